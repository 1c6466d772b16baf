// The built viewer page in headless Chromium (SwiftShader WebGL), served by a tiny static server.
import assert from 'node:assert/strict';
import {after, before, test} from 'node:test';

import {browserTestTimeoutMs, canvasStats, closeBrowser, closePage, launchBrowser, newPage, readFixture, requireBuiltViewer, screenshotStats, serveStatic,
        waitReady} from './helpers.mjs';

let browser;
before(async () => {
  requireBuiltViewer();
  browser = await launchBrowser();
});
after(async () => {
  await closeBrowser(browser);
});

async function openWith(graphText) {
  const server = await serveStatic(graphText);
  let page;
  try {
    page = await newPage(browser);
    await page.goto(server.url);
    return {page, server};
  } catch (e) {
    if (page) await closePage(page);
    await server.close();
    throw e;
  }
}

const limits = {timeout: browserTestTimeoutMs};

test('drawn node and edge counts equal the graph and the screenshot is not blank', limits, async () => {
  const text = readFixture('small_graph.json');
  const graph = JSON.parse(text);
  const {page, server} = await openWith(text);
  try {
    await waitReady(page);
    const counts = await page.evaluate(() => window.__g2n.counts);
    const members = graph.regions.reduce((n, r) => n + r.objects.length, 0);
    assert.deepEqual(counts, {
      objects: graph.objects.length,
      regions: graph.regions.length,
      site: 1,
      relations: graph.relations.length,
      hierarchy: graph.site.regions.length + members,
      connections: graph.connections.length,
      voxels: graph.voxels.points.length,
      trajectory: graph.trajectory.length,
    });
    assert.match(await page.textContent('#summary'), /9 objects · 2 regions · 7 relations/);
    assert.ok(await page.evaluate(() => window.__g2n.labelsPlaced()) >= 5, 'labels are drawn');

    const shot = await screenshotStats(page, 'viewer_small_graph.png');
    const canvas = await canvasStats(page);
    // A cleared canvas has variance 0; boxes, edges, grid and labels give far more than 50.
    assert.ok(canvas.variance > 50, `WebGL canvas looks blank (variance ${canvas.variance.toFixed(1)})`);
    assert.ok(shot.variance > 50 && shot.distinctColors > 50,
              `screenshot looks blank: ${JSON.stringify(shot)}`);
    const noLayers = await page.evaluate(async () => {
      for (const l of ['objects', 'relations', 'regions', 'site', 'hierarchy', 'connections', 'voxels',
                       'trajectory', 'labels', 'edgeLabels']) window.__g2n.setLayer(l, false);
      await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
      return window.__g2n.counts;
    });
    assert.equal(Object.values(noLayers).reduce((a, b) => a + b, 0), 0);
    const empty = await canvasStats(page);
    assert.ok(empty.variance < canvas.variance / 3, 'hiding every layer visibly empties the canvas');
  } finally {
    await closePage(page);
    await server.close();
  }
});

test('clicking an object opens its attribute panel; clicking empty space closes it', limits, async () => {
  const {page, server} = await openWith(readFixture('small_graph.json'));
  try {
    await waitReady(page);
    assert.equal(await page.isVisible('#panel'), false);
    const at = await page.evaluate(() => window.__g2n.screenPosition('object', 10));
    assert.ok(at.visible, 'the refrigerator is in view');
    await page.mouse.click(at.x, at.y);
    await page.waitForSelector('#panel:not([hidden])');
    assert.equal(await page.getAttribute('#panel', 'data-object-id'), '10');
    const panel = await page.textContent('#panel');
    for (const want of ['refrigerator_10', 'refrigerator (id 72)', 'confidence', '0.88', 'observations', '11',
                        'first seen', 'keyframe 6', 'last seen', 'keyframe 26', 'kitchen (2)',
                        'Relations (1)', 'beside → dining_table_12']) {
      assert.ok(panel.includes(want), `panel shows "${want}": ${panel}`);
    }
    // Following a relation selects the other object.
    await page.click('#panel li.rel');
    assert.equal(await page.getAttribute('#panel', 'data-object-id'), '12');
    await page.mouse.click(1190, 790);
    await page.waitForSelector('#panel', {state: 'hidden'});
  } finally {
    await closePage(page);
    await server.close();
  }
});

test('predicate toggles and search filter what is drawn', limits, async () => {
  const {page, server} = await openWith(readFixture('small_graph.json'));
  try {
    await waitReady(page);
    await page.uncheck('#predicates input[data-predicate="on"]');
    assert.equal(await page.evaluate(() => window.__g2n.counts.relations), 4);
    assert.match(await page.textContent('#summary'), /\(4 shown\)/);
    await page.click('#pred-none');
    assert.equal(await page.evaluate(() => window.__g2n.counts.relations), 0);
    await page.click('#pred-all');
    assert.equal(await page.evaluate(() => window.__g2n.counts.relations), 7);
    await page.uncheck('#layers input[data-layer="regions"]');
    assert.equal(await page.evaluate(() => window.__g2n.counts.regions), 0);

    await page.fill('#search', 'table');
    assert.equal(await page.textContent('#search-info'), '2 matches');
    await page.press('#search', 'Enter');
    assert.equal(await page.getAttribute('#panel', 'data-object-id'), '4');
    await page.fill('#search', 'zebra');
    assert.equal(await page.textContent('#search-info'), 'no match');
  } finally {
    await closePage(page);
    await server.close();
  }
});

