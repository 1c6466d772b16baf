// `graph2nav search`: one object-search episode in a simulated world (issue 8). Writes the
// trajectory (CSV), the decision log, episode.json and a picture of the path.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cmd_search_options.hpp"
#include "command.hpp"
#include "g2n/experiments/search_bench.hpp"
#include "g2n/experiments/search_episode.hpp"
#include "g2n/experiments/search_scenario.hpp"
#include "g2n/io/atomic_file.hpp"
#include "g2n/planning/llm_client.hpp"
#include "g2n/planning/search_planner.hpp"

namespace {

namespace fs = std::filesystem;
using namespace g2n;

struct SearchOptions {
  std::string world = "lab";
  std::uint64_t seed = 1;
  std::string relations = "on";
  std::string planner = "heuristic";
  std::string target;
  std::string out;
  std::string cassette;
  std::string cassette_mode = "auto";
  double max_time_s = 900.0;
  bool quiet = false;
  g2n::cli::SearchEpisodeFlags episode;
};

int runSearch(const SearchOptions& o) {
  if (o.relations != "on" && o.relations != "off") {
    throw std::invalid_argument("--relations: must be on or off, got '" + o.relations + "'");
  }
  if (o.planner != "heuristic" && o.planner != "llm") {
    throw std::invalid_argument("--planner: must be heuristic or llm, got '" + o.planner + "'");
  }
  o.episode.validate();
  experiments::ScenarioOptions so;
  so.world = o.world;
  so.seed = o.seed;
  so.target_class = o.target;
  const auto scenario = experiments::makeSearchScenario(so);
  experiments::SearchEpisodeConfig cfg = o.episode.config;
  cfg.use_relations = o.relations == "on";
  cfg.max_time_s = o.max_time_s;

  std::unique_ptr<planning::LlmClient> client;
  std::unique_ptr<planning::SearchPlanner> planner;
  if (o.planner == "llm") {
    const auto llm_cfg = planning::LlmConfig::fromEnvironment();
    const auto mode = planning::cassetteModeFromString(o.cassette_mode);
    if (!o.cassette.empty()) {
      std::unique_ptr<planning::LlmClient> inner;
      if (llm_cfg.configured()) inner = planning::makeOpenAiClient(llm_cfg);
      client = std::make_unique<planning::CassetteClient>(
          o.cassette, inner ? mode : planning::CassetteClient::Mode::kReplay, std::move(inner),
          llm_cfg.model);
    } else {
      client = planning::makeOpenAiClient(llm_cfg);  // throws a clear error when not configured
    }
    planning::HeuristicPlannerConfig hc = cfg.heuristic;
    hc.use_relations = cfg.use_relations;
    planning::LlmPlannerConfig lc;
    lc.prompt.include_relations = cfg.use_relations;
    planner = std::make_unique<planning::LlmSearchPlanner>(
        *client, planning::HeuristicPlanner(hc, planning::PriorTable::defaults()), lc);
  }
  if (!o.quiet) {
    std::fprintf(stderr, "search: %s seed %llu, target %s (%s %s), %zu large / %zu small objects\n",
                 o.world.c_str(), static_cast<unsigned long long>(o.seed),
                 scenario.target_class.c_str(), scenario.placement.c_str(),
                 scenario.anchor_class.c_str(), scenario.large_objects, scenario.small_objects);
  }
  const auto r = experiments::runSearchEpisode(scenario, cfg, planner.get());
  if (!o.out.empty()) {
    const fs::path dir(o.out);
    std::string csv = "t_s,x,y,yaw,event\n";
    char line[160];
    for (const auto& p : r.trajectory) {
      std::snprintf(line, sizeof line, "%.3f,%.3f,%.3f,%.4f,%s\n", p.t, p.xy.x(), p.xy.y(), p.yaw,
                    p.event.c_str());
      csv += line;
    }
    io::writeFileAtomic(dir / "trajectory.csv", csv);
    std::string log;
    for (const auto& l : r.log) log += l + "\n";
    io::writeFileAtomic(dir / "log.txt", log);
    auto j = experiments::toJson(r);
    j["world"] = o.world;
    j["seed"] = o.seed;
    j["target"] = scenario.target_class;
    j["anchor"] = scenario.anchor_class;
    j["placement"] = scenario.placement;
    j["relations"] = o.relations;
    j["planner"] = o.planner;
    if (client) {
      const auto u = client->usage();
      j["llm"] = {{"calls", u.calls},
                  {"failures", u.failures},
                  {"cassette_hits", u.cassette_hits},
                  {"prompt_tokens", u.prompt_tokens},
                  {"completion_tokens", u.completion_tokens},
                  {"total_latency_s", u.total_latency_s}};
    }
    io::writeFileAtomic(dir / "episode.json", j.dump(2) + "\n");
    experiments::writeSearchPathsSvg(scenario, cfg.use_relations ? nullptr : &r,
                                     cfg.use_relations ? &r : nullptr, dir / "path.svg");
  }
  std::printf(
      "%s: %s after %.1f s (motion %.1f s, looking %.1f s, planning %.1f s), path %.1f m, "
      "%zu keyframes, %zu plans%s\n",
      r.success ? "found" : "not found", scenario.target_class.c_str(), r.time_s, r.motion_s,
      r.look_s, r.planning_s, r.path_length_m, r.keyframes, r.plans,
      o.planner == "llm" ? (", LLM latency " + std::to_string(r.llm_latency_s) + " s").c_str()
                         : "");
  return r.success ? g2n::cli::kExitOk : g2n::cli::kExitError;
}

const bool registered = g2n::cli::registerCommand(
    "search", "Search a simulated world for an object (one episode)", [](CLI::App& sub) {
      auto o = std::make_shared<SearchOptions>();
      sub.add_option("--world", o->world,
                     "Search world: lab | apartment | sim preset | spec .yaml");
      sub.add_option("--seed", o->seed, "Scenario seed");
      sub.add_option("--relations", o->relations, "Use object relations: on | off");
      sub.add_option("--planner", o->planner, "heuristic (offline) | llm (OpenAI-compatible API)");
      sub.add_option("--target", o->target, "Target class (default: backpack / bottle by seed)");
      sub.add_option("--out", o->out, "Write trajectory.csv, log.txt, episode.json, path.svg here");
      sub.add_option("--llm-cassette", o->cassette, "Record/replay LLM answers in this JSONL file");
      sub.add_option("--llm-cassette-mode", o->cassette_mode, "replay | record | auto");
      sub.add_option("--max-time", o->max_time_s, "Give up after this much search time (s)");
      sub.add_flag("--quiet", o->quiet, "No scenario line on stderr");
      o->episode.add(sub);
      return [o] { return runSearch(*o); };
    });

}  // namespace
