#pragma once
// A whole evaluation of one run against one ground truth: objects, relations, regions and the
// two baselines, as `graph2nav eval` prints it (JSON keys in docs/RESULTS.md).

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "g2n/eval/baselines.hpp"
#include "g2n/eval/region_metrics.hpp"

namespace g2n::eval {

enum class Environment { kIndoor, kOutdoor };
std::string_view toString(Environment e);  // "indoor" | "outdoor"
// Outdoor when the ground truth has regions and all are areas; indoor otherwise.
Environment environmentOf(const io::GroundTruth& gt);

struct EvalConfig {
  ObjectSelection selection = ObjectSelection::kLarge;
  std::optional<double> gate_m;  // default by environment:
  double gate_indoor_m = 1.0;
  double gate_outdoor_m = 2.0;
  bool similar_classes = true;
  VisibilityConfig visibility;
  double door_gate_m = 1.5;
  // 2D-graph baseline: true pixels each object needs in a keyframe to "appear" (baselines.hpp).
  int appear_min_pixels = 1024;
  void validate() const;  // throws std::invalid_argument naming the field
};

struct EvalReport {
  Environment environment = Environment::kIndoor;
  ObjectSelection selection = ObjectSelection::kLarge;
  bool visibility_filtered = false;  // false when no rig/poses were available
  // In view also needs the object visible (>= visible_min_pixels true pixels, gt/frames.jsonl) in
  // at least VisibilityConfig::min_views keyframes: true when every keyframe_2d lists pixels.
  bool occlusion_filtered = false;
  ObjectMetrics objects;
  RelationMetrics relations;
  RegionMetrics regions;
  std::optional<SingleImageBaseline> single_image;             // needs observations
  std::optional<SingleFrameRelationBaseline> single_frame_2d;  // needs keyframes_2d
  // The graph on the relations the 2D baseline could judge (same denominator as the baseline).
  std::optional<double> relation_accuracy_on_coobserved;
  // Objects matched by the graph and seen by the single-image baseline: both means on them.
  std::size_t paired_objects = 0;
  double paired_graph_error_m = 0.0;
  double paired_single_image_error_m = 0.0;
};

// `rig`: sensor calibration for the in-view filter (nullopt: every evaluated object counts).
// With `keyframes_2d` that list pixels (the simulator's frame truth) the filter also drops
// objects that fewer than min_views keyframes really show (occluded).
// `observations`: nullopt leaves the single-image baseline out; `keyframes_2d` (the sequence's
// 2D graphs on true instances, loadKeyframeRelations2D): nullopt leaves the 2D-graph baseline out.
EvalReport evaluate(
    const io::GroundTruth& gt, const SceneGraph& graph,
    const std::optional<std::vector<KeyframeObservations>>& observations,
    const std::optional<SensorRig>& rig, const EvalConfig& config = {},
    const LabelSpace& labels = LabelSpace::psg(),
    const std::optional<std::vector<KeyframeRelations2D>>& keyframes_2d = std::nullopt);

// Reads RUN_DIR/graph.json, RUN_DIR/observations.jsonl (single-image baseline left out when
// absent) and GT_DIR (readGroundTruth; the rig comes from GT_DIR/../sequence.json when it
// exists; the 2D-graph baseline from GT_DIR/frames.jsonl and GT_DIR/../psg/ when frames.jsonl
// exists). Errors name the file and the field.
EvalReport evaluateRun(const std::filesystem::path& run_dir, const std::filesystem::path& gt_dir,
                       const EvalConfig& config = {}, const LabelSpace& labels = LabelSpace::psg());

nlohmann::json toJson(const EvalReport& report);
// Human-readable tables.
std::string formatReport(const EvalReport& report);

}  // namespace g2n::eval
