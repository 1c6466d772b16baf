// Parses and checks a graph2nav/1 scene graph (docs/formats/graph2nav-1.md) into the plain model
// the scene is drawn from. Pure: no DOM, no three.js, so node's test runner can check it.

export const FORMAT = 'graph2nav/1';

export class GraphFormatError extends Error {
  constructor(source, message) {
    super(`${source}: ${message}`);
    this.name = 'GraphFormatError';
    this.source = source;
  }
}

function isNum(v) {
  return typeof v === 'number' && Number.isFinite(v);
}

function isId(v) {
  return (typeof v === 'number' && Number.isFinite(v)) || (typeof v === 'string' && v !== '');
}

function vec(source, where, v, n) {
  if (!Array.isArray(v) || v.length < n || !v.slice(0, n).every(isNum)) {
    throw new GraphFormatError(source, `${where}: expected an array of ${n} numbers, got ${brief(v)}`);
  }
  return v.slice(0, n);
}

function brief(v) {
  if (v === undefined) return 'nothing (the key is missing)';
  const s = JSON.stringify(v);
  return s === undefined ? String(v) : s.length > 60 ? `${s.slice(0, 57)}...` : s;
}

function arrayOrEmpty(source, graph, key) {
  const v = graph[key];
  if (v === undefined || v === null) return [];
  if (!Array.isArray(v)) throw new GraphFormatError(source, `${key}: expected an array, got ${brief(v)}`);
  return v;
}

// JSON.parse with a message that says where the text stops making sense.
export function parseGraphText(text, source = 'graph.json') {
  if (typeof text !== 'string' || text.trim() === '') {
    throw new GraphFormatError(source, 'the file is empty');
  }
  let graph;
  try {
    graph = JSON.parse(text);
  } catch (e) {
    const detail = String(e.message || e);
    const at = /position (\d+)/.exec(detail);
    const pos = at ? Number(at[1]) : null;
    let where = '';
    if (pos !== null && !/line \d+/.test(detail)) {
      const before = text.slice(0, pos).split('\n');
      where = ` at line ${before.length}, column ${before[before.length - 1].length + 1}`;
    }
    const truncated = /end of (json )?input/i.test(detail) || (pos !== null && pos >= text.trimEnd().length);
    throw new GraphFormatError(
        source, `malformed JSON${where} (${detail})${truncated ? ' — the file looks cut short' : ''}`);
  }
  return parseGraph(graph, source);
}

