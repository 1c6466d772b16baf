// Shared pieces of the viewer's browser tests: Debian's Chromium driven by playwright-core
// (installed in viewer/node_modules), a tiny static server for fixtures, the graph2nav CLI.
import {spawn} from 'node:child_process';
import {existsSync, mkdirSync, readFileSync} from 'node:fs';
import {createServer} from 'node:http';
import {createRequire} from 'node:module';
import {dirname, join, resolve} from 'node:path';
import {fileURLToPath} from 'node:url';

export const testsDir = dirname(fileURLToPath(import.meta.url));
export const repoRoot = resolve(testsDir, '../..');
export const viewerDir = process.env.G2N_VIEWER_DIR || join(repoRoot, 'viewer/dist');
export const fixturesDir = join(testsDir, 'fixtures');
export const artefactDir = process.env.G2N_ARTEFACT_DIR || join(repoRoot, 'build', 'viewer-artefacts');
export const cliPath = process.env.G2N_CLI || join(repoRoot, 'build/bin/graph2nav');
export const chromiumPath = process.env.G2N_CHROMIUM || '/usr/bin/chromium';

const require = createRequire(join(repoRoot, 'viewer/package.json'));

export function requireBuiltViewer() {
  const index = join(viewerDir, 'index.html');
  if (!existsSync(index)) {
    throw new Error(`viewer not built: ${index} is missing (run: cd viewer && npm ci && npm run build)`);
  }
  return index;
}

export function fixture(name) {
  return join(fixturesDir, name);
}

export function readFixture(name) {
  return readFileSync(fixture(name), 'utf8');
}

export function artefactPath(name) {
  mkdirSync(artefactDir, {recursive: true});
  return join(artefactDir, name);
}

// Headless Chromium with WebGL in software (SwiftShader); no network, fresh profile.
export async function launchBrowser() {
  let chromium;
  try {
    ({chromium} = require('playwright-core'));
  } catch (e) {
    throw new Error(`playwright-core is not installed in viewer/node_modules (run: cd viewer && npm ci): ${e.message}`);
  }
  if (!existsSync(chromiumPath)) throw new Error(`Chromium not found at ${chromiumPath} (Debian package chromium)`);
  return chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking',
           '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--ignore-gpu-blocklist'],
  });
}

// A page in its own context; closePage() closes both, so no context (and none of its sockets to
// the fixture server) outlives its test.
// Closes the browser but gives up waiting after a while: a wedged Chromium must not keep the
// test process (and so the ctest entry) alive after every test has reported.
export async function closeBrowser(browser, waitMs = 15000) {
  if (!browser) return;
  let timer;
  const gaveUp = new Promise((ok) => { timer = setTimeout(() => ok('timeout'), waitMs); });
  const outcome = await Promise.race([browser.close().then(() => 'closed'), gaveUp]);
  clearTimeout(timer);
  if (outcome === 'timeout') {
    console.error(`Chromium did not close within ${waitMs} ms; killing it`);
    try { browser.process?.()?.kill('SIGKILL'); } catch {}
  }
}

