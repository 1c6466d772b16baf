// `graph2nav sim`: simulate a world and write a complete g2n-seq/1 sequence.
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "g2n/io/progress.hpp"
#include "g2n/sim/simulate.hpp"
#include "g2n/sim/world_spec.hpp"

namespace {

struct SimCliOptions {
  std::string world = "lab";
  std::uint64_t seed = 1;
  std::string out;
  std::string sensor = "rgbd";
  std::string noise = "psgformer";
  std::optional<double> length_m;
  std::optional<std::size_t> max_keyframes;
  int threads = 0;
};

int runSim(const SimCliOptions& cli) {
  g2n::sim::SimulateOptions o;
  o.world = cli.world;
  o.seed = cli.seed;
  const auto kind = g2n::sensorKindFromString(cli.sensor);
  if (!kind) {
    throw std::invalid_argument("--sensor: unknown sensor '" + cli.sensor +
                                "' (rgbd or lidar_camera)");
  }
  o.sensor = *kind;
  o.noise = cli.noise;
  o.length_m = cli.length_m;
  o.max_keyframes = cli.max_keyframes;
  o.threads = cli.threads;
  std::unique_ptr<g2n::io::ProgressBar> bar;
  const auto summary = g2n::sim::simulate(o, cli.out, [&](std::size_t done, std::size_t total) {
    if (!bar) bar = std::make_unique<g2n::io::ProgressBar>("sim " + cli.world, total);
    bar->set(done);
  });
  if (bar) bar->finish();
  std::printf(
      "sim: wrote %s: world %s (seed %llu, %s, noise %s): %zu keyframes over %.1f m (%.0f s), "
      "%zu objects, %zu relations, %zu regions, %zu doors/connections, %zu loop closures, "
      "final drift %.2f m, in %.1f s\n",
      cli.out.c_str(), cli.world.c_str(), static_cast<unsigned long long>(cli.seed),
      cli.sensor.c_str(), cli.noise.c_str(), summary.keyframes, summary.length_m,
      summary.duration_s, summary.objects, summary.relations, summary.regions, summary.doors,
      summary.loop_closures, summary.final_drift_m, summary.seconds);
  return g2n::cli::kExitOk;
}

std::string presetList() {
  std::string s;
  for (const auto& n : g2n::sim::presetNames()) s += (s.empty() ? "" : "|") + n;
  return s;
}

const bool registered = g2n::cli::registerCommand(
    "sim", "Simulate a world (preset or YAML spec) and write a g2n-seq/1 sequence",
    [](CLI::App& sub) {
      auto opts = std::make_shared<SimCliOptions>();
      sub.add_option("--world", opts->world, "World preset (" + presetList() + ") or spec .yaml")
          ->capture_default_str();
      sub.add_option("--seed", opts->seed, "Random seed (world layout, trajectory, noise)")
          ->capture_default_str();
      sub.add_option("--out", opts->out, "Output sequence directory")->required();
      sub.add_option("--sensor", opts->sensor, "rgbd | lidar_camera")
          ->check(CLI::IsMember({"rgbd", "lidar_camera"}))
          ->capture_default_str();
      sub.add_option("--noise", opts->noise,
                     "2D PSG noise profile: clean | psgformer | psgformer-outdoor | harsh")
          ->capture_default_str();
      sub.add_option("--length-m", opts->length_m,
                     "Trajectory length in metres (default: one tour of the world and back)")
          ->check(CLI::PositiveNumber);
      sub.add_option("--max-keyframes", opts->max_keyframes, "Stop after this many keyframes")
          ->check(CLI::PositiveNumber);
      sub.add_option("--threads", opts->threads, "Worker threads (0 = all cores)")
          ->check(CLI::NonNegativeNumber);
      return [opts] { return runSim(*opts); };
    });

}  // namespace
