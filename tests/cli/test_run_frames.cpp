// `graph2nav run --frames BEGIN:END`: a slice of the source runs as if the sequence started at
// BEGIN; pose updates before the slice are dropped; bad ranges are one clear error.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/sequence.hpp"
#include "support/test_support.hpp"
#include "two_room_sequence.hpp"

namespace g2n {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

using test::quoted;

// A sequence of `frames` frames (the scene has 38) with a loop-closure batch after frame 10
// (re-stating frames 3 and 4, moved by 2 cm) and, when it is that long, one after frame 30
// (frame 28).
// Returns the poses of poses.txt (before the batches).
std::vector<io::StampedPose> writeSequence(const fs::path& seq, std::size_t frames) {
  const auto poses = test::writeTwoRoomSequence(seq, 96, 72, frames);
  std::vector<io::PoseUpdateBatch> batches(frames > 30 ? 2 : 1);
  batches[0].after_frame = 10;
  for (const std::size_t f : {3u, 4u}) {
    auto p = poses[f];
    p.T_world_sensor.translation().x() += 0.02;
    batches[0].poses.push_back(p);
  }
  if (frames > 30) {
    batches[1].after_frame = 30;
    batches[1].poses = {poses[28]};
  }
  io::writePoseUpdates(seq / "pose_updates.jsonl", batches);
  return poses;
}

std::set<std::uint64_t> observedKeyframes(const fs::path& observations) {
  std::set<std::uint64_t> ids;
  std::ifstream in(observations);
  for (std::string line; std::getline(in, line);) {
    ids.insert(json::parse(line).at("keyframe").get<std::uint64_t>());
  }
  return ids;
}

// run.json of a slice: its range, the sequence's length, and the keyframes and loop-closure
// batches the run took, dropped batches included.
void expectSlice(const json& run, int begin, int end, int of, int batches, int dropped) {
  EXPECT_EQ(run["frames"]["begin"], begin);
  EXPECT_EQ(run["frames"]["end"], end);
  EXPECT_EQ(run["frames"]["of"], of);
  EXPECT_EQ(run["counts"]["keyframes"], end - begin);
  EXPECT_EQ(run["counts"]["pose_update_batches"], batches);
  EXPECT_EQ(run["frames"]["pose_update_batches_dropped"], dropped);
}

TEST(RunFrames, PrefixSliceEqualsTheShorterSequence) {
  test::TempDir dir;
  writeSequence(dir / "long" / "seq", 38);
  // Same frames 0..23 and the batch after frame 10; the slice never reaches the long one's
  // batch after frame 30.
  writeSequence(dir / "short" / "seq", 24);
  auto r = test::runCli("run " + quoted(dir / "long" / "seq") + " --out " +
                        quoted(dir / "out-slice") + " --frames 0:24 -q");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  r = test::runCli("run " + quoted(dir / "short" / "seq") + " --out " + quoted(dir / "out-short") +
                   " -q");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (const char* f : {"graph.json", "graph.spark_dsg.json", "prompt.txt", "observations.jsonl"}) {
    EXPECT_EQ(io::readFile(dir / "out-slice" / f), io::readFile(dir / "out-short" / f)) << f;
  }
  // The batch after frame 30 is kept (it lies past the slice's start) but never reached.
  expectSlice(json::parse(io::readFile(dir / "out-slice" / "run.json")), 0, 24, 38, 1, 0);
}

TEST(RunFrames, LaterSliceStartsAFreshMapAndDropsPastPoseUpdates) {
  test::TempDir dir;
  writeSequence(dir / "seq", 38);
  const auto r = test::runCli("run " + quoted(dir / "seq") + " --out " + quoted(dir / "out") +
                              " --frames 20:");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("18 keyframes ->"), std::string::npos) << r.stdout_text;
  // The batch after frame 10 lies before the slice; the one after 30 moves frame 28, inside it.
  expectSlice(json::parse(io::readFile(dir / "out" / "run.json")), 20, 38, 38, 1, 1);
  const auto ids = observedKeyframes(dir / "out" / "observations.jsonl");
  ASSERT_FALSE(ids.empty());
  EXPECT_EQ(*ids.begin(), 20u);
  EXPECT_EQ(*ids.rbegin(), 37u);
  // latency.csv: one row per keyframe of the slice, indices from 0, ids from BEGIN.
  std::ifstream csv(dir / "out" / "latency.csv");
  std::string line;
  std::getline(csv, line);
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(line.rfind(std::to_string(rows) + "," + std::to_string(20 + rows) + ",", 0), 0u)
        << line;
    ++rows;
  }
  EXPECT_EQ(rows, 18u);
}

TEST(RunFrames, PoseUpdateEntriesBeforeTheSliceAreDropped) {
  test::TempDir dir;
  const auto poses = writeSequence(dir / "seq", 38);
  // Slice from frame 4: of the batch after frame 10, frame 3 is dropped and frame 4 is applied.
  const auto r = test::runCli("run " + quoted(dir / "seq") + " --out " + quoted(dir / "out") +
                              " --frames 4:20 -q");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  expectSlice(json::parse(io::readFile(dir / "out" / "run.json")), 4, 20, 38, 1, 0);
  // The trajectory holds the final poses, from frame 4 on: frame 4 moved by the batch.
  const json graph = json::parse(io::readFile(dir / "out" / "graph.json"));
  ASSERT_TRUE(graph.contains("trajectory")) << "graph.json lacks the trajectory";
  ASSERT_EQ(graph["trajectory"].size(), 16u);
  const Vec3 t4 = poses[4].T_world_sensor.translation();
  EXPECT_NEAR(graph["trajectory"][0][0].get<double>(), t4.x() + 0.02, 1e-6);
  EXPECT_NEAR(graph["trajectory"][0][1].get<double>(), t4.y(), 1e-6);
  const Vec3 t5 = poses[5].T_world_sensor.translation();
  EXPECT_NEAR(graph["trajectory"][1][0].get<double>(), t5.x(), 1e-6);
}

TEST(RunFrames, BadRangesAreOneClearError) {
  test::TempDir dir;
  writeSequence(dir / "seq", 38);
  for (const char* range : {"5", "a:9", "3:b", "-1:4", "9:3", "4:4", "0:39", ":", "1:2:3"}) {
    const auto r = test::runCli("run " + quoted(dir / "seq") + " --out " + quoted(dir / "out") +
                                " -q --frames='" + range + "'");
    EXPECT_EQ(r.exit_code, 1) << range;
    EXPECT_EQ(r.stderr_text.rfind("graph2nav run: error: --frames: ", 0), 0u)
        << range << ": " << r.stderr_text;
    EXPECT_NE(r.stderr_text.find(std::string("'") + range + "'"), std::string::npos)
        << range << ": " << r.stderr_text;
    EXPECT_FALSE(fs::exists(dir / "out" / "graph.json")) << range;
  }
  const auto r = test::runCli("run " + quoted(dir / "seq") + " --out " + quoted(dir / "out") +
                              " -q --frames 0:39");
  EXPECT_NE(r.stderr_text.find("past the sequence's 38 keyframes"), std::string::npos)
      << r.stderr_text;
}

}  // namespace
}  // namespace g2n
