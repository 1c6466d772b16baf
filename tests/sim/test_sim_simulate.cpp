// End to end: simulate() writes a complete, readable, byte-for-byte reproducible g2n-seq/1.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "g2n/io/sequence.hpp"
#include "g2n/sim/simulate.hpp"
#include "support/test_support.hpp"

namespace g2n::sim {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

SimulateOptions smallRun(SensorKind sensor) {
  SimulateOptions o;
  o.world = "lab";
  o.seed = 5;
  o.sensor = sensor;
  o.length_m = 12.0;
  o.max_keyframes = 8;
  o.camera.intrinsics = PinholeIntrinsics{160, 120, 80.0, 94.2, 79.5, 59.5, 1000.0, 0.3, 8.0};
  o.lidar.points_per_sweep = 3000;
  return o;
}

std::vector<fs::path> filesUnder(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir));
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Simulate, SameOptionsGiveByteIdenticalSequences) {
  test::TempDir a, b;
  const SimulateOptions o = smallRun(SensorKind::kRgbd);
  std::size_t calls = 0;
  const SimulateSummary s = simulate(o, a.path(), [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_LE(done, total);
  });
  simulate(o, b.path());
  EXPECT_EQ(calls, s.keyframes);
  EXPECT_EQ(s.keyframes, 8u);
  const auto fa = filesUnder(a.path()), fb = filesUnder(b.path());
  ASSERT_EQ(fa, fb);
  for (const char* f : {"sequence.json", "poses.txt", "pose_updates.jsonl", "gt/objects.json",
                        "gt/relations.json", "gt/regions.json", "gt/poses.txt", "rgb/000000.png",
                        "depth/000007.png", "psg/000003.png", "psg/000003.json"}) {
    EXPECT_TRUE(fs::exists(a.path() / f)) << f;
  }
  for (const auto& f : fa) EXPECT_EQ(slurp(a.path() / f), slurp(b.path() / f)) << f;

  // A different seed changes the world and the images.
  test::TempDir c;
  SimulateOptions o2 = o;
  o2.seed = 6;
  simulate(o2, c.path());
  EXPECT_NE(slurp(a.path() / "gt/objects.json"), slurp(c.path() / "gt/objects.json"));
}

TEST(Simulate, SequenceReadsBackWithGroundTruth) {
  test::TempDir dir;
  const SimulateSummary s = simulate(smallRun(SensorKind::kRgbd), dir.path());
  const io::SequenceReader reader(dir.path());
  EXPECT_EQ(reader.size(), s.keyframes);
  EXPECT_EQ(reader.info().world, "lab");
  EXPECT_EQ(reader.info().rig.kind, SensorKind::kRgbd);
  const auto gt = reader.groundTruth();
  ASSERT_TRUE(gt.has_value());
  EXPECT_EQ(gt->objects.size(), s.objects);
  EXPECT_EQ(gt->relations.size(), s.relations);
  EXPECT_EQ(gt->poses.size(), s.keyframes);
  const Keyframe k = reader.keyframe(3);
  EXPECT_EQ(k.depth.width(), 160);
  std::size_t valid = 0;
  for (float d : k.depth.pixels()) valid += d > 0;
  EXPECT_GT(valid, k.depth.size() / 2);  // indoors nearly everything is within 8 m
  EXPECT_TRUE(reader.hasPsg());
  const PanopticGraph2D g = reader.psg(3);
  EXPECT_FALSE(g.segments.empty());
}

TEST(Simulate, LidarCameraSequencesHaveCloudsAndExtrinsics) {
  test::TempDir dir;
  const SimulateSummary s = simulate(smallRun(SensorKind::kLidarCamera), dir.path());
  EXPECT_FALSE(fs::exists(dir.path() / "depth"));
  const io::SequenceReader reader(dir.path());
  EXPECT_EQ(reader.info().rig.kind, SensorKind::kLidarCamera);
  const Isometry3 expected = baseToCamera(1.0, 10.0).inverse() * baseToLidar(1.2);
  EXPECT_TRUE(reader.info().rig.T_camera_lidar.isApprox(expected, 1e-6));
  const Keyframe k = reader.keyframe(s.keyframes - 1);
  EXPECT_GT(k.points_L.size(), 2500u);
  for (const auto& p : k.points_L) {
    EXPECT_LT(p.norm(), 40.1f);
    EXPECT_GT(p.norm(), 0.09f);
  }
}

TEST(Simulate, BadOptionsAreClearErrors) {
  test::TempDir dir;
  SimulateOptions o = smallRun(SensorKind::kRgbd);
  o.noise = "gentle";
  EXPECT_THROW(simulate(o, dir.path()), std::invalid_argument);
  o = smallRun(SensorKind::kRgbd);
  o.world = "atlantis";
  try {
    simulate(o, dir.path());
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown preset 'atlantis'"), std::string::npos);
  }
  o = smallRun(SensorKind::kRgbd);
  o.length_m = -1;
  EXPECT_THROW(simulate(o, dir.path()), std::invalid_argument);
  // A non-empty folder that is not a sequence is never written into.
  test::writeText(dir / "notes.txt", "keep me");
  EXPECT_THROW(simulate(smallRun(SensorKind::kRgbd), dir.path()), std::invalid_argument);
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
}

}  // namespace
}  // namespace g2n::sim
