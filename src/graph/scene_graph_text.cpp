#include "g2n/graph/scene_graph_text.hpp"

#include <fmt/format.h>

#include <set>
#include <stdexcept>

namespace g2n {

void SceneGraphTextOptions::validate() const {
  if (precision < 0 || precision > 9) {
    throw std::invalid_argument("SceneGraphTextOptions.precision must be in [0, 9]");
  }
  if (!(min_relation_confidence >= 0.0 && min_relation_confidence <= 1.0)) {
    throw std::invalid_argument("SceneGraphTextOptions.min_relation_confidence must be in [0, 1]");
  }
}

namespace {

std::string point2(double x, double y, int precision) {
  return fmt::format("({:.{}f}, {:.{}f})", x, precision, y, precision);
}

bool listed(const ObjectNode& o, const SceneGraphTextOptions& opt) {
  return opt.include_small_objects || o.is_large;
}

// Relations whose subject and object are both in `members` (listed objects of one block).
std::vector<std::string> relationLines(const SceneGraph& graph, const std::set<ObjectId>& members,
                                       const SceneGraphTextOptions& opt) {
  std::vector<std::string> lines;
  for (const auto& r : graph.relations()) {
    if (r.confidence < opt.min_relation_confidence) continue;
    if (!members.count(r.subject) || !members.count(r.object)) continue;
    const auto* s = graph.findObject(r.subject);
    const auto* o = graph.findObject(r.object);
    if (!s || !o) continue;
    lines.push_back(fmt::format("{} {} {}", s->name, r.predicate_name, o->name));
  }
  // 2D small-object evidence (ObjectNode::small_objects): SayNav's "cup on table" for a cup that is
  // no object of the graph (yet); a class already named by a line above is not repeated.
  for (const ObjectId id : members) {
    const auto* o = graph.findObject(id);
    if (!o) continue;
    std::set<std::string> named;
    for (const auto& r : graph.relations()) {
      if (r.object != id || !members.count(r.subject)) continue;
      if (r.confidence < opt.min_relation_confidence) continue;
      if (const auto* s = graph.findObject(r.subject)) named.insert(s->class_name);
    }
    for (const auto& e : o->small_objects) {
      if (named.insert(e.class_name).second) {
        lines.push_back(fmt::format("{} {} {}", e.class_name, e.predicate_name, o->name));
      }
    }
  }
  return lines;
}

std::string block(const SceneGraph& graph, const std::string& header,
                  const std::vector<const ObjectNode*>& objects,
                  const std::vector<std::string>& door_lines, const SceneGraphTextOptions& opt) {
  std::string out = header + "\n";
  out += "Objects:\n";
  std::set<ObjectId> members;
  for (const auto* o : objects) {
    if (!listed(*o, opt)) continue;
    members.insert(o->id);
    out += describeObject(*o, opt.precision) + "\n";
  }
  if (members.empty()) out += "(none seen so far)\n";
  if (opt.include_doors && !door_lines.empty()) {
    out += "Doors:\n";
    for (const auto& d : door_lines) out += d + "\n";
  }
  if (opt.include_relations) {
    const auto rel = relationLines(graph, members, opt);
    if (!rel.empty()) {
      out += "Relations:\n";
      for (const auto& l : rel) out += l + "\n";
    }
  }
  if (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

}  // namespace

std::string describeObject(const ObjectNode& object, int precision) {
  return fmt::format("{} {}", object.name,
                     point2(object.centroid.x(), object.centroid.y(), precision));
}

std::string describeRegion(const SceneGraph& graph, RegionId region,
                           const SceneGraphTextOptions& options) {
  options.validate();
  const auto* r = graph.findRegion(region);
  if (!r) throw std::out_of_range(fmt::format("describeRegion: no region with id {}", region));
  std::vector<const ObjectNode*> objects;
  for (const auto id : r->objects) {
    if (const auto* o = graph.findObject(id)) objects.push_back(o);
  }
  std::vector<std::string> doors;
  for (const auto& c : graph.connections()) {
    if (c.a != region && c.b != region) continue;
    const auto other_id = c.a == region ? c.b : c.a;
    const auto* other = graph.findRegion(other_id);
    const std::string other_name = other ? other->name : fmt::format("region {}", other_id);
    const std::string via = c.via == "door" ? "door" : c.via;
    doors.push_back(fmt::format("{} to {} {}", via, other_name,
                                point2(c.position.x(), c.position.y(), options.precision)));
  }
  return block(graph, fmt::format("Region: {} ({} {})", r->name, toString(r->kind), r->id), objects,
               doors, options);
}

std::string describeSceneGraph(const SceneGraph& graph, const SceneGraphTextOptions& options) {
  options.validate();
  std::string out;
  for (const auto& [id, r] : graph.regions()) {
    if (!out.empty()) out += "\n\n";
    out += describeRegion(graph, id, options);
  }
  std::vector<const ObjectNode*> unassigned;
  for (const auto& [id, o] : graph.objects()) {
    if (!o.region || !graph.findRegion(*o.region)) unassigned.push_back(&o);
  }
  bool any_listed = false;
  for (const auto* o : unassigned) any_listed = any_listed || listed(*o, options);
  if (any_listed) {
    if (!out.empty()) out += "\n\n";
    out += block(graph, "Region: unassigned", unassigned, {}, options);
  }
  if (!out.empty()) out += "\n";
  return out;
}

}  // namespace g2n
