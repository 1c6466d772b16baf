#pragma once
// Object-search scenarios like the paper's §V-C: an unknown indoor world with 13 large objects
// (tables, chairs, shelves, a couch …) and many small ones, one small target (backpack or bottle)
// placed next to a large object drawn with the commonsense priors (config/planning/priors.yaml):
// the class weight times the relational context factor of the small objects the world's
// ground-truth relations put on / beside it or its group (a desk with a laptop), and a random
// start pose. Everything is seeded: the same (world, seed) gives the same scenario.
//
// Worlds: "lab" (one 12 m × 9 m lab room: three tables with two chairs each, two shelves, a
// refrigerator, a couch — the paper's layout) and "apartment" (kitchen – living room – bedroom –
// bathroom joined by doors, 13 large objects). Neither holds other bottles or backpacks, so "found"
// means the one target. Any other sim preset or world .yaml also works (then other instances of the
// target class may exist; only the placed one counts).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "g2n/planning/prior_table.hpp"
#include "g2n/sim/occupancy_grid.hpp"
#include "g2n/sim/renderer.hpp"
#include "g2n/sim/world.hpp"
#include "g2n/sim/world_spec.hpp"

namespace g2n::experiments {

// "lab" and "apartment" as search worlds (13 large objects each); others from sim presets / yaml.
sim::WorldSpec searchWorldSpec(const std::string& name_or_path);
const std::vector<std::string>& searchWorldNames();

struct SearchScenario {
  std::string world_name;
  std::uint64_t seed = 0;
  std::string target_class;  // "backpack" | "bottle" | any class in the prior table
  std::uint64_t target_instance = 0;
  std::uint64_t anchor_instance = 0;  // the large object it was placed next to
  std::string anchor_class;
  std::string placement;  // on | beside | in front of
  // The anchor's relational context in the world's ground truth (small classes related to it or
  // its relation group, sorted): what the placement's context factor used. For diagnostics only.
  std::vector<std::string> anchor_context;
  // What the placement's relational part says, as the chance of the true anchor among the listed
  // large objects: by the class weights alone (what a planner without relations can know) and by
  // class weight × context factor (what a planner that perceived every context object could know).
  // anchor_context_p / anchor_prior_p > 1 on average is what relations can gain at most; near 1
  // the scenario gives them nothing to say. Diagnostics only.
  double anchor_prior_p = 0.0;
  double anchor_context_p = 0.0;
  Vec2 start_xy = Vec2::Zero();
  double start_yaw = 0.0;
  std::size_t large_objects = 0;
  std::size_t small_objects = 0;

  // Built world (target added), its renderer and occupancy grid; shared by the two runs.
  std::shared_ptr<sim::World> world;
  std::shared_ptr<sim::Renderer> renderer;
  std::shared_ptr<sim::OccupancyGrid> occupancy;
};

struct ScenarioOptions {
  std::string world = "lab";
  std::uint64_t seed = 1;
  std::string target_class;           // empty: backpack for even seeds, bottle for odd
  double min_start_distance_m = 4.0;  // start at least this far from the target
  // Starts are drawn among those from which the target is hidden or at least this far away
  // (when there are any).
  double hidden_distance_m = 10.0;
  // Candidate starts whose look-around is rendered to check that the target does not show.
  std::size_t max_start_probes = 40;
  double robot_radius_m = 0.3;
};

// Throws std::invalid_argument on an unknown world/target, std::runtime_error when no placement or
// start pose can be found.
SearchScenario makeSearchScenario(
    const ScenarioOptions& options,
    const planning::PriorTable& priors = planning::PriorTable::defaults());

}  // namespace g2n::experiments
