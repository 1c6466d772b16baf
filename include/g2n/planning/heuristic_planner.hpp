#pragma once
// The offline commonsense planner, SayNav's default when no LLM is configured. It ranks the large
// objects of the graph as search stops:
//   score = P(stop) / cost(stop),
//   P(stop) = sum of the prior weights (PriorTable) of the objects the stop inspects,
//   cost = straight-line travel from the previous stop at the robot's speed + looking time.
// Without relations a stop inspects one object. With relations a stop at object A also inspects
// every uninspected large object B linked to A by coverage predicates ("beside", "in front of",
// "on", …; transitively, chair – table – chair) within coverage_radius_m of A, so such a group is
// visited once (the paper's Fig. 5: visiting the table covers the two chairs beside it).
// With relations the planner also reads the relational context (PriorTable::context): a large
// object whose relation group carries small objects that co-occur with the target ("laptop_3 on
// dining_table_1", "chair_5 in front of dining_table_1") has its weight multiplied by
// PriorTable::contextFactor of those small classes — the desk with a laptop is where the backpack
// is likely left. The 2D small-object evidence on a large node (ObjectNode::small_objects: "cup on
// dining_table_1" from the 2D graphs while the cup is no 3D object yet) counts the same way; it is
// relational knowledge too, so the planner without relations does not read it. Without relations
// the planner sees the same small objects but not what they stand on, so it ranks large objects by
// class, distance and (no) coverage only (SayNav). In both modes, an object of the target class
// that is already in the graph (a backpack mapped from 5 m) is the first stop, nearest first,
// before any large object: a robot that has seen its target goes to it and confirms it from close
// by (SearchState::inspected holds the sightings it already looked at). In both modes, fragments of
// one physical object (same class, overlapping footprints: the map may split a table in two) are
// one candidate, inspected together and counted once. Stops are chained greedily from the robot's
// position; ties break on object id, so plans are deterministic.

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "g2n/graph/scene_graph.hpp"
#include "g2n/planning/plan.hpp"
#include "g2n/planning/prior_table.hpp"

namespace g2n::planning {

// What the planner knows besides the graph.
struct SearchState {
  std::string target_class;  // PSG class name, e.g. "bottle"
  Vec2 robot_xy = Vec2::Zero();
  double robot_yaw = 0.0;
  std::set<ObjectId> inspected;  // large objects and target sightings already looked at
};

struct HeuristicPlannerConfig {
  bool use_relations = true;
  double coverage_radius_m = 2.5;  // farthest related object a stop still inspects
  // PSG predicates that put two objects within one camera view of each other.
  std::vector<std::string> coverage_predicates = {"beside",     "in front of", "on",
                                                  "leaning on", "standing on", "sitting on"};
  double min_relation_confidence = 0.0;
  double speed_mps = 0.5;    // for the travel cost
  double look_time_s = 3.0;  // per inspected object
  // Same-class large objects this close (or closer than twice this with overlapping footprints)
  // are taken as fragments of one object.
  double duplicate_merge_m = 0.6;
  std::size_t max_stops = 0;  // 0 = all candidates
  // How the stops over large objects are ordered (the same rule in both modes):
  //   "greedy": chained from the robot, each next stop the best prior / cost;
  //   "tour": the candidates are first cut into disjoint stops (a group and the member that
  //   covers most of it as anchor), then the first tour_size of them are ordered to minimise the
  //   expected time until the target's place is looked at (sum over stops of the prior mass
  //   still unlooked-at times the stop's travel + look time; exact, by dynamic programming over
  //   subsets), so a stop on the way to a likely far one is taken on the way. The rest follow
  //   greedily.
  std::string order = "greedy";
  std::size_t tour_size = 9;  // stops ordered exactly (2^n · n² work); at most 14
  // Looking time of a stop: look_time_s for its first object and this for each further one
  // (a group seen from one standing point shares the turn; 1.0 = every object its own look).
  double group_look_fraction = 1.0;
  void validate() const;  // throws std::invalid_argument naming the field
};

struct SearchStop {
  ObjectId anchor = 0;           // where to go
  std::vector<ObjectId> covers;  // anchor first, then the related objects it inspects
  double prior = 0.0;            // summed weight of `covers`
  double cost_s = 0.0;
  double score = 0.0;
};

class HeuristicPlanner {
 public:
  HeuristicPlanner(HeuristicPlannerConfig config, const PriorTable& priors);

  // Ordered stops over the uninspected large objects. Empty when there are none.
  std::vector<SearchStop> rankStops(const SceneGraph& graph, const SearchState& state) const;
  // The stops as a SayNav plan: "navigate; (x, y); Go to A" + "look; (target, A, B …); …" per stop.
  Plan plan(const SceneGraph& graph, const SearchState& state) const;
  // Which uninspected large objects a stop at `anchor` inspects (anchor first). Without
  // relations: the anchor and its fragments.
  std::vector<ObjectId> coverageOf(const SceneGraph& graph, ObjectId anchor,
                                   const std::set<ObjectId>& inspected) const;

  // Small classes the relation group of `id` carries (related to the object or to a large object
  // of its group by any predicate, or listed in a member's 2D small-object evidence), sorted and
  // distinct; empty without relations.
  std::vector<std::string> contextClassesOf(const SceneGraph& graph, ObjectId id) const;
  // Context factor > 1 of every large object with relational context for this target (empty
  // without relations or without context). The episode replans when this changes.
  std::map<ObjectId, double> contextFactors(const SceneGraph& graph,
                                            const std::string& target_class) const;

  // Whether two graph objects look like fragments of one physical object (see above).
  bool sameObject(const ObjectNode& a, const ObjectNode& b) const;
  std::vector<ObjectId> duplicatesOf(const SceneGraph& graph, ObjectId id) const;

  const HeuristicPlannerConfig& config() const { return config_; }
  HeuristicPlannerConfig& mutableConfig() { return config_; }

 private:
  // Candidate large objects with their prior weight (context applied), and those already covered.
  std::map<ObjectId, double> candidateWeights(const SceneGraph& graph,
                                              const SearchState& state) const;
  // Prior mass and looking time of a stop covering `covers` (fragments count once).
  void priceStop(const SceneGraph& graph, const std::map<ObjectId, double>& weight,
                 SearchStop& stop, double& look_s) const;
  std::vector<SearchStop> tourStops(const SceneGraph& graph,
                                    const std::map<ObjectId, double>& weight,
                                    std::set<ObjectId> covered, const Vec2& from) const;

  HeuristicPlannerConfig config_;
  const PriorTable& priors_;
};

}  // namespace g2n::planning
