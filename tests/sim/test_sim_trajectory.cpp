// Trajectories through free space and SLAM drift / loop-closure emulation.
#include <gtest/gtest.h>

#include <cmath>

#include "g2n/sim/occupancy_grid.hpp"
#include "g2n/sim/slam_emulator.hpp"
#include "g2n/sim/trajectory.hpp"
#include "g2n/sim/world_builder.hpp"

namespace g2n::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Planned {
  World world;
  OccupancyGrid grid;
  std::vector<RobotPose> poses;
};

Planned plan(const std::string& name, std::optional<double> length = std::nullopt) {
  Planned p;
  const WorldSpec spec = presetSpec(name);
  p.world = buildWorld(spec, 4);
  OccupancyOptions o;
  o.resolution_m = spec.occupancy_resolution_m;
  p.grid = buildOccupancyGrid(p.world, o);
  TrajectoryOptions t;
  t.length_m = length;
  p.poses = planTrajectory(p.world, p.grid, t, 4);
  return p;
}

TEST(OccupancyGrid, MarksFurnitureAndInflates) {
  World w;
  w.regions.push_back({1, "room", "r", {Vec2(0, 0), Vec2(4, 0), Vec2(4, 4), Vec2(0, 4)}});
  WorldObject o;
  o.gt.class_name = "cabinet-merged";
  Primitive b;
  b.T_world_primitive.translation() = Vec3(2, 2, 0.5);
  b.half_extents = Vec3(0.5, 0.5, 0.5);
  o.primitives = {b};
  w.addObject(o, LabelSpace::psg());
  OccupancyOptions opt;
  opt.robot_radius_m = 0.3;
  const OccupancyGrid g = buildOccupancyGrid(w, opt);
  EXPECT_TRUE(g.obstacle(g.cellOf(Vec2(2, 2))));
  EXPECT_FALSE(g.obstacle(g.cellOf(Vec2(2.7, 2))));
  EXPECT_TRUE(g.blocked(g.cellOf(Vec2(2.7, 2))));    // within the robot radius
  EXPECT_FALSE(g.blocked(g.cellOf(Vec2(2.95, 2))));  // beyond it
  EXPECT_TRUE(g.blocked(g.cellOf(Vec2(-0.5, 2))));   // outside every region
  const auto path = g.planPath(Vec2(0.8, 2), Vec2(3.2, 2));
  ASSERT_TRUE(path.has_value());
  for (const auto& p : *path) EXPECT_FALSE(g.blocked(g.cellOf(p)));
  EXPECT_FALSE(g.planPath(Vec2(0.8, 2), Vec2(2, 2)).has_value());
  OccupancyOptions bad;
  bad.resolution_m = 0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Trajectory, KeyframesEveryHalfMetreOr15DegreesThroughFreeSpace) {
  const Planned p = plan("lab");
  ASSERT_GT(p.poses.size(), 50u);
  double length = 0.0;
  for (std::size_t i = 1; i < p.poses.size(); ++i) {
    const auto& a = p.poses[i - 1].T_world_base;
    const auto& b = p.poses[i].T_world_base;
    const double d = translationDistance(a, b);
    const double r = rotationAngle(a, b);
    EXPECT_LE(d, 0.5 + 0.051);
    EXPECT_LE(r, 15.0 * kDeg + 1.1 * kDeg);
    EXPECT_TRUE(d >= 0.5 - 1e-6 || r >= 15.0 * kDeg - 1e-6 || i + 1 == p.poses.size());
    EXPECT_GT(p.poses[i].stamp, p.poses[i - 1].stamp);
    // Not faster than the configured speed.
    EXPECT_LE(d / (p.poses[i].stamp - p.poses[i - 1].stamp), 0.5 + 1e-6);
    length += d;
  }
  for (const auto& pose : p.poses) {
    const Vec2 xy = pose.T_world_base.translation().head<2>();
    EXPECT_FALSE(p.grid.obstacle(p.grid.cellOf(xy))) << xy.transpose();
  }
  // The tour visits every room.
  std::set<std::uint64_t> visited;
  for (const auto& pose : p.poses) {
    if (auto r = p.world.regionAt(pose.T_world_base.translation().head<2>())) visited.insert(*r);
  }
  EXPECT_EQ(visited.size(), p.world.regions.size());
  EXPECT_NEAR(pathLength(p.poses), length, 1e-9);
}

TEST(Trajectory, HonoursTheRequestedLengthUpToAKilometre) {
  const Planned p = plan("courtyard", 1000.0);
  const double len = pathLength(p.poses);
  EXPECT_GT(len, 999.0);
  EXPECT_LT(len, 1000.0 + 1e-6);
  const Planned s = plan("apartment", 20.0);
  EXPECT_NEAR(pathLength(s.poses), 20.0, 0.06);
  TrajectoryOptions bad;
  bad.length_m = -3;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

std::vector<io::StampedPose> sensorPoses(const std::vector<RobotPose>& robot) {
  std::vector<io::StampedPose> out;
  for (std::size_t i = 0; i < robot.size(); ++i) {
    out.push_back({static_cast<KeyframeId>(i), robot[i].stamp, robot[i].T_world_base});
  }
  return out;
}

TEST(SlamEmulator, WithoutNoiseTheEstimateIsTheTruth) {
  const auto truth = sensorPoses(plan("apartment").poses);
  SlamDriftOptions o;
  o.translation_sigma_per_m = 0;
  o.yaw_sigma_deg_per_m = 0;
  o.residual_translation_m = 0;
  o.residual_yaw_deg = 0;
  const SlamResult r = emulateSlam(truth, o, 1);
  ASSERT_EQ(r.estimate.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_LT(translationDistance(r.estimate[i].T_world_sensor, truth[i].T_world_sensor), 1e-9);
  }
}

TEST(SlamEmulator, DriftGrowsAndLoopClosuresCorrectBackToTruth) {
  const auto truth = sensorPoses(plan("lab", 300.0).poses);
  const SlamResult r = emulateSlam(truth, SlamDriftOptions{}, 3);
  ASSERT_EQ(r.estimate.size(), truth.size());
  ASSERT_FALSE(r.loop_closures.empty());
  double max_drift = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    max_drift = std::max(
        max_drift, translationDistance(r.estimate[i].T_world_sensor, truth[i].T_world_sensor));
  }
  EXPECT_GT(max_drift, 0.1);
  KeyframeId prev = 0;
  for (const auto& b : r.loop_closures) {
    EXPECT_GE(b.after_frame, prev);
    prev = b.after_frame;
    for (const auto& p : b.poses) {
      EXPECT_LE(p.frame, b.after_frame);
      EXPECT_LT(translationDistance(p.T_world_sensor, truth[p.frame].T_world_sensor), 0.25);
      EXPECT_LT(rotationAngle(p.T_world_sensor, truth[p.frame].T_world_sensor), 2.0 * kDeg);
    }
    // A closure really moves the drifted keyframes.
    EXPECT_FALSE(b.poses.empty());
  }
  // Deterministic in the seed.
  const SlamResult again = emulateSlam(truth, SlamDriftOptions{}, 3);
  EXPECT_TRUE(again.estimate.back().T_world_sensor.isApprox(r.estimate.back().T_world_sensor));
  const SlamResult other = emulateSlam(truth, SlamDriftOptions{}, 4);
  EXPECT_FALSE(other.estimate.back().T_world_sensor.isApprox(r.estimate.back().T_world_sensor));
}

}  // namespace
}  // namespace g2n::sim
