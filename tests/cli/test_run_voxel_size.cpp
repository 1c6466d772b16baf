// `graph2nav run`: map.voxel_size_m left to the sensor (RGB-D 5 cm, LiDAR from its point spacing),
// an explicit value winning, run.json recording the value used, and a sweep too small to measure.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "g2n/io/atomic_file.hpp"
#include "g2n/pipeline/pipeline_config.hpp"
#include "support/test_support.hpp"

namespace g2n {
namespace {

using nlohmann::json;
using test::runCli;
namespace fs = std::filesystem;

class RunVoxelSize : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    for (const auto& [name, args] :
         {std::pair<std::string, std::string>{"lidar", "--world parking --sensor lidar_camera"},
          {"rgbd", "--world apartment"}}) {
      const auto r = runCli("sim " + args + " --seed 2 --noise clean --max-keyframes 2 --out " +
                            (*dir_ / name).string());
      ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static json runJson(const std::string& seq, const std::string& out, const std::string& extra) {
    const auto r =
        runCli("run " + (*dir_ / seq).string() + " -q --out " + (*dir_ / out).string() + extra);
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    return json::parse(io::readFile(*dir_ / out / "run.json"));
  }
  static test::TempDir* dir_;
};
test::TempDir* RunVoxelSize::dir_ = nullptr;

TEST_F(RunVoxelSize, LidarDefaultComesFromThePointSpacing) {
  const json run = runJson("lidar", "run-lidar", "");
  EXPECT_EQ(run.at("voxel_size_from"), "sensor");
  // The simulated 20k-point, 360 x 59 deg LiDAR: ~0.017 rad between returns, at 10 m (outdoors the
  // first sweep's few thousand returns read up to ~0.02 rad: the 0.2 m cap).
  const double v = run.at("voxel_size_m").get<double>();
  EXPECT_GT(v, 0.14);
  EXPECT_LE(v, kLidarMaxVoxelSizeM);
  // config.yaml next to the outputs holds the value used.
  const auto cfg = parsePipelineConfigYaml(io::readFile(*dir_ / "run-lidar" / "config.yaml"), "c");
  EXPECT_DOUBLE_EQ(cfg.map.voxel_size_m, v);
}

TEST_F(RunVoxelSize, RgbdDefaultIsFiveCentimetres) {
  const json run = runJson("rgbd", "run-rgbd", "");
  EXPECT_EQ(run.at("voxel_size_from"), "sensor");
  EXPECT_DOUBLE_EQ(run.at("voxel_size_m").get<double>(), kRgbdVoxelSizeM);
}

TEST_F(RunVoxelSize, ExplicitValueWinsAndAutoIsTheSensorDefault) {
  test::writeText(*dir_ / "explicit.yaml", "map:\n  voxel_size_m: 0.08\n");
  json run = runJson("lidar", "run-explicit", " --config " + (*dir_ / "explicit.yaml").string());
  EXPECT_EQ(run.at("voxel_size_from"), "config");
  EXPECT_DOUBLE_EQ(run.at("voxel_size_m").get<double>(), 0.08);
  test::writeText(*dir_ / "auto.yaml", "map:\n  voxel_size_m: auto\n  p_correct: 0.7\n");
  run = runJson("lidar", "run-auto", " --config " + (*dir_ / "auto.yaml").string());
  EXPECT_EQ(run.at("voxel_size_from"), "sensor");
  EXPECT_GT(run.at("voxel_size_m").get<double>(), 0.14);
}

TEST_F(RunVoxelSize, BadValuesAndAnEmptySweepAreOneClearError) {
  test::writeText(*dir_ / "bad.yaml", "map:\n  voxel_size_m: large\n");
  auto r = runCli("run " + (*dir_ / "lidar").string() + " -q --out " +
                  (*dir_ / "run-bad").string() + " --config " + (*dir_ / "bad.yaml").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("bad.yaml:2: map.voxel_size_m: expected a number or auto"),
            std::string::npos)
      << r.stderr_text;
  // A LiDAR sequence whose first sweep holds no points: nothing to measure the spacing on.
  const fs::path empty = *dir_ / "lidar-empty";
  fs::copy(*dir_ / "lidar", empty, fs::copy_options::recursive);
  io::writeFileAtomic(empty / "cloud" / "000000.bin", "");
  r = runCli("run " + empty.string() + " -q --out " + (*dir_ / "run-empty").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("map.voxel_size_m: auto needs a LiDAR sweep"), std::string::npos)
      << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("lidar-empty"), std::string::npos) << r.stderr_text;
  // With an explicit size the same sequence runs. (ctest runs each test in its own process, so
  // the file of ExplicitValueWins... is not there.)
  test::writeText(*dir_ / "explicit-empty.yaml", "map:\n  voxel_size_m: 0.08\n");
  r = runCli("run " + empty.string() + " -q --out " + (*dir_ / "run-empty2").string() +
             " --config " + (*dir_ / "explicit-empty.yaml").string());
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
}

}  // namespace
}  // namespace g2n
