// `graph2nav search` and `search-bench`: a couple of episodes, outputs, and bad flags.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_support.hpp"

namespace g2n {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SearchCli, OneEpisodeWritesTrajectoryLogAndPicture) {
  test::TempDir dir;
  const auto r = test::runCli("search --world lab --seed 5 --relations on --quiet --out " +
                              dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text << r.stdout_text;
  EXPECT_NE(r.stdout_text.find("found:"), std::string::npos) << r.stdout_text;
  const std::string csv = slurp(dir / "trajectory.csv");
  EXPECT_EQ(csv.rfind("t_s,x,y,yaw,event\n", 0), 0u);
  EXPECT_NE(csv.find(",start\n"), std::string::npos);
  EXPECT_NE(slurp(dir / "log.txt").find("plan 1 (heuristic)"), std::string::npos);
  const auto j = nlohmann::json::parse(slurp(dir / "episode.json"));
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_EQ(j["relations"], "on");
  EXPECT_NEAR(
      j["time_s"].get<double>(),
      j["motion_s"].get<double>() + j["look_s"].get<double>() + j["planning_s"].get<double>(),
      1e-6);
  EXPECT_NE(slurp(dir / "path.svg").find("<polyline"), std::string::npos);
}

TEST(SearchCli, BenchJsonHasTheContractKeys) {
  test::TempDir dir;
  const auto r = test::runCli("search-bench --world lab --episodes 2 --seed 11 --json --out " +
                              dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto j = nlohmann::json::parse(r.stdout_text);
  EXPECT_EQ(j["episodes"], 2);
  for (const char* mode : {"with_relations", "without_relations"}) {
    EXPECT_TRUE(j[mode].contains("success_rate")) << mode;
    EXPECT_TRUE(j[mode].contains("mean_time_s")) << mode;
  }
  EXPECT_TRUE(j.contains("reduction"));
  ASSERT_EQ(j["reduction_ci95"].size(), 2u);
  EXPECT_LE(j["reduction_ci95"][0].get<double>(), j["reduction_ci95"][1].get<double>());
  EXPECT_NE(slurp(dir / "table.md").find("| **mean** |"), std::string::npos);
  EXPECT_NE(slurp(dir / "paths.svg").find("with relations"), std::string::npos);
  const auto full = nlohmann::json::parse(slurp(dir / "search_bench.json"));
  EXPECT_EQ(full["rows"].size(), 2u);
}

TEST(SearchCli, BadFlagsGiveOneClearError) {
  auto r = test::runCli("search --relations maybe");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("--relations"), std::string::npos) << r.stderr_text;
  r = test::runCli("search --planner oracle");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("--planner"), std::string::npos);
  r = test::runCli("search --world atlantis");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("atlantis"), std::string::npos) << r.stderr_text;
  r = test::runCli("search --target zebra");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("zebra"), std::string::npos);
  r = test::runCli("search --max-time -5");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("max_time_s"), std::string::npos) << r.stderr_text;
  r = test::runCli("search-bench --episodes 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("episodes"), std::string::npos);
  r = test::runCli("search-bench --episodes 2 --picture 5");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("--picture"), std::string::npos);
}

TEST(SearchCli, LlmPlannerWithoutServerSaysHowToConfigure) {
  // Nothing may leave the machine: make sure no server is configured for the child.
  for (const char* v : {"G2N_LLM_BASE_URL", "G2N_LLM_MODEL", "G2N_LLM_API_KEY", "OPENAI_BASE_URL",
                        "OPENAI_MODEL", "OPENAI_API_KEY"}) {
    ::unsetenv(v);
  }
  const auto s = test::runCli("search --planner llm --seed 1 --quiet --max-time 30");
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_NE(s.stderr_text.find("G2N_LLM_BASE_URL"), std::string::npos) << s.stderr_text;
  const auto c = test::runCli("search --planner llm --llm-cassette /nonexistent/c.jsonl --quiet");
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.stderr_text.find("c.jsonl"), std::string::npos) << c.stderr_text;
}

TEST(SearchCli, EpisodeFlagsNameTheFlagOnBadValues) {
  // Both commands share the flags (cmd_search_options.hpp); each start of the CLI costs ~1 s here.
  const std::pair<const char*, const char*> cases[] = {
      {"search --voxel-size 0", "--voxel-size"},
      {"search-bench --episodes 1 --pixel-stride 0", "--pixel-stride"},
      {"search --min-voxels 0", "--min-voxels"},
      {"search-bench --episodes 1 --order zigzag", "--order"},
      {"search --tour-size 20", "--tour-size"},
      {"search --group-look-fraction 1.5", "--group-look-fraction"},
      {"search-bench --episodes 1 --group-inspect-range -1", "--group-inspect-range"},
      {"search-bench --episodes 1 --small-objects-min-support 0", "--small-objects-min-support"},
  };
  for (const auto& [args, flag] : cases) {
    const auto r = test::runCli(args);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_NE(r.stderr_text.find(flag), std::string::npos) << args << ": " << r.stderr_text;
  }
  const auto r = test::runCli("search --context-min-voxels many");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.stderr_text.find("--context-min-voxels"), std::string::npos) << r.stderr_text;
  const auto s = test::runCli("search --small-objects maybe");
  EXPECT_NE(s.exit_code, 0);
  EXPECT_NE(s.stderr_text.find("--small-objects"), std::string::npos) << s.stderr_text;
  for (const char* bad : {"search --viewpoints nearest", "search --member-credit all"}) {
    const auto v = test::runCli(bad);
    EXPECT_NE(v.exit_code, 0) << bad;
    EXPECT_NE(v.stderr_text.find(std::string(bad).substr(7, 12)), std::string::npos)
        << bad << ": " << v.stderr_text;
  }
}

// The flags reach the episode: a coarser map and a tour order change what the episode does.
TEST(SearchCli, EpisodeFlagsChangeTheEpisode) {
  test::TempDir a, b;
  auto r = test::runCli("search --world lab --seed 5 --quiet --out " + a.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  r = test::runCli(
      "search --world lab --seed 5 --quiet --voxel-size 0.2 --order tour "
      "--context-min-voxels 2 --out " +
      b.path().string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.stderr_text;
  EXPECT_NE(slurp(a / "log.txt"), slurp(b / "log.txt"));
}

}  // namespace
}  // namespace g2n
