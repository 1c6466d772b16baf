// Entry point: finds the graph (inlined by export-html, or graph.json from `graph2nav view`),
// draws it, wires the side panels, follows live updates over server-sent events, and exposes a
// small hook (window.__g2n) that the browser tests and the benchmark read.
import {parseGraphText, search} from './graph_model.js';
import {objectLabel} from './labels.js';
import {GraphScene, predicateColor} from './scene.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);

const state = {scene: null, model: null, selected: null, version: 0, userMoved: false};

const hook = {
  ready: false,
  error: null,
  notice: null,
  loadMs: null,
  timings: {},
  version: 0,
  updates: 0,
  live: false,
  warnings: [],
  get counts() {
    return state.scene ? state.scene.counts() : null;
  },
  get graphCounts() {
    const m = state.model;
    return m ? {objects: m.objects.length, regions: m.regions.length, relations: m.relations.length,
                site: m.site ? 1 : 0} : null;
  },
  get selected() {
    return state.selected ? {kind: state.selected.kind, id: state.selected.item.id ?? null} : null;
  },
  screenPosition: (kind, id) => state.scene?.screenPosition(kind, id) ?? null,
  select: (id) => selectObject(state.model?.objectIndex.get(id) ?? null),
  setLayer: (layer, on) => setLayer(layer, on),
  setPredicate: (predicate, on) => setPredicate(predicate, on),
  benchOrbit: (frames, options) => state.scene.benchOrbit(frames, options),
  labelsPlaced: () => state.scene?.labels.placed ?? 0,
  get detail() {
    const s = state.scene;
    return s ? {moving: s.moving, reduced: s.reducedDetail(), ...s.drawnDetail(),
                pixelRatio: s.renderer.getPixelRatio(), software: s.software} : null;
  },
};
window.__g2n = hook;

function el(tag, props = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === 'class') node.className = v;
    else if (k === 'dataset') Object.assign(node.dataset, v);
    else if (k.startsWith('on')) node.addEventListener(k.slice(2), v);
    else if (k === 'style') node.style.cssText = v;
    else node[k] = v;
  }
  for (const c of children) if (c !== null && c !== undefined) node.append(c);
  return node;
}

function showError(text, hint) {
  hook.error = text;
  const box = $('message');
  box.className = '';
  box.replaceChildren(el('strong', {}, 'Could not show this scene graph'), text, hint ? `\n\n${hint}` : '');
  box.hidden = false;
}

// A problem with a live update: the last good graph stays on screen.
function showNotice(text) {
  hook.notice = text;
  const box = $('message');
  box.className = 'notice';
  box.replaceChildren(el('strong', {}, 'Live update not applied'), text);
  box.hidden = false;
}

function clearNotice() {
  if (hook.error) return;
  hook.notice = null;
  $('message').hidden = true;
}

const fmt = (v, digits = 2) => (typeof v === 'number' ? v.toFixed(digits) : '—');
const vec = (p) => `(${p.map((x) => x.toFixed(2)).join(', ')})`;
const seen = (s) => {
  if (!s || typeof s !== 'object') return '—';
  const parts = [];
  if (s.keyframe !== undefined) parts.push(`keyframe ${s.keyframe}`);
  if (typeof s.stamp === 'number') parts.push(`t = ${s.stamp.toFixed(2)} s`);
  return parts.join(', ') || '—';
};

function relationItem(rel, outgoing) {
  const other = outgoing ? rel.object : rel.subject;
  const text = outgoing ? `${rel.predicate} → ${other.name}` : `${other.name} ${rel.predicate} → this`;
  const extra = [rel.confidence !== null ? fmt(rel.confidence) : null, rel.support !== null ? `support ${rel.support}` : null,
                 rel.source].filter(Boolean).join(', ');
  return el('li', {class: 'rel', onclick: () => selectObject(other, {focus: true})},
            el('span', {class: 'swatch', style: `background:#${predicateColor(rel.predicate).getHexString()}`}),
            text, extra ? el('span', {class: 'count'}, ` (${extra})`) : null);
}

