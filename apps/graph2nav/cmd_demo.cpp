// `graph2nav demo [--out DIR]`: simulate the `lab` world, build its scene graph, print the
// summary and where everything is. The README's first command.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "g2n/io/progress.hpp"
#include "g2n/sim/simulate.hpp"
#include "run_command.hpp"

namespace g2n::cli {
namespace {

struct DemoOptions {
  std::filesystem::path out_dir = "graph2nav-demo";
  std::string world = "lab";
  std::uint64_t seed = 1;
  std::string noise = "psgformer";
  // The first part of the lab tour (about 40 m through both rooms) keeps the demo short on a
  // 2-core machine; --max-keyframes 0 runs the whole tour.
  std::size_t max_keyframes = 120;
  std::optional<std::filesystem::path> config_file;
};

int runDemo(const DemoOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto seq_dir = opt.out_dir / "sequence";
  const auto graph_dir = opt.out_dir / "graph";
  sim::SimulateOptions sim_opt;
  sim_opt.world = opt.world;
  sim_opt.seed = opt.seed;
  sim_opt.noise = opt.noise;
  if (opt.max_keyframes > 0) sim_opt.max_keyframes = opt.max_keyframes;
  std::printf("graph2nav demo: simulating the '%s' world (seed %llu, noise '%s') into %s\n",
              opt.world.c_str(), static_cast<unsigned long long>(opt.seed), opt.noise.c_str(),
              seq_dir.string().c_str());
  sim::SimulateSummary sim_summary;
  {
    io::ProgressBar bar("simulate", 1);
    sim_summary = sim::simulate(sim_opt, seq_dir, [&](std::size_t done, std::size_t total) {
      bar.setTotal(total);
      bar.set(done);
    });
    bar.finish();
  }
  std::printf(
      "simulated %zu keyframes, %zu objects, %zu relations, %zu regions, %zu loop "
      "closures (%.1f s)\n",
      sim_summary.keyframes, sim_summary.objects, sim_summary.relations, sim_summary.regions,
      sim_summary.loop_closures, sim_summary.seconds);

  RunOptions run;
  run.sequence = seq_dir;
  run.out_dir = graph_dir;
  run.config_file = opt.config_file;
  std::printf("graph2nav demo: building the scene graph into %s\n", graph_dir.string().c_str());
  const RunSummary s = runSequence(run);
  printRunSummary(s, stdout);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\ndemo done in %.1f s. Look at:\n", seconds);
  std::printf("  %s   the layered scene graph (graph2nav/1)\n",
              (graph_dir / "graph.json").string().c_str());
  std::printf("  %s    the scene as text for an LLM planner\n",
              (graph_dir / "prompt.txt").string().c_str());
  std::printf("  %s  Spark-DSG JSON for Hydra tools\n",
              (graph_dir / "graph.spark_dsg.json").string().c_str());
  std::printf("  %s      config, counts and latency\n", (graph_dir / "run.json").string().c_str());
  std::printf("  graph2nav view %s   to look at it in a browser\n",
              (graph_dir / "graph.json").string().c_str());
  return kExitOk;
}

const bool registered = registerCommand(
    "demo", "Simulate the lab world, build its scene graph and print where the outputs are",
    [](CLI::App& sub) {
      auto opts = std::make_shared<DemoOptions>();
      sub.add_option("--out,-o", opts->out_dir, "Output directory")->capture_default_str();
      sub.add_option("--world", opts->world, "World preset or spec .yaml")->capture_default_str();
      sub.add_option("--seed", opts->seed, "Simulation seed")->capture_default_str();
      sub.add_option("--noise", opts->noise, "2D PSG noise profile")->capture_default_str();
      sub.add_option("--max-keyframes", opts->max_keyframes,
                     "Keyframes to simulate (0 = the whole tour)")
          ->capture_default_str();
      sub.add_option("--config", opts->config_file, "Pipeline config YAML");
      return [opts] { return runDemo(*opts); };
    });

}  // namespace
}  // namespace g2n::cli
