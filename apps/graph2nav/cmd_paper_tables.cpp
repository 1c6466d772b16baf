// `graph2nav paper-tables`: the paper's Tables I and II on the four simulated environments
// (experiments/paper_tables.hpp), with report.md, results.json and SVG plots.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "g2n/experiments/paper_tables.hpp"
#include "g2n/io/progress.hpp"

namespace {

struct PaperTablesCliOptions {
  std::string out_dir;
  bool quick = false;
  std::uint64_t seed = 1;
  std::string noise = "psgformer";
  std::vector<std::string> environments;
  std::optional<double> length_m;
  std::string objects = "large";
  int threads = 0;
};

int runPaperTablesCommand(const PaperTablesCliOptions& cli) {
  g2n::experiments::PaperTablesOptions opts;
  opts.out_dir = cli.out_dir;
  opts.quick = cli.quick;
  opts.seed = cli.seed;
  opts.noise = cli.noise;
  opts.environments = cli.environments;
  opts.length_m = cli.length_m;
  const auto selection = g2n::eval::objectSelectionFromString(cli.objects);
  if (!selection) {
    throw std::invalid_argument("--objects: expected 'large' or 'all', got '" + cli.objects + "'");
  }
  opts.eval.selection = *selection;
  if (cli.threads < 0) throw std::invalid_argument("--threads: must be >= 0");
  opts.threads = cli.threads;
  if (cli.length_m && !(std::isfinite(*cli.length_m) && *cli.length_m > 0.0)) {
    throw std::invalid_argument("--length-m: must be > 0");
  }
  opts.validate();

  constexpr std::size_t kSteps = 1000;
  g2n::io::ProgressBar bar("paper-tables", kSteps);
  const auto result =
      g2n::experiments::runPaperTables(opts, [&](double fraction, const std::string& note) {
        bar.set(static_cast<std::size_t>(std::lround(fraction * kSteps)), note);
      });
  bar.finish();

  // Relations: 2D baseline and graph on the same (co-observed) relations, then the graph on all.
  std::printf("%-9s %-10s %5s  %-22s  %-30s  %s\n", "", "world", "kf", "centroid err single/fused",
              "relations 2D/fused (all)", "obj P/R");
  for (const auto& e : result.environments) {
    const auto& f = e.fused();
    std::printf(
        "%-9s %-10s %5zu  %8.3f / %-8.3f m     %5.1f %% / %5.1f %% (%5.1f %%)  %3.0f/%3.0f %%\n",
        e.environment.label.c_str(), e.environment.world.c_str(), e.simulation.keyframes,
        f.single_image ? f.single_image->centroid_error.mean : 0.0, f.objects.centroid_error.mean,
        f.single_frame_2d ? 100.0 * f.single_frame_2d->accuracy : 0.0,
        100.0 * f.relation_accuracy_on_coobserved.value_or(0.0), 100.0 * f.relations.accuracy,
        100.0 * f.objects.precision, 100.0 * f.objects.recall);
  }
  std::printf("%.0f s; report: %s\n", result.seconds,
              result.outputs.empty() ? "-" : result.outputs.front().string().c_str());
  return g2n::cli::kExitOk;
}

const bool registered = g2n::cli::registerCommand(
    "paper-tables",
    "Reproduce the paper's Tables I and II on four simulated environments (report.md + plots)",
    [](CLI::App& sub) {
      auto opts = std::make_shared<PaperTablesCliOptions>();
      sub.add_option("--out,-o", opts->out_dir, "Output directory")->required();
      sub.add_flag("--quick", opts->quick, "Short trajectories (minutes instead of the full run)");
      sub.add_option("--seed", opts->seed, "Simulation seed (default 1)");
      sub.add_option("--noise", opts->noise, "2D noise profile (default psgformer)");
      sub.add_option("--env", opts->environments,
                     "Only these environments (Indoor1|cafeteria, Indoor2|lab, Outdoor1|courtyard, "
                     "Outdoor2|parking); repeatable");
      sub.add_option("--length-m", opts->length_m, "Trajectory length for every environment");
      sub.add_option("--objects", opts->objects, "Evaluated objects: large (default) or all");
      sub.add_option("--threads", opts->threads,
                     "Worker threads for simulation and pipelines (0 = all cores, default)");
      return [opts] { return runPaperTablesCommand(*opts); };
    });

}  // namespace
