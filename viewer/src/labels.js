// Text labels drawn on a 2D canvas over the WebGL canvas: nearest first, skipping any that would
// overlap one already placed, and capped, so thousands of nodes stay readable and cheap.
import {Vector3} from 'three';

const MAX_LABELS = 220;
const CELL = 6;
const MAX_TRIES = 4000;  // candidates looked at per frame, nearest first
const FONTS = {predicate: 'italic 11px sans-serif', object: '12px sans-serif', region: 'bold 13px sans-serif',
               site: 'bold 13px sans-serif'};

export class LabelOverlay {
  constructor(container) {
    this.canvas = document.createElement('canvas');
    this.canvas.className = 'label-overlay';
    container.appendChild(this.canvas);
    this.ctx = this.canvas.getContext('2d');
    this.width = 1;
    this.height = 1;
    this.ratio = 1;
    this.scratch = new Vector3();
    this.widths = new Map();
    this.hidden = false;
    this.placed = 0;
  }

  // A hidden overlay is neither drawn nor composited (an empty but visible one still costs a
  // full-page composite each frame in software rendering).
  setHidden(hidden) {
    if (this.hidden === hidden) return;
    this.hidden = hidden;
    if (hidden) {
      this.ctx.setTransform(1, 0, 0, 1, 0, 0);
      this.ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
      this.placed = 0;
    }
    this.canvas.style.visibility = hidden ? 'hidden' : '';
  }

  resize(w, h, ratio) {
    this.width = w;
    this.height = h;
    this.ratio = ratio;
    this.canvas.width = Math.round(w * ratio);
    this.canvas.height = Math.round(h * ratio);
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${h}px`;
  }

  draw(view) {
    if (this.hidden) return;
    const {ctx, width, height} = this;
    ctx.setTransform(this.ratio, 0, 0, this.ratio, 0, 0);
    ctx.clearRect(0, 0, width, height);
    const m = view.model;
    const v = view.visible;
    if (!v.labels && !v.edgeLabels) return;
    const camera = view.camera;
    const camPos = camera.position;
    const candidates = [];
    const p = this.scratch;
    const push = (x, y, z, text, style, priority) => {
      p.set(x, y, z).project(camera);
      if (p.z <= -1 || p.z >= 1 || p.x < -1 || p.x > 1 || p.y < -1 || p.y > 1) return;
      const dx = x - camPos.x;
      const dy = y - camPos.y;
      const dz = z - camPos.z;
      candidates.push({sx: ((p.x + 1) / 2) * width, sy: ((1 - p.y) / 2) * height, text, style,
                       key: priority * 1e12 + dx * dx + dy * dy + dz * dz});
    };
    if (v.labels) {
      if (v.site && m.site) push(view.sitePosition.x, view.sitePosition.y, view.sitePosition.z, m.site.name, 'site', 0);
      if (v.regions) {
        m.regions.forEach((r, i) => {
          const q = view.regionPositions[i];
          push(q.x, q.y, q.z, r.name, 'region', 0);
        });
      }
      if (v.objects) {
        for (const o of m.objects) {
          if (view.highlight && !view.highlight.has(o.index)) continue;
          push(o.centroid[0], o.centroid[1], o.max[2], objectLabel(o), 'object', 1);
        }
      }
    }
    if (v.edgeLabels && v.relations) {
      for (const r of view.drawnRelations) {
        const a = r.subject.centroid;
        const b = r.object.centroid;
        push((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2, r.predicate, 'predicate', 2);
      }
    }
    candidates.sort((x, y) => x.key - y.key);

    const cols = Math.ceil(width / CELL) + 1;
    const rows = Math.ceil(height / CELL) + 1;
    const used = new Uint8Array(cols * rows);
    ctx.textBaseline = 'middle';
    ctx.textAlign = 'center';
    let placed = 0;
    let tried = 0;
    let font = null;
    for (const c of candidates) {
      if (placed >= MAX_LABELS || ++tried > MAX_TRIES) break;
      const want = FONTS[c.style];
      if (want !== font) ctx.font = font = want;
      const w = this.textWidth(c.style, c.text) + 6;
      const h = 14;
      const x0 = Math.max(0, Math.floor((c.sx - w / 2) / CELL));
      const x1 = Math.min(cols - 1, Math.floor((c.sx + w / 2) / CELL));
      const y0 = Math.max(0, Math.floor((c.sy - h / 2) / CELL));
      const y1 = Math.min(rows - 1, Math.floor((c.sy + h / 2) / CELL));
      let free = true;
      for (let y = y0; y <= y1 && free; ++y) for (let x = x0; x <= x1; ++x) if (used[y * cols + x]) { free = false; break; }
      if (!free) continue;
      for (let y = y0; y <= y1; ++y) for (let x = x0; x <= x1; ++x) used[y * cols + x] = 1;
      ctx.fillStyle = 'rgba(12, 14, 20, 0.72)';
      ctx.fillRect(c.sx - w / 2, c.sy - h / 2, w, h);
      ctx.fillStyle = c.style === 'predicate' ? '#ffd38a' : c.style === 'site' ? '#f2c14e'
                    : c.style === 'region' ? '#b9e3ff' : '#f0f2f5';
      ctx.fillText(c.text, c.sx, c.sy);
      ++placed;
    }
    this.placed = placed;
  }

  // measureText is the costly part with thousands of candidates; names repeat across frames.
  textWidth(style, text) {
    const key = `${style}\u0000${text}`;
    let w = this.widths.get(key);
    if (w === undefined) {
      if (this.widths.size > 50000) this.widths.clear();
      w = this.ctx.measureText(text).width;
      this.widths.set(key, w);
    }
    return w;
  }
}

// "chair_3" already names class and instance; otherwise say both.
export function objectLabel(o) {
  const id = String(o.id);
  return o.name.includes(id) && o.name.includes(o.className) ? o.name : `${o.name} (${o.className} ${id})`;
}
