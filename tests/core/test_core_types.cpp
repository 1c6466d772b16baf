#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/label_space.hpp"
#include "g2n/core/lidar_camera.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/core/pinhole_camera.hpp"
#include "g2n/core/transform.hpp"

namespace g2n {
namespace {

TEST(LabelSpace, PsgListsHaveTheDocumentedShape) {
  const auto& ls = LabelSpace::psg();
  EXPECT_EQ(ls.numClasses(), 133u);
  EXPECT_EQ(ls.numThingClasses(), 80u);
  EXPECT_EQ(ls.numPredicates(), 56u);
  EXPECT_EQ(ls.className(0), "person");
  EXPECT_EQ(ls.className(80), "banner");
  EXPECT_TRUE(ls.isThing(79));
  EXPECT_TRUE(ls.isStuff(80));
  EXPECT_EQ(ls.predicateName(3), "on");
  EXPECT_EQ(*ls.predicateId("beside"), 2);
}

TEST(LabelSpace, NamesResolveBothWays) {
  const auto& ls = LabelSpace::psg();
  const ClassId table = ls.requireClass("dining table");
  EXPECT_EQ(ls.shortName(table), "dining_table");
  EXPECT_EQ(*ls.classId("dining_table"), table);
  EXPECT_EQ(ls.shortName(ls.requireClass("tree-merged")), "tree");
  EXPECT_EQ(*ls.classId("wall"), ls.requireClass("wall-other-merged"));
  EXPECT_FALSE(ls.classId("spaceship").has_value());
  EXPECT_THROW(ls.requireClass("spaceship"), std::invalid_argument);
  EXPECT_THROW(ls.className(133), std::out_of_range);
  EXPECT_THROW(ls.className(-1), std::out_of_range);
}

TEST(LabelSpace, LargeClassesAreConfigurable) {
  LabelSpace ls = LabelSpace::psg();
  EXPECT_TRUE(ls.isLarge(ls.requireClass("chair")));
  EXPECT_FALSE(ls.isLarge(ls.requireClass("bottle")));
  ls.setLargeClasses({"bottle"});
  EXPECT_TRUE(ls.isLarge(ls.requireClass("bottle")));
  EXPECT_FALSE(ls.isLarge(ls.requireClass("chair")));
  EXPECT_THROW(ls.setLargeClasses({"not a class"}), std::invalid_argument);
}

TEST(LabelSpace, RejectsBadLists) {
  EXPECT_THROW(LabelSpace({}, 0, {}), std::invalid_argument);
  EXPECT_THROW(LabelSpace({"a", "a"}, 1, {}), std::invalid_argument);
  EXPECT_THROW(LabelSpace({"a"}, 2, {}), std::invalid_argument);
  const auto small = LabelSpace::fromText("cat\n\ndog\r\nsky\n", 2, "on\nbeside\n");
  EXPECT_EQ(small.numClasses(), 3u);
  EXPECT_TRUE(small.isStuff(2));
  EXPECT_EQ(small.numPredicates(), 2u);
}

TEST(Transform, PoseValidity) {
  const Isometry3 T = makePose(1, 2, 3, 0, 0, std::sin(0.25), std::cos(0.25));
  EXPECT_TRUE(isValidPose(T));
  EXPECT_NEAR(yawOf(T), 0.5, 1e-12);
  Isometry3 bad = T;
  bad(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(isValidPose(bad));
  EXPECT_THROW(requireValidPose(bad, "keyframe 3"), std::invalid_argument);
  Isometry3 skew = T;
  skew.linear()(0, 0) *= 1.5;
  EXPECT_FALSE(isValidPose(skew));
  EXPECT_NEAR(rotationAngle(makePoseXYYaw(0, 0, 0, 0.1), makePoseXYYaw(1, 0, 0, 0.4)), 0.3, 1e-12);
}

TEST(PinholeCamera, ProjectUnprojectRoundTrip) {
  PinholeIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = 500;
  k.fy = 510;
  k.cx = 320;
  k.cy = 240;
  const PinholeCamera cam(k);
  const Vec3 p = cam.unproject(100.25, 50.5, 3.0);
  const auto uv = cam.project(p);
  ASSERT_TRUE(uv);
  EXPECT_NEAR(uv->x(), 100.25, 1e-9);
  EXPECT_NEAR(uv->y(), 50.5, 1e-9);
  const auto px = cam.projectToPixel(p);
  ASSERT_TRUE(px);
  EXPECT_EQ(px->u, 100);
  EXPECT_EQ(px->v, 51);  // 50.5 rounds up
  EXPECT_FALSE(cam.project(Vec3(0, 0, -1)));
  EXPECT_FALSE(cam.projectToPixel(cam.unproject(-3, 10, 2.0)));
  EXPECT_FALSE(cam.projectToPixel(cam.unproject(640, 10, 2.0)));
  EXPECT_TRUE(cam.depthInRange(5.0));
  EXPECT_FALSE(cam.depthInRange(0.05));
  EXPECT_FALSE(cam.depthInRange(std::numeric_limits<double>::quiet_NaN()));
}

TEST(PinholeCamera, RejectsImpossibleIntrinsics) {
  PinholeIntrinsics k;
  k.fx = 0;
  try {
    PinholeCamera cam(k);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'fx'"), std::string::npos) << e.what();
  }
  k = {};
  k.max_depth_m = k.min_depth_m;
  EXPECT_THROW(PinholeCamera{k}, std::invalid_argument);
  k = {};
  k.width = 0;
  EXPECT_THROW(PinholeCamera{k}, std::invalid_argument);
}

TEST(LidarCamera, PointsMapToPixelsThroughExtrinsics) {
  const PinholeCamera cam(PinholeIntrinsics{});
  // LiDAR x forward, y left, z up; camera z forward, x right, y down.
  Isometry3 T_camera_lidar = Isometry3::Identity();
  T_camera_lidar.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  T_camera_lidar.translation() = Vec3(0, 0.1, 0);
  const LidarCamera rig(cam, T_camera_lidar);
  const auto ahead = rig.pixelOf(Vec3(5, 0, 0.1));
  ASSERT_TRUE(ahead);
  EXPECT_NEAR(ahead->u, 319.5, 0.6);
  EXPECT_NEAR(ahead->v, 239.5, 0.6);
  EXPECT_FALSE(rig.pixelOf(Vec3(-5, 0, 0)));  // behind the camera
  EXPECT_FALSE(rig.pixelOf(Vec3(0.1, 5, 0)));  // far outside the field of view
  Isometry3 nan = T_camera_lidar;
  nan(1, 1) = std::nan("");
  EXPECT_THROW(LidarCamera(cam, nan), std::invalid_argument);
}

TEST(PanopticGraph2D, ValidateNamesTheField) {
  const auto& ls = LabelSpace::psg();
  PanopticGraph2D g;
  g.segment_ids = SegmentIdImage(4, 2, 0);
  g.segment_ids(0, 0) = 7;
  g.segment_ids(1, 0) = 9;
  g.segments = {{7, ls.requireClass("chair"), 0.9f, true}, {9, ls.requireClass("dining table"), 0.8f, true}};
  g.relations = {{0, 1, ls.requirePredicate("beside"), 0.7f}};
  EXPECT_NO_THROW(g.validate(ls));
  EXPECT_EQ(g.segmentIndex(9), 1u);
  EXPECT_FALSE(g.segmentIndex(3));

  auto expectError = [&](PanopticGraph2D bad, const std::string& needle) {
    try {
      bad.validate(ls);
      FAIL() << "expected error containing " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  auto b = g;
  b.segments[1].class_id = 500;
  expectError(b, "segments_info[1].category_id");
  b = g;
  b.relations[0].object = 5;
  expectError(b, "relations[0]");
  b = g;
  b.relations[0].predicate = 56;
  expectError(b, "unknown predicate");
  b = g;
  b.segment_ids(3, 1) = 42;
  expectError(b, "pixel id 42");
  b = g;
  b.segments[0].score = std::nanf("");
  expectError(b, "segments_info[0].score");
  b = g;
  b.segments[1].id = 7;
  expectError(b, "duplicate segment id");
}

TEST(Image, SizeAndAccess) {
  Image<int> img(3, 2, 5);
  EXPECT_EQ(img.size(), 6u);
  img(2, 1) = 9;
  EXPECT_EQ(img.pixels().back(), 9);
  EXPECT_TRUE(img.contains(2, 1));
  EXPECT_FALSE(img.contains(3, 0));
  EXPECT_THROW(Image<int>(-1, 2), std::invalid_argument);
}

TEST(SensorKind, RoundTrip) {
  EXPECT_EQ(toString(SensorKind::kLidarCamera), "lidar_camera");
  EXPECT_EQ(sensorKindFromString("rgbd"), SensorKind::kRgbd);
  EXPECT_FALSE(sensorKindFromString("sonar"));
}

}  // namespace
}  // namespace g2n
