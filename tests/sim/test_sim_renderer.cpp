// Renderer correctness: depth of a known plane, panoptic id of a known box, LiDAR points on the
// surfaces they hit, sensor noise.
#include <gtest/gtest.h>

#include <cmath>

#include "g2n/sim/renderer.hpp"
#include "g2n/sim/simulate.hpp"
#include "g2n/sim/world.hpp"
#include "test_world_shapes.hpp"

namespace g2n::sim {
namespace {

using test::addBox;

// A 10 x 10 x 3 m closed room centred at the origin (floor z in [-0.1, 0]).
World closedRoom() {
  World w;
  w.regions.push_back({1, "room", "room", {Vec2(-5, -5), Vec2(5, -5), Vec2(5, 5), Vec2(-5, 5)}});
  addBox(w, "floor-wood", Vec3(0, 0, -0.05), Vec3(10, 10, 0.1));
  addBox(w, "ceiling-merged", Vec3(0, 0, 3.05), Vec3(10, 10, 0.1));
  addBox(w, "wall-other-merged", Vec3(5.05, 0, 1.5), Vec3(0.1, 10.2, 3.2));
  addBox(w, "wall-other-merged", Vec3(-5.05, 0, 1.5), Vec3(0.1, 10.2, 3.2));
  addBox(w, "wall-brick", Vec3(0, 5.05, 1.5), Vec3(10.2, 0.1, 3.2));
  addBox(w, "wall-brick", Vec3(0, -5.05, 1.5), Vec3(10.2, 0.1, 3.2));
  return w;
}

// Camera at (0,0,1.5) looking along +x.
Isometry3 cameraLookingAlongX() {
  return Isometry3(Eigen::Translation3d(-0.1, 0, 0)) * baseToCamera(1.5, 0.0);
}

RgbdSensorSpec smallCamera(bool noise) {
  RgbdSensorSpec s;
  s.intrinsics = PinholeIntrinsics{160, 120, 80.0, 94.0, 79.5, 59.5, 1000.0, 0.3, 8.0};
  s.noise = noise;
  return s;
}

TEST(Renderer, DepthOfAPlaneAtAKnownDistance) {
  World w;
  w.regions.push_back({1, "room", "room", {Vec2(-5, -5), Vec2(5, -5), Vec2(5, 5), Vec2(-5, 5)}});
  const auto wall = addBox(w, "wall-other-merged", Vec3(3.05, 0, 1.5), Vec3(0.1, 40, 40));
  const Renderer r(w);
  const RgbdFrame f = r.renderRgbd(smallCamera(false), cameraLookingAlongX(), 0, 1);
  // Plane x = 3 is perpendicular to the optical axis: depth 3 m everywhere.
  for (int v = 0; v < f.depth_m.height(); v += 7) {
    for (int u = 0; u < f.depth_m.width(); u += 7) {
      EXPECT_NEAR(f.depth_true_m(u, v), 3.0, 1e-4);
      EXPECT_NEAR(f.depth_m(u, v), 3.0, 1e-4);
      EXPECT_EQ(f.instance_ids(u, v), wall);
    }
  }
  const auto hit = r.castRay(Vec3(0, 0, 1.5), Vec3(2, 0, 0), 10.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 3.0, 1e-5);
  EXPECT_EQ(hit->instance, wall);
  EXPECT_NEAR(hit->normal_W.x(), -1.0, 1e-6);
  EXPECT_FALSE(r.castRay(Vec3(0, 0, 1.5), Vec3(-1, 0, 0), 10.0).has_value());
}

TEST(Renderer, TiltedPlaneDepthFollowsTheOpticalAxis) {
  // The floor seen by a camera pitched down: depth z_C = h / (sin(pitch) + cos(pitch) * y_n).
  World w;
  w.regions.push_back(
      {1, "room", "room", {Vec2(-50, -50), Vec2(50, -50), Vec2(50, 50), Vec2(-50, 50)}});
  addBox(w, "floor-wood", Vec3(0, 0, -0.05), Vec3(100, 100, 0.1));
  const Renderer r(w);
  const double pitch = 30.0 * 3.14159265358979323846 / 180.0;
  const Isometry3 T = Isometry3(Eigen::Translation3d(-0.1, 0, 0)) * baseToCamera(1.2, 30.0);
  const RgbdSensorSpec cam = smallCamera(false);
  const RgbdFrame f = r.renderRgbd(cam, T, 0, 1);
  const auto& K = cam.intrinsics;
  for (int v = 70; v < K.height; v += 10) {
    const double yn = (v - K.cy) / K.fy;
    const double expected = 1.2 / (std::sin(pitch) + std::cos(pitch) * yn);
    EXPECT_NEAR(f.depth_true_m(80, v), expected, 1e-3 * expected) << "row " << v;
  }
}

TEST(Renderer, PanopticIdOfAKnownBox) {
  World w = closedRoom();
  const auto cube = addBox(w, "cabinet-merged", Vec3(3.0, 0.0, 1.5), Vec3(0.6, 0.6, 0.6));
  const Renderer r(w);
  const RgbdFrame f = r.renderRgbd(smallCamera(false), cameraLookingAlongX(), 0, 1);
  // Centre pixel sees the cube's front face at 2.7 m.
  EXPECT_EQ(f.instance_ids(80, 60), cube);
  EXPECT_NEAR(f.depth_true_m(80, 60), 2.7, 1e-4);
  // The cube spans atan(0.3 / 2.7) on each side: about fx * 0.111 = 8.9 px.
  EXPECT_EQ(f.instance_ids(80 + 7, 60), cube);
  EXPECT_NE(f.instance_ids(80 + 11, 60), cube);
  EXPECT_EQ(f.instance_ids(80, 60 + 9), cube);
  EXPECT_NE(f.instance_ids(80, 60 + 13), cube);
  // Everything else is the room.
  EXPECT_NE(f.instance_ids(2, 2), 0u);
  EXPECT_NE(f.instance_ids(2, 2), cube);
  // Colours differ between the cube and the wall behind it.
  EXPECT_FALSE(f.rgb(80, 60) == f.rgb(80 + 30, 60));
}

TEST(Renderer, NoiseGrowsWithRangeAndEdgesLoseDepth) {
  World near_w, far_w;
  for (World* w : {&near_w, &far_w}) {
    w->regions.push_back({1, "room", "room", {Vec2(-9, -9), Vec2(9, -9), Vec2(9, 9), Vec2(-9, 9)}});
  }
  addBox(near_w, "wall-other-merged", Vec3(1.55, 0, 1.5), Vec3(0.1, 40, 40));
  addBox(far_w, "wall-other-merged", Vec3(6.05, 0, 1.5), Vec3(0.1, 40, 40));
  const auto stats = [](const World& w, double truth) {
    const Renderer r(w);
    const RgbdFrame f = r.renderRgbd(smallCamera(true), cameraLookingAlongX(), 3, 9);
    double sum = 0, sq = 0;
    int n = 0;
    for (float d : f.depth_m.pixels()) {
      if (d <= 0) continue;
      sum += d - truth;
      sq += (d - truth) * (d - truth);
      ++n;
    }
    return std::make_pair(sum / n, std::sqrt(sq / n - (sum / n) * (sum / n)));
  };
  const auto [mean_near, sd_near] = stats(near_w, 1.5);
  const auto [mean_far, sd_far] = stats(far_w, 6.0);
  EXPECT_NEAR(mean_near, 0.0, 0.002);
  EXPECT_NEAR(mean_far, 0.0, 0.01);
  EXPECT_NEAR(sd_near, 0.001 + 0.0025 * 1.5 * 1.5, 0.002);
  EXPECT_NEAR(sd_far, 0.001 + 0.0025 * 36.0, 0.015);
  EXPECT_GT(sd_far, 5 * sd_near);

  // A box in front of a wall: pixels on its silhouette lose depth more often than inside it.
  World w = closedRoom();
  addBox(w, "cabinet-merged", Vec3(2.0, 0.0, 1.5), Vec3(0.6, 0.6, 0.6));
  const Renderer r(w);
  const RgbdFrame f = r.renderRgbd(smallCamera(true), cameraLookingAlongX(), 0, 1);
  int edge = 0, edge_holes = 0, flat = 0, flat_holes = 0;
  for (int v = 1; v + 1 < 120; ++v) {
    for (int u = 1; u + 1 < 160; ++u) {
      const float z = f.depth_true_m(u, v);
      const bool is_edge = std::abs(f.depth_true_m(u + 1, v) - z) > 0.5 ||
                           std::abs(f.depth_true_m(u - 1, v) - z) > 0.5 ||
                           std::abs(f.depth_true_m(u, v + 1) - z) > 0.5 ||
                           std::abs(f.depth_true_m(u, v - 1) - z) > 0.5;
      (is_edge ? edge : flat) += 1;
      if (f.depth_m(u, v) == 0.0f) (is_edge ? edge_holes : flat_holes) += 1;
    }
  }
  ASSERT_GT(edge, 20);
  EXPECT_GT(static_cast<double>(edge_holes) / edge, 0.3);
  EXPECT_LT(static_cast<double>(flat_holes) / flat, 0.05);
}

TEST(Renderer, OutOfRangeDepthIsDropped) {
  World w;
  w.regions.push_back(
      {1, "room", "room", {Vec2(-20, -20), Vec2(20, -20), Vec2(20, 20), Vec2(-20, 20)}});
  addBox(w, "wall-other-merged", Vec3(12.05, 0, 1.5), Vec3(0.1, 80, 80));
  const Renderer r(w);
  const RgbdFrame f = r.renderRgbd(smallCamera(true), cameraLookingAlongX(), 0, 1);
  EXPECT_NEAR(f.depth_true_m(80, 60), 12.0, 1e-3);
  EXPECT_EQ(f.depth_m(80, 60), 0.0f);  // beyond the 8 m of the D455 model
  EXPECT_NE(f.instance_ids(80, 60), 0u);
}

double distanceToBoxSurface(const Primitive& p, const Vec3& q_W) {
  const Vec3 l = p.T_world_primitive.inverse() * q_W;
  const Vec3 d = l.cwiseAbs() - p.half_extents;
  if ((d.array() <= 0).all()) return -d.maxCoeff();  // inside: distance to the nearest face
  return d.cwiseMax(0.0).norm();
}

TEST(Renderer, LidarPointsLieOnTheSurfacesTheyHit) {
  World w = closedRoom();
  addBox(w, "cabinet-merged", Vec3(2.0, 1.0, 0.5), Vec3(0.8, 0.6, 1.0));
  const Renderer r(w);
  LidarSpec spec;
  spec.range_noise_sigma_m = 0.0;
  const Isometry3 T_world_lidar = makePoseXYYaw(-1.0, 0.5, 0.8, 0.3);
  const LidarSweep s = r.renderLidar(spec, T_world_lidar, 4, 2);
  // A closed room returns (nearly) every ray.
  EXPECT_GT(s.points_L.size(), 19900u);
  ASSERT_EQ(s.points_L.size(), s.instances.size());
  double max_elev = -90, min_elev = 90;
  for (std::size_t i = 0; i < s.points_L.size(); ++i) {
    const Vec3 p_L = s.points_L[i].cast<double>();
    const Vec3 p_W = T_world_lidar * p_L;
    const WorldObject* o = w.find(s.instances[i]);
    ASSERT_NE(o, nullptr);
    EXPECT_LT(distanceToBoxSurface(o->primitives[0], p_W), 2e-3) << o->gt.class_name;
    const double elev = std::atan2(p_L.z(), p_L.head<2>().norm()) * 180.0 / 3.14159265358979323846;
    max_elev = std::max(max_elev, elev);
    min_elev = std::min(min_elev, elev);
  }
  EXPECT_NEAR(min_elev, -7.0, 0.5);
  EXPECT_NEAR(max_elev, 52.0, 0.5);

  // With 2 cm noise the points scatter around the surfaces by about that much.
  LidarSpec noisy;
  const LidarSweep sn = r.renderLidar(noisy, T_world_lidar, 4, 2);
  double sq = 0;
  for (std::size_t i = 0; i < sn.points_L.size(); ++i) {
    const Vec3 p_W = T_world_lidar * sn.points_L[i].cast<double>();
    const double d = distanceToBoxSurface(w.find(sn.instances[i])->primitives[0], p_W);
    sq += d * d;
  }
  const double rms = std::sqrt(sq / static_cast<double>(sn.points_L.size()));
  EXPECT_GT(rms, 0.008);
  EXPECT_LT(rms, 0.03);
}

TEST(Renderer, SameFrameAndSeedRenderIdentically) {
  World w = closedRoom();
  addBox(w, "cabinet-merged", Vec3(2.0, 0.0, 1.5), Vec3(0.6, 0.6, 0.6));
  const Renderer r(w);
  const auto a = r.renderRgbd(smallCamera(true), cameraLookingAlongX(), 5, 1);
  const auto b = r.renderRgbd(smallCamera(true), cameraLookingAlongX(), 5, 1);
  const auto c = r.renderRgbd(smallCamera(true), cameraLookingAlongX(), 6, 1);
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_NE(a.depth_m, c.depth_m);
  LidarSpec spec;
  EXPECT_EQ(r.renderLidar(spec, Isometry3::Identity(), 2, 3).points_L,
            r.renderLidar(spec, Isometry3::Identity(), 2, 3).points_L);
}

TEST(Renderer, SpecsRejectImpossibleValues) {
  LidarSpec l;
  l.points_per_sweep = 0;
  EXPECT_THROW(l.validate(), std::invalid_argument);
  l = LidarSpec{};
  l.min_elevation_deg = 60;
  EXPECT_THROW(l.validate(), std::invalid_argument);
  RgbdSensorSpec c;
  c.edge_hole_probability = 2;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace g2n::sim
