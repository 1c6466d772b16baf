// Rendering into a reused RgbdFrame gives the frame a fresh render gives, whatever the frame held
// before, and the parallel render equals the single-threaded one.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "g2n/sim/renderer.hpp"
#include "g2n/sim/simulate.hpp"
#include "g2n/sim/world.hpp"
#include "test_world_shapes.hpp"

namespace g2n::sim {
namespace {

using test::addBox;

// Floor, one wall and a box: the upper part of the image sees nothing (misses), the far floor is
// beyond the 8 m range, the box has depth edges.
World openScene() {
  World w;
  w.regions.push_back(
      {1, "site", "site", {Vec2(-30, -30), Vec2(30, -30), Vec2(30, 30), Vec2(-30, 30)}});
  addBox(w, "floor-wood", Vec3(0, 0, -0.05), Vec3(60, 60, 0.1));
  addBox(w, "wall-brick", Vec3(4.0, 2.0, 1.0), Vec3(0.2, 3.0, 2.0));
  addBox(w, "cabinet-merged", Vec3(2.0, -0.5, 0.5), Vec3(0.6, 0.6, 1.0));
  return w;
}

RgbdSensorSpec camera(int width, int height, bool noise) {
  RgbdSensorSpec s;
  const double fx = 0.5 * width;
  s.intrinsics = PinholeIntrinsics{width,  height, fx, fx, 0.5 * width - 0.5, 0.5 * height - 0.5,
                                   1000.0, 0.3,    8.0};
  s.noise = noise;
  return s;
}

Isometry3 cameraAt(double x, double yaw_rad) {
  return Isometry3(Eigen::Translation3d(x, 0, 0) * Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ())) *
         baseToCamera(1.2, 5.0);
}

void expectSameFrame(const RgbdFrame& a, const RgbdFrame& b) {
  EXPECT_TRUE(a.rgb == b.rgb);
  EXPECT_TRUE(a.depth_true_m == b.depth_true_m);
  EXPECT_TRUE(a.depth_m == b.depth_m);
  EXPECT_TRUE(a.instance_ids == b.instance_ids);
}

TEST(RendererReuse, ReusedFrameEqualsAFreshRender) {
  const Renderer r(openScene());
  const RgbdSensorSpec cam = camera(97, 71, true);  // not a multiple of the 4x4 ray tiles
  RgbdFrame reused = r.renderRgbd(cam, cameraAt(0.0, 0.3), 0, 1);
  for (int k = 1; k < 6; ++k) {
    const Isometry3 T = cameraAt(-0.4 * k, -0.15 * k);
    r.renderRgbd(cam, T, static_cast<KeyframeId>(k), 4, reused);
    const RgbdFrame fresh = r.renderRgbd(cam, T, static_cast<KeyframeId>(k), 4);
    expectSameFrame(reused, fresh);
  }
}

TEST(RendererReuse, StaleContentsAndOtherSizesAreOverwritten) {
  const Renderer r(openScene());
  for (const bool noise : {false, true}) {
    const RgbdSensorSpec cam = camera(64, 48, noise);
    const RgbdFrame fresh = r.renderRgbd(cam, cameraAt(-1.0, 0.1), 2, 3);
    // The scene has misses, out-of-range pixels and (with noise) holes: all must be rewritten.
    std::size_t misses = 0, beyond = 0;
    for (float z : fresh.depth_true_m.pixels()) {
      misses += z == 0.0f;
      beyond += z > 8.0f;
    }
    ASSERT_GT(misses, 0u);
    ASSERT_GT(beyond, 0u);

    RgbdFrame stale;
    stale.rgb = RgbImage(64, 48, Rgb8{7, 7, 7});
    stale.depth_true_m = DepthImage(64, 48, 5.0f);
    stale.depth_m = DepthImage(64, 48, 5.0f);
    stale.instance_ids = SegmentIdImage(64, 48, 9);
    r.renderRgbd(cam, cameraAt(-1.0, 0.1), 2, 3, stale);
    expectSameFrame(stale, fresh);

    RgbdFrame other_size = r.renderRgbd(camera(33, 17, noise), cameraAt(0.0, 0.0), 0, 1);
    r.renderRgbd(cam, cameraAt(-1.0, 0.1), 2, 3, other_size);
    expectSameFrame(other_size, fresh);
  }
}

TEST(RendererReuse, ParallelRenderEqualsSingleThreaded) {
  const Renderer r(openScene());
  const RgbdSensorSpec cam = camera(320, 240, true);
  const RgbdFrame parallel = r.renderRgbd(cam, cameraAt(-0.5, 0.2), 5, 8);
  RgbdFrame single;
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    single = r.renderRgbd(cam, cameraAt(-0.5, 0.2), 5, 8);
  }
  expectSameFrame(parallel, single);
}

}  // namespace
}  // namespace g2n::sim
