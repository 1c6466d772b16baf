#pragma once
// The paper's accuracy experiments as code (Tables I and II, shared/paper/graph2nav.tex §V-B):
// simulate the four environments (indoor 1 cafeteria, indoor 2 lab, outdoor 1 courtyard,
// outdoor 2 parking; psgformer 2D noise; RGB-D indoors, LiDAR-camera outdoors), run the pipeline
// with fused, 2D-only and 3D-only relations, evaluate each against the ground truth (eval module,
// with the single-image and single-2D-graph baselines), and write report.md, results.json and
// SVG plots. `graph2nav paper-tables` is a thin wrapper.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/eval/evaluation.hpp"
#include "g2n/graph/scene_graph.hpp"
#include "g2n/pipeline/graph2nav.hpp"
#include "g2n/sim/simulate.hpp"

namespace g2n::experiments {

struct PaperEnvironment {
  std::string label;  // "Indoor1", ...
  std::string world;  // sim preset
  SensorKind sensor = SensorKind::kRgbd;
  double length_m = 0.0;        // full run (the paper's recordings: 0.25 - 1 km)
  double quick_length_m = 0.0;  // --quick
  // The paper's Table I row values (metres) for this environment.
  double paper_single_image_m = 0.0;
  double paper_graph2nav_m = 0.0;
};
// Indoor1 cafeteria, Indoor2 lab, Outdoor1 courtyard, Outdoor2 parking.
const std::vector<PaperEnvironment>& paperEnvironments();
// The noise profile an environment is simulated with (PaperTablesOptions::noise).
std::string environmentNoiseProfile(const PaperEnvironment& env, const std::string& noise);

// The paper's Table II (percent; indoor and outdoor pooled), with its counts.
struct PaperRelationRow {
  double single_2d_percent;
  int single_2d_correct;
  double graph2nav_percent;
  int graph2nav_correct;
  int relations;
};
PaperRelationRow paperRelationRow(eval::Environment e);

inline const std::vector<RelationSource>& relationVariants() {
  static const std::vector<RelationSource> v = {RelationSource::kFused, RelationSource::k2d,
                                                RelationSource::k3d};
  return v;
}

struct PaperTablesOptions {
  std::filesystem::path out_dir;
  bool quick = false;
  std::uint64_t seed = 1;
  // "psgformer" is the network: its indoor calibration for the RGB-D environments and its outdoor
  // calibration ("psgformer-outdoor", docs/noise_profiles.md) for the LiDAR-camera ones. Any
  // other profile applies to all four.
  std::string noise = "psgformer";
  // map.voxel_size_m from each environment's sensor (pipeline_config.hpp, sensorDefaultVoxelSize)
  // instead of pipeline.map.voxel_size_m.
  bool sensor_voxel_size = true;
  std::vector<std::string> environments;  // labels or world names; empty = all four
  std::optional<double> length_m;         // overrides every environment's length
  PipelineConfig pipeline;                // relations are set per variant
  eval::EvalConfig eval;
  // Worker threads for the whole job (TBB: the environments, the three pipelines of each
  // keyframe and the simulator's frames run as parallel tasks); 0 = all cores.
  int threads = 0;
  void validate() const;  // throws std::invalid_argument naming the field
};

// One pipeline run over a sequence, in-process (what `graph2nav run` does, without exports).
struct SequenceRun {
  SceneGraph graph;
  std::vector<eval::KeyframeObservations> observations;
  std::size_t keyframes = 0;
  double seconds = 0.0;
};
// Runs one pipeline per entry of `configs` over the g2n-seq/1 directory in a single pass
// (keyframes are read once), applying pose_updates.jsonl as the batches arrive, then finalizes.
// Configs that differ only in `graph` (e.g. the relation variants) share one Graph2Nav with a
// builder each (one map, extractor and object index); each run equals that of a pipeline of its
// own, and its `seconds` is the shared pipeline's. The pipelines of one keyframe run as parallel
// TBB tasks (each instance is used by one task at a time); the result equals a sequential run.
// progress(done, total) per keyframe (all pipelines).
std::vector<SequenceRun> runPipelines(
    const std::filesystem::path& sequence_dir, const std::vector<PipelineConfig>& configs,
    const std::function<void(std::size_t, std::size_t)>& progress);

struct EnvironmentResult {
  PaperEnvironment environment;
  eval::Environment kind = eval::Environment::kIndoor;
  std::filesystem::path sequence_dir;
  sim::SimulateSummary simulation;
  std::map<RelationSource, eval::EvalReport> reports;  // per relation variant
  std::map<RelationSource, double> run_seconds;
  std::string noise;          // the profile the environment was simulated with
  double voxel_size_m = 0.0;  // the pipelines' map.voxel_size_m
  const eval::EvalReport& fused() const { return reports.at(RelationSource::kFused); }
};

struct PaperTablesResult {
  PaperTablesOptions options;
  std::vector<EnvironmentResult> environments;
  double seconds = 0.0;
  std::vector<std::filesystem::path> outputs;  // report.md, results.json, plots
};

// progress(fraction in [0, 1], note).
PaperTablesResult runPaperTables(const PaperTablesOptions& options,
                                 const std::function<void(double, const std::string&)>& progress);

// Pooled Table II numbers of several environments (same kind). Table II scores both of its rows
// on one set of relations, as the paper's rows share their 30 / 17 annotated relations: the
// *co-observed* ones, whose two objects appear together in at least one keyframe (the only ones
// a single 2D graph can label). There, the 2D baseline is the mean per-relation accuracy and the
// graph's accuracy is correct_on_coobserved / coobserved. `accuracy` = correct / relations is the
// stricter figure over every evaluated relation in view, reported beside it.
struct PooledRelations {
  std::size_t relations = 0;
  std::size_t correct = 0;
  double accuracy = 0.0;
  std::size_t coobserved = 0;
  std::size_t correct_on_coobserved = 0;
  double baseline_2d_accuracy = 0.0;
  double accuracy_on_coobserved = 0.0;
};
PooledRelations poolRelations(const std::vector<const eval::EvalReport*>& reports);

// report.md text, results.json content and the SVG plots (written to `dir`, names returned).
std::string paperTablesMarkdown(const PaperTablesResult& result);
nlohmann::json paperTablesJson(const PaperTablesResult& result);
std::vector<std::filesystem::path> writePaperTablesPlots(const PaperTablesResult& result,
                                                         const std::filesystem::path& dir);

}  // namespace g2n::experiments