function showPanel() {
  const panel = $('panel');
  const sel = state.selected;
  if (!sel) {
    panel.hidden = true;
    panel.replaceChildren();
    return;
  }
  const close = el('button', {class: 'close', type: 'button', title: 'Close', onclick: () => selectObject(null)}, '×');
  const rows = (pairs) => el('table', {}, ...pairs.map(([k, v]) => el('tr', {}, el('td', {}, k), el('td', {}, v))));
  if (sel.kind === 'object') {
    const o = sel.item;
    panel.dataset.kind = 'object';
    panel.dataset.objectId = String(o.id);
    const size = o.max.map((v, k) => (v - o.min[k]).toFixed(2)).join(' × ');
    panel.replaceChildren(
        close, el('h2', {}, objectLabel(o)),
        rows([
          ['class', `${o.className}${o.classId !== null ? ` (id ${o.classId})` : ''}`],
          ['confidence', fmt(o.confidence)],
          ['observations', o.observations ?? '—'],
          ['voxels', o.voxelCount ?? '—'],
          ['centroid', vec(o.centroid)],
          ['size', `${size} m`],
          ['first seen', seen(o.firstSeen)],
          ['last seen', seen(o.lastSeen)],
          ['layer', o.layer ?? '—'],
          ['region', o.region ? `${o.region.name} (${o.region.id})` : '—'],
        ]),
        el('h3', {}, `Relations (${o.outgoing.length + o.incoming.length})`),
        el('ul', {class: 'relations'}, ...o.outgoing.map((r) => relationItem(r, true)),
           ...o.incoming.map((r) => relationItem(r, false))));
  } else if (sel.kind === 'region') {
    const r = sel.item;
    panel.dataset.kind = 'region';
    delete panel.dataset.objectId;
    const links = state.model.connections.filter((c) => c.a === r || c.b === r);
    panel.replaceChildren(
        close, el('h2', {}, r.name),
        rows([['id', String(r.id)], ['kind', r.kind ?? '—'], ['objects', String(r.objects.length)],
              ['connections', links.map((c) => `${(c.a === r ? c.b : c.a).name}${c.via ? ` via ${c.via}` : ''}`).join(', ') || '—']]),
        el('h3', {}, 'Objects'),
        el('ul', {}, ...r.objects.map((o) => el('li', {class: 'rel', onclick: () => selectObject(o, {focus: true})}, objectLabel(o)))));
  } else {
    const s = sel.item;
    panel.dataset.kind = 'site';
    delete panel.dataset.objectId;
    panel.replaceChildren(close, el('h2', {}, s.name), rows([['regions', String(s.regions.length)],
                                                             ['objects', String(state.model.objects.length)]]));
  }
  panel.hidden = false;
}

function selectObject(obj, {focus = false} = {}) {
  selectItem(obj ? {kind: 'object', item: obj} : null, {focus});
}

function selectItem(sel, {focus = false} = {}) {
  state.selected = sel;
  state.scene.select(sel && sel.kind === 'object' ? sel.item : null);
  if (sel && focus && sel.kind === 'object') {
    state.scene.focus(sel.item.centroid);
  }
  showPanel();
}

const LAYER_NAMES = [['objects', 'Objects'], ['relations', 'Relations'], ['regions', 'Regions'], ['site', 'Site'],
                     ['hierarchy', 'Hierarchy edges'], ['connections', 'Region connections'],
                     ['voxels', 'Voxel map'], ['trajectory', 'Trajectory'], ['labels', 'Node labels'],
                     ['edgeLabels', 'Predicate labels']];

function setLayer(layer, on) {
  state.scene.setLayerVisible(layer, on);
  const box = document.querySelector(`#layers input[data-layer="${layer}"]`);
  if (box) box.checked = on;
  updateSummary();
}

function setPredicate(predicate, on) {
  state.scene.setPredicateEnabled(predicate, on);
  for (const box of document.querySelectorAll('#predicates input')) {
    if (box.dataset.predicate === predicate) box.checked = on;
  }
  updateSummary();
}

