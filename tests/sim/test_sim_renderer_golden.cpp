// The renderer's outputs pinned byte for byte: simulated sequences (and every table measured on
// them) must not change when the renderer is made faster. The digests were recorded with the
// renderer as first committed (7d0664e); a failure here means the rendered images changed.
#include <gtest/gtest.h>

#include <cstdint>

#include "g2n/sim/renderer.hpp"
#include "g2n/sim/simulate.hpp"
#include "g2n/sim/world.hpp"
#include "test_world_shapes.hpp"

namespace g2n::sim {
namespace {

using test::addShape;

// A room with a door-sized gap to the outside, boxes, a cylinder and an ellipsoid: depth edges,
// slanted surfaces, misses (through the gap) and pixels beyond the 8 m range.
World goldenWorld() {
  World w;
  w.regions.push_back({1, "room", "room", {Vec2(-5, -5), Vec2(5, -5), Vec2(5, 5), Vec2(-5, 5)}});
  addShape(w, "floor-wood", PrimitiveKind::kBox, Vec3(0, 0, -0.05), Vec3(10, 10, 0.1));
  addShape(w, "wall-other-merged", PrimitiveKind::kBox, Vec3(5.05, -2.0, 1.5), Vec3(0.1, 6.2, 3));
  addShape(w, "wall-other-merged", PrimitiveKind::kBox, Vec3(5.05, 3.5, 1.5), Vec3(0.1, 3.2, 3));
  addShape(w, "wall-brick", PrimitiveKind::kBox, Vec3(0, 5.05, 1.5), Vec3(10.2, 0.1, 3));
  addShape(w, "dining table", PrimitiveKind::kBox, Vec3(2.0, -0.6, 0.4), Vec3(0.8, 1.2, 0.8), 0.4);
  addShape(w, "bottle", PrimitiveKind::kCylinder, Vec3(1.6, 0.5, 0.5), Vec3(0.3, 0.3, 1.0));
  addShape(w, "potted plant", PrimitiveKind::kEllipsoid, Vec3(3.0, 1.2, 1.0), Vec3(0.8, 0.6, 1.4));
  addShape(w, "building-other-merged", PrimitiveKind::kBox, Vec3(14.0, 1.3, 3.0),
           Vec3(1.0, 4.0, 6.0));
  return w;
}

std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}

template <typename T>
std::uint64_t digest(std::uint64_t h, const Image<T>& image) {
  return fnv1a(h, image.data(), image.size() * sizeof(T));
}

struct Digests {
  std::uint64_t rgb, depth_true, depth, ids;
};

Digests digestsOf(const RgbdFrame& f) {
  const std::uint64_t basis = 1469598103934665603ULL;
  return {digest(basis, f.rgb), digest(basis, f.depth_true_m), digest(basis, f.depth_m),
          digest(basis, f.instance_ids)};
}

RgbdSensorSpec camera(int width, int height, bool noise) {
  RgbdSensorSpec s;
  const double fx = 0.5 * width;
  s.intrinsics = PinholeIntrinsics{
      width, height, fx, fx * 1.177, 0.5 * width - 0.5, 0.5 * height - 0.5, 1000.0, 0.3, 8.0};
  s.noise = noise;
  return s;
}

Isometry3 cameraAt(double x, double y, double yaw_deg) {
  return Isometry3(Eigen::Translation3d(x, y, 0) *
                   Eigen::AngleAxisd(yaw_deg * 3.14159265358979323846 / 180.0, Vec3::UnitZ())) *
         baseToCamera(1.3, 15.0);
}

struct GoldenCase {
  int width, height;
  bool noise;
  double x, y, yaw_deg;
  KeyframeId frame;
  std::uint64_t seed;
  Digests expected;
};

TEST(RendererGolden, FramesAreByteIdenticalToTheRecordedRenderer) {
  const Renderer r(goldenWorld());
  const GoldenCase cases[] = {
      {160,
       120,
       true,
       -1.0,
       0.0,
       0.0,
       0,
       1,
       {2809217601893228281ULL, 13997669080779722707ULL, 6290930885757155048ULL,
        16005162944904234688ULL}},
      {160,
       120,
       false,
       -1.0,
       0.0,
       0.0,
       0,
       1,
       {2809217601893228281ULL, 13997669080779722707ULL, 5310919947039449462ULL,
        16005162944904234688ULL}},
      {161,
       119,
       true,
       0.5,
       -2.0,
       35.0,
       7,
       99,
       {17124597556549489604ULL, 18214454818195164066ULL, 18277852212507211685ULL,
        15410541637918215505ULL}},
      {61,
       45,
       true,
       -3.0,
       2.0,
       -20.0,
       3,
       5,
       {14844795806071167428ULL, 15772338210575216828ULL, 14949992449803566343ULL,
        17308818982395725404ULL}},
      {640,
       480,
       true,
       -2.0,
       1.0,
       5.0,
       12,
       77,
       {8034160986997184454ULL, 5403656357456564805ULL, 8414104538977038915ULL,
        5659800536828630485ULL}},
  };
  std::size_t misses = 0, beyond_range = 0, holes = 0;
  for (const auto& c : cases) {
    const RgbdFrame f = r.renderRgbd(camera(c.width, c.height, c.noise),
                                     cameraAt(c.x, c.y, c.yaw_deg), c.frame, c.seed);
    for (std::size_t i = 0; i < f.depth_true_m.size(); ++i) {
      const float z = f.depth_true_m.data()[i];
      misses += z == 0.0f;
      beyond_range += z > 8.0f;
      holes += c.noise && z >= 0.3f && z <= 8.0f && f.depth_m.data()[i] == 0.0f;
    }
    const Digests d = digestsOf(f);
    const std::string where = std::to_string(c.width) + "x" + std::to_string(c.height) +
                              (c.noise ? " noise" : " clean") + " frame " + std::to_string(c.frame);
    EXPECT_EQ(d.rgb, c.expected.rgb) << where << " rgb";
    EXPECT_EQ(d.depth_true, c.expected.depth_true) << where << " depth_true_m";
    EXPECT_EQ(d.depth, c.expected.depth) << where << " depth_m";
    EXPECT_EQ(d.ids, c.expected.ids) << where << " instance_ids";
  }
  // The cases cover every branch of the sensor model.
  EXPECT_GT(misses, 0u);
  EXPECT_GT(beyond_range, 0u);
  EXPECT_GT(holes, 0u);
}

}  // namespace
}  // namespace g2n::sim
