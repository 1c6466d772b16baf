// `graph2nav search-bench`: the paper's Table III on simulated scenarios — each scenario searched
// without and with relations (same seed); table, mean, median, success, bootstrap interval of the
// reduction, and a picture of one episode's two paths.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cmd_search_options.hpp"
#include "command.hpp"
#include "g2n/experiments/search_bench.hpp"
#include "g2n/io/atomic_file.hpp"
#include "g2n/io/progress.hpp"

namespace {

namespace fs = std::filesystem;
using namespace g2n;

struct BenchOptions {
  std::string world = "lab";
  std::size_t episodes = 10;
  std::uint64_t seed = 1;
  std::string target;
  bool json = false;
  std::string out;
  int threads = 0;
  double max_time_s = 900.0;
  std::size_t picture_episode = 0;  // 0: the episode with the median reduction
  g2n::cli::SearchEpisodeFlags episode;
};

int runBench(const BenchOptions& o) {
  experiments::SearchBenchOptions bo;
  bo.world = o.world;
  bo.episodes = o.episodes;
  bo.seed = o.seed;
  bo.target_class = o.target;
  bo.threads = o.threads;
  o.episode.validate();
  bo.episode = o.episode.config;
  bo.episode.max_time_s = o.max_time_s;
  bo.validate();
  if (o.picture_episode > o.episodes) {
    throw std::invalid_argument("--picture: episode " + std::to_string(o.picture_episode) +
                                " is beyond --episodes " + std::to_string(o.episodes));
  }
  io::ProgressBar bar("search-bench " + o.world, o.episodes);
  const auto report =
      experiments::runSearchBench(bo, [&](std::size_t done, std::size_t) { bar.set(done); });
  bar.finish();
  const std::string table = experiments::formatSearchTable(report);
  if (!o.out.empty()) {
    const fs::path dir(o.out);
    io::writeFileAtomic(dir / "table.md",
                        "# Object search time (paper Table III, simulated)\n\n" + table);
    io::writeFileAtomic(dir / "search_bench.json", experiments::toJson(report).dump(2) + "\n");
    // Picture: the chosen episode, or the one whose reduction is closest to the median.
    std::size_t pick = o.picture_episode;
    if (pick == 0) {
      double best = 1e9;
      for (const auto& row : report.rows) {
        const double d = std::abs(row.reduction - report.median_episode_reduction);
        if (d < best) best = d, pick = row.episode;
      }
    }
    const auto& row = report.rows.at(pick - 1);
    experiments::ScenarioOptions so;
    so.world = o.world;
    so.seed = row.seed;
    so.target_class = o.target;
    const auto sc = experiments::makeSearchScenario(so);
    experiments::writeSearchPathsSvg(sc, &row.without_relations, &row.with_relations,
                                     dir / "paths.svg");
  }
  if (o.json) {
    auto j = experiments::toJson(report);
    j.erase("rows");
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s", table.c_str());
    std::printf("(%zu episodes in %.1f s wall%s)\n", report.rows.size(), report.wall_s,
                o.out.empty()
                    ? ""
                    : (", wrote " + o.out + "/{table.md,search_bench.json,paths.svg}").c_str());
  }
  return g2n::cli::kExitOk;
}

const bool registered = g2n::cli::registerCommand(
    "search-bench", "Object search with vs without relations over many episodes (Table III)",
    [](CLI::App& sub) {
      auto o = std::make_shared<BenchOptions>();
      sub.add_option("--world", o->world,
                     "Search world: lab | apartment | sim preset | spec .yaml");
      sub.add_option("--episodes", o->episodes, "Number of scenarios (each run twice)");
      sub.add_option("--seed", o->seed, "First scenario seed (episode i uses seed + i)");
      sub.add_option("--target", o->target, "Target class (default: alternate backpack / bottle)");
      sub.add_flag("--json", o->json, "Print one JSON summary object on stdout");
      sub.add_option("--out", o->out, "Write table.md, search_bench.json and paths.svg here");
      sub.add_option("--threads", o->threads, "Episodes in parallel (0 = all cores)");
      sub.add_option("--max-time", o->max_time_s, "Give up an episode after this search time (s)");
      sub.add_option("--picture", o->picture_episode,
                     "Episode drawn in paths.svg (default: median)");
      o->episode.add(sub);
      return [o] { return runBench(*o); };
    });

}  // namespace