function buildLayerToggles() {
  const m = state.model;
  const present = {voxels: !!m.voxels, trajectory: m.trajectory.length > 0, site: !!m.site,
                   connections: m.connections.length > 0};
  $('layers').replaceChildren(...LAYER_NAMES.filter(([key]) => present[key] !== false).map(([key, name]) => {
    const input = el('input', {type: 'checkbox', checked: state.scene.visible[key], dataset: {layer: key},
                               onchange: (e) => setLayer(key, e.target.checked)});
    return el('label', {}, input, ` ${name}`);
  }));
}

function buildPredicateToggles() {
  const entries = [...state.model.predicates.entries()].sort((a, b) => b[1] - a[1] || a[0].localeCompare(b[0]));
  $('predicates').replaceChildren(...entries.map(([p, n]) => {
    const input = el('input', {type: 'checkbox', checked: state.scene.predicateEnabled(p), dataset: {predicate: p},
                               onchange: (e) => setPredicate(p, e.target.checked)});
    return el('label', {}, input, ' ', el('span', {class: 'swatch', style: `background:#${predicateColor(p).getHexString()}`}),
              p, el('span', {class: 'count'}, ` ${n}`));
  }));
  if (entries.length === 0) $('predicates').replaceChildren(el('span', {class: 'count'}, 'no relations'));
}

function updateSummary() {
  const m = state.model;
  const c = state.scene.counts();
  $('summary').textContent = `${m.objects.length} objects · ${m.regions.length} regions · ${m.relations.length} relations` +
      (c.relations !== m.relations.length ? ` (${c.relations} shown)` : '');
  $('warnings').textContent = m.warnings.join('; ');
}

function runSearch() {
  const q = $('search').value;
  const {total, hits} = search(state.model, q);
  const list = $('search-results');
  if (q.trim() === '') {
    $('search-info').textContent = '';
    list.replaceChildren();
    state.scene.setHighlight(null);
    return hits;
  }
  $('search-info').textContent = total === 0 ? 'no match' : `${total} match${total === 1 ? '' : 'es'}`;
  const matched = new Set();
  const ql = q.trim().toLowerCase();
  for (const o of state.model.objects) {
    if (o.name.toLowerCase().includes(ql) || o.className.toLowerCase().includes(ql)) matched.add(o.index);
  }
  state.scene.setHighlight(matched);
  list.replaceChildren(...hits.map((h) => el('li', {class: 'hit', onclick: () => {
    if (h.kind === 'object') selectObject(h.item, {focus: true});
    else selectItem(h, {focus: false});
  }}, h.kind === 'object' ? objectLabel(h.item) : `region: ${h.item.name}`)));
  return hits;
}

function wireInput() {
  $('search').addEventListener('input', runSearch);
  $('search').addEventListener('keydown', (e) => {
    if (e.key !== 'Enter') return;
    const hits = runSearch();
    const first = hits.find((h) => h.kind === 'object');
    if (first) selectObject(first.item, {focus: true});
  });
  $('pred-all').addEventListener('click', () => {
    for (const p of state.model.predicates.keys()) state.scene.setPredicateEnabled(p, true);
    buildPredicateToggles();
    updateSummary();
  });
  $('pred-none').addEventListener('click', () => {
    for (const p of state.model.predicates.keys()) state.scene.setPredicateEnabled(p, false);
    buildPredicateToggles();
    updateSummary();
  });
  const canvas = state.scene.renderer.domElement;
  let down = null;
  canvas.addEventListener('pointerdown', (e) => {
    down = {x: e.clientX, y: e.clientY};
  });
  canvas.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down.x, e.clientY - down.y) > 5) return;
    down = null;
    const hit = state.scene.pick(e.clientX, e.clientY);
    selectItem(hit);
  });
  state.scene.controls.addEventListener('start', () => {
    state.userMoved = true;
  });
}

