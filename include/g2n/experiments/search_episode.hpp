#pragma once
// One object-search episode in an unknown simulated world (issue 8, the paper's §V-C):
//   look around (a timed 360° turn) → keyframes are rendered at the robot's camera pose, turned
//   into emulated 2D panoptic scene graphs and fed to the live Graph2Nav pipeline → the planner
//   (heuristic or LLM) plans over the scene graph → the robot drives the plan on the occupancy
//   grid (A*, 0.5 m/s, turn rate) and looks at the planned objects → it replans when the graph
//   gains large objects, and explores unseen space (nearest frontier) when nothing is left. When
//   an object of the target class enters the graph the robot stops driving, replans and goes to
//   it first (both modes); a sighting that two close looks do not confirm counts as inspected.
// Success: a keyframe's emulated 2D graph holds a segment of the target class that comes from
// the target instance, in a keyframe taken within found_range_m of the target. Search time = motion
// + looking + modelled planning time; LLM latency is reported separately.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "g2n/experiments/search_scenario.hpp"
#include "g2n/pipeline/graph2nav.hpp"
#include "g2n/planning/nav_grid.hpp"
#include "g2n/planning/search_planner.hpp"
#include "g2n/planning/viewpoint.hpp"

namespace g2n::experiments {

struct SearchEpisodeConfig {
  bool use_relations = true;
  planning::MotionModel motion;  // 0.5 m/s, 45°/s, 1 s dwell
  // Camera: the D455 of the simulator scaled to width × height (same field of view). The
  // emulator's pixel-area thresholds are scaled by the same area ratio, so detection odds match
  // its 640×480 calibration.
  int image_width = 320;
  int image_height = 240;
  double camera_height_m = 1.0;
  double camera_pitch_deg = 15.0;  // downwards, to see table tops and the floor near objects
  std::string noise = "psgformer";
  double keyframe_distance_m = 0.75;  // a keyframe when moved this far …
  double keyframe_angle_deg = 30.0;   // … or turned this much
  double standoff_m = 0.8;            // stop this far from an object's footprint
  // A look inspects an object only when its footprint is this close and in sight (a small target
  // beside it is rarely detected from farther at the episode camera's resolution).
  double inspect_range_m = 2.5;
  // The same for the other objects of a stop's group (relations mode; 0: inspect_range_m): a
  // group's look counts only for the members it sees this close, the rest stay candidates.
  double group_inspect_range_m = 0.0;
  // Where a stop stands (planning::ViewpointConfig::weigh_coverage): true: the standing point with
  // the most prior mass seen per second of driving and looking (weights: the prior table's class
  // weight for the target, times the relational context factor where the planner reads one;
  // fragments of one object share its weight); false: the point that sees the most of the stop's
  // objects, then the nearest. Same rule in both modes; a stop without relations is one object.
  bool weigh_viewpoints = false;
  // A group's look counts for a further object (not a fragment of the anchor) only when the whole
  // footprint is within the group inspect range (planning::ViewpointConfig::
  // member_whole_footprint), for the standing point's choice and the "inspected" credit alike.
  bool member_whole_footprint = false;
  double planning_time_s = 1.0;  // modelled time per (re)plan, counted in the search time
  double max_time_s = 900.0;     // give up after this much search time
  // Found means detected from at most this far (0: from anywhere), like ObjectNav's success
  // radius: the paper's small targets "cannot be detected from far-away distances", and a
  // 10-pixel detection across the room is not what a robot would stop its search for.
  double found_range_m = 3.0;
  double view_range_m = 5.0;  // for marking explored space
  // Pipeline settings for episodes (cheaper than the mapping defaults; documented in
  // docs/BENCHMARKS.md): map resolution, depth pixel stride, and how often an object must be
  // seen before it becomes a graph node (suppresses one-frame false positives).
  double voxel_size_m = 0.1;
  int pixel_stride = 2;
  std::uint32_t min_observations = 3;
  std::size_t min_voxels = 10;
  // Objects of the prior table's context classes (cups, laptops, keyboards …: what the relations
  // planner's context reads) need only this many voxels (0: min_voxels like every class). A cup is
  // 1–5 voxels of the 0.1 m map.
  std::size_t context_min_voxels = 0;
  // 2D small-object evidence on the large objects (GraphBuilderConfig::small_object_evidence: "cup
  // on dining_table_4" from the 2D graphs while the cup is no 3D object). The graph is built the
  // same way in both modes; only the relations planner reads it (it is relational knowledge).
  bool small_object_evidence = false;
  std::uint32_t small_evidence_min_support = 2;  // keyframes; >= 1
  std::size_t region_interval = 0;  // pipeline regions only when the planner needs them
  // Predicates the pipeline also takes from the 3D map's geometry when no 2D vote names the pair
  // (GraphBuilderConfig::geometry_only_predicates; its default is on, in). The search episodes
  // add the proximity predicates, so objects that stand together are related even when the 2D
  // graphs of the few keyframes seen so far did not vote for the pair.
  std::vector<std::string> geometry_only_predicates = {"on", "in", "beside", "in front of"};
  planning::HeuristicPlannerConfig heuristic;  // use_relations is overridden
  void validate() const;                       // throws std::invalid_argument naming the field
};

struct TrajectoryPoint {
  double t = 0.0;  // search time so far
  Vec2 xy = Vec2::Zero();
  double yaw = 0.0;
  std::string event;  // "start" | "keyframe" | "stop" | "found" | …
};

struct SearchEpisodeResult {
  bool success = false;
  double time_s = 0.0;  // motion + looking + planning
  double motion_s = 0.0;
  double look_s = 0.0;
  double planning_s = 0.0;
  double llm_latency_s = 0.0;  // real LLM wall time (not in time_s)
  double planner_cpu_s = 0.0;  // real wall time inside planner calls (not in time_s)
  double path_length_m = 0.0;
  // Wall time of the simulation itself (not search time): rendering + 2D graph emulation, and
  // the Graph2Nav pipeline.
  double sim_wall_s = 0.0;
  double pipeline_wall_s = 0.0;
  std::size_t keyframes = 0;
  std::size_t plans = 0;
  std::size_t stops = 0;         // navigate goals reached
  std::size_t explorations = 0;  // frontier moves
  std::size_t large_objects_in_graph = 0;
  std::size_t relations_in_graph = 0;
  std::size_t llm_fallbacks = 0;
  std::string found_by;  // keyframe event that saw the target
  // Search time when an object of the target class first entered the graph (-1: never); from
  // then on the robot drives to it.
  double first_sighting_s = -1.0;
  // Ground-truth diagnostics of what the plans knew (they decide nothing). Counted over the plans
  // made while the target was neither found nor mapped: the graph holds the true anchor (an object
  // of its class over its footprint); small objects of the anchor's true context classes that
  // boost this target are in the graph near it (within 1.5 m of its footprint); such a class is
  // related to it (what the relations planner's context reads, measured in both modes); the
  // plan's first stop covers it.
  struct ContextStats {
    std::size_t plans = 0;
    std::size_t anchor_mapped = 0;
    std::size_t context_nearby = 0;
    std::size_t context_related = 0;
    std::size_t anchor_first = 0;
  };
  ContextStats context;
  // Small objects of the prior table's context classes in the final graph, and those with a true
  // object of their class within 0.5 m (their precision; ground truth, diagnostics only).
  std::size_t context_objects = 0;
  std::size_t context_objects_true = 0;
  std::vector<TrajectoryPoint> trajectory;
  std::vector<std::string> log;  // one line per decision
};

// Whether a plan step's free text names the graph object `name` as a whole word (letters, digits
// and '_' around it end the match): "near chair_13" names chair_13, not chair_1. The episode reads
// a stop's objects from its look step's comment this way.
bool textNamesObject(const std::string& text, const std::string& name);

// Runs one episode. `planner` decides; when null the heuristic planner (with the config's
// relations switch) is used. Deterministic for the heuristic planner.
SearchEpisodeResult runSearchEpisode(const SearchScenario& scenario,
                                     const SearchEpisodeConfig& config,
                                     planning::SearchPlanner* planner = nullptr);

}  // namespace g2n::experiments
