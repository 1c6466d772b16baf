#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "g2n/mapping/label_projector.hpp"
#include "mapping/synthetic_scene.hpp"

namespace g2n {
namespace {

using ::testing::HasSubstr;

struct Fixture {
  const LabelSpace& labels = LabelSpace::psg();
  PinholeCamera cam{test::smallIntrinsics(8, 6)};
  DepthImage depth{8, 6, 2.0f};
  PanopticGraph2D psg;
  Fixture() {
    psg.segment_ids = SegmentIdImage(8, 6, 7);
    psg.segments.push_back(Segment{7, labels.requireClass("chair"), 0.9f, true});
  }
};

TEST(LabelProjector, DepthPointsCarrySegmentClassAndUnprojectCorrectly) {
  Fixture f;
  f.depth(3, 2) = 1.5f;
  const LabeledCloud cloud = LabelProjector().fromDepth(f.cam, f.depth, f.psg, f.labels);
  ASSERT_EQ(cloud.points.size(), 48u);
  EXPECT_EQ(cloud.stats.input, 48u);
  EXPECT_EQ(cloud.stats.kept, 48u);
  const LabeledPoint& p = cloud.points[2 * 8 + 3];  // raster order
  const Vec3 expect = f.cam.unproject(3, 2, 1.5);
  EXPECT_NEAR(p.p_S.x(), expect.x(), 1e-6);
  EXPECT_NEAR(p.p_S.y(), expect.y(), 1e-6);
  EXPECT_NEAR(p.p_S.z(), 1.5, 1e-6);
  EXPECT_EQ(p.segment, 7u);
  EXPECT_EQ(p.class_id, f.labels.requireClass("chair"));
  EXPECT_FLOAT_EQ(p.score, 0.9f);
}

TEST(LabelProjector, DropsAndCountsNonFiniteOutOfRangeVoidAndLowScore) {
  Fixture f;
  f.depth(0, 0) = std::numeric_limits<float>::quiet_NaN();
  f.depth(1, 0) = std::numeric_limits<float>::infinity();
  f.depth(2, 0) = 0.0f;         // no measurement
  f.depth(3, 0) = 0.05f;        // below min depth
  f.depth(4, 0) = 100.0f;       // beyond max depth
  f.psg.segment_ids(5, 0) = 0;  // void
  f.psg.segment_ids(6, 0) = 9;
  f.psg.segments.push_back(Segment{9, f.labels.requireClass("wall"), 0.1f, false});
  LabelProjectorConfig cfg;
  cfg.min_score = 0.5f;
  const LabeledCloud cloud = LabelProjector(cfg).fromDepth(f.cam, f.depth, f.psg, f.labels);
  EXPECT_EQ(cloud.stats.non_finite, 2u);
  EXPECT_EQ(cloud.stats.out_of_range, 3u);
  EXPECT_EQ(cloud.stats.void_label, 1u);
  EXPECT_EQ(cloud.stats.low_score, 1u);
  EXPECT_EQ(cloud.stats.kept, 48u - 7u);
  EXPECT_EQ(cloud.points.size(), cloud.stats.kept);
}

TEST(LabelProjector, PixelStrideSubsamples) {
  Fixture f;
  LabelProjectorConfig cfg;
  cfg.pixel_stride = 2;
  const LabeledCloud cloud = LabelProjector(cfg).fromDepth(f.cam, f.depth, f.psg, f.labels);
  EXPECT_EQ(cloud.stats.input, 12u);
  EXPECT_EQ(cloud.points.size(), 12u);
}

TEST(LabelProjector, SizeMismatchIsOneClearError) {
  Fixture f;
  const DepthImage wrong_depth(7, 6, 1.0f);
  try {
    LabelProjector().fromDepth(f.cam, wrong_depth, f.psg, f.labels);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("depth image is 7x6 but the camera is 8x6"));
  }
  f.psg.segment_ids = SegmentIdImage(8, 5, 7);
  try {
    LabelProjector().fromDepth(f.cam, f.depth, f.psg, f.labels);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("panoptic image is 8x5 but the depth image is 8x6"));
  }
}

TEST(LabelProjector, UnknownClassAndUnlistedPixelIdAreNamed) {
  Fixture f;
  f.psg.segments[0].class_id = 5000;
  try {
    LabelProjector().fromDepth(f.cam, f.depth, f.psg, f.labels);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown class id 5000"));
    EXPECT_THAT(e.what(), HasSubstr("id 7"));
  }
  Fixture g;
  g.psg.segment_ids(4, 3) = 42;
  try {
    LabelProjector().fromDepth(g.cam, g.depth, g.psg, g.labels);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("pixel (4, 3) has segment id 42"));
  }
}

TEST(LabelProjector, LidarPointsAreLabeledThroughTheCamera) {
  Fixture f;
  // LiDAR x forward, y left, z up; camera z forward, x right, y down.
  Isometry3 T_camera_lidar = Isometry3::Identity();
  T_camera_lidar.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const LidarCamera rig(f.cam, T_camera_lidar, 0.3, 50.0);
  const std::vector<Vec3f> pts = {
      Vec3f(3, 0, 0),                                        // straight ahead: kept
      Vec3f(-3, 0, 0),                                       // behind the camera
      Vec3f(0.1f, 0, 0),                                     // too close
      Vec3f(std::numeric_limits<float>::quiet_NaN(), 0, 0),  // non-finite
      Vec3f(3, 30, 0),                                       // far outside the image
  };
  const LabeledCloud cloud = LabelProjector().fromLidar(rig, pts, f.psg, f.labels);
  ASSERT_EQ(cloud.points.size(), 1u);
  EXPECT_EQ(cloud.points[0].p_S, pts[0]);  // stays in the LiDAR frame
  EXPECT_EQ(cloud.points[0].segment, 7u);
  EXPECT_EQ(cloud.stats.outside_image, 2u);
  EXPECT_EQ(cloud.stats.out_of_range, 1u);
  EXPECT_EQ(cloud.stats.non_finite, 1u);
  EXPECT_EQ(cloud.stats.input, 5u);
}

TEST(LabelProjector, ConfigValidationNamesTheField) {
  LabelProjectorConfig cfg;
  cfg.pixel_stride = 0;
  EXPECT_THAT([&] { LabelProjector p(cfg); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("pixel_stride")));
  cfg = {};
  cfg.min_score = 2.0f;
  EXPECT_THAT([&] { LabelProjector p(cfg); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("min_score")));
}

}  // namespace
}  // namespace g2n
