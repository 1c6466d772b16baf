#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "g2n/io/atomic_file.hpp"
#include "g2n/pipeline/pipeline_config.hpp"

namespace g2n {
namespace {

TEST(PipelineConfig, DefaultFileEqualsBuiltInDefaults) {
  const auto path = std::filesystem::path(G2N_SOURCE_DIR) / "config" / "graph2nav.yaml";
  const auto parsed = parsePipelineConfigYaml(io::readFile(path), path.string());
  EXPECT_EQ(pipelineConfigToYaml(parsed), pipelineConfigToYaml(PipelineConfig{}));
}

TEST(PipelineConfig, RoundTripAndOverrides) {
  PipelineConfig c;
  c.map.voxel_size_m = 0.1;
  c.graph.relations = RelationSource::k3d;
  c.graph.geometry_only_predicates = {"on"};
  c.graph.regions.door_max_width_m = 1.5;
  const auto back = parsePipelineConfigYaml(pipelineConfigToYaml(c), "x.yaml");
  EXPECT_EQ(pipelineConfigToYaml(back), pipelineConfigToYaml(c));
  const auto partial = parsePipelineConfigYaml("graph:\n  no_fusion: true\n", "p.yaml");
  EXPECT_TRUE(partial.graph.no_fusion);
  EXPECT_DOUBLE_EQ(partial.map.voxel_size_m, PipelineConfig{}.map.voxel_size_m);
  EXPECT_NO_THROW(parsePipelineConfigYaml("", "empty.yaml"));
}

TEST(PipelineConfig, BadInputNamesFileLineAndKey) {
  auto expectError = [](const std::string& yaml, const std::string& needle) {
    try {
      parsePipelineConfigYaml(yaml, "c.yaml");
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("graph:\n  relations: maybe\n",
              "c.yaml:2: graph.relations: expected 2d, 3d or fused");
  expectError("map:\n  voxel_size_m: big\n", "c.yaml:2: map.voxel_size_m: expected a number");
  expectError("graph:\n  geometry:\n    on_gap: 1\n",
              "c.yaml:3: graph.geometry.on_gap: unknown key");
  expectError("colour: red\n", "c.yaml:1: colour: unknown key");
  expectError("graph: [1, 2]\n", "graph: expected a mapping");
  expectError("objects:\n  min_voxels: -3\n", "objects.min_voxels");
  expectError("map:\n  voxel_size_m: -1\n", "voxel_size_m");
  expectError("graph:\n  box_trim_fraction: 0.4\n", "box_trim_fraction");
  expectError("graph:\n  small_object_evidence: often\n", "c.yaml:2: graph.small_object_evidence");
  expectError("graph:\n  small_evidence_min_support: 0\n", "small_evidence_min_support");
  expectError("graph:\n  small_evidence_min_support: -2\n", "graph.small_evidence_min_support");
  expectError("map: {\n", "c.yaml:");
}

TEST(PipelineConfig, VoxelSizeAutoOrAbsentIsLeftToTheSensor) {
  bool automatic = false;
  PipelineConfig base;
  base.map.voxel_size_m = 0.07;
  auto c = parsePipelineConfigYaml("map:\n  voxel_size_m: auto\n", "a.yaml", base, &automatic);
  EXPECT_TRUE(automatic);
  EXPECT_DOUBLE_EQ(c.map.voxel_size_m, 0.07);
  c = parsePipelineConfigYaml("map:\n  p_correct: 0.8\n", "b.yaml", {}, &automatic);
  EXPECT_TRUE(automatic);
  c = parsePipelineConfigYaml("", "e.yaml", {}, &automatic);
  EXPECT_TRUE(automatic);
  // An explicit value always wins.
  c = parsePipelineConfigYaml("map:\n  voxel_size_m: 0.12\n", "c.yaml", {}, &automatic);
  EXPECT_FALSE(automatic);
  EXPECT_DOUBLE_EQ(c.map.voxel_size_m, 0.12);
  // The shipped config leaves it to the sensor.
  const auto path = std::filesystem::path(G2N_SOURCE_DIR) / "config" / "graph2nav.yaml";
  parsePipelineConfigYaml(io::readFile(path), path.string(), {}, &automatic);
  EXPECT_TRUE(automatic);
  try {
    parsePipelineConfigYaml("map:\n  voxel_size_m: automatic\n", "d.yaml", {}, &automatic);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("d.yaml:2: map.voxel_size_m: expected a number or auto"),
              std::string::npos)
        << e.what();
  }
}

// Directions drawn uniformly over the band of elevations [el0, el1] deg, at range `range_m`.
std::vector<Vec3f> randomSweep(std::size_t n, double el0_deg, double el1_deg, std::uint32_t seed,
                               double range_m = 10.0) {
  std::mt19937 rng(seed);
  const double kDeg = 3.141592653589793 / 180.0;
  std::uniform_real_distribution<double> az(-3.141592653589793, 3.141592653589793);
  std::uniform_real_distribution<double> s(std::sin(el0_deg * kDeg), std::sin(el1_deg * kDeg));
  std::vector<Vec3f> pts;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = az(rng), z = s(rng), c = std::sqrt(1.0 - z * z);
    pts.emplace_back(static_cast<float>(range_m * c * std::cos(a)),
                     static_cast<float>(range_m * c * std::sin(a)),
                     static_cast<float>(range_m * z));
  }
  return pts;
}

double bandSolidAngle(double el0_deg, double el1_deg) {
  const double kDeg = 3.141592653589793 / 180.0;
  return 2.0 * 3.141592653589793 * (std::sin(el1_deg * kDeg) - std::sin(el0_deg * kDeg));
}

TEST(PipelineConfig, LidarAngularSpacingOfKnownSweeps) {
  // The simulated LiDAR: 20k points over 360 x 59 deg (-7 ... +52).
  const auto full = lidarAngularSpacingRad(randomSweep(20000, -7, 52, 1));
  ASSERT_TRUE(full);
  const double expected = std::sqrt(bandSolidAngle(-7, 52) / 20000.0);
  EXPECT_NEAR(*full, expected, 0.05 * expected);
  // Outdoors most upward rays return nothing: only the returns' directions count, so the spacing
  // is the same when only the band below +10 deg answers (with the same density of returns).
  const std::size_t low_n = static_cast<std::size_t>(
      std::lround(20000.0 * bandSolidAngle(-7, 10) / bandSolidAngle(-7, 52)));
  const auto low = lidarAngularSpacingRad(randomSweep(low_n, -7, 10, 2, 25.0));
  ASSERT_TRUE(low);
  // (Cells at the edge of the returns count whole: on a 17-deg band that is ~10 % more spacing.)
  EXPECT_NEAR(*low, expected, 0.15 * expected);
  // Four times the points: half the spacing.
  const auto dense = lidarAngularSpacingRad(randomSweep(80000, -7, 52, 3));
  ASSERT_TRUE(dense);
  EXPECT_NEAR(*dense, 0.5 * expected, 0.05 * expected);
  EXPECT_FALSE(lidarAngularSpacingRad(randomSweep(99, -7, 52, 4)));
  EXPECT_FALSE(lidarAngularSpacingRad({}));
}

TEST(PipelineConfig, SensorDefaultVoxelSize) {
  EXPECT_DOUBLE_EQ(sensorDefaultVoxelSize(SensorKind::kRgbd, {}), kRgbdVoxelSizeM);
  // 20k points over 360 x 59 deg: ~0.0169 rad between returns, 0.169 m at the 10 m reference.
  const double v = sensorDefaultVoxelSize(SensorKind::kLidarCamera, randomSweep(20000, -7, 52, 5));
  EXPECT_NEAR(v, std::sqrt(bandSolidAngle(-7, 52) / 20000.0) * kLidarVoxelReferenceRangeM, 0.01);
  EXPECT_GT(v, 0.15);
  EXPECT_LT(v, 0.19);
  // A dense LiDAR keeps the RGB-D floor; a very sparse one is capped.
  EXPECT_DOUBLE_EQ(sensorDefaultVoxelSize(SensorKind::kLidarCamera, randomSweep(400000, -7, 52, 6)),
                   kRgbdVoxelSizeM);
  EXPECT_DOUBLE_EQ(sensorDefaultVoxelSize(SensorKind::kLidarCamera, randomSweep(2000, -7, 52, 7)),
                   kLidarMaxVoxelSizeM);
  try {
    sensorDefaultVoxelSize(SensorKind::kLidarCamera, randomSweep(10, -7, 52, 8));
    ADD_FAILURE() << "no error for a sweep of 10 points";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("map.voxel_size_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace g2n
