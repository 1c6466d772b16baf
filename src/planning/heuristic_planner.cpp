#include "g2n/planning/heuristic_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "g2n/core/label_space.hpp"

namespace g2n::planning {

void HeuristicPlannerConfig::validate() const {
  auto bad = [](const std::string& f, const std::string& why) {
    throw std::invalid_argument("HeuristicPlannerConfig." + f + ": " + why);
  };
  if (!(coverage_radius_m >= 0) || !std::isfinite(coverage_radius_m))
    bad("coverage_radius_m", "must be >= 0");
  if (!(speed_mps > 0) || !std::isfinite(speed_mps)) bad("speed_mps", "must be > 0");
  if (!(look_time_s >= 0) || !std::isfinite(look_time_s)) bad("look_time_s", "must be >= 0");
  if (!(duplicate_merge_m >= 0) || !std::isfinite(duplicate_merge_m))
    bad("duplicate_merge_m", "must be >= 0");
  if (!(min_relation_confidence >= 0 && min_relation_confidence <= 1)) {
    bad("min_relation_confidence", "must be in [0, 1]");
  }
}

HeuristicPlanner::HeuristicPlanner(HeuristicPlannerConfig config, const PriorTable& priors)
    : config_(std::move(config)), priors_(priors) {
  config_.validate();
}

namespace {
Vec2 xy(const ObjectNode& o) { return o.centroid.head<2>(); }

bool footprintsOverlap(const ObjectNode& a, const ObjectNode& b) {
  return a.aabb.min.x() <= b.aabb.max.x() && b.aabb.min.x() <= a.aabb.max.x() &&
         a.aabb.min.y() <= b.aabb.max.y() && b.aabb.min.y() <= a.aabb.max.y();
}
}  // namespace

bool HeuristicPlanner::sameObject(const ObjectNode& a, const ObjectNode& b) const {
  if (a.id == b.id) return true;
  if (!a.is_large || !b.is_large || a.class_name != b.class_name) return false;
  const double d = (xy(a) - xy(b)).norm();
  return d <= config_.duplicate_merge_m ||
         (d <= 2.0 * config_.duplicate_merge_m && footprintsOverlap(a, b));
}

std::vector<ObjectId> HeuristicPlanner::duplicatesOf(const SceneGraph& graph, ObjectId id) const {
  std::vector<ObjectId> out;
  const ObjectNode* a = graph.findObject(id);
  if (!a) return out;
  for (const auto& [other, o] : graph.objects()) {
    if (other != id && sameObject(*a, o)) out.push_back(other);
  }
  return out;
}

std::vector<ObjectId> HeuristicPlanner::coverageOf(const SceneGraph& graph, ObjectId anchor,
                                                   const std::set<ObjectId>& inspected) const {
  std::vector<ObjectId> out{anchor};
  const ObjectNode* a = graph.findObject(anchor);
  if (!a) return out;
  std::set<ObjectId> seen{anchor};
  auto take = [&](ObjectId id) {
    if (inspected.count(id) || !seen.insert(id).second) return false;
    out.push_back(id);
    return true;
  };
  // Fragments of the same physical object are inspected with it (in both modes: this is map
  // quality, not relational knowledge).
  for (const ObjectId d : duplicatesOf(graph, anchor)) take(d);
  if (config_.use_relations) {
    // The relation group around the anchor: objects linked by coverage predicates, transitively
    // (chair – table – chair), as long as they stay within the camera's reach of the anchor.
    std::vector<ObjectId> frontier(out.begin(), out.end());
    while (!frontier.empty()) {
      const ObjectId cur = frontier.back();
      frontier.pop_back();
      for (const RelationEdge* r : graph.relationsOf(cur)) {
        if (r->confidence < config_.min_relation_confidence) continue;
        if (std::find(config_.coverage_predicates.begin(), config_.coverage_predicates.end(),
                      r->predicate_name) == config_.coverage_predicates.end()) {
          continue;
        }
        const ObjectId other = r->subject == cur ? r->object : r->subject;
        const ObjectNode* b = graph.findObject(other);
        if (!b || !b->is_large) continue;
        if ((xy(*b) - xy(*a)).norm() > config_.coverage_radius_m) continue;
        if (take(other)) {
          frontier.push_back(other);
          for (const ObjectId d : duplicatesOf(graph, other))
            if (take(d)) frontier.push_back(d);
        }
      }
    }
  }
  std::sort(out.begin() + 1, out.end());
  return out;
}

std::vector<std::string> HeuristicPlanner::contextClassesOf(const SceneGraph& graph,
                                                            ObjectId id) const {
  std::vector<std::string> out;
  if (!config_.use_relations) return out;
  for (const ObjectId member : coverageOf(graph, id, {})) {
    for (const RelationEdge* r : graph.relationsOf(member)) {
      if (r->confidence < config_.min_relation_confidence) continue;
      const ObjectNode* other = graph.findObject(r->subject == member ? r->object : r->subject);
      if (other && !other->is_large && other->is_thing) out.push_back(other->class_name);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::map<ObjectId, double> HeuristicPlanner::contextFactors(const SceneGraph& graph,
                                                            const std::string& target_class) const {
  std::map<ObjectId, double> out;
  if (!config_.use_relations || priors_.context(target_class).empty()) return out;
  for (const auto& [id, o] : graph.objects()) {
    if (!o.is_large) continue;
    const double f = priors_.contextFactor(target_class, contextClassesOf(graph, id));
    if (f > 1.0) out[id] = f;
  }
  return out;
}

std::vector<SearchStop> HeuristicPlanner::rankStops(const SceneGraph& graph,
                                                    const SearchState& state) const {
  // Candidates: uninspected large objects with their prior weight.
  const auto& labels = LabelSpace::psg();
  std::map<ObjectId, double> weight;
  for (const auto& [id, o] : graph.objects()) {
    if (!o.is_large || state.inspected.count(id)) continue;
    // Stuff (doors, fences, walls) is a landmark, not a place to search, unless the table names it
    // for this target (counters, shelves).
    const auto cls = labels.classId(o.class_name);
    bool listed = false;
    for (const auto& e : priors_.entries(state.target_class))
      listed = listed || e.anchor_class == o.class_name;
    if (cls && labels.isStuff(*cls) && !listed) continue;
    weight[id] = priors_.weight(state.target_class, o.class_name);
  }
  for (const auto& [id, f] : contextFactors(graph, state.target_class)) {
    if (weight.count(id)) weight[id] *= f;
  }
  // A fragment of an inspected object is inspected too.
  std::set<ObjectId> covered = state.inspected;
  for (const ObjectId id : state.inspected)
    for (const ObjectId d : duplicatesOf(graph, id)) covered.insert(d);
  std::vector<SearchStop> stops;
  Vec2 at = state.robot_xy;
  // A robot that has its target in the map goes to it first (both modes: this is what the map
  // shows, not relational knowledge), nearest sighting first; only then the large objects.
  std::vector<const ObjectNode*> sightings;
  for (const auto& [id, o] : graph.objects())
    if (o.class_name == state.target_class && !state.inspected.count(id)) sightings.push_back(&o);
  while (!sightings.empty()) {
    auto nearest = std::min_element(sightings.begin(), sightings.end(),
                                    [&](const ObjectNode* a, const ObjectNode* b) {
                                      const double da = (xy(*a) - at).norm();
                                      const double db = (xy(*b) - at).norm();
                                      return da < db || (da == db && a->id < b->id);
                                    });
    const ObjectNode* o = *nearest;
    sightings.erase(nearest);
    SearchStop s;
    s.anchor = o->id;
    s.covers = {o->id};
    s.prior = 1.0;
    s.cost_s = (xy(*o) - at).norm() / config_.speed_mps + config_.look_time_s;
    s.score = s.prior / std::max(s.cost_s, 1e-6);
    at = xy(*o);
    stops.push_back(std::move(s));
    if (config_.max_stops && stops.size() >= config_.max_stops) return stops;
  }
  while (true) {
    std::optional<SearchStop> best;
    for (const auto& [id, w] : weight) {
      if (covered.count(id)) continue;
      const ObjectNode* o = graph.findObject(id);
      SearchStop s;
      s.anchor = id;
      s.covers = coverageOf(graph, id, covered);
      // Prior mass and looking time per physical object: fragments count once.
      std::vector<const ObjectNode*> distinct;
      for (const ObjectId c : s.covers) {
        const ObjectNode* co = graph.findObject(c);
        if (!co) continue;
        bool dup = false;
        for (const ObjectNode* d : distinct) dup = dup || sameObject(*d, *co);
        if (dup) continue;
        distinct.push_back(co);
        s.prior += weight.count(c) ? weight.at(c) : 0.0;
      }
      s.cost_s = (xy(*o) - at).norm() / config_.speed_mps +
                 config_.look_time_s * static_cast<double>(distinct.size());
      s.score = s.prior / std::max(s.cost_s, 1e-6);
      if (!best || s.score > best->score + 1e-12) best = std::move(s);
    }
    if (!best) break;
    for (const ObjectId c : best->covers) covered.insert(c);
    at = xy(*graph.findObject(best->anchor));
    stops.push_back(std::move(*best));
    if (config_.max_stops && stops.size() >= config_.max_stops) break;
  }
  return stops;
}

Plan HeuristicPlanner::plan(const SceneGraph& graph, const SearchState& state) const {
  Plan p;
  for (const auto& s : rankStops(graph, state)) {
    const ObjectNode* a = graph.findObject(s.anchor);
    PlanStep nav;
    nav.action = PlanAction::kNavigate;
    nav.target = xy(*a);
    nav.comment = "Go to " + a->name;
    if (a->class_name == state.target_class) {
      // A mapped sighting: confirm it from close by.
      nav.comment += " (a " + state.target_class + " is in the map there)";
      p.steps.push_back(std::move(nav));
      PlanStep look;
      look.action = PlanAction::kLook;
      look.objects = {state.target_class, a->name};
      look.comment = "Confirm the " + state.target_class + " " + a->name;
      p.steps.push_back(std::move(look));
      continue;
    }
    p.steps.push_back(std::move(nav));
    PlanStep look;
    look.action = PlanAction::kLook;
    look.objects.push_back(state.target_class);
    std::string names;
    for (const ObjectId c : s.covers) {
      const ObjectNode* o = graph.findObject(c);
      look.objects.push_back(o->name);
      names += (names.empty() ? "" : ", ") + o->name;
    }
    look.comment = "Look for the " + state.target_class + " near " + names;
    const auto context = contextClassesOf(graph, s.anchor);
    std::string with;
    for (const auto& c : context)
      if (priors_.contextBoost(state.target_class, c) > 0) with += (with.empty() ? "" : ", ") + c;
    if (!with.empty()) look.comment += " (" + with + " there)";
    p.steps.push_back(std::move(look));
  }
  return p;
}

}  // namespace g2n::planning
