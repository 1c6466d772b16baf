#include "g2n/io/graph_json.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

#include "g2n/io/atomic_file.hpp"

namespace g2n::io {

using nlohmann::json;

namespace {

json vec3(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json vec2(const Vec2& v) { return json::array({v.x(), v.y()}); }

}  // namespace

json graphToJson(const SceneGraph& graph, const LabelSpace& labels, const GraphJsonExtras& extras) {
  json doc;
  doc["format"] = kGraphFormat;
  doc["label_space"] = {{"name", "psg"},
                        {"num_classes", labels.numClasses()},
                        {"num_predicates", labels.numPredicates()}};
  doc["site"] = {{"id", "site"}, {"name", graph.site().name}, {"regions", graph.site().regions}};
  json regions = json::array();
  for (const auto& [id, r] : graph.regions()) {
    json poly = json::array();
    for (const auto& p : r.polygon) poly.push_back(vec2(p));
    regions.push_back({{"id", id},
                       {"kind", std::string(toString(r.kind))},
                       {"name", r.name},
                       {"polygon", poly},
                       {"objects", r.objects},
                       {"centroid", vec3(r.centroid)},
                       {"area_m2", r.area_m2}});
  }
  doc["regions"] = regions;
  json objects = json::array();
  for (const auto& [id, o] : graph.objects()) {
    objects.push_back({{"id", id},
                       {"name", o.name},
                       {"class", o.class_name},
                       {"class_id", o.class_id},
                       {"confidence", o.confidence},
                       {"centroid", vec3(o.centroid)},
                       {"aabb", {{"min", vec3(o.aabb.min)}, {"max", vec3(o.aabb.max)}}},
                       {"size", vec3(o.aabb.size())},
                       {"voxel_count", o.voxel_count},
                       {"observations", o.observations},
                       {"first_seen", {{"keyframe", o.first_seen}, {"stamp", o.first_seen_stamp}}},
                       {"last_seen", {{"keyframe", o.last_seen}, {"stamp", o.last_seen_stamp}}},
                       {"region", o.region ? json(*o.region) : json(nullptr)},
                       {"layer", o.is_large ? "large" : "small"},
                       {"thing", o.is_thing}});
    // Written only when there is some (GraphBuilderConfig::small_object_evidence), so graphs
    // without it are unchanged.
    if (!o.small_objects.empty()) {
      json small = json::array();
      for (const auto& e : o.small_objects) {
        small.push_back({{"class", e.class_name},
                         {"class_id", e.class_id},
                         {"predicate", e.predicate_name},
                         {"predicate_id", e.predicate},
                         {"support", e.support}});
      }
      objects.back()["small_objects"] = small;
    }
  }
  doc["objects"] = objects;
  json relations = json::array();
  for (const auto& r : graph.relations()) {
    relations.push_back({{"subject", r.subject},
                         {"predicate", r.predicate_name},
                         {"predicate_id", r.predicate},
                         {"object", r.object},
                         {"confidence", r.confidence},
                         {"support", r.support},
                         {"covisible", r.covisible},
                         {"source", std::string(toString(r.source))}});
  }
  doc["relations"] = relations;
  json connections = json::array();
  for (const auto& c : graph.connections()) {
    connections.push_back({{"a", c.a},
                           {"b", c.b},
                           {"via", c.via},
                           {"through", c.through ? json(*c.through) : json(nullptr)},
                           {"position", vec3(c.position)}});
  }
  doc["connections"] = connections;
  if (!extras.trajectory.empty()) {
    json t = json::array();
    for (const auto& p : extras.trajectory) t.push_back(vec3(p));
    doc["trajectory"] = t;
  }
  if (extras.voxels) {
    json pts = json::array();
    for (const auto& [p, c] : extras.voxels->points) pts.push_back({p.x(), p.y(), p.z(), c});
    doc["voxels"] = {{"size", extras.voxels->size}, {"points", pts}};
  }
  if (!extras.stats.empty()) doc["stats"] = extras.stats;
  return doc;
}

void writeGraphJson(const std::filesystem::path& file, const SceneGraph& graph,
                    const LabelSpace& labels, const GraphJsonExtras& extras) {
  writeFileAtomic(file, graphToJson(graph, labels, extras).dump(1) + "\n");
}

// ---- reading ----
namespace {

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw std::runtime_error(source_ + ": " + field + ": " + what);
  }
  const json& member(const json& obj, const std::string& key, const std::string& path) const {
    if (!obj.is_object()) fail(path, "expected an object");
    const auto it = obj.find(key);
    if (it == obj.end()) fail(path.empty() ? key : path + "." + key, "missing");
    return *it;
  }
  const json& array(const json& obj, const std::string& key, const std::string& path) const {
    const json& v = member(obj, key, path);
    if (!v.is_array()) fail(join(path, key), "expected an array");
    return v;
  }
  std::string str(const json& obj, const std::string& key, const std::string& path) const {
    const json& v = member(obj, key, path);
    if (!v.is_string()) fail(join(path, key), "expected a string");
    return v.get<std::string>();
  }
  double num(const json& obj, const std::string& key, const std::string& path) const {
    return number(member(obj, key, path), join(path, key));
  }
  double number(const json& v, const std::string& field) const {
    if (!v.is_number()) fail(field, "expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(field, "not finite");
    return d;
  }
  std::uint64_t id(const json& v, const std::string& field) const {
    if (!v.is_number_integer() || v.get<std::int64_t>() < 0) {
      fail(field, "expected a non-negative integer id");
    }
    return v.get<std::uint64_t>();
  }
  std::uint64_t uint(const json& obj, const std::string& key, const std::string& path) const {
    return id(member(obj, key, path), join(path, key));
  }
  Vec3 vec3(const json& obj, const std::string& key, const std::string& path) const {
    const json& v = member(obj, key, path);
    const std::string f = join(path, key);
    if (!v.is_array() || v.size() != 3) fail(f, "expected 3 numbers");
    return Vec3(number(v[0], f + "[0]"), number(v[1], f + "[1]"), number(v[2], f + "[2]"));
  }
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string at(const std::string& key, std::size_t i) {
    return key + "[" + std::to_string(i) + "]";
  }

 private:
  std::string source_;
};

}  // namespace

SceneGraph graphFromJson(const json& doc, const LabelSpace& labels, const std::string& source,
                         GraphJsonExtras* extras) {
  const Reader rd(source);
  if (!doc.is_object()) rd.fail("(document)", "expected a JSON object");
  const std::string format = rd.str(doc, "format", "");
  if (format != kGraphFormat) {
    rd.fail("format", "expected \"" + std::string(kGraphFormat) + "\", got \"" + format + "\"");
  }
  SceneGraph g;
  // objects
  const json& objects = rd.array(doc, "objects", "");
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const json& o = objects[i];
    const std::string p = Reader::at("objects", i);
    ObjectNode n;
    n.id = rd.uint(o, "id", p);
    if (g.findObject(n.id)) rd.fail(p + ".id", "duplicate object id " + std::to_string(n.id));
    n.name = rd.str(o, "name", p);
    n.class_name = rd.str(o, "class", p);
    const json& cid = rd.member(o, "class_id", p);
    if (!cid.is_number_integer()) rd.fail(p + ".class_id", "expected an integer");
    n.class_id = cid.get<ClassId>();
    if (!labels.validClass(n.class_id)) {
      rd.fail(p + ".class_id", "unknown class id " + std::to_string(n.class_id));
    }
    if (labels.className(n.class_id) != n.class_name) {
      rd.fail(p + ".class", "\"" + n.class_name + "\" does not match class_id " +
                                std::to_string(n.class_id) + " (\"" + labels.className(n.class_id) +
                                "\")");
    }
    n.confidence = rd.num(o, "confidence", p);
    if (n.confidence < 0.0 || n.confidence > 1.0) rd.fail(p + ".confidence", "outside [0, 1]");
    n.centroid = rd.vec3(o, "centroid", p);
    const json& box = rd.member(o, "aabb", p);
    n.aabb.min = rd.vec3(box, "min", p + ".aabb");
    n.aabb.max = rd.vec3(box, "max", p + ".aabb");
    if ((n.aabb.min.array() > n.aabb.max.array()).any()) rd.fail(p + ".aabb", "min > max");
    n.voxel_count = rd.uint(o, "voxel_count", p);
    n.observations = static_cast<std::uint32_t>(rd.uint(o, "observations", p));
    const json& fs = rd.member(o, "first_seen", p);
    n.first_seen = rd.uint(fs, "keyframe", p + ".first_seen");
    n.first_seen_stamp = rd.num(fs, "stamp", p + ".first_seen");
    const json& ls = rd.member(o, "last_seen", p);
    n.last_seen = rd.uint(ls, "keyframe", p + ".last_seen");
    n.last_seen_stamp = rd.num(ls, "stamp", p + ".last_seen");
    const json& region = rd.member(o, "region", p);
    if (!region.is_null()) n.region = rd.id(region, p + ".region");
    const std::string layer = rd.str(o, "layer", p);
    if (layer != "large" && layer != "small") {
      rd.fail(p + ".layer", "expected \"large\" or \"small\", got \"" + layer + "\"");
    }
    n.is_large = layer == "large";
    if (const auto it = o.find("thing"); it != o.end()) {
      if (!it->is_boolean()) rd.fail(p + ".thing", "expected a boolean");
      n.is_thing = it->get<bool>();
    } else {
      n.is_thing = labels.isThing(n.class_id);
    }
    if (const auto it = o.find("small_objects"); it != o.end()) {
      if (!it->is_array()) rd.fail(p + ".small_objects", "expected an array");
      for (std::size_t k = 0; k < it->size(); ++k) {
        const json& e = (*it)[k];
        const std::string q = p + "." + Reader::at("small_objects", k);
        SmallObjectEvidence ev;
        ev.class_name = rd.str(e, "class", q);
        const json& ec = rd.member(e, "class_id", q);
        if (!ec.is_number_integer()) rd.fail(q + ".class_id", "expected an integer");
        ev.class_id = ec.get<ClassId>();
        if (!labels.validClass(ev.class_id) || labels.className(ev.class_id) != ev.class_name) {
          rd.fail(q + ".class", "\"" + ev.class_name + "\" does not match class_id " +
                                    std::to_string(ev.class_id));
        }
        ev.predicate_name = rd.str(e, "predicate", q);
        const json& ep = rd.member(e, "predicate_id", q);
        if (!ep.is_number_integer()) rd.fail(q + ".predicate_id", "expected an integer");
        ev.predicate = ep.get<PredicateId>();
        if (!labels.validPredicate(ev.predicate) ||
            labels.predicateName(ev.predicate) != ev.predicate_name) {
          rd.fail(q + ".predicate", "\"" + ev.predicate_name + "\" does not match predicate_id " +
                                        std::to_string(ev.predicate));
        }
        ev.support = static_cast<std::uint32_t>(rd.uint(e, "support", q));
        n.small_objects.push_back(std::move(ev));
      }
    }
    g.upsertObject(n);
  }
  // relations
  std::vector<RelationEdge> relations;
  const json& rels = rd.array(doc, "relations", "");
  for (std::size_t i = 0; i < rels.size(); ++i) {
    const json& r = rels[i];
    const std::string p = Reader::at("relations", i);
    RelationEdge e;
    e.subject = rd.uint(r, "subject", p);
    e.object = rd.uint(r, "object", p);
    if (!g.findObject(e.subject)) rd.fail(p + ".subject", "no object " + std::to_string(e.subject));
    if (!g.findObject(e.object)) rd.fail(p + ".object", "no object " + std::to_string(e.object));
    const json& pid = rd.member(r, "predicate_id", p);
    if (!pid.is_number_integer()) rd.fail(p + ".predicate_id", "expected an integer");
    e.predicate = pid.get<PredicateId>();
    if (!labels.validPredicate(e.predicate)) {
      rd.fail(p + ".predicate_id", "unknown predicate id " + std::to_string(e.predicate));
    }
    e.predicate_name = rd.str(r, "predicate", p);
    if (labels.predicateName(e.predicate) != e.predicate_name) {
      rd.fail(p + ".predicate", "\"" + e.predicate_name + "\" does not match predicate_id " +
                                    std::to_string(e.predicate));
    }
    e.confidence = rd.num(r, "confidence", p);
    if (e.confidence < 0.0 || e.confidence > 1.0) rd.fail(p + ".confidence", "outside [0, 1]");
    e.support = static_cast<std::uint32_t>(rd.uint(r, "support", p));
    e.covisible = static_cast<std::uint32_t>(rd.uint(r, "covisible", p));
    const std::string src = rd.str(r, "source", p);
    if (src == "2d") {
      e.source = RelationSource::k2d;
    } else if (src == "3d") {
      e.source = RelationSource::k3d;
    } else if (src == "fused") {
      e.source = RelationSource::kFused;
    } else {
      rd.fail(p + ".source", "expected 2d, 3d or fused, got \"" + src + "\"");
    }
    relations.push_back(e);
  }
  g.setRelations(std::move(relations));
  // regions + connections
  std::vector<RegionNode> regions;
  std::set<RegionId> region_ids;
  const json& regs = rd.array(doc, "regions", "");
  for (std::size_t i = 0; i < regs.size(); ++i) {
    const json& r = regs[i];
    const std::string p = Reader::at("regions", i);
    RegionNode n;
    n.id = rd.uint(r, "id", p);
    if (!region_ids.insert(n.id).second) {
      rd.fail(p + ".id", "duplicate region id " + std::to_string(n.id));
    }
    const std::string kind = rd.str(r, "kind", p);
    if (kind != "room" && kind != "area") rd.fail(p + ".kind", "expected room or area");
    n.kind = kind == "room" ? RegionKind::kRoom : RegionKind::kArea;
    n.name = rd.str(r, "name", p);
    const json& poly = rd.array(r, "polygon", p);
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const std::string f = p + "." + Reader::at("polygon", k);
      if (!poly[k].is_array() || poly[k].size() != 2) rd.fail(f, "expected 2 numbers");
      n.polygon.emplace_back(rd.number(poly[k][0], f), rd.number(poly[k][1], f));
    }
    const json& members = rd.array(r, "objects", p);
    for (std::size_t k = 0; k < members.size(); ++k) {
      const std::string f = p + "." + Reader::at("objects", k);
      const ObjectId oid = rd.id(members[k], f);
      if (!g.findObject(oid)) rd.fail(f, "no object " + std::to_string(oid));
      n.objects.push_back(oid);
    }
    if (r.contains("centroid")) n.centroid = rd.vec3(r, "centroid", p);
    if (r.contains("area_m2")) n.area_m2 = rd.num(r, "area_m2", p);
    regions.push_back(std::move(n));
  }
  for (const auto& [oid, o] : g.objects()) {
    if (o.region && !region_ids.count(*o.region)) {
      rd.fail("objects (id " + std::to_string(oid) + ").region",
              "no region " + std::to_string(*o.region));
    }
  }
  std::vector<RegionConnection> connections;
  const json& cons = rd.array(doc, "connections", "");
  for (std::size_t i = 0; i < cons.size(); ++i) {
    const json& c = cons[i];
    const std::string p = Reader::at("connections", i);
    RegionConnection rc;
    rc.a = rd.uint(c, "a", p);
    rc.b = rd.uint(c, "b", p);
    if (!region_ids.count(rc.a)) rd.fail(p + ".a", "no region " + std::to_string(rc.a));
    if (!region_ids.count(rc.b)) rd.fail(p + ".b", "no region " + std::to_string(rc.b));
    rc.via = rd.str(c, "via", p);
    const json& through = rd.member(c, "through", p);
    if (!through.is_null()) rc.through = rd.id(through, p + ".through");
    rc.position = rd.vec3(c, "position", p);
    connections.push_back(rc);
  }
  g.setRegions(std::move(regions), std::move(connections));
  const json& site = rd.member(doc, "site", "");
  g.site().name = rd.str(site, "name", "site");
  if (extras) {
    *extras = GraphJsonExtras{};
    if (const auto it = doc.find("trajectory"); it != doc.end()) {
      if (!it->is_array()) rd.fail("trajectory", "expected an array");
      for (std::size_t i = 0; i < it->size(); ++i) {
        const json& q = (*it)[i];
        const std::string f = Reader::at("trajectory", i);
        if (!q.is_array() || q.size() != 3) rd.fail(f, "expected 3 numbers");
        extras->trajectory.emplace_back(rd.number(q[0], f), rd.number(q[1], f), rd.number(q[2], f));
      }
    }
    if (const auto it = doc.find("voxels"); it != doc.end()) {
      VoxelCloud vc;
      vc.size = rd.num(*it, "size", "voxels");
      const json& pts = rd.array(*it, "points", "voxels");
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const json& q = pts[i];
        const std::string f = "voxels." + Reader::at("points", i);
        if (!q.is_array() || q.size() != 4 || !q[3].is_number_integer()) {
          rd.fail(f, "expected [x, y, z, class_id]");
        }
        vc.points.emplace_back(Vec3(rd.number(q[0], f), rd.number(q[1], f), rd.number(q[2], f)),
                               q[3].get<ClassId>());
      }
      extras->voxels = std::move(vc);
    }
    if (const auto it = doc.find("stats"); it != doc.end()) extras->stats = *it;
  }
  g.takeChanges();
  return g;
}

SceneGraph readGraphJson(const std::filesystem::path& file, const LabelSpace& labels,
                         GraphJsonExtras* extras) {
  const std::string text = readFile(file);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(file.string() + ": not valid JSON (" + e.what() + ")");
  }
  return graphFromJson(doc, labels, file.string(), extras);
}

}  // namespace g2n::io
