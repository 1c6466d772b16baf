// The graph2nav/1 reader of the viewer, without a browser: fixtures parse, bad input names the field.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {parseGraph, parseGraphText, search} from '../../viewer/src/graph_model.js';
import {readFixture} from './helpers.mjs';

test('small fixture parses with every layer resolved', () => {
  const text = readFixture('small_graph.json');
  const raw = JSON.parse(text);
  const m = parseGraphText(text, 'small_graph.json');
  assert.equal(m.objects.length, raw.objects.length);
  assert.equal(m.regions.length, raw.regions.length);
  assert.equal(m.relations.length, raw.relations.length);
  assert.equal(m.connections.length, 1);
  assert.equal(m.site.regions.length, 2);
  assert.equal(m.trajectory.length, raw.trajectory.length);
  assert.equal(m.voxels.count, raw.voxels.points.length);
  const cup = m.objectIndex.get(5);
  assert.equal(cup.region.name, 'office');
  assert.deepEqual(cup.outgoing.map((r) => `${r.predicate} ${r.object.id}`).sort(), ['beside 6', 'on 4']);
  assert.equal(m.objectIndex.get(9).region, null, 'the door has region null');
  assert.equal([...m.predicates.values()].reduce((a, b) => a + b, 0), raw.relations.length);
  assert.deepEqual(m.warnings, []);
});

test('truncated JSON says it is malformed and looks cut short', () => {
  assert.throws(() => parseGraphText(readFixture('truncated.json'), 'truncated.json'),
                /truncated\.json: malformed JSON .*cut short/);
});

test('a missing field is named with its index', () => {
  assert.throws(() => parseGraphText(readFixture('missing_centroid.json'), 'g.json'),
                /g\.json: objects\[1\]\.centroid: expected an array of 3 numbers, got nothing/);
});

test('a relation to an unknown object is named', () => {
  assert.throws(() => parseGraphText(readFixture('dangling_relation.json'), 'g.json'),
                /relations\[0\]\.object: no object with id 999/);
});

test('other bad inputs give one clear message each', () => {
  const base = () => JSON.parse(readFixture('small_graph.json'));
  const cases = [
    [() => '', /the file is empty/],
    [() => '[1, 2]', /expected a JSON object at the top level/],
    [() => JSON.stringify({...base(), format: 'spark_dsg'}), /format: expected "graph2nav\/1", got "spark_dsg"/],
    [() => JSON.stringify({...base(), objects: {}}), /objects: expected an array/],
    [() => { const g = base(); g.objects[2].aabb.min = [0, 0]; return JSON.stringify(g); }, /objects\[2\]\.aabb\.min/],
    [() => { const g = base(); g.objects[0].aabb.min[2] = 5; return JSON.stringify(g); }, /objects\[0\]\.aabb: min\[2\]/],
    [() => { const g = base(); g.objects[1].id = g.objects[0].id; return JSON.stringify(g); }, /objects\[1\]\.id: duplicate/],
    [() => { const g = base(); g.regions[1].objects.push(77); return JSON.stringify(g); }, /regions\[1\]\.objects\[3\]: no object with id 77/],
    [() => { const g = base(); g.objects[0].region = 42; return JSON.stringify(g); }, /objects\[0\]\.region: no region with id 42/],
    [() => { const g = base(); g.connections[0].b = 8; return JSON.stringify(g); }, /connections\[0\]\.b: no region/],
    [() => { const g = base(); g.voxels.size = 0; return JSON.stringify(g); }, /voxels\.size/],
    [() => { const g = base(); g.trajectory[3] = [1, 'x', 2]; return JSON.stringify(g); }, /trajectory\[3\]/],
    [() => { const g = base(); g.relations[2].predicate = ''; return JSON.stringify(g); }, /relations\[2\]\.predicate/],
  ];
  for (const [make, pattern] of cases) assert.throws(() => parseGraphText(make(), 'g.json'), pattern);
});

test('a minimal graph (only format and objects) is enough; missing boxes are drawn from size', () => {
  const m = parseGraph({format: 'graph2nav/1', objects: [{id: 1, class: 'cup', centroid: [0, 0, 1], size: [0.2, 0.2, 0.4]}]});
  assert.equal(m.objects[0].name, 'cup_1');
  assert.deepEqual(m.objects[0].min.map((v) => +v.toFixed(3)), [-0.1, -0.1, 0.8]);
  assert.equal(m.warnings.length, 1);
  assert.equal(m.site, null);
});

test('search ranks exact and prefix matches first and finds regions', () => {
  const m = parseGraphText(readFixture('small_graph.json'));
  const r = search(m, 'table');
  assert.equal(r.total, 2);
  assert.equal(r.hits[0].item.className, 'table');
  assert.equal(search(m, 'KITCH').hits[0].kind, 'region');
  assert.equal(search(m, '  ').total, 0);
  assert.equal(search(m, 'zebra').total, 0);
});
