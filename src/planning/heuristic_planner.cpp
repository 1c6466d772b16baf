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
}  // namespace

std::vector<ObjectId> HeuristicPlanner::coverageOf(const SceneGraph& graph, ObjectId anchor,
                                                   const std::set<ObjectId>& inspected) const {
  std::vector<ObjectId> out{anchor};
  if (!config_.use_relations) return out;
  const ObjectNode* a = graph.findObject(anchor);
  if (!a) return out;
  std::set<ObjectId> seen{anchor};
  for (const RelationEdge* r : graph.relationsOf(anchor)) {
    if (r->confidence < config_.min_relation_confidence) continue;
    if (std::find(config_.coverage_predicates.begin(), config_.coverage_predicates.end(),
                  r->predicate_name) == config_.coverage_predicates.end()) {
      continue;
    }
    const ObjectId other = r->subject == anchor ? r->object : r->subject;
    const ObjectNode* b = graph.findObject(other);
    if (!b || !b->is_large || inspected.count(other) || seen.count(other)) continue;
    if ((xy(*b) - xy(*a)).norm() > config_.coverage_radius_m) continue;
    seen.insert(other);
    out.push_back(other);
  }
  std::sort(out.begin() + 1, out.end());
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
  std::set<ObjectId> covered = state.inspected;
  std::vector<SearchStop> stops;
  Vec2 at = state.robot_xy;
  while (true) {
    std::optional<SearchStop> best;
    for (const auto& [id, w] : weight) {
      if (covered.count(id)) continue;
      const ObjectNode* o = graph.findObject(id);
      SearchStop s;
      s.anchor = id;
      s.covers = coverageOf(graph, id, covered);
      for (const ObjectId c : s.covers) s.prior += weight.count(c) ? weight.at(c) : 0.0;
      s.cost_s = (xy(*o) - at).norm() / config_.speed_mps +
                 config_.look_time_s * static_cast<double>(s.covers.size());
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
    p.steps.push_back(std::move(look));
  }
  return p;
}

}  // namespace g2n::planning
