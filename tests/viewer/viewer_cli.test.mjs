// The viewer as graph2nav serves and exports it: `graph2nav view` (with live updates pushed over
// server-sent events when graph.json changes) and the self-contained page of `export-html`.
import assert from 'node:assert/strict';
import {copyFileSync, mkdtempSync, readFileSync, renameSync, rmSync, writeFileSync} from 'node:fs';
import {tmpdir} from 'node:os';
import {join} from 'node:path';
import {after, before, test} from 'node:test';
import {pathToFileURL} from 'node:url';

import {artefactPath, browserTestTimeoutMs, canvasStats, closeBrowser, closePage, fixture, launchBrowser, newPage, readFixture, requireBuiltViewer, runCli,
        screenshotStats, startView, viewerDir, waitReady} from './helpers.mjs';

let browser;
let work;
before(async () => {
  requireBuiltViewer();
  browser = await launchBrowser();
  work = mkdtempSync(join(tmpdir(), 'g2n-viewer-'));
});
after(async () => {
  await closeBrowser(browser);
  if (work) rmSync(work, {recursive: true, force: true});
});

test('graph2nav view serves the page on 127.0.0.1 and the live view receives an update', {timeout: browserTestTimeoutMs}, async () => {
  const runDir = join(work, 'run');
  const graphPath = join(runDir, 'graph.json');
  rmSync(runDir, {recursive: true, force: true});
  await import('node:fs').then((fs) => fs.mkdirSync(runDir));
  copyFileSync(fixture('small_graph.json'), graphPath);
  const view = await startView([runDir, '--port', '0', '--exit-after', '60', '--viewer-dir', viewerDir]);
  const page = await newPage(browser);
  try {
    assert.match(view.url, /^http:\/\/127\.0\.0\.1:\d+\/$/);
    await page.goto(view.url);
    await waitReady(page);
    assert.equal(await page.evaluate(() => window.__g2n.counts.objects), 9);
    await page.waitForFunction(() => window.__g2n.live, null, {timeout: 10000});

    // A run rewrites graph.json (atomically): the page must grow without a reload.
    const grown = readFixture('small_graph_grown.json');
    writeFileSync(`${graphPath}.tmp`, grown);
    renameSync(`${graphPath}.tmp`, graphPath);
    await page.waitForFunction(() => window.__g2n.counts.objects === 10, null, {timeout: 15000});
    const state = await page.evaluate(() => ({counts: window.__g2n.counts, updates: window.__g2n.updates,
                                              version: window.__g2n.version}));
    assert.equal(state.counts.relations, JSON.parse(grown).relations.length);
    assert.ok(state.updates >= 1 && state.version >= 2, JSON.stringify(state));
    assert.match(await page.textContent('#live'), /live · update \d+/);

    // A half-written file is not published: the page keeps the last good graph.
    writeFileSync(graphPath, grown.slice(0, 200));
    await new Promise((r) => setTimeout(r, 1200));
    assert.equal(await page.evaluate(() => window.__g2n.counts.objects), 10);
    await screenshotStats(page, 'viewer_live_after_update.png');
  } finally {
    await closePage(page);
    const code = await view.stop();
    assert.equal(code, 0, 'graph2nav view exits 0 on Ctrl-C');
  }
});

test('export-html writes one self-contained page that works from file://', {timeout: browserTestTimeoutMs}, async () => {
  const out = artefactPath('exported_small_graph.html');
  const result = await runCli(['export-html', fixture('small_graph.json'), '-o', out, '--viewer-dir', viewerDir]);
  assert.equal(result.code, 0, result.stderr);
  assert.match(result.stdout, /wrote .*9 objects, 2 regions, 7 relations/);
  const html = readFileSync(out, 'utf8');
  assert.doesNotMatch(html, /<script[^>]+src=/, 'no external scripts');
  assert.doesNotMatch(html, /<link[^>]+href=/, 'no external styles');

  const page = await newPage(browser);
  const requests = [];
  page.on('request', (r) => requests.push(r.url()));
  try {
    await page.goto(pathToFileURL(out).href);
    await waitReady(page);
    const graph = JSON.parse(readFixture('small_graph.json'));
    const counts = await page.evaluate(() => window.__g2n.counts);
    assert.equal(counts.objects, graph.objects.length);
    assert.equal(counts.regions, graph.regions.length);
    assert.equal(counts.relations, graph.relations.length);
    assert.ok((await canvasStats(page)).variance > 50, 'the exported page draws the graph');
    assert.deepEqual(requests.filter((u) => !u.startsWith('file:') && !u.startsWith('data:')), [],
                     'nothing is fetched from the network');
    await screenshotStats(page, 'viewer_exported_file_url.png');
  } finally {
    await closePage(page);
  }
});

test('export-html keeps script-like text in names inert', {timeout: browserTestTimeoutMs}, async () => {
  const graph = JSON.parse(readFixture('small_graph.json'));
  graph.objects[0].name = '</script><script>window.__pwned = 1</script>';
  const input = join(work, 'hostile.json');
  writeFileSync(input, JSON.stringify(graph));
  const out = join(work, 'hostile.html');
  const result = await runCli(['export-html', input, '-o', out, '--viewer-dir', viewerDir]);
  assert.equal(result.code, 0, result.stderr);
  const page = await newPage(browser);
  try {
    await page.goto(pathToFileURL(out).href);
    await waitReady(page);
    assert.equal(await page.evaluate(() => window.__pwned), undefined);
    assert.equal(await page.evaluate(() => window.__g2n.counts.objects), graph.objects.length);
  } finally {
    await closePage(page);
  }
});
