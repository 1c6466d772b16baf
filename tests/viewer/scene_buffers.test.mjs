// The viewer's static buffers without a browser: merged copies (boxes, arrowheads) and the spread
// order that lets a moving frame draw an even sample of the edges.
import assert from 'node:assert/strict';
import {test} from 'node:test';

// scene.js resolves 'three' from viewer/node_modules; the same file here, so one three.js instance.
import * as THREE from '../../viewer/node_modules/three/build/three.module.js';

import {lambertShade, mergedCopies, spreadOrder} from '../../viewer/src/scene.js';

const UNIT_BOX = new THREE.BoxGeometry(1, 1, 1);

test('zero copies give an empty, drawable geometry (a graph with no objects)', () => {
  const g = mergedCopies(UNIT_BOX, 0, () => assert.fail('no matrix for zero copies'),
                         () => assert.fail('no colour for zero copies'));
  assert.equal(g.attributes.position.count, 0);
  assert.equal(g.index.count, 0);
  assert.equal(g.userData.trianglesPerCopy, 12);
  assert.equal(g.index.count / (3 * g.userData.trianglesPerCopy), 0, 'counts() reads 0 objects');
  assert.ok(g.boundingSphere.isEmpty(), 'an empty bounding sphere: frustum-culled, never NaN');
  // A ray through the origin hits nothing and does not throw.
  const mesh = new THREE.Mesh(g, new THREE.MeshBasicMaterial());
  const ray = new THREE.Raycaster(new THREE.Vector3(0, 0, 10), new THREE.Vector3(0, 0, -1));
  assert.deepEqual(ray.intersectObject(mesh), []);
});

test('each copy is the template moved by its matrix, with its colour, and a hit maps back to it', () => {
  const at = [[0, 0, 0], [5, 0, 0], [0, 7, 1]];
  const colors = [new THREE.Color(1, 0, 0), new THREE.Color(0, 1, 0), new THREE.Color(0, 0, 1)];
  const matrices = at.map(([x, y, z], i) => new THREE.Matrix4().makeScale(i + 1, 1, 1).setPosition(x, y, z));
  const g = mergedCopies(UNIT_BOX, 3, (i) => matrices[i], (i) => colors[i]);
  const n = UNIT_BOX.attributes.position.count;
  assert.equal(g.attributes.position.count, 3 * n);
  assert.equal(g.index.count, 3 * UNIT_BOX.index.count);
  const v = new THREE.Vector3();
  for (let i = 0; i < 3; ++i) {
    const box = new THREE.Box3();
    for (let k = 0; k < n; ++k) box.expandByPoint(v.fromBufferAttribute(g.attributes.position, i * n + k));
    assert.deepEqual(box.getCenter(new THREE.Vector3()).toArray(), at[i]);
    assert.deepEqual(box.getSize(new THREE.Vector3()).toArray(), [i + 1, 1, 1]);
    assert.deepEqual([g.attributes.color.getX(i * n), g.attributes.color.getY(i * n), g.attributes.color.getZ(i * n)],
                     colors[i].toArray());
    for (let k = i * n; k < (i + 1) * n; ++k) assert.ok(g.index.array.indexOf(k) >= 0);
  }
  for (let k = 0; k < g.index.count; ++k) {
    const copy = Math.floor(k / 3 / g.userData.trianglesPerCopy);
    assert.equal(Math.floor(g.index.array[k] / n), copy, 'triangle k belongs to copy floor(k / 3 / trianglesPerCopy)');
  }
  // Picking as the viewer does it: faceIndex / trianglesPerCopy.
  const mesh = new THREE.Mesh(g, new THREE.MeshBasicMaterial());
  const ray = new THREE.Raycaster(new THREE.Vector3(5, 0, 10), new THREE.Vector3(0, 0, -1));
  const hit = ray.intersectObject(mesh)[0];
  assert.equal(Math.floor(hit.faceIndex / g.userData.trianglesPerCopy), 1);
  // Normals follow the (non-uniform) scale and stay unit length.
  for (let k = 0; k < g.attributes.normal.count; ++k) {
    assert.ok(Math.abs(v.fromBufferAttribute(g.attributes.normal, k).length() - 1) < 1e-6);
  }
});

test('baked shading multiplies each vertex colour and follows the lights like Lambert', () => {
  const shade = new Float32Array(UNIT_BOX.attributes.position.count * 3).map((_, i) => 0.1 + (i % 7) / 10);
  const g = mergedCopies(UNIT_BOX, 2, () => new THREE.Matrix4(), () => new THREE.Color(0.5, 1, 0.25), shade);
  const n = UNIT_BOX.attributes.position.count;
  for (let k = 0; k < 2 * n; ++k) {
    const t = (k % n) * 3;
    assert.ok(Math.abs(g.attributes.color.getX(k) - 0.5 * shade[t]) < 1e-6);
    assert.ok(Math.abs(g.attributes.color.getY(k) - 1 * shade[t + 1]) < 1e-6);
    assert.ok(Math.abs(g.attributes.color.getZ(k) - 0.25 * shade[t + 2]) < 1e-6);
  }
  assert.equal(g.userData.shade, shade);
  const sky = new THREE.HemisphereLight(0xffffff, 0x000000, Math.PI);  // up: +y
  const sun = new THREE.DirectionalLight(0xff0000, Math.PI);
  sun.position.set(0, 0, 1);
  const up = lambertShade(new THREE.Vector3(0, 1, 0), [sky]);
  const down = lambertShade(new THREE.Vector3(0, -1, 0), [sky]);
  assert.deepEqual(up.map((x) => +x.toFixed(6)), [1, 1, 1]);
  assert.deepEqual(down, [0, 0, 0]);
  assert.deepEqual(lambertShade(new THREE.Vector3(0, 0, 1), [sun]).map((x) => +x.toFixed(6)), [1, 0, 0]);
  assert.deepEqual(lambertShade(new THREE.Vector3(0, 0, -1), [sun]), [0, 0, 0], 'no light from behind');
});

test('spreadOrder is a permutation whose prefixes sample the whole range evenly', () => {
  for (const n of [0, 1, 2, 3, 10, 97, 1000, 10000, 12345]) {
    const order = spreadOrder(n);
    assert.equal(order.length, n);
    const seen = new Uint8Array(n);
    for (const k of order) {
      assert.ok(k < n && !seen[k], `n=${n}: ${k} twice or out of range`);
      seen[k] = 1;
    }
    if (n < 1000) continue;
    // The first 20 % hit every tenth of the range about equally often (within 25 %).
    const prefix = Math.floor(n / 5);
    const bins = new Array(10).fill(0);
    for (let i = 0; i < prefix; ++i) bins[Math.floor((order[i] * 10) / n)] += 1;
    for (const b of bins) assert.ok(Math.abs(b - prefix / 10) <= prefix / 40, `n=${n}: bins ${bins}`);
  }
});