export async function newPage(browser, {width = 1200, height = 800} = {}) {
  const context = await browser.newContext({viewport: {width, height}});
  context.setDefaultTimeout(30000);
  const page = await context.newPage();
  const logs = [];
  page.on('console', (m) => logs.push(`${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
  page.logs = logs;
  return page;
}

export async function closePage(page) {
  await page.context().close();
}

// Every browser test gets this bound, so a hung Chromium fails one test with a message instead of
// stalling the whole ctest entry until its timeout.
export const browserTestTimeoutMs = 90000;

export async function waitReady(page, timeout = 20000) {
  await page.waitForFunction(() => window.__g2n && (window.__g2n.ready || window.__g2n.error), null, {timeout});
  const error = await page.evaluate(() => window.__g2n.error);
  if (error) throw new Error(`viewer reported: ${error}\n${page.logs.join('\n')}`);
}

// Serves the built viewer at / and the given text at /graph.json, on 127.0.0.1 only.
export async function serveStatic(graphText) {
  const html = readFileSync(requireBuiltViewer());
  const server = createServer((req, res) => {
    const path = new URL(req.url, 'http://x').pathname;
    if (path === '/' || path === '/index.html') {
      res.writeHead(200, {'Content-Type': 'text/html; charset=utf-8'});
      res.end(html);
    } else if (path === '/graph.json') {
      res.writeHead(200, {'Content-Type': 'application/json'});
      res.end(graphText);
    } else {
      res.writeHead(404);
      res.end();
    }
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  server.unref();  // a fixture server never keeps the test process alive on its own
  // Chromium keeps keep-alive and speculative (preconnect) sockets open; close() alone would wait
  // for them, so drop every connection first.
  const close = () => new Promise((ok) => {
    server.close(ok);
    server.closeAllConnections();
  });
  return {url: `http://127.0.0.1:${server.address().port}/`, close};
}

// Starts `graph2nav view ...` and resolves with the URL it prints.
export function startView(args) {
  if (!existsSync(cliPath)) throw new Error(`graph2nav CLI not found at ${cliPath} (build target graph2nav_cli)`);
  const child = spawn(cliPath, ['view', ...args], {stdio: ['ignore', 'pipe', 'pipe']});
  let out = '';
  let err = '';
  return new Promise((ok, fail) => {
    const timer = setTimeout(() => fail(new Error(`graph2nav view printed no URL in 10 s:\n${out}\n${err}`)), 10000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:\d+\//);
      if (m) {
        clearTimeout(timer);
        ok({url: m[0], child, stop: () => stopChild(child)});
      }
    });
    child.stderr.on('data', (d) => { err += d; });
    child.on('exit', (code) => {
      clearTimeout(timer);
      fail(new Error(`graph2nav view exited with ${code}:\n${out}\n${err}`));
    });
  });
}

function stopChild(child) {
  if (child.exitCode !== null) return Promise.resolve(child.exitCode);
  return new Promise((ok) => {
    child.removeAllListeners('exit');
    child.on('exit', (code) => ok(code));
    child.kill('SIGINT');
  });
}

export function runCli(args) {
  return new Promise((ok) => {
    const child = spawn(cliPath, args, {stdio: ['ignore', 'pipe', 'pipe']});
    let stdout = '';
    let stderr = '';
    child.stdout.on('data', (d) => { stdout += d; });
    child.stderr.on('data', (d) => { stderr += d; });
    child.on('exit', (code) => ok({code, stdout, stderr}));
  });
}

// Saves a screenshot and measures its grey-level variance in the page itself (no PNG decoder here).
export async function screenshotStats(page, name) {
  const path = artefactPath(name);
  const png = await page.screenshot({path});
  const stats = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width;
    c.height = img.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    let sum = 0;
    let sum2 = 0;
    const colors = new Set();
    const n = d.length / 4;
    for (let i = 0; i < d.length; i += 4) {
      const g = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      sum += g;
      sum2 += g * g;
      if ((i / 4) % 7 === 0) colors.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    }
    const mean = sum / n;
    return {mean, variance: sum2 / n - mean * mean, distinctColors: colors.size};
  }, png.toString('base64'));
  return {path, ...stats};
}

// Pixel variance of the WebGL canvas alone (the side panels would make any page "not blank").
export async function canvasStats(page) {
  return page.evaluate(() => {
    const src = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = src.width;
    c.height = src.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(src, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    let sum = 0;
    let sum2 = 0;
    const n = d.length / 4;
    for (let i = 0; i < d.length; i += 4) {
      const g = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      sum += g;
      sum2 += g * g;
    }
    const mean = sum / n;
    return {mean, variance: sum2 / n - mean * mean};
  });
}
