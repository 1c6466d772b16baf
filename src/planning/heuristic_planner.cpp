#include "g2n/planning/heuristic_planner.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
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
  if (order != "greedy" && order != "tour")
    bad("order", "must be greedy or tour, got '" + order + "'");
  if (tour_size < 1 || tour_size > 14) bad("tour_size", "must be in [1, 14]");
  if (!(group_look_fraction >= 0 && group_look_fraction <= 1))
    bad("group_look_fraction", "must be in [0, 1]");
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
    if (const ObjectNode* m = graph.findObject(member)) {
      for (const auto& e : m->small_objects) out.push_back(e.class_name);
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

std::map<ObjectId, double> HeuristicPlanner::candidateWeights(const SceneGraph& graph,
                                                              const SearchState& state) const {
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
  return weight;
}

void HeuristicPlanner::priceStop(const SceneGraph& graph, const std::map<ObjectId, double>& weight,
                                 SearchStop& stop, double& look_s) const {
  // Prior mass and looking time per physical object: fragments count once.
  std::vector<const ObjectNode*> distinct;
  stop.prior = 0.0;
  for (const ObjectId c : stop.covers) {
    const ObjectNode* co = graph.findObject(c);
    if (!co) continue;
    bool dup = false;
    for (const ObjectNode* d : distinct) dup = dup || sameObject(*d, *co);
    if (dup) continue;
    distinct.push_back(co);
    const auto it = weight.find(c);
    stop.prior += it != weight.end() ? it->second : 0.0;
  }
  const double extra = distinct.empty() ? 0.0 : static_cast<double>(distinct.size() - 1);
  look_s = config_.look_time_s * (1.0 + config_.group_look_fraction * extra);
}

std::vector<SearchStop> HeuristicPlanner::tourStops(const SceneGraph& graph,
                                                    const std::map<ObjectId, double>& weight,
                                                    std::set<ObjectId> covered,
                                                    const Vec2& from) const {
  struct Candidate {
    SearchStop stop;
    Vec2 at = Vec2::Zero();
    double look_s = 0.0;
  };
  // Disjoint stops: repeatedly the uncovered object whose stop covers the most (then the most
  // prior mass, then the lowest id) becomes an anchor, its group is taken out.
  std::vector<Candidate> cands;
  while (true) {
    std::optional<Candidate> best;
    for (const auto& [id, w] : weight) {
      if (covered.count(id)) continue;
      Candidate c;
      c.stop.anchor = id;
      c.stop.covers = coverageOf(graph, id, covered);
      priceStop(graph, weight, c.stop, c.look_s);
      c.at = xy(*graph.findObject(id));
      if (!best || c.stop.covers.size() > best->stop.covers.size() ||
          (c.stop.covers.size() == best->stop.covers.size() &&
           c.stop.prior > best->stop.prior + 1e-12)) {
        best = std::move(c);
      }
    }
    if (!best) break;
    for (const ObjectId c : best->stop.covers) covered.insert(c);
    cands.push_back(std::move(*best));
  }
  if (cands.empty()) return {};
  auto leg = [&](const Vec2& a, const Candidate& c) {
    return (c.at - a).norm() / config_.speed_mps + c.look_s;
  };
  // The exactly ordered part: the candidates with the best prior / cost from the robot.
  std::vector<std::size_t> order(cands.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return cands[a].stop.prior / std::max(leg(from, cands[a]), 1e-6) >
           cands[b].stop.prior / std::max(leg(from, cands[b]), 1e-6) + 1e-12;
  });
  const std::size_t n = std::min(order.size(), config_.tour_size);
  std::vector<std::size_t> tour(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n));
  std::sort(tour.begin(), tour.end());  // deterministic DP over candidate order
  double total = 0.0;
  for (const auto& c : cands) total += c.stop.prior;
  // dp[S][g]: least expected-time contribution of visiting set S, ending at g. Each leg costs its
  // duration times the prior mass not yet looked at when it starts.
  const std::size_t full = (std::size_t{1} << n) - 1;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dp((full + 1) * n, inf), mass(full + 1, 0.0);
  std::vector<int> parent((full + 1) * n, -1);
  for (std::size_t set = 1; set <= full; ++set) {
    const std::size_t low = static_cast<std::size_t>(std::countr_zero(set));
    mass[set] = mass[set & (set - 1)] + cands[tour[low]].stop.prior;
  }
  for (std::size_t g = 0; g < n; ++g)
    dp[(std::size_t{1} << g) * n + g] = leg(from, cands[tour[g]]) * total;
  for (std::size_t set = 1; set <= full; ++set) {
    const double left = total - mass[set];
    for (std::size_t g = 0; g < n; ++g) {
      const double here = dp[set * n + g];
      if (!(set >> g & 1) || here == inf) continue;
      for (std::size_t h = 0; h < n; ++h) {
        if (set >> h & 1) continue;
        const std::size_t next = set | (std::size_t{1} << h);
        const double v = here + leg(cands[tour[g]].at, cands[tour[h]]) * left;
        if (v < dp[next * n + h] - 1e-9) {
          dp[next * n + h] = v;
          parent[next * n + h] = static_cast<int>(g);
        }
      }
    }
  }
  std::size_t last = 0;
  for (std::size_t g = 1; g < n; ++g)
    if (dp[full * n + g] < dp[full * n + last] - 1e-9) last = g;
  std::vector<std::size_t> seq;
  for (std::size_t set = full, g = last; set;) {
    seq.push_back(tour[g]);
    const int p = parent[set * n + g];
    set &= ~(std::size_t{1} << g);
    if (p < 0) break;
    g = static_cast<std::size_t>(p);
  }
  std::reverse(seq.begin(), seq.end());
  // The rest greedily after the tour.
  std::vector<bool> used(cands.size(), false);
  for (const std::size_t i : seq) used[i] = true;
  std::vector<SearchStop> out;
  Vec2 at = from;
  auto emit = [&](std::size_t i) {
    SearchStop s = cands[i].stop;
    s.cost_s = leg(at, cands[i]);
    s.score = s.prior / std::max(s.cost_s, 1e-6);
    at = cands[i].at;
    out.push_back(std::move(s));
  };
  for (const std::size_t i : seq) emit(i);
  while (out.size() < cands.size()) {
    std::optional<std::size_t> best;
    double best_score = -1.0;
    for (std::size_t i = 0; i < cands.size(); ++i) {
      if (used[i]) continue;
      const double sc = cands[i].stop.prior / std::max(leg(at, cands[i]), 1e-6);
      if (!best || sc > best_score + 1e-12) best = i, best_score = sc;
    }
    used[*best] = true;
    emit(*best);
  }
  return out;
}

std::vector<SearchStop> HeuristicPlanner::rankStops(const SceneGraph& graph,
                                                    const SearchState& state) const {
  const std::map<ObjectId, double> weight = candidateWeights(graph, state);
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
  if (config_.order == "tour") {
    for (auto& s : tourStops(graph, weight, covered, at)) {
      stops.push_back(std::move(s));
      if (config_.max_stops && stops.size() >= config_.max_stops) break;
    }
    return stops;
  }
  while (true) {
    std::optional<SearchStop> best;
    for (const auto& [id, w] : weight) {
      if (covered.count(id)) continue;
      const ObjectNode* o = graph.findObject(id);
      SearchStop s;
      s.anchor = id;
      s.covers = coverageOf(graph, id, covered);
      double look_s = 0.0;
      priceStop(graph, weight, s, look_s);
      s.cost_s = (xy(*o) - at).norm() / config_.speed_mps + look_s;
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
