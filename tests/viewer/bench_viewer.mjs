// Viewer benchmark (not a test): a generated graph of 2,000 objects and 10,000 relation edges in
// headless Chromium with SwiftShader (software WebGL). Prints load time (navigation start → first
// frame drawn: fetch, parse, check, build, render) and orbit frame times, each page load measured
// once, medians over G2N_BENCH_RUNS (5) loads. Run: cd viewer && npm run bench
import {writeFileSync} from 'node:fs';

import {artefactPath, closeBrowser, closePage, launchBrowser, newPage, requireBuiltViewer, serveStatic, waitReady} from './helpers.mjs';

const OBJECTS = Number(process.env.G2N_BENCH_OBJECTS || 2000);
const EDGES = Number(process.env.G2N_BENCH_EDGES || 10000);
const RUNS = Number(process.env.G2N_BENCH_RUNS || 5);
const FRAMES = Number(process.env.G2N_BENCH_FRAMES || 60);  // one turn around the target, while moving
const STILL_FRAMES = Number(process.env.G2N_BENCH_STILL_FRAMES || 20);

// Deterministic generator (mulberry32) so every run draws the same scene.
function rng(seed) {
  return () => {
    seed |= 0;
    seed = (seed + 0x6d2b79f5) | 0;
    let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

export function generateGraph(objects, edges, seed = 7) {
  const rand = rng(seed);
  const classes = ['chair', 'table', 'cup', 'bottle', 'couch', 'bed', 'tv', 'laptop', 'book', 'plant', 'door', 'sink'];
  const predicates = ['on', 'beside', 'in front of', 'over', 'under', 'in', 'behind', 'near'];
  const side = Math.ceil(Math.sqrt(objects / 4));  // a campus of rooms, 4 objects per 2x2 m cell
  const regions = [];
  const roomsPerSide = Math.max(1, Math.ceil(side / 5));
  const roomSize = (side * 2) / roomsPerSide;
  for (let i = 0; i < roomsPerSide * roomsPerSide; ++i) {
    const x0 = (i % roomsPerSide) * roomSize;
    const y0 = Math.floor(i / roomsPerSide) * roomSize;
    regions.push({id: i + 1, kind: 'room', name: `room_${i + 1}`, objects: [],
                  polygon: [[x0, y0], [x0 + roomSize, y0], [x0 + roomSize, y0 + roomSize], [x0, y0 + roomSize]],
                  centroid: [x0 + roomSize / 2, y0 + roomSize / 2, 0]});
  }
  const objs = [];
  for (let i = 0; i < objects; ++i) {
    const c = Math.floor(rand() * classes.length);
    const x = rand() * side * 2;
    const y = rand() * side * 2;
    const sx = 0.2 + rand() * 0.8;
    const sy = 0.2 + rand() * 0.8;
    const sz = 0.2 + rand() * 1.5;
    const region = regions[Math.min(roomsPerSide - 1, Math.floor(x / roomSize)) +
                           Math.min(roomsPerSide - 1, Math.floor(y / roomSize)) * roomsPerSide];
    const id = i + 1;
    region.objects.push(id);
    objs.push({id, name: `${classes[c]}_${id}`, class: classes[c], class_id: c, confidence: 0.5 + rand() * 0.5,
               centroid: [x, y, sz / 2], aabb: {min: [x - sx / 2, y - sy / 2, 0], max: [x + sx / 2, y + sy / 2, sz]},
               size: [sx, sy, sz], voxel_count: 100, observations: 1 + Math.floor(rand() * 30),
               first_seen: {keyframe: 0, stamp: 0}, last_seen: {keyframe: 10, stamp: 5}, region: region.id,
               layer: sz > 1 ? 'large' : 'small'});
  }
  const relations = [];
  for (let i = 0; i < edges; ++i) {
    const s = Math.floor(rand() * objects);
    // Relations join nearby objects, as in a real graph.
    const o = Math.min(objects - 1, Math.max(0, s + 1 + Math.floor(rand() * 20) - 10));
    relations.push({subject: objs[s].id, object: objs[o === s ? (s + 1) % objects : o].id,
                    predicate: predicates[Math.floor(rand() * predicates.length)], confidence: rand(), support: 3,
                    source: 'fused'});
  }
  return {format: 'graph2nav/1', site: {id: 'site', name: 'campus', regions: regions.map((r) => r.id)}, regions,
          objects: objs, relations};
}

const LAYERS = ['objects', 'relations', 'regions', 'site', 'hierarchy', 'connections', 'labels', 'edgeLabels'];

// Frame times of one loaded page: as during a user's drag (level of detail on), at rest (full
// detail), both again with every layer hidden (the floor of clear + composite + read-back at the
// same resolution), and a drag without read-back (frames pipelined, rAF interval).
async function measureFrames(page) {
  await page.evaluate(() => window.__g2n.benchOrbit(10));  // warm-up (shader compiles)
  const moving = await page.evaluate((n) => window.__g2n.benchOrbit(n, {moving: true}), FRAMES);
  const movingPipelined = await page.evaluate((n) => window.__g2n.benchOrbit(n, {moving: true, finish: false}), FRAMES);
  const still = await page.evaluate((n) => window.__g2n.benchOrbit(n, {moving: false}), STILL_FRAMES);
  const empty = await page.evaluate(async ({n, layers}) => {
    for (const l of layers) window.__g2n.setLayer(l, false);
    const movingFloor = await window.__g2n.benchOrbit(n, {moving: true});
    const stillFloor = await window.__g2n.benchOrbit(n, {moving: false});
    for (const l of layers) window.__g2n.setLayer(l, true);
    return {movingFloor, stillFloor};
  }, {n: STILL_FRAMES, layers: LAYERS});
  return {moving, movingPipelined, still, emptyMoving: empty.movingFloor, emptyStill: empty.stillFloor};
}

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length ? s[Math.floor(s.length / 2)] : null;
};
const round1 = (x) => Math.round(x * 10) / 10;

async function main() {
  requireBuiltViewer();
  const graph = generateGraph(OBJECTS, EDGES);
  const text = JSON.stringify(graph);
  const server = await serveStatic(text);
  const browser = await launchBrowser();
  const os = await import('node:os');
  const loadBefore = os.loadavg().map((x) => +x.toFixed(2));
  const runs = [];
  let counts = null;
  try {
    for (let run = 0; run < RUNS; ++run) {
      const page = await newPage(browser, {width: 1280, height: 800});
      const t0 = Date.now();
      await page.goto(server.url);
      await waitReady(page, 60000);
      const wall = Date.now() - t0;
      const {loadMs, timings} = await page.evaluate(() => ({loadMs: window.__g2n.loadMs, timings: window.__g2n.timings}));
      counts = await page.evaluate(() => window.__g2n.counts);
      const frames = await measureFrames(page);
      const r = {loadMs: round1(loadMs), wallMs: wall, timings,
                 movingP50: round1(frames.moving.render.p50), movingP95: round1(frames.moving.render.p95),
                 movingPipelinedIntervalP50: round1(frames.movingPipelined.interval.p50),
                 stillP50: round1(frames.still.render.p50), emptyMovingP50: round1(frames.emptyMoving.render.p50),
                 emptyStillP50: round1(frames.emptyStill.render.p50)};
      runs.push(r);
      console.error(`run ${run + 1}/${RUNS}: ${JSON.stringify({...r, timings: undefined})}`);
      if (run === RUNS - 1) await page.screenshot({path: artefactPath('bench_2000_objects.png')});
      await closePage(page);
    }
  } finally {
    await closeBrowser(browser);
    await server.close();
  }
  const med = (key) => round1(median(runs.map((r) => r[key])));
  const result = {objects: OBJECTS, edges: EDGES, jsonBytes: text.length, viewport: '1280x800', runs: RUNS,
                  framesMoving: FRAMES, framesStill: STILL_FRAMES, counts,
                  median: {loadMs: med('loadMs'), movingP50: med('movingP50'), movingP95: med('movingP95'),
                           movingPipelinedIntervalP50: med('movingPipelinedIntervalP50'), stillP50: med('stillP50'),
                           emptyMovingP50: med('emptyMovingP50'), emptyStillP50: med('emptyStillP50'),
                           movingOverEmptyMoving: round1(median(runs.map((r) => r.movingP50 / r.emptyMovingP50))),
                           stillOverEmptyStill: round1(median(runs.map((r) => r.stillP50 / r.emptyStillP50)))},
                  runsDetail: runs, loadAverageBefore: loadBefore,
                  loadAverageAfter: os.loadavg().map((x) => +x.toFixed(2)), date: new Date().toISOString()};
  writeFileSync(artefactPath('bench_viewer.json'), JSON.stringify(result, null, 1));
  console.log(JSON.stringify({...result, runsDetail: undefined}, null, 1));
}

if (import.meta.url === `file://${process.argv[1]}`) await main();
