// Draws a parsed graph2nav/1 model with three.js as the paper's layered figure: objects as boxes at
// their 3D positions, region nodes floating above them, the site node on top, hierarchy edges
// between the layers, relation edges between objects. Instanced meshes and merged line buffers keep
// draw calls constant in the number of nodes and edges.
import * as THREE from 'three';
import {OrbitControls} from 'three/addons/controls/OrbitControls.js';

import {classHue, hashString} from './graph_model.js';
import {LabelOverlay} from './labels.js';

export const LAYERS = ['objects', 'relations', 'regions', 'site', 'hierarchy', 'connections', 'voxels',
                       'trajectory', 'labels', 'edgeLabels'];

export function classColor(classId, className) {
  return new THREE.Color().setHSL(classHue(classId, className), 0.62, 0.55);
}

export function predicateColor(predicate) {
  return new THREE.Color().setHSL((hashString(predicate) % 360) / 360, 0.85, 0.5);
}

export const MOTION_DETAIL_LIMIT = 2000;
// While a big graph moves (see setMoving), at most this many relation lines and object hierarchy
// lines are drawn: an evenly spread sample of them (spreadOrder), all of them again at rest.
export const MOTION_RELATION_LINES = 2000;
export const MOTION_HIERARCHY_LINES = 400;

// How long after the last drag or wheel step the camera counts as at rest.
export const REST_DELAY_MS = 150;

const BACKGROUND = 0x12151c;

const BOX_EDGES = [[0, 1], [1, 3], [3, 2], [2, 0], [4, 5], [5, 7], [7, 6], [6, 4], [0, 4], [1, 5], [2, 6], [3, 7]];

function boxCorner(min, max, c) {
  return [c & 1 ? max[0] : min[0], c & 2 ? max[1] : min[1], c & 4 ? max[2] : min[2]];
}

// `opacity` below 1 is baked into the colours as a mix with the background instead of blending:
// blended lines cost software WebGL (SwiftShader) several times more per pixel, and thin lines
// over the dark background look the same either way.
function lineSegments(positions, colors, opacity = 1) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  const bg = new THREE.Color(BACKGROUND);
  const color = new THREE.Color(colors ? 0xffffff : 0x9aa4b2);
  if (colors && opacity < 1) {
    colors = Float32Array.from(colors, (c, i) => c * opacity + (i % 3 === 0 ? bg.r : i % 3 === 1 ? bg.g : bg.b) * (1 - opacity));
  } else if (opacity < 1) {
    color.lerp(bg, 1 - opacity);
  }
  if (colors) geometry.setAttribute('color', new THREE.Float32BufferAttribute(colors, 3));
  const material = new THREE.LineBasicMaterial({vertexColors: !!colors, color});
  return new THREE.LineSegments(geometry, material);
}

// A permutation of 0..n-1 whose every prefix is spread evenly over 0..n-1 (a Weyl sequence: steps
// of about n / golden ratio, coprime with n), so drawing the first k segments of a buffer laid out
// in this order shows a uniform sample of the edges, wherever the file listed them.
export function spreadOrder(n) {
  const order = new Uint32Array(n);
  if (n === 0) return order;
  const gcd = (a, b) => (b === 0 ? a : gcd(b, a % b));
  let step = Math.max(1, Math.round(n * 0.6180339887));
  while (gcd(step, n) !== 1) ++step;
  for (let i = 0, k = 0; i < n; ++i, k = (k + step) % n) order[i] = k;
  return order;
}

// Arrowhead: a tetrahedron with its tip at +z (4 triangles; a smooth cone needs 12 or more and
// 10,000 of them cost software WebGL most of a frame).
const ARROWHEAD = (() => {
  const g = new THREE.BufferGeometry();
  const p = [0, 0, 0.5];
  for (let k = 0; k < 3; ++k) p.push(Math.cos((k * 2 * Math.PI) / 3), Math.sin((k * 2 * Math.PI) / 3), -0.5);
  g.setAttribute('position', new THREE.Float32BufferAttribute(p, 3));
  g.setIndex([0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2]);
  return g;
})();
const UNIT_BOX = new THREE.BoxGeometry(1, 1, 1);

