#include "g2n/io/spark_dsg.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "g2n/io/atomic_file.hpp"

namespace g2n::io {

using nlohmann::json;

std::uint64_t sparkNodeId(char prefix, std::uint64_t index) {
  if (index >> 56) throw std::out_of_range("sparkNodeId: index does not fit in 56 bits");
  return (static_cast<std::uint64_t>(static_cast<unsigned char>(prefix)) << 56) | index;
}
char sparkNodePrefix(std::uint64_t node_id) { return static_cast<char>(node_id >> 56); }
std::uint64_t sparkNodeIndex(std::uint64_t node_id) { return node_id & ((1ULL << 56) - 1); }

namespace {

json vec3(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json identityQuat() { return {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}; }

// A stable, distinct colour per class (golden-angle hue walk), for Spark-DSG viewers.
json classColor(ClassId c) {
  const double h = std::fmod(static_cast<double>(c) * 137.508, 360.0) / 60.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = 1, g = x;
      break;
    case 1:
      r = x, g = 1;
      break;
    case 2:
      g = 1, b = x;
      break;
    case 3:
      g = x, b = 1;
      break;
    case 4:
      r = x, b = 1;
      break;
    default:
      r = 1, b = x;
      break;
  }
  auto u8 = [](double v) { return static_cast<int>(std::lround(55 + 200 * v)); };
  return {{"r", u8(r)}, {"g", u8(g)}, {"b", u8(b)}, {"a", 255}};
}

json box(const Vec3& min, const Vec3& max) {
  return {{"type", "AABB"},
          {"min", vec3(min)},
          {"max", vec3(max)},
          {"world_P_center", vec3(0.5 * (min + max))},
          {"world_R_center", identityQuat()}};
}

json edge(std::uint64_t source, std::uint64_t target, json metadata = json::object()) {
  return {{"source", source},
          {"target", target},
          {"info",
           {{"type", "EdgeAttributes"},
            {"weighted", false},
            {"weight", 1.0},
            {"metadata", std::move(metadata)}}}};
}

}  // namespace

json sceneGraphToSparkDsg(const SceneGraph& graph, const LabelSpace& labels) {
  json doc;
  doc["SPARK_DSG_header"] = {{"project_name", "main"},
                             {"version", {{"major", 1}, {"minor", 0}, {"patch", 2}}}};
  doc["directed"] = false;
  doc["multigraph"] = false;
  doc["layer_ids"] = {kSparkLayerObjects, kSparkLayerRooms, kSparkLayerBuildings};
  doc["layer_names"] = {{"OBJECTS", kSparkLayerObjects},
                        {"ROOMS", kSparkLayerRooms},
                        {"BUILDINGS", kSparkLayerBuildings}};
  doc["metadata"] = {{"generator", "graph2nav"},
                     {"source_format", "graph2nav/1"},
                     {"label_space",
                      {{"name", "psg"},
                       {"classes", labels.classNames()},
                       {"num_thing_classes", labels.numThingClasses()},
                       {"predicates", labels.predicateNames()}}},
                     {"node_prefixes", {{"O", "object"}, {"R", "region"}, {"S", "site"}}}};
  json nodes = json::array();
  json edges = json::array();

  const std::uint64_t site_id = sparkNodeId('S', 0);
  Vec3 site_min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 site_max = -site_min;
  for (const auto& [id, o] : graph.objects()) {
    site_min = site_min.cwiseMin(o.aabb.min);
    site_max = site_max.cwiseMax(o.aabb.max);
    nodes.push_back({{"id", sparkNodeId('O', id)},
                     {"layer", kSparkLayerObjects},
                     {"partition", 0},
                     {"attributes",
                      {{"type", "ObjectNodeAttributes"},
                       {"position", vec3(o.centroid)},
                       {"last_update_time_ns", static_cast<std::int64_t>(o.last_seen_stamp * 1e9)},
                       {"is_active", false},
                       {"is_predicted", false},
                       {"name", o.name},
                       {"color", classColor(o.class_id)},
                       {"bounding_box", box(o.aabb.min, o.aabb.max)},
                       {"semantic_label", o.class_id},
                       {"registered", false},
                       {"world_R_object", identityQuat()},
                       {"metadata",
                        {{"class", o.class_name},
                         {"confidence", o.confidence},
                         {"layer", o.is_large ? "large" : "small"},
                         {"voxel_count", o.voxel_count},
                         {"observations", o.observations}}}}}});
  }
  for (const auto& [id, r] : graph.regions()) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const auto& p : r.polygon) {
      lo = lo.cwiseMin(Vec3(p.x(), p.y(), r.centroid.z()));
      hi = hi.cwiseMax(Vec3(p.x(), p.y(), r.centroid.z()));
    }
    if (r.polygon.empty()) lo = hi = r.centroid;
    site_min = site_min.cwiseMin(lo);
    site_max = site_max.cwiseMax(hi);
    json polygon = json::array();
    for (const auto& p : r.polygon) polygon.push_back({p.x(), p.y()});
    nodes.push_back({{"id", sparkNodeId('R', id)},
                     {"layer", kSparkLayerRooms},
                     {"partition", 0},
                     {"attributes",
                      {{"type", "RoomNodeAttributes"},
                       {"position", vec3(r.centroid)},
                       {"last_update_time_ns", 0},
                       {"is_active", false},
                       {"is_predicted", false},
                       {"name", r.name},
                       {"color", classColor(static_cast<ClassId>(id * 7))},
                       {"bounding_box", box(lo, hi)},
                       {"semantic_label", r.kind == RegionKind::kRoom ? 0 : 1},
                       {"metadata",
                        {{"kind", std::string(toString(r.kind))},
                         {"polygon", polygon},
                         {"area_m2", r.area_m2}}}}}});
    for (const auto oid : r.objects) {
      if (graph.findObject(oid)) edges.push_back(edge(sparkNodeId('R', id), sparkNodeId('O', oid)));
    }
    edges.push_back(edge(site_id, sparkNodeId('R', id)));
  }
  if (!std::isfinite(site_min.x())) site_min = site_max = Vec3::Zero();
  nodes.push_back({{"id", site_id},
                   {"layer", kSparkLayerBuildings},
                   {"partition", 0},
                   {"attributes",
                    {{"type", "SemanticNodeAttributes"},
                     {"position", vec3(0.5 * (site_min + site_max))},
                     {"last_update_time_ns", 0},
                     {"is_active", false},
                     {"is_predicted", false},
                     {"name", graph.site().name},
                     {"color", {{"r", 200}, {"g", 200}, {"b", 200}, {"a", 255}}},
                     {"bounding_box", box(site_min, site_max)},
                     {"semantic_label", 0}}}});

  // One edge per unordered object pair, both directions' predicates in its metadata.
  std::map<std::pair<ObjectId, ObjectId>, json> pairs;
  for (const auto& r : graph.relations()) {
    const auto key = std::pair{std::min(r.subject, r.object), std::max(r.subject, r.object)};
    auto& preds = pairs[key];
    if (preds.is_null()) preds = json::array();
    preds.push_back({{"subject", sparkNodeId('O', r.subject)},
                     {"object", sparkNodeId('O', r.object)},
                     {"predicate", r.predicate_name},
                     {"predicate_id", r.predicate},
                     {"confidence", r.confidence},
                     {"support", r.support},
                     {"covisible", r.covisible},
                     {"source", std::string(toString(r.source))}});
  }
  for (auto& [key, preds] : pairs) {
    edges.push_back(edge(sparkNodeId('O', key.first), sparkNodeId('O', key.second),
                         {{"relation", "predicates"}, {"predicates", std::move(preds)}}));
  }
  std::set<std::pair<RegionId, RegionId>> seen;
  for (const auto& c : graph.connections()) {
    const auto key = std::pair{std::min(c.a, c.b), std::max(c.a, c.b)};
    if (!seen.insert(key).second) continue;
    json meta = {{"relation", "connection"}, {"via", c.via}, {"position", vec3(c.position)}};
    meta["through"] = c.through ? json(sparkNodeId('O', *c.through)) : json(nullptr);
    edges.push_back(edge(sparkNodeId('R', key.first), sparkNodeId('R', key.second), meta));
  }
  doc["nodes"] = std::move(nodes);
  doc["edges"] = std::move(edges);
  return doc;
}

void writeSparkDsgJson(const std::filesystem::path& file, const SceneGraph& graph,
                       const LabelSpace& labels) {
  writeFileAtomic(file, sceneGraphToSparkDsg(graph, labels).dump() + "\n");
}

}  // namespace g2n::io
