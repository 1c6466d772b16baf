// `graph2nav run`: outputs on a synthetic g2n-seq/1 sequence, bad input, flags.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/graph_json.hpp"
#include "g2n/io/sequence.hpp"
#include "g2n/pipeline/pipeline_config.hpp"
#include "support/test_support.hpp"
#include "two_room_sequence.hpp"

namespace g2n {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

class RunCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    const fs::path seq = sequence();
    const auto poses = test::writeTwoRoomSequence(seq, 120, 90);
    // One loop-closure batch that re-states two poses.
    io::PoseUpdateBatch b;
    b.after_frame = 20;
    b.poses = {poses[3], poses[4]};
    io::writePoseUpdates(seq / "pose_updates.jsonl", {b});
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path sequence() { return dir_->path() / "seq"; }
  // A copy of the sequence to break.
  static fs::path copySequence(const test::TempDir& into) {
    const fs::path out = into / "seq";
    fs::copy(sequence(), out, fs::copy_options::recursive);
    return out;
  }
  static test::TempDir* dir_;
};
test::TempDir* RunCommand::dir_ = nullptr;

using test::quoted;

TEST_F(RunCommand, WritesAllOutputs) {
  test::TempDir out;
  const auto r = test::runCli("run " + quoted(sequence()) + " --out " + quoted(out.path()));
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("keyframes ->"), std::string::npos) << r.stdout_text;
  for (const char* f : {"graph.json", "graph.spark_dsg.json", "prompt.txt", "run.json",
                        "observations.jsonl", "config.yaml"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  io::GraphJsonExtras extras;
  const auto graph = io::readGraphJson(out / "graph.json", LabelSpace::psg(), &extras);
  EXPECT_GE(graph.objects().size(), 5u);
  EXPECT_EQ(graph.regions().size(), 2u);
  EXPECT_EQ(extras.trajectory.size(), 38u);
  ASSERT_TRUE(extras.voxels);
  EXPECT_FALSE(extras.voxels->points.empty());

  const json run = json::parse(io::readFile(out / "run.json"));
  for (const char* stage : {"projection", "fusion", "extraction", "graph", "total"}) {
    ASSERT_TRUE(run["latency_ms"].contains(stage)) << stage;
    for (const char* k : {"p50", "p95", "max"}) EXPECT_GE(run["latency_ms"][stage][k], 0.0);
    // The same stages on the thread-CPU clock.
    ASSERT_TRUE(run["latency_cpu_ms"].contains(stage)) << stage;
    EXPECT_EQ(run["latency_cpu_ms"][stage]["count"], run["latency_ms"][stage]["count"]) << stage;
  }
  EXPECT_EQ(run["counts"]["keyframes"], 38);
  EXPECT_EQ(run["counts"]["pose_update_batches"], 1);
  EXPECT_EQ(run["relations"], "fused");
  // The config written back parses to the one used.
  const auto cfg = parsePipelineConfigYaml(io::readFile(out / "config.yaml"), "config.yaml");
  EXPECT_EQ(pipelineConfigToYaml(cfg), run["config"].get<std::string>());

  // observations.jsonl: one line per keyframe; object ids are those of graph.json.
  std::ifstream obs(out / "observations.jsonl");
  std::string line;
  std::size_t lines = 0, associated = 0;
  while (std::getline(obs, line)) {
    const json o = json::parse(line);
    EXPECT_EQ(o["keyframe"], lines);
    for (const auto& s : o["segments"]) {
      if (s["object"].is_null()) continue;
      ++associated;
      EXPECT_TRUE(graph.findObject(s["object"].get<ObjectId>())) << line;
      EXPECT_EQ(s["centroid"].size(), 3u);
    }
    for (const auto& rel : o["relations"]) EXPECT_TRUE(rel.contains("predicate_id"));
    ++lines;
  }
  EXPECT_EQ(lines, 38u);
  EXPECT_GT(associated, 38u);  // walls and floors form no objects
  const std::string prompt = io::readFile(out / "prompt.txt");
  EXPECT_NE(prompt.find("Region: kitchen"), std::string::npos) << prompt;
  EXPECT_NE(prompt.find("door to bedroom"), std::string::npos) << prompt;
}

TEST_F(RunCommand, RelationSourcesAndNoFusion) {
  for (const char* flags : {"--relations 2d", "--relations 3d", "--no-fusion"}) {
    test::TempDir out;
    const auto r = test::runCli("run " + quoted(sequence()) + " --out " + quoted(out.path()) +
                                " --quiet " + flags);
    ASSERT_EQ(r.exit_code, 0) << flags << ": " << r.stderr_text;
    const json g = json::parse(io::readFile(out / "graph.json"));
    const json run = json::parse(io::readFile(out / "run.json"));
    for (const auto& rel : g["relations"]) {
      if (std::string(flags) == "--relations 2d") {
        EXPECT_EQ(rel["source"], "2d");
      }
      if (std::string(flags) == "--relations 3d") {
        EXPECT_EQ(rel["source"], "3d");
      }
    }
    if (std::string(flags) == "--no-fusion") {
      EXPECT_EQ(run["no_fusion"], true);
      EXPECT_EQ(run["counts"]["labels_corrected"], 0);
    }
    EXPECT_FALSE(g["relations"].empty()) << flags;
  }
}

TEST_F(RunCommand, BadFlagsAndConfig) {
  test::TempDir out;
  auto r = test::runCli("run " + quoted(sequence()) + " --out " + quoted(out.path()) +
                        " --relations maybe");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("--relations"), std::string::npos) << r.stderr_text;

  test::writeText(out / "bad.yaml", "map:\n  voxel_size_m: 0.05\n  voxel_sise_m: 0.1\n");
  r = test::runCli("run " + quoted(sequence()) + " --out " + quoted(out / "o") + " --config " +
                   quoted(out / "bad.yaml"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("bad.yaml:3: map.voxel_sise_m: unknown key"), std::string::npos)
      << r.stderr_text;

  test::writeText(out / "neg.yaml", "graph:\n  min_overlap_fraction: 2\n");
  r = test::runCli("run " + quoted(sequence()) + " --out " + quoted(out / "o") + " --config " +
                   quoted(out / "neg.yaml"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("min_overlap_fraction"), std::string::npos) << r.stderr_text;

  r = test::runCli("run " + quoted(out / "nowhere") + " --out " + quoted(out / "o"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("nowhere"), std::string::npos) << r.stderr_text;
}

// Each broken input: exit 1 and one error line naming the file.
TEST_F(RunCommand, BadInputNamesFileAndLine) {
  struct Case {
    const char* what;
    std::function<void(const fs::path&)> breakIt;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"missing psg frame", [](const fs::path& s) { fs::remove(s / "psg" / "000005.json"); },
       "000005.json"},
      {"relation index out of range",
       [](const fs::path& s) {
         const fs::path f = s / "psg" / "000002.json";
         json j = json::parse(io::readFile(f));
         j["relations"].push_back({0, 99, 1, 0.5});
         io::writeFileAtomic(f, j.dump());
       },
       "000002.json"},
      {"segment id absent from the PNG's list",
       [](const fs::path& s) {
         const fs::path f = s / "psg" / "000001.json";
         json j = json::parse(io::readFile(f));
         j["segments_info"].erase(j["segments_info"].begin());
         j["relations"] = json::array();
         io::writeFileAtomic(f, j.dump());
       },
       "000001"},
      {"malformed pose_updates.jsonl",
       [](const fs::path& s) {
         std::ofstream(s / "pose_updates.jsonl", std::ios::app) << "{\"after_frame\": oops}\n";
       },
       "pose_updates.jsonl: line 2"},
  };
  for (const auto& c : cases) {
    test::TempDir tmp;
    const fs::path seq = copySequence(tmp);
    c.breakIt(seq);
    const auto r = test::runCli("run " + quoted(seq) + " --out " + quoted(tmp / "out") + " -q");
    EXPECT_EQ(r.exit_code, 1) << c.what;
    EXPECT_NE(r.stderr_text.find(c.needle), std::string::npos) << c.what << ": " << r.stderr_text;
    EXPECT_EQ(r.stderr_text.rfind("graph2nav run: error: ", 0), 0u) << r.stderr_text;
    EXPECT_FALSE(fs::exists(tmp / "out" / "graph.json")) << c.what;
  }
}

}  // namespace
}  // namespace g2n