test('a big graph drops arrowheads and predicate labels while the camera moves, and restores them', limits,
     async () => {
  const {generateGraph} = await import('./bench_viewer.mjs');
  const graph = generateGraph(400, 2500);
  const {page, server} = await openWith(JSON.stringify(graph));
  try {
    await waitReady(page);
    const still = await page.evaluate(() => window.__g2n.detail);
    assert.equal(still.reduced, false);
    assert.equal(still.cones, true);
    const counts = await page.evaluate(() => window.__g2n.counts);
    assert.equal(counts.objects, 400);
    assert.equal(counts.relations, 2500);
    assert.deepEqual({boxEdges: still.boxEdges, labels: still.labels, relationLines: still.relationLines,
                      hierarchyLines: still.hierarchyLines},
                     {boxEdges: true, labels: true, relationLines: 2500, hierarchyLines: counts.hierarchy});
    assert.ok(await page.evaluate(() => window.__g2n.labelsPlaced()) > 0);
    // A real drag through OrbitControls: start → reduced detail, end → full detail again.
    await page.mouse.move(600, 400);
    await page.mouse.down();
    await page.mouse.move(660, 420, {steps: 4});
    const moving = await page.evaluate(() => window.__g2n.detail);
    assert.equal(moving.moving, true);
    assert.equal(moving.reduced, true);
    assert.equal(moving.cones, false);
    assert.equal(moving.boxEdges, false);
    assert.equal(moving.labels, false);
    assert.equal(moving.relationLines, 2000, 'an even sample of the relation lines while moving');
    // Site-region edges all stay; of the region-object ones at most 400.
    assert.equal(moving.hierarchyLines, Math.min(counts.hierarchy, graph.site.regions.length + 400));
    if (moving.software) assert.equal(moving.pixelRatio, still.pixelRatio / 2);
    // The hidden overlay is not left holding a stale picture.
    assert.equal(await page.evaluate(() => window.__g2n.labelsPlaced()), 0);
    await page.mouse.up();
    // Full detail comes back shortly after the drag ends (REST_DELAY_MS, 150 ms).
    await page.waitForFunction(() => !window.__g2n.detail.moving, null, {timeout: 5000});
    const after = await page.evaluate(() => window.__g2n.detail);
    assert.deepEqual(after, still);
    assert.deepEqual(await page.evaluate(() => window.__g2n.counts), counts);
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    assert.ok(await page.evaluate(() => window.__g2n.labelsPlaced()) > 0, 'labels are drawn again at rest');
    // A wheel step is a start/end pair: drawn at motion detail, then at full detail once at rest.
    await page.mouse.wheel(0, 120);
    await page.waitForFunction(() => window.__g2n.detail.moving, null, {timeout: 5000});
    await page.waitForFunction(() => !window.__g2n.detail.moving, null, {timeout: 5000});
    assert.deepEqual(await page.evaluate(() => window.__g2n.detail), still);
  } finally {
    await closePage(page);
    await server.close();
  }
});

// A graph with no objects yet (the first keyframes of a run, or an empty room) is an empty scene.
for (const [name, graph] of [
  ['no objects, no regions', {format: 'graph2nav/1', objects: [], relations: []}],
  ['regions and site but no objects', {format: 'graph2nav/1', site: {id: 'site', name: 'lab', regions: [1]},
                                       regions: [{id: 1, kind: 'room', name: 'office', objects: [],
                                                  polygon: [[0, 0], [4, 0], [4, 3], [0, 3]]}],
                                       objects: [], relations: []}],
]) {
  test(`a graph with ${name} shows an empty scene, not an error`, limits, async () => {
    const {page, server} = await openWith(JSON.stringify(graph));
    try {
      await waitReady(page);
      const regions = graph.regions?.length ?? 0;
      assert.deepEqual(await page.evaluate(() => window.__g2n.counts), {
        objects: 0, regions, site: graph.site ? 1 : 0, relations: 0, hierarchy: regions, connections: 0, voxels: 0,
        trajectory: 0});
      assert.match(await page.textContent('#summary'), new RegExp(`^0 objects · ${regions} regions · 0 relations`));
      assert.equal(await page.isVisible('#message'), false);
      // Drag, click into the scene, zoom: still no error.
      await page.mouse.move(500, 400);
      await page.mouse.down();
      await page.mouse.move(560, 430, {steps: 3});
      await page.mouse.up();
      await page.mouse.click(500, 400);
      await page.mouse.wheel(0, 200);
      await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
      const selected = await page.evaluate(() => window.__g2n.selected);
      assert.ok(selected === null || selected.kind !== 'object', JSON.stringify(selected));
      assert.equal(await page.evaluate(() => window.__g2n.error), null);
      assert.deepEqual(page.logs.filter((l) => /error/i.test(l) && !/Failed to load resource/.test(l)), []);
      // The floor grid is drawn: not a blank canvas.
      assert.ok((await canvasStats(page)).variance > 0.5);
      await screenshotStats(page, `viewer_empty_${regions}_regions.png`);
    } finally {
      await closePage(page);
      await server.close();
    }
  });
}

for (const [name, pattern] of [
  ['truncated.json', /malformed JSON.*line \d+.*column \d+.*cut short/s],
  ['missing_centroid.json', /objects\[1\]\.centroid: expected an array of 3 numbers/],
  ['dangling_relation.json', /relations\[0\]\.object: no object with id 999/],
]) {
  test(`${name} shows a readable message instead of a blank canvas`, limits, async () => {
    const {page, server} = await openWith(readFixture(name));
    try {
      await page.waitForFunction(() => window.__g2n && window.__g2n.error);
      await page.waitForSelector('#message:not([hidden])');
      const message = await page.textContent('#message');
      assert.match(message, /Could not show this scene graph/);
      assert.match(message, pattern);
      assert.equal(await page.evaluate(() => window.__g2n.ready), false);
      await screenshotStats(page, `viewer_error_${name.replace('.json', '')}.png`);
    } finally {
      await closePage(page);
      await server.close();
    }
  });
}