// Checks the structure and resolves cross references; throws GraphFormatError naming the field.
export function parseGraph(graph, source = 'graph.json') {
  if (graph === null || typeof graph !== 'object' || Array.isArray(graph)) {
    throw new GraphFormatError(source, `expected a JSON object at the top level, got ${brief(graph)}`);
  }
  if (graph.format !== FORMAT) {
    throw new GraphFormatError(source, `format: expected "${FORMAT}", got ${brief(graph.format)}`);
  }
  if (!Array.isArray(graph.objects)) {
    throw new GraphFormatError(source, `objects: expected an array, got ${brief(graph.objects)}`);
  }
  const warnings = [];

  const objects = [];
  const objectIndex = new Map();
  let missingBoxes = 0;
  graph.objects.forEach((o, i) => {
    const at = `objects[${i}]`;
    if (o === null || typeof o !== 'object') throw new GraphFormatError(source, `${at}: expected an object`);
    if (!isId(o.id)) throw new GraphFormatError(source, `${at}.id: expected a number or string, got ${brief(o.id)}`);
    if (objectIndex.has(o.id)) throw new GraphFormatError(source, `${at}.id: duplicate object id ${brief(o.id)}`);
    if (typeof o.class !== 'string' || o.class === '') {
      throw new GraphFormatError(source, `${at}.class: expected a class name, got ${brief(o.class)}`);
    }
    const centroid = vec(source, `${at}.centroid`, o.centroid, 3);
    let min;
    let max;
    if (o.aabb !== undefined && o.aabb !== null) {
      min = vec(source, `${at}.aabb.min`, o.aabb.min, 3);
      max = vec(source, `${at}.aabb.max`, o.aabb.max, 3);
      for (let k = 0; k < 3; ++k) {
        if (min[k] > max[k]) {
          throw new GraphFormatError(source, `${at}.aabb: min[${k}] = ${min[k]} is above max[${k}] = ${max[k]}`);
        }
      }
    } else {
      const size = Array.isArray(o.size) && o.size.length >= 3 && o.size.every(isNum) ? o.size : [0.3, 0.3, 0.3];
      min = centroid.map((c, k) => c - size[k] / 2);
      max = centroid.map((c, k) => c + size[k] / 2);
      ++missingBoxes;
    }
    const obj = {
      index: objects.length,
      id: o.id,
      name: typeof o.name === 'string' && o.name !== '' ? o.name : `${o.class}_${o.id}`,
      className: o.class,
      classId: isNum(o.class_id) ? o.class_id : null,
      confidence: isNum(o.confidence) ? o.confidence : null,
      centroid,
      min,
      max,
      voxelCount: isNum(o.voxel_count) ? o.voxel_count : null,
      observations: isNum(o.observations) ? o.observations : null,
      firstSeen: o.first_seen ?? null,
      lastSeen: o.last_seen ?? null,
      regionId: o.region ?? null,
      layer: typeof o.layer === 'string' ? o.layer : null,
      region: null,
      outgoing: [],
      incoming: [],
    };
    objects.push(obj);
    objectIndex.set(o.id, obj);
  });
  if (missingBoxes > 0) warnings.push(`${missingBoxes} object(s) have no aabb; drawn from their size`);

  const regions = [];
  const regionIndex = new Map();
  arrayOrEmpty(source, graph, 'regions').forEach((r, i) => {
    const at = `regions[${i}]`;
    if (r === null || typeof r !== 'object') throw new GraphFormatError(source, `${at}: expected an object`);
    if (!isId(r.id)) throw new GraphFormatError(source, `${at}.id: expected a number or string, got ${brief(r.id)}`);
    if (regionIndex.has(r.id)) throw new GraphFormatError(source, `${at}.id: duplicate region id ${brief(r.id)}`);
    let polygon = [];
    if (r.polygon !== undefined && r.polygon !== null) {
      if (!Array.isArray(r.polygon)) throw new GraphFormatError(source, `${at}.polygon: expected an array of [x, y]`);
      polygon = r.polygon.map((p, k) => vec(source, `${at}.polygon[${k}]`, p, 2));
    }
    const members = [];
    if (r.objects !== undefined && r.objects !== null) {
      if (!Array.isArray(r.objects)) throw new GraphFormatError(source, `${at}.objects: expected an array of object ids`);
      r.objects.forEach((id, k) => {
        const obj = objectIndex.get(id);
        if (!obj) throw new GraphFormatError(source, `${at}.objects[${k}]: no object with id ${brief(id)}`);
        members.push(obj);
      });
    }
    const region = {
      index: regions.length,
      id: r.id,
      name: typeof r.name === 'string' && r.name !== '' ? r.name : `region_${r.id}`,
      kind: typeof r.kind === 'string' ? r.kind : null,
      polygon,
      centroid: r.centroid != null ? vec(source, `${at}.centroid`, r.centroid, 2) : null,
      objects: members,
    };
    regions.push(region);
    regionIndex.set(r.id, region);
  });

  // An object's region comes from objects[].region, or else from a region's member list.
  objects.forEach((obj, i) => {
    if (obj.regionId !== null) {
      const region = regionIndex.get(obj.regionId);
      if (!region) throw new GraphFormatError(source, `objects[${i}].region: no region with id ${brief(obj.regionId)}`);
      obj.region = region;
      if (!region.objects.includes(obj)) region.objects.push(obj);
    }
  });
  for (const region of regions) {
    for (const obj of region.objects) if (!obj.region) obj.region = region;
  }

  const relations = [];
  arrayOrEmpty(source, graph, 'relations').forEach((r, i) => {
    const at = `relations[${i}]`;
    if (r === null || typeof r !== 'object') throw new GraphFormatError(source, `${at}: expected an object`);
    const subject = objectIndex.get(r.subject);
    if (!subject) throw new GraphFormatError(source, `${at}.subject: no object with id ${brief(r.subject)}`);
    const object = objectIndex.get(r.object);
    if (!object) throw new GraphFormatError(source, `${at}.object: no object with id ${brief(r.object)}`);
    if (typeof r.predicate !== 'string' || r.predicate === '') {
      throw new GraphFormatError(source, `${at}.predicate: expected a predicate name, got ${brief(r.predicate)}`);
    }
    const rel = {
      index: relations.length,
      subject,
      object,
      predicate: r.predicate,
      predicateId: isNum(r.predicate_id) ? r.predicate_id : null,
      confidence: isNum(r.confidence) ? r.confidence : null,
      support: isNum(r.support) ? r.support : null,
      source: typeof r.source === 'string' ? r.source : null,
    };
    relations.push(rel);
    subject.outgoing.push(rel);
    object.incoming.push(rel);
  });

  const connections = [];
  arrayOrEmpty(source, graph, 'connections').forEach((c, i) => {
    const at = `connections[${i}]`;
    if (c === null || typeof c !== 'object') throw new GraphFormatError(source, `${at}: expected an object`);
    const a = regionIndex.get(c.a);
    if (!a) throw new GraphFormatError(source, `${at}.a: no region with id ${brief(c.a)}`);
    const b = regionIndex.get(c.b);
    if (!b) throw new GraphFormatError(source, `${at}.b: no region with id ${brief(c.b)}`);
    connections.push({a, b, via: typeof c.via === 'string' ? c.via : null,
                      position: c.position != null ? vec(source, `${at}.position`, c.position, 3) : null});
  });

  let site = null;
  if (graph.site !== undefined && graph.site !== null) {
    if (typeof graph.site !== 'object') throw new GraphFormatError(source, `site: expected an object, got ${brief(graph.site)}`);
    let siteRegions = regions;
    if (Array.isArray(graph.site.regions)) {
      siteRegions = graph.site.regions.map((id, k) => {
        const region = regionIndex.get(id);
        if (!region) throw new GraphFormatError(source, `site.regions[${k}]: no region with id ${brief(id)}`);
        return region;
      });
    }
    site = {id: graph.site.id ?? 'site', name: typeof graph.site.name === 'string' ? graph.site.name : 'site',
            regions: siteRegions};
  }

  let trajectory = [];
  if (graph.trajectory !== undefined && graph.trajectory !== null) {
    if (!Array.isArray(graph.trajectory)) throw new GraphFormatError(source, 'trajectory: expected an array of [x, y, z]');
    trajectory = graph.trajectory.map((p, k) => vec(source, `trajectory[${k}]`, p, 3));
  }

  let voxels = null;
  if (graph.voxels !== undefined && graph.voxels !== null) {
    const v = graph.voxels;
    if (typeof v !== 'object' || !isNum(v.size) || v.size <= 0) {
      throw new GraphFormatError(source, `voxels.size: expected a positive number, got ${brief(v?.size)}`);
    }
    if (!Array.isArray(v.points)) throw new GraphFormatError(source, 'voxels.points: expected an array of [x, y, z, class_id]');
    const points = new Float32Array(v.points.length * 3);
    const classes = new Int32Array(v.points.length);
    v.points.forEach((p, k) => {
      const q = vec(source, `voxels.points[${k}]`, p, 4);
      points.set(q.slice(0, 3), k * 3);
      classes[k] = q[3];
    });
    voxels = {size: v.size, points, classes, count: v.points.length};
  }

  const predicates = new Map();
  for (const rel of relations) predicates.set(rel.predicate, (predicates.get(rel.predicate) ?? 0) + 1);

  return {
    source,
    labelSpace: graph.label_space ?? null,
    site,
    regions,
    objects,
    relations,
    connections,
    trajectory,
    voxels,
    predicates,
    stats: graph.stats ?? null,
    warnings,
    objectIndex,
    regionIndex,
  };
}