// What MeshLambertMaterial computes for a flat face with world normal `n` under these fixed lights
// (irradiance × 1/π, three.js's physically based units), per colour channel. Boxes are only
// scaled and moved, so each face keeps its template normal and this is exact per face; baking it
// into vertex colours lets the boxes use the unlit material, whose fragments software WebGL draws
// much faster.
export function lambertShade(n, lights) {
  const out = [0, 0, 0];
  const v = new THREE.Vector3();
  for (const light of lights) {
    if (light.isHemisphereLight) {
      const w = 0.5 * n.dot(v.copy(light.position).normalize()) + 0.5;
      const c = light.groundColor.clone().lerp(light.color, w).multiplyScalar(light.intensity);
      out[0] += c.r;
      out[1] += c.g;
      out[2] += c.b;
    } else if (light.isDirectionalLight) {
      const d = Math.max(0, n.dot(v.copy(light.position).sub(light.target.position).normalize())) * light.intensity;
      out[0] += d * light.color.r;
      out[1] += d * light.color.g;
      out[2] += d * light.color.b;
    }
  }
  return out.map((x) => x / Math.PI);
}

function templateShade(template, lights) {
  const normals = template.attributes.normal;
  const shade = new Float32Array(normals.count * 3);
  const n = new THREE.Vector3();
  for (let k = 0; k < normals.count; ++k) shade.set(lambertShade(n.fromBufferAttribute(normals, k), lights), k * 3);
  return shade;
}