function applyModel(model, {keepView}) {
  state.model = model;
  state.scene.setModel(model, {keepView});
  hook.warnings = model.warnings;
  $('source').textContent = model.source;
  if (state.selected) {
    const sel = state.selected;
    const again = sel.kind === 'object' ? model.objectIndex.get(sel.item.id)
                : sel.kind === 'region' ? model.regionIndex.get(sel.item.id) : model.site;
    state.selected = again ? {kind: sel.kind, item: again} : null;
    state.scene.select(state.selected?.kind === 'object' ? again : null);
    showPanel();
  }
  buildLayerToggles();
  buildPredicateToggles();
  updateSummary();
  if ($('search').value) runSearch();
}

async function fetchText(url) {
  const res = await fetch(url, {cache: 'no-store'});
  if (!res.ok) throw new Error(`HTTP ${res.status} ${res.statusText}`);
  return {text: await res.text(), version: Number(res.headers.get('X-G2N-Version') ?? 0),
          live: res.headers.get('X-G2N-Live') === '1'};
}

// Server-sent events carry only the new version number; the page then fetches graph.json, and
// skips versions it already has so bursts of updates collapse into one fetch.
function followLive(url) {
  const live = $('live');
  live.hidden = false;
  live.textContent = 'live · connecting';
  let fetching = false;
  let wanted = state.version;
  const pull = async () => {
    if (fetching) return;
    fetching = true;
    try {
      while (wanted > state.version) {
        const target = wanted;
        const {text, version} = await fetchText(`${url}${url.includes('?') ? '&' : '?'}v=${target}`);
        try {
          const model = parseGraphText(text, state.model.source);
          applyModel(model, {keepView: state.userMoved});
          clearNotice();
        } catch (e) {
          showNotice(e.message);
        }
        state.version = Math.max(version || target, target);
        hook.version = state.version;
        hook.updates += 1;
        live.textContent = `live · update ${hook.updates} (version ${state.version})`;
      }
    } catch (e) {
      live.textContent = `live · fetch failed (${e.message}), waiting for the next update`;
    } finally {
      fetching = false;
    }
  };
  const events = new EventSource('events');
  events.addEventListener('open', () => {
    hook.live = true;
    live.className = '';
    if (hook.updates === 0) live.textContent = 'live · waiting for updates';
  });
  events.addEventListener('graph', (e) => {
    const v = Number(e.data);
    if (Number.isFinite(v) && v > wanted) {
      wanted = v;
      pull();
    }
  });
  events.addEventListener('error', () => {
    hook.live = false;
    live.className = 'down';
    live.textContent = 'live · disconnected, retrying';
  });
}

async function start() {
  let text;
  let source;
  let url = null;
  let live = false;
  const inline = $('g2n-graph');
  if (inline && inline.textContent.trim() !== '') {
    text = inline.textContent;
    source = inline.dataset.source || 'graph.json';
  } else {
    url = params.get('graph') || 'graph.json';
    source = url;
    if (location.protocol === 'file:' && !params.get('graph')) {
      showError('This page holds no graph.',
                'Open a graph with `graph2nav view RUN_DIR|graph.json`, or write a self-contained page with ' +
                '`graph2nav export-html graph.json -o graph.html`.');
      return;
    }
    try {
      const got = await fetchText(url);
      text = got.text;
      state.version = got.version;
      hook.version = got.version;
      live = got.live;
    } catch (e) {
      showError(`${source}: could not be loaded (${e.message}).`);
      return;
    }
  }
  hook.timings.textMs = performance.now();
  let model;
  try {
    model = parseGraphText(text, source);
    hook.timings.parsedMs = performance.now();
  } catch (e) {
    showError(e.message, 'The file does not follow the graph2nav/1 format (docs/formats/graph2nav-1.md).');
    return;
  }
  try {
    state.scene = new GraphScene($('view'));
  } catch (e) {
    showError(`WebGL is not available in this browser (${e.message}).`);
    return;
  }
  state.scene.onRender = () => {
    if (!hook.ready) {
      hook.ready = true;
      hook.loadMs = performance.now();
    }
  };
  wireInput();
  applyModel(model, {keepView: false});
  hook.timings.builtMs = performance.now();
  // Only graph2nav's server streams updates (it marks graph.json with X-G2N-Live).
  if (url && live && params.get('live') !== '0') followLive(url);
}

start().catch((e) => showError(`unexpected error: ${e.message}`));