// Case-insensitive search over object names/classes and region names; best matches first.
export function search(model, query, limit = 20) {
  const q = query.trim().toLowerCase();
  if (q === '') return {total: 0, hits: []};
  const hits = [];
  for (const obj of model.objects) {
    const name = obj.name.toLowerCase();
    const cls = obj.className.toLowerCase();
    if (name === q || cls === q) hits.push({kind: 'object', item: obj, rank: 0});
    else if (name.startsWith(q) || cls.startsWith(q)) hits.push({kind: 'object', item: obj, rank: 1});
    else if (name.includes(q) || cls.includes(q)) hits.push({kind: 'object', item: obj, rank: 2});
  }
  for (const region of model.regions) {
    const name = region.name.toLowerCase();
    if (name.includes(q)) hits.push({kind: 'region', item: region, rank: name === q ? 0 : 1});
  }
  hits.sort((a, b) => a.rank - b.rank);
  return {total: hits.length, hits: hits.slice(0, limit)};
}

// Stable, well-spread colours: golden-ratio hues keyed by class id (or a hash of the name).
export function hashString(s) {
  let h = 2166136261;
  for (let i = 0; i < s.length; ++i) {
    h ^= s.charCodeAt(i);
    h = Math.imul(h, 16777619);
  }
  return h >>> 0;
}

export function classHue(classId, className) {
  const key = classId !== null && classId !== undefined ? classId : hashString(className ?? '') % 997;
  return (key * 0.618033988749895) % 1;
}
