// `graph2nav eval`: a run's graph (and its per-keyframe observations) against a sequence's ground
// truth: object centroid error, precision and recall, relation accuracy / precision / recall,
// regions, and the single-image and single-2D-graph baselines.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "g2n/eval/evaluation.hpp"

namespace {

struct EvalOptions {
  std::string run_dir;
  std::string gt_dir;
  bool json = false;
  std::string objects = "large";
  std::optional<double> gate_m;
  int min_views = 2;
  bool strict_classes = false;
};

int runEval(const EvalOptions& opts) {
  g2n::eval::EvalConfig config;
  const auto selection = g2n::eval::objectSelectionFromString(opts.objects);
  if (!selection) {
    throw std::invalid_argument("--objects: expected 'large' or 'all', got '" + opts.objects + "'");
  }
  config.selection = *selection;
  if (opts.gate_m) {
    if (!(*opts.gate_m > 0.0)) throw std::invalid_argument("--gate-m: must be > 0");
    config.gate_m = opts.gate_m;
  }
  if (opts.min_views < 1) throw std::invalid_argument("--min-views: must be >= 1");
  config.visibility.min_views = opts.min_views;
  config.similar_classes = !opts.strict_classes;
  const auto report = g2n::eval::evaluateRun(opts.run_dir, opts.gt_dir, config);
  if (opts.json) {
    std::printf("%s\n", g2n::eval::toJson(report).dump(2).c_str());
  } else {
    std::printf("%s", g2n::eval::formatReport(report).c_str());
  }
  return g2n::cli::kExitOk;
}

const bool registered = g2n::cli::registerCommand(
    "eval", "Evaluate a run's scene graph against ground truth (objects, relations, baselines)",
    [](CLI::App& sub) {
      auto opts = std::make_shared<EvalOptions>();
      sub.add_option("--run", opts->run_dir, "Output directory of `graph2nav run`")->required();
      sub.add_option("--gt", opts->gt_dir, "Ground-truth directory (SEQ_DIR/gt)")->required();
      sub.add_flag("--json", opts->json, "Print one JSON object instead of tables");
      sub.add_option("--objects", opts->objects,
                     "Evaluated objects: large (default; landmarks) or all (also small things)");
      sub.add_option("--gate-m", opts->gate_m,
                     "Matching gate in metres (default 1.0 indoors, 2.0 outdoors)");
      sub.add_option("--min-views", opts->min_views,
                     "True poses that must see an object for it to count for recall (default 2)");
      sub.add_flag("--strict-classes", opts->strict_classes,
                   "Match only identical classes (default: also similar pairs, e.g. chair/couch)");
      return [opts] { return runEval(*opts); };
    });

}  // namespace