// One static geometry holding `count` transformed copies of `template`, with per-copy colours.
// Software WebGL (SwiftShader) draws an InstancedMesh instance by instance, so thousands of
// instances cost far more there than the same triangles in one buffer; on a GPU both are cheap.
// Copy i owns triangles [i * trianglesPerCopy, (i + 1) * trianglesPerCopy).
// `shade` (optional, 3 per template vertex) multiplies each vertex colour: baked lighting.
export function mergedCopies(template, count, matrixAt, colorAt, shade = null) {
  const src = template.attributes.position;
  const srcNormal = template.attributes.normal;
  const index = template.index.array;
  const n = src.count;
  const positions = new Float32Array(count * n * 3);
  const normals = srcNormal ? new Float32Array(count * n * 3) : null;
  const colors = new Float32Array(count * n * 3);
  const IndexArray = count * n > 65535 ? Uint32Array : Uint16Array;
  const indices = new IndexArray(count * index.length);
  // Plain arithmetic on the arrays: per-vertex Vector3 calls made loading a 10k-edge graph slow.
  const sp = src.array;
  const sn = srcNormal ? srcNormal.array : null;
  const nm = new THREE.Matrix3();
  for (let i = 0; i < count; ++i) {
    const e = matrixAt(i).elements;
    const c = colorAt(i);
    if (sn) nm.getNormalMatrix(matrixAt(i));
    const q = nm.elements;
    for (let k = 0; k < n; ++k) {
      const s3 = k * 3;
      const o = (i * n + k) * 3;
      const x = sp[s3];
      const y = sp[s3 + 1];
      const z = sp[s3 + 2];
      positions[o] = e[0] * x + e[4] * y + e[8] * z + e[12];
      positions[o + 1] = e[1] * x + e[5] * y + e[9] * z + e[13];
      positions[o + 2] = e[2] * x + e[6] * y + e[10] * z + e[14];
      if (sn) {
        const a = sn[s3];
        const b = sn[s3 + 1];
        const d = sn[s3 + 2];
        const nx = q[0] * a + q[3] * b + q[6] * d;
        const ny = q[1] * a + q[4] * b + q[7] * d;
        const nz = q[2] * a + q[5] * b + q[8] * d;
        const len = Math.hypot(nx, ny, nz) || 1;
        normals[o] = nx / len;
        normals[o + 1] = ny / len;
        normals[o + 2] = nz / len;
      }
      colors[o] = shade ? c.r * shade[s3] : c.r;
      colors[o + 1] = shade ? c.g * shade[s3 + 1] : c.g;
      colors[o + 2] = shade ? c.b * shade[s3 + 2] : c.b;
    }
    const base = i * n;
    const io = i * index.length;
    for (let k = 0; k < index.length; ++k) indices[io + k] = index[k] + base;
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  if (normals) geometry.setAttribute('normal', new THREE.BufferAttribute(normals, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
  geometry.setIndex(new THREE.BufferAttribute(indices, 1));
  geometry.userData.trianglesPerCopy = index.length / 3;
  geometry.userData.verticesPerCopy = n;
  geometry.userData.shade = shade;
  if (count > 0) geometry.computeBoundingSphere();
  else geometry.boundingSphere = new THREE.Sphere();
  return geometry;
}

function disposeTree(root) {
  root.traverse((node) => {
    node.geometry?.dispose();
    if (node.material) (Array.isArray(node.material) ? node.material : [node.material]).forEach((m) => m.dispose());
  });
}

function isSoftwareWebGL() {
  try {
    const gl = document.createElement('canvas').getContext('webgl2');
    const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
    const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
    return /swiftshader|llvmpipe|software/i.test(name);
  } catch {
    return false;
  }
}

export class GraphScene {
  constructor(container) {
    this.container = container;
    // Multisampling costs SwiftShader (software WebGL, as in headless test browsers) about 4x per
    // frame, so it is used only on a real GPU.
    this.software = isSoftwareWebGL();
    this.renderer = new THREE.WebGLRenderer({antialias: !this.software, preserveDrawingBuffer: true});
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(BACKGROUND);
    container.appendChild(this.renderer.domElement);
    this.labels = new LabelOverlay(container);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.05, 5000);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());
    // While the camera moves, big graphs drop their costly details (see setMoving). Full detail
    // comes back REST_DELAY_MS after the last interaction ends, so a burst of wheel steps (each a
    // start/end pair) is drawn at motion detail with one full frame at the end, not a full frame
    // per step.
    this.restTimer = null;
    this.controls.addEventListener('start', () => {
      clearTimeout(this.restTimer);
      this.restTimer = null;
      this.setMoving(true);
    });
    this.controls.addEventListener('end', () => {
      clearTimeout(this.restTimer);
      this.restTimer = setTimeout(() => {
        this.restTimer = null;
        this.setMoving(false);
      }, REST_DELAY_MS);
    });
    this.moving = false;
    const sky = new THREE.HemisphereLight(0xffffff, 0x445566, 2.2);
    const sun = new THREE.DirectionalLight(0xffffff, 1.2);
    sun.position.set(3, -5, 10);
    this.scene.add(sky, sun);
    this.boxShade = templateShade(UNIT_BOX, [sky, sun]);

    this.visible = Object.fromEntries(LAYERS.map((l) => [l, true]));
    this.enabledPredicates = null;  // null: all
    this.highlight = null;          // Set of object indices kept bright (search), or null
    this.model = null;
    this.root = null;
    this.renderPending = false;
    this.onRender = null;

    this.resize();
    window.addEventListener('resize', () => {
      this.resize();
      this.requestRender();
    });
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h);
    this.labels.resize(w, h, Math.min(window.devicePixelRatio || 1, 2));
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  // Replaces the drawn graph. `keepView` keeps the camera (live updates); otherwise it is fitted.
  setModel(model, {keepView = false} = {}) {
    if (this.root) {
      this.scene.remove(this.root);
      disposeTree(this.root);
    }
    this.model = model;
    this.root = new THREE.Group();
    this.scene.add(this.root);
    if (this.enabledPredicates) {
      for (const p of model.predicates.keys()) if (!this.knownPredicates.has(p)) this.enabledPredicates.add(p);
    }
    this.knownPredicates = new Set(model.predicates.keys());
    this.computeLayout();
    this.buildObjects();
    this.buildRegionsAndSite();
    this.buildRelations();
    this.buildExtras();
    this.applyVisibility();
    if (!keepView) this.fitView();
    this.requestRender();
  }

  computeLayout() {
    const m = this.model;
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    const grow = (p, dims = 3) => {
      for (let k = 0; k < dims; ++k) {
        lo[k] = Math.min(lo[k], p[k]);
        hi[k] = Math.max(hi[k], p[k]);
      }
    };
    for (const o of m.objects) {
      grow(o.min);
      grow(o.max);
    }
    for (const r of m.regions) for (const p of r.polygon) grow(p, 2);
    for (const p of m.trajectory) grow(p);
    if (m.voxels) {
      for (let i = 0; i < m.voxels.count; i += Math.max(1, Math.floor(m.voxels.count / 5000))) {
        grow(m.voxels.points.subarray(i * 3, i * 3 + 3));
      }
    }
    for (let k = 0; k < 3; ++k) {
      if (!Number.isFinite(lo[k])) {
        lo[k] = 0;
        hi[k] = 1;
      }
    }
    const extent = Math.max(4, Math.hypot(hi[0] - lo[0], hi[1] - lo[1]));
    const gap = Math.max(1.5, 0.22 * extent);
    this.bounds = {lo, hi, extent};
    this.floorZ = Math.min(0, lo[2]);
    this.regionZ = hi[2] + gap;
    this.siteZ = this.regionZ + gap;
    this.center = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (this.floorZ + this.siteZ) / 2);
    // Node sizes follow the scene size so a campus and a room both read well.
    this.nodeRadius = Math.max(0.12, extent * 0.012);
    this.regionPositions = m.regions.map((r) => {
      let x;
      let y;
      if (r.centroid) [x, y] = r.centroid;
      else if (r.polygon.length) {
        x = r.polygon.reduce((s, p) => s + p[0], 0) / r.polygon.length;
        y = r.polygon.reduce((s, p) => s + p[1], 0) / r.polygon.length;
      } else if (r.objects.length) {
        x = r.objects.reduce((s, o) => s + o.centroid[0], 0) / r.objects.length;
        y = r.objects.reduce((s, o) => s + o.centroid[1], 0) / r.objects.length;
      } else {
        x = this.center.x;
        y = this.center.y;
      }
      return new THREE.Vector3(x, y, this.regionZ);
    });
    this.sitePosition = new THREE.Vector3(this.center.x, this.center.y, this.siteZ);
  }

  buildObjects() {
    const objects = this.model.objects;
    const boxMatrices = [];
    const edgePositions = new Float32Array(objects.length * 24 * 3);
    const edgeColors = new Float32Array(objects.length * 24 * 3);
    objects.forEach((o, i) => {
      const size = o.max.map((v, k) => Math.max(0.02, v - o.min[k]));
      const mid = o.min.map((v, k) => (v + o.max[k]) / 2);
      boxMatrices.push(new THREE.Matrix4().makeScale(size[0], size[1], size[2]).setPosition(mid[0], mid[1], mid[2]));
      const color = classColor(o.classId, o.className);
      o.color = color;
      const edgeColor = color.clone().multiplyScalar(0.6);
      BOX_EDGES.forEach(([a, b], e) => {
        edgePositions.set(boxCorner(o.min, o.max, a), (i * 24 + e * 2) * 3);
        edgePositions.set(boxCorner(o.min, o.max, b), (i * 24 + e * 2 + 1) * 3);
        edgeColor.toArray(edgeColors, (i * 24 + e * 2) * 3);
        edgeColor.toArray(edgeColors, (i * 24 + e * 2 + 1) * 3);
      });
    });
    const mesh = new THREE.Mesh(mergedCopies(UNIT_BOX, objects.length, (i) => boxMatrices[i], (i) => objects[i].color,
                                             this.boxShade),
                                new THREE.MeshBasicMaterial({vertexColors: true}));
    this.objectMesh = mesh;
    this.boxEdges = lineSegments(edgePositions, edgeColors);
    this.objectGroup = new THREE.Group();
    this.objectGroup.add(mesh, this.boxEdges);
    this.root.add(this.objectGroup);
    this.applyHighlight();
  }

  buildRegionsAndSite() {
    const m = this.model;
    const regionMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(1, 14, 10),
                                               new THREE.MeshLambertMaterial(), Math.max(1, m.regions.length));
    regionMesh.count = m.regions.length;
    const matrix = new THREE.Matrix4();
    const outline = [];
    const outlineColors = [];
    m.regions.forEach((r, i) => {
      const p = this.regionPositions[i];
      const s = this.nodeRadius * 2.2;
      matrix.makeScale(s, s, s).setPosition(p.x, p.y, p.z);
      regionMesh.setMatrixAt(i, matrix);
      r.color = new THREE.Color().setHSL((hashString(String(r.id)) % 360) / 360, 0.45, 0.62);
      regionMesh.setColorAt(i, r.color);
      for (let k = 0; k < r.polygon.length; ++k) {
        const a = r.polygon[k];
        const b = r.polygon[(k + 1) % r.polygon.length];
        outline.push(a[0], a[1], this.floorZ + 0.01, b[0], b[1], this.floorZ + 0.01);
        r.color.toArray(outlineColors, outlineColors.length);
        r.color.toArray(outlineColors, outlineColors.length);
      }
    });
    regionMesh.instanceMatrix.needsUpdate = true;
    if (regionMesh.instanceColor) regionMesh.instanceColor.needsUpdate = true;
    regionMesh.computeBoundingSphere();
    this.regionMesh = regionMesh;
    this.regionGroup = new THREE.Group();
    this.regionGroup.add(regionMesh);
    if (outline.length) this.regionGroup.add(lineSegments(outline, outlineColors, 0.9));
    this.root.add(this.regionGroup);

    this.siteGroup = new THREE.Group();
    this.siteMesh = null;
    if (m.site) {
      const site = new THREE.Mesh(new THREE.OctahedronGeometry(this.nodeRadius * 3.2),
                                  new THREE.MeshLambertMaterial({color: 0xf2c14e}));
      site.position.copy(this.sitePosition);
      this.siteMesh = site;
      this.siteGroup.add(site);
    }
    this.root.add(this.siteGroup);

    // Hierarchy: site → its regions, region → its member objects (to the top of each box).
    const hier = [];
    let hierarchyEdges = 0;
    if (m.site) {
      for (const r of m.site.regions) {
        const p = this.regionPositions[r.index];
        hier.push(this.sitePosition.x, this.sitePosition.y, this.sitePosition.z, p.x, p.y, p.z);
        ++hierarchyEdges;
      }
    }
    this.siteHierarchyEdges = hierarchyEdges;
    const members = [];
    m.regions.forEach((r, i) => {
      for (const o of r.objects) members.push([this.regionPositions[i], o]);
    });
    for (const k of spreadOrder(members.length)) {
      const [p, o] = members[k];
      hier.push(p.x, p.y, p.z, o.centroid[0], o.centroid[1], o.max[2]);
      ++hierarchyEdges;
    }
    this.hierarchyEdges = hierarchyEdges;
    this.hierarchyGroup = new THREE.Group();
    this.hierarchyLines = hier.length ? lineSegments(hier, null, 0.35) : null;
    if (this.hierarchyLines) this.hierarchyGroup.add(this.hierarchyLines);
    this.root.add(this.hierarchyGroup);

    const conn = [];
    for (const c of m.connections) {
      const a = this.regionPositions[c.a.index];
      const b = this.regionPositions[c.b.index];
      conn.push(a.x, a.y, a.z, b.x, b.y, b.z);
    }
    this.connectionGroup = new THREE.Group();
    if (conn.length) {
      const lines = lineSegments(conn, null);
      lines.material.color.set(0x7fd1ff);
      this.connectionGroup.add(lines);
    }
    this.root.add(this.connectionGroup);
  }

  // Relation edges (subject → object) with a cone two thirds along each showing the direction.
  // Rebuilt when the predicate filter changes.
  buildRelations() {
    if (this.relationGroup) {
      this.root.remove(this.relationGroup);
      disposeTree(this.relationGroup);
    }
    const rels = this.model.relations.filter((r) => this.predicateEnabled(r.predicate));
    this.drawnRelations = rels;
    const positions = new Float32Array(rels.length * 6);
    const colors = new Float32Array(rels.length * 6);
    const coneMatrices = [];
    const coneColors = [];
    const a = new THREE.Vector3();
    const b = new THREE.Vector3();
    const q = new THREE.Quaternion();
    const forward = new THREE.Vector3(0, 0, 1);
    const dir = new THREE.Vector3();
    const scale = new THREE.Vector3();
    const colorCache = new Map();
    const colorOf = (r) => {
      let c = colorCache.get(r.predicate);
      if (!c) colorCache.set(r.predicate, (c = predicateColor(r.predicate)));
      return c;
    };
    const order = spreadOrder(rels.length);
    for (let i = 0; i < rels.length; ++i) {
      const r = rels[order[i]];
      const c = colorOf(r);
      positions.set(r.subject.centroid, i * 6);
      positions.set(r.object.centroid, i * 6 + 3);
      c.toArray(colors, i * 6);
      c.toArray(colors, i * 6 + 3);
    }
    rels.forEach((r) => {
      const c = colorOf(r);
      a.fromArray(r.subject.centroid);
      b.fromArray(r.object.centroid);
      dir.subVectors(b, a);
      const len = dir.length();
      if (len > 1e-6) q.setFromUnitVectors(forward, dir.divideScalar(len));
      else q.identity();
      const s = Math.min(this.nodeRadius * 0.9, Math.max(len, 0.05) * 0.25);
      scale.set(s * 0.5, s * 0.5, s);
      coneMatrices.push(new THREE.Matrix4().compose(a.lerp(b, 0.66), q, scale));
      coneColors.push(c);
    });
    const cones = new THREE.Mesh(mergedCopies(ARROWHEAD, rels.length, (i) => coneMatrices[i], (i) => coneColors[i]),
                                 new THREE.MeshBasicMaterial({vertexColors: true}));
    this.relationGroup = new THREE.Group();
    this.relationLines = lineSegments(positions, colors);
    this.relationGroup.add(this.relationLines);
    if (rels.length) this.relationGroup.add(cones);
    this.relationCones = rels.length ? cones : null;
    this.applyMotionDetail();
    this.relationGroup.visible = this.visible.relations;
    this.root.add(this.relationGroup);
  }

  buildExtras() {
    const m = this.model;
    this.voxelGroup = new THREE.Group();
    if (m.voxels && m.voxels.count > 0) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(m.voxels.points, 3));
      const colors = new Float32Array(m.voxels.count * 3);
      const cache = new Map();
      for (let i = 0; i < m.voxels.count; ++i) {
        const id = m.voxels.classes[i];
        let c = cache.get(id);
        if (!c) cache.set(id, (c = classColor(id, null)));
        c.toArray(colors, i * 3);
      }
      geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
      this.voxelGroup.add(new THREE.Points(geometry, new THREE.PointsMaterial(
          {size: m.voxels.size, vertexColors: true, sizeAttenuation: true, transparent: true, opacity: 0.55})));
    }
    this.root.add(this.voxelGroup);

    this.trajectoryGroup = new THREE.Group();
    if (m.trajectory.length) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.Float32BufferAttribute(m.trajectory.flat(), 3));
      this.trajectoryGroup.add(new THREE.Line(geometry, new THREE.LineBasicMaterial({color: 0xffe066})));
      this.trajectoryGroup.add(new THREE.Points(geometry.clone(), new THREE.PointsMaterial(
          {color: 0xffe066, size: 4, sizeAttenuation: false})));
    }
    this.root.add(this.trajectoryGroup);

    const size = Math.ceil(Math.max(this.bounds.hi[0] - this.bounds.lo[0], this.bounds.hi[1] - this.bounds.lo[1]) + 2);
    const grid = new THREE.GridHelper(size, Math.min(200, size), 0x2c3340, 0x222833);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(this.center.x, this.center.y, this.floorZ - 0.005);
    this.root.add(grid);

    this.selectionGroup = new THREE.Group();
    this.root.add(this.selectionGroup);
  }

  predicateEnabled(p) {
    return this.enabledPredicates === null || this.enabledPredicates.has(p);
  }

  setPredicateEnabled(predicate, on) {
    if (this.enabledPredicates === null) this.enabledPredicates = new Set(this.knownPredicates);
    if (on) this.enabledPredicates.add(predicate);
    else this.enabledPredicates.delete(predicate);
    this.buildRelations();
    this.requestRender();
  }

  setLayerVisible(layer, on) {
    this.visible[layer] = on;
    this.applyVisibility();
    this.requestRender();
  }

  applyVisibility() {
    this.objectGroup.visible = this.visible.objects;
    this.relationGroup.visible = this.visible.relations;
    this.regionGroup.visible = this.visible.regions;
    this.siteGroup.visible = this.visible.site;
    this.hierarchyGroup.visible = this.visible.hierarchy;
    this.connectionGroup.visible = this.visible.connections;
    this.voxelGroup.visible = this.visible.voxels;
    this.trajectoryGroup.visible = this.visible.trajectory;
  }

  // What is drawn now (after toggles): the numbers the browser tests compare with the graph.
  counts() {
    const m = this.model;
    if (!m) return null;
    const v = this.visible;
    return {
      objects: v.objects ? this.objectMesh.geometry.index.count / (3 * this.objectMesh.geometry.userData.trianglesPerCopy) : 0,
      regions: v.regions ? this.regionMesh.count : 0,
      site: v.site && this.siteMesh ? 1 : 0,
      relations: v.relations ? this.drawnRelations.length : 0,
      hierarchy: v.hierarchy ? this.hierarchyEdges : 0,
      connections: v.connections ? m.connections.length : 0,
      voxels: v.voxels && m.voxels ? m.voxels.count : 0,
      trajectory: v.trajectory ? m.trajectory.length : 0,
    };
  }

  setHighlight(indices) {
    this.highlight = indices;
    this.applyHighlight();
    this.requestRender();
  }

  applyHighlight() {
    const grey = new THREE.Color(0x3a404c);
    const colors = this.objectMesh.geometry.attributes.color;
    const {verticesPerCopy: perCopy, shade} = this.objectMesh.geometry.userData;
    this.model.objects.forEach((o, i) => {
      const c = !this.highlight || this.highlight.has(i) ? o.color : grey;
      for (let k = 0; k < perCopy; ++k) {
        const s3 = k * 3;
        colors.setXYZ(i * perCopy + k, c.r * shade[s3], c.g * shade[s3 + 1], c.b * shade[s3 + 2]);
      }
    });
    colors.needsUpdate = true;
  }

  select(obj) {
    disposeTree(this.selectionGroup);
    this.selectionGroup.clear();
    if (!obj) {
      this.requestRender();
      return;
    }
    const pad = 0.03;
    const min = obj.min.map((v) => v - pad);
    const max = obj.max.map((v) => v + pad);
    const pos = [];
    for (const [a, b] of BOX_EDGES) pos.push(...boxCorner(min, max, a), ...boxCorner(min, max, b));
    const lines = lineSegments(pos, null);
    lines.material.color.set(0xffffff);
    this.selectionGroup.add(lines);
    this.requestRender();
  }

  focus(point) {
    if (Array.isArray(point)) point = new THREE.Vector3().fromArray(point);
    const offset = this.camera.position.clone().sub(this.controls.target);
    const dist = Math.min(offset.length(), Math.max(4, this.bounds.extent * 0.4));
    this.controls.target.copy(point);
    this.camera.position.copy(point).add(offset.setLength(dist));
    this.controls.update();
    this.requestRender();
  }

  fitView() {
    const e = this.bounds.extent;
    const height = this.siteZ - this.floorZ;
    const dist = Math.max(e, height) * 1.0 + 2;
    this.controls.target.copy(this.center);
    this.camera.position.set(this.center.x + dist * 0.55, this.center.y - dist * 0.85, this.center.z + dist * 0.45);
    this.camera.near = Math.max(0.01, dist / 2000);
    this.camera.far = dist * 20;
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }

  // Picks the object, region or site under a canvas pixel.
  pick(clientX, clientY) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1,
                                  -((clientY - rect.top) / rect.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const targets = [];
    if (this.visible.objects) targets.push(this.objectMesh);
    if (this.visible.regions) targets.push(this.regionMesh);
    if (this.visible.site && this.siteMesh) targets.push(this.siteMesh);
    const hit = ray.intersectObjects(targets, false)[0];
    if (!hit) return null;
    if (hit.object === this.objectMesh) {
      const copy = Math.floor(hit.faceIndex / this.objectMesh.geometry.userData.trianglesPerCopy);
      return {kind: 'object', item: this.model.objects[copy]};
    }
    if (hit.object === this.regionMesh) return {kind: 'region', item: this.model.regions[hit.instanceId]};
    return {kind: 'site', item: this.model.site};
  }

  // Where a node appears in page pixels (for tests and for placing labels).
  screenPosition(kind, id) {
    const m = this.model;
    let p;
    if (kind === 'object') {
      const o = m.objectIndex.get(id);
      if (!o) return null;
      p = new THREE.Vector3().fromArray(o.centroid);
    } else if (kind === 'region') {
      const r = m.regionIndex.get(id);
      if (!r) return null;
      p = this.regionPositions[r.index].clone();
    } else if (kind === 'site') {
      p = this.sitePosition.clone();
    } else {
      return null;
    }
    p.project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return {x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height,
            visible: p.z > -1 && p.z < 1 && Math.abs(p.x) <= 1 && Math.abs(p.y) <= 1};
  }

  // Level of detail while the camera moves: with more drawn relations than MOTION_DETAIL_LIMIT a
  // moving frame leaves out what costs software WebGL (SwiftShader, two CPU cores) most and tells
  // least while the view turns: the direction cones, the box edge lines, every text label (the
  // overlay canvas itself costs a composite per frame), all but an even sample of
  // MOTION_RELATION_LINES relation lines and MOTION_HIERARCHY_LINES region-object lines, and, on
  // software WebGL, half the pixel ratio. Boxes, region and site nodes, site-region edges and the
  // grid stay. Everything comes back in the frame drawn when the camera stops.
  setMoving(moving) {
    if (this.moving === moving) return;
    this.moving = moving;
    this.applyMotionDetail();
    this.requestRender();
  }

  reducedDetail() {
    return this.moving && (this.drawnRelations?.length ?? 0) > MOTION_DETAIL_LIMIT;
  }

  applyMotionDetail() {
    const reduced = this.reducedDetail();
    if (this.relationCones) this.relationCones.visible = !reduced;
    if (this.boxEdges) this.boxEdges.visible = !reduced;
    this.relationLines?.geometry.setDrawRange(0, reduced ? 2 * MOTION_RELATION_LINES : Infinity);
    this.hierarchyLines?.geometry.setDrawRange(
        0, reduced ? 2 * (this.siteHierarchyEdges + MOTION_HIERARCHY_LINES) : Infinity);
    this.labels.setHidden(reduced);
    // Software WebGL is bound by fragments (long relation lines): render moving frames at half
    // resolution, upscaled by the browser, and sharp again once the camera stops.
    const ratio = Math.min(window.devicePixelRatio || 1, 2) * (reduced && this.software ? 0.5 : 1);
    if (this.renderer.getPixelRatio() !== ratio) {
      this.renderer.setPixelRatio(ratio);
      this.resize();
    }
  }

  // What a moving frame draws now (for the tests): all of it unless reducedDetail().
  drawnDetail() {
    const lines = (l, all) => (l ? Math.min(all, l.geometry.drawRange.count / 2) : 0);
    return {cones: this.relationCones?.visible ?? false, boxEdges: this.boxEdges?.visible ?? false,
            labels: !this.labels.hidden,
            relationLines: lines(this.relationLines, this.drawnRelations?.length ?? 0),
            hierarchyLines: lines(this.hierarchyLines, this.hierarchyEdges ?? 0)};
  }

  requestRender() {
    if (this.renderPending) return;
    this.renderPending = true;
    requestAnimationFrame(() => {
      this.renderPending = false;
      this.renderNow();
    });
  }

  renderNow() {
    this.renderer.render(this.scene, this.camera);
    if (this.model) this.labels.draw(this);
    if (this.onRender) this.onRender();
  }

  // Turns the camera once around the target, one step per animation frame, and times each frame
  // (render + labels + a 1-pixel read-back that waits for the GPU, here SwiftShader).
  // `moving` draws as during a user's drag (level of detail on); false times full-detail frames.
  // `finish: false` leaves out the read-back, so the browser pipelines frames as during a real drag;
  // then only the interval between animation frames says how fast it goes.
  async benchOrbit(frames = 120, {moving = true, finish = true} = {}) {
    clearTimeout(this.restTimer);
    this.restTimer = null;
    this.setMoving(moving);
    const gl = this.renderer.getContext();
    const pixel = new Uint8Array(4);
    const offset = this.camera.position.clone().sub(this.controls.target);
    const renderMs = [];
    const intervalMs = [];
    let last = null;
    for (let i = 0; i < frames; ++i) {
      const stamp = await new Promise((resolve) => requestAnimationFrame(resolve));
      if (last !== null) intervalMs.push(stamp - last);
      last = stamp;
      const t0 = performance.now();
      offset.applyAxisAngle(new THREE.Vector3(0, 0, 1), (2 * Math.PI) / frames);
      this.camera.position.copy(this.controls.target).add(offset);
      this.camera.lookAt(this.controls.target);
      this.renderer.render(this.scene, this.camera);
      this.labels.draw(this);
      if (finish) gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      renderMs.push(performance.now() - t0);
    }
    this.setMoving(false);
    this.controls.update();
    const stats = (xs) => {
      const s = [...xs].sort((x, y) => x - y);
      return {mean: s.reduce((a, b) => a + b, 0) / Math.max(1, s.length), p50: s[Math.floor(s.length * 0.5)] ?? 0,
              p95: s[Math.min(s.length - 1, Math.floor(s.length * 0.95))] ?? 0};
    };
    return {frames, moving, finish, render: stats(renderMs), interval: stats(intervalMs)};
  }
}
