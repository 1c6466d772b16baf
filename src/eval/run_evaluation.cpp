// evaluateRun: the files of a `graph2nav run` output directory against a gt/ directory.
#include <filesystem>
#include <stdexcept>

#include "g2n/eval/evaluation.hpp"
#include "g2n/io/graph_json.hpp"

namespace g2n::eval {

EvalReport evaluateRun(const std::filesystem::path& run_dir, const std::filesystem::path& gt_dir,
                       const EvalConfig& config, const LabelSpace& labels) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(run_dir)) {
    throw std::runtime_error(run_dir.string() + ": run directory not found");
  }
  if (!fs::is_directory(gt_dir)) {
    throw std::runtime_error(gt_dir.string() + ": ground-truth directory not found");
  }
  const fs::path graph_file = run_dir / "graph.json";
  if (!fs::exists(graph_file)) throw std::runtime_error(graph_file.string() + ": file not found");
  const SceneGraph graph = io::readGraphJson(graph_file, labels);
  const io::GroundTruth gt = io::readGroundTruth(gt_dir, labels);

  std::optional<SensorRig> rig;
  fs::path gt_abs = fs::absolute(gt_dir).lexically_normal();
  if (!gt_abs.has_filename()) gt_abs = gt_abs.parent_path();  // "seq/gt/"
  const fs::path seq_dir = gt_abs.parent_path();
  if (fs::exists(seq_dir / "sequence.json")) rig = io::readSequenceInfo(seq_dir).rig;

  std::optional<std::vector<KeyframeObservations>> observations;
  const fs::path obs_file = run_dir / "observations.jsonl";
  if (fs::exists(obs_file)) {
    observations = readObservations(obs_file, labels);
    checkObservationsAgainstGraph(*observations, graph, obs_file.string());
  }
  std::optional<std::vector<KeyframeRelations2D>> keyframes_2d;
  if (fs::exists(seq_dir / "sequence.json"))
    keyframes_2d = loadKeyframeRelations2D(seq_dir, labels);
  return evaluate(gt, graph, observations, rig, config, labels, keyframes_2d);
}

}  // namespace g2n::eval
