#pragma once
// The paper's Table III on simulated scenarios: every scenario (world, seed) is searched twice
// with the same seed — graph without relations (SayNav) and with them (Graph2Nav) — and the search
// times are compared: per-episode table, mean, median, success rates, and a seeded bootstrap 95 %
// interval of the reduction of the mean search time. Also the SVG picture of one episode's paths.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "g2n/experiments/search_episode.hpp"
#include "g2n/experiments/search_scenario.hpp"

namespace g2n::experiments {

struct SearchBenchOptions {
  std::string world = "lab";
  std::size_t episodes = 10;
  std::uint64_t seed = 1;       // episode i uses scenario seed seed + i
  std::string target_class;     // empty: alternate backpack / bottle
  SearchEpisodeConfig episode;  // use_relations is set per run
  int threads = 0;              // 0 = all cores
  std::size_t bootstrap_samples = 2000;
  void validate() const;
};

struct SearchBenchRow {
  std::size_t episode = 0;
  std::uint64_t seed = 0;
  std::string target_class, anchor_class, placement;
  double anchor_prior_p = 0.0, anchor_context_p = 0.0;  // SearchScenario's
  SearchEpisodeResult without_relations, with_relations;
  double reduction = 0.0;  // 1 - with/without (per episode)
};

struct SearchModeSummary {
  double success_rate = 0.0;
  double mean_time_s = 0.0;  // failures count with the time they searched (max_time_s)
  double median_time_s = 0.0;
  double mean_path_m = 0.0;
  double mean_keyframes = 0.0;
  double mean_plans = 0.0;
  double mean_llm_latency_s = 0.0;
  double mean_first_sighting_s = -1.0;  // over the episodes with a sighting (-1: none)
  std::size_t sightings = 0;            // episodes in which the target was mapped
  // SearchEpisodeResult::ContextStats summed over the episodes (shares = field / plans).
  SearchEpisodeResult::ContextStats context;
  std::size_t context_objects = 0, context_objects_true = 0;  // summed over the episodes
  std::size_t n = 0;                                          // episodes
};

struct SearchBenchReport {
  std::string world;
  std::uint64_t seed = 0;
  std::vector<SearchBenchRow> rows;
  SearchModeSummary without_relations, with_relations;
  double reduction = 0.0;         // 1 - mean(with) / mean(without)
  double reduction_ci_low = 0.0;  // bootstrap 95 % interval of `reduction` over episodes
  double reduction_ci_high = 0.0;
  double median_episode_reduction = 0.0;
  double wall_s = 0.0;
};

// Runs all episodes (in parallel over threads); progress(done, total) after each episode.
SearchBenchReport runSearchBench(
    const SearchBenchOptions& options,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

// Summary statistics and the bootstrap, from rows (exposed for tests).
void summarize(SearchBenchReport& report, std::size_t bootstrap_samples, std::uint64_t seed);

// Markdown table like the paper's Table III (one row per episode, then mean / median / success).
std::string formatSearchTable(const SearchBenchReport& report, std::size_t max_rows = 0);
nlohmann::json toJson(const SearchBenchReport& report);
nlohmann::json toJson(const SearchEpisodeResult& result);

// Map of the world (occupancy, objects, target) with one or two trajectories (without relations in
// orange, with relations in blue), like the paper's Fig. 5. Written atomically.
void writeSearchPathsSvg(const SearchScenario& scenario, const SearchEpisodeResult* without,
                         const SearchEpisodeResult* with, const std::filesystem::path& path);

}  // namespace g2n::experiments
