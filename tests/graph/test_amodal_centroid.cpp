// Amodal centroids: synthetic visible surfaces of boxes seen from known sensor positions.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "g2n/graph/amodal_centroid.hpp"
#include "g2n/graph/graph_builder.hpp"
#include "graph/voxel_objects.hpp"

namespace g2n {
namespace {

ClassSizePrior carPrior() { return ClassSizeTable::defaults().find("car").value(); }

// A box footprint (centre, yaw, length along its x axis, width) of height h on the ground.
struct Box {
  Vec2 centre;
  double yaw = 0.0;
  double length = 3.88, width = 1.63, height = 1.53;
  Vec2 axis(int i) const {
    return i == 0 ? Vec2(std::cos(yaw), std::sin(yaw)) : Vec2(-std::sin(yaw), std::cos(yaw));
  }
  double half(int i) const { return 0.5 * (i == 0 ? length : width); }
};

// Points on the vertical faces of the box that face `sensor` (a 4 cm grid, z 0.3 m up to the
// roof), as a LiDAR or depth camera sees them: a face is seen when its outward normal points
// towards the sensor by more than `min_cos`.
std::vector<Vec3> visibleFaces(const Box& b, const Vec2& sensor, double min_cos = 0.05) {
  std::vector<Vec3> out;
  for (int i = 0; i < 2; ++i) {
    for (const double side : {-1.0, 1.0}) {
      const Vec2 normal = side * b.axis(i);
      const Vec2 face_centre = b.centre + normal * b.half(i);
      if (normal.dot((sensor - face_centre).normalized()) < min_cos) continue;
      const Vec2 along = b.axis(1 - i);
      const double half_len = b.half(1 - i);
      for (double t = -half_len; t <= half_len + 1e-9; t += 0.04) {
        for (double z = 0.3; z <= b.height + 1e-9; z += 0.04) {
          const Vec2 p = face_centre + along * t;
          out.emplace_back(p.x(), p.y(), z);
        }
      }
    }
  }
  return out;
}

// The builder's base: the centre of the points' axis-aligned box.
Vec3 boxCentre(const std::vector<Vec3>& pts) {
  Vec3 lo = pts.front(), hi = lo;
  for (const auto& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return 0.5 * (lo + hi);
}

double horizontalError(const Vec3& estimate, const Box& b) {
  return (estimate.head<2>() - b.centre).norm();
}

TEST(AmodalCentroid, OneFaceSeenShiftsByHalfTheMissingDepth) {
  const ClassSizePrior car = carPrior();
  // Rear view: the car points away from the sensor along +x; only its 1.63 m rear face is seen.
  const Box rear{Vec2(12.0, 0.0), 0.0};
  const std::vector<Vec3> sensors = {Vec3(0, 0, 1.7), Vec3(1, 0.2, 1.7)};
  const auto pts = visibleFaces(rear, Vec2(0, 0));
  const Vec3 base = boxCentre(pts);
  const auto a = estimateAmodalCentroid(base, pts, sensors, &car, {});
  EXPECT_EQ(a.outcome, AmodalOutcome::kCompleted);
  EXPECT_NEAR(a.observed_extent_m.minCoeff(), 0.0, 1e-6);  // a face has no depth
  // Missing depth = the whole length: the centre moves back by half of it, away from the sensor.
  EXPECT_NEAR(a.shift_W.x(), 0.5 * car.length_m, 0.02);
  EXPECT_NEAR(a.shift_W.y(), 0.0, 0.02);
  EXPECT_DOUBLE_EQ(a.shift_W.z(), 0.0);
  EXPECT_LT(horizontalError(a.centroid_W, rear), 0.03);
  EXPECT_GT(horizontalError(base, rear), 1.9);

  // Side view: the long side faces the sensor; the missing depth is the width.
  const Box side{Vec2(0.0, 9.0), 0.0};
  const auto side_pts = visibleFaces(side, Vec2(0, 0));
  const auto s = estimateAmodalCentroid(boxCentre(side_pts), side_pts, sensors, &car, {});
  EXPECT_EQ(s.outcome, AmodalOutcome::kCompleted);
  EXPECT_NEAR(s.shift_W.y(), 0.5 * car.width_m, 0.02);
  EXPECT_NEAR(s.shift_W.x(), 0.0, 0.02);
  EXPECT_LT(horizontalError(s.centroid_W, side), 0.03);
}

TEST(AmodalCentroid, LShapeSeenFromACornerMovesLittle) {
  const ClassSizePrior car = carPrior();
  const std::vector<Vec3> sensors = {Vec3(0, 0, 1.7)};
  // Axis-aligned car ahead and to the left: rear and right side are both seen, whole.
  const Box corner{Vec2(10.0, 5.0), 0.0};
  const auto pts = visibleFaces(corner, Vec2(0, 0));
  const Vec3 base = boxCentre(pts);
  const auto a = estimateAmodalCentroid(base, pts, sensors, &car, {});
  EXPECT_EQ(a.outcome, AmodalOutcome::kCompleted);
  EXPECT_LT(a.shift_W.norm(), 0.05);
  EXPECT_LT(horizontalError(a.centroid_W, corner), 0.05);

  // Rotated 30 degrees (bearing 53 degrees: rear and right side both seen): the L's axis-aligned
  // box centre is off, the fitted footprint is not.
  const Box turned{Vec2(6.0, 8.0), 30.0 * std::numbers::pi / 180.0};
  const auto tp = visibleFaces(turned, Vec2(0, 0));
  const auto t = estimateAmodalCentroid(boxCentre(tp), tp, sensors, &car, {});
  EXPECT_EQ(t.outcome, AmodalOutcome::kCompleted);
  EXPECT_NEAR(t.observed_extent_m.maxCoeff(), car.length_m, 0.15);
  EXPECT_NEAR(t.observed_extent_m.minCoeff(), car.width_m, 0.15);  // ends trimmed
  EXPECT_LT(horizontalError(t.centroid_W, turned), 0.08);
  EXPECT_GT(horizontalError(boxCentre(tp), turned), 0.3);
}

TEST(AmodalCentroid, NoPriorNoViewsOrSeveralSidesKeepTheBase) {
  const ClassSizePrior car = carPrior();
  const Box rear{Vec2(12.0, 0.0), 0.0};
  const auto pts = visibleFaces(rear, Vec2(0, 0));
  const Vec3 base = boxCentre(pts);
  const std::vector<Vec3> one = {Vec3(0, 0, 1.7)};

  const auto none = estimateAmodalCentroid(base, pts, one, nullptr, {});
  EXPECT_EQ(none.outcome, AmodalOutcome::kNoPrior);
  EXPECT_EQ(none.centroid_W, base);
  EXPECT_EQ(none.shift_W, Vec3::Zero());

  const auto no_views = estimateAmodalCentroid(base, pts, {}, &car, {});
  EXPECT_EQ(no_views.outcome, AmodalOutcome::kNoViews);
  EXPECT_EQ(no_views.centroid_W, base);

  const std::vector<Vec3> few(pts.begin(), pts.begin() + 4);
  EXPECT_EQ(estimateAmodalCentroid(base, few, one, &car, {}).outcome, AmodalOutcome::kTooFewPoints);

  // Driven around: seen from four sides, every face is observed.
  const std::vector<Vec3> around = {Vec3(0, 0, 1.7), Vec3(24, 0, 1.7), Vec3(12, 10, 1.7),
                                    Vec3(12, -10, 1.7)};
  std::vector<Vec3> all;
  for (const auto& s : around) {
    const auto f = visibleFaces(rear, s.head<2>());
    all.insert(all.end(), f.begin(), f.end());
  }
  const auto sides = estimateAmodalCentroid(boxCentre(all), all, around, &car, {});
  EXPECT_EQ(sides.outcome, AmodalOutcome::kSeenFromSeveralSides);
  EXPECT_LT(sides.view_concentration, 0.7);
  EXPECT_EQ(sides.centroid_W, boxCentre(all));
  EXPECT_LT(horizontalError(sides.centroid_W, rear), 0.03);
}

TEST(AmodalCentroid, OversizeClusterIsNotCompleted) {
  const ClassSizePrior car = carPrior();
  // Two cars parked nose to tail merged into one 8 m "car": completion would be a guess.
  const Box merged{Vec2(0.0, 9.0), 0.0, 8.2, 1.63, 1.53};
  const auto pts = visibleFaces(merged, Vec2(0, 0));
  const auto a =
      estimateAmodalCentroid(boxCentre(pts), pts, std::vector<Vec3>{Vec3::Zero()}, &car, {});
  EXPECT_EQ(a.outcome, AmodalOutcome::kOversize);
  EXPECT_EQ(a.centroid_W, boxCentre(pts));
}

// Property: boxes of the prior's size at random poses and bearings come out within a few cm of
// their centres, and no shift is ever larger than half the prior along the footprint axes.
TEST(AmodalCentroid, RandomPosesRecoverTheCentreAndNeverExceedThePrior) {
  const ClassSizePrior car = carPrior();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> yaw(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> range(6.0, 30.0);
  int completed = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const double bearing = yaw(rng), r = range(rng);
    const Box b{Vec2(r * std::cos(bearing), r * std::sin(bearing)), yaw(rng)};
    const auto pts = visibleFaces(b, Vec2(0, 0), 0.15);
    const Vec3 base = boxCentre(pts);
    const auto a = estimateAmodalCentroid(base, pts, std::vector<Vec3>{Vec3(0, 0, 1.7)}, &car, {});
    ASSERT_EQ(a.outcome, AmodalOutcome::kCompleted) << "trial " << trial;
    ++completed;
    // Never beyond the prior: the completed centre is within half the car of the observed box.
    EXPECT_LE(a.shift_W.norm(), 0.5 * std::hypot(car.length_m, car.width_m) + 1e-9) << trial;
    EXPECT_LT(horizontalError(a.centroid_W, b), 0.15)
        << "trial " << trial << " yaw " << b.yaw << " bearing " << bearing;
    EXPECT_LT(horizontalError(a.centroid_W, b), horizontalError(base, b) + 0.05) << trial;
  }
  EXPECT_EQ(completed, 60);
}

TEST(AmodalCentroid, BadConfigNamesTheField) {
  auto expectField = [](AmodalCentroidConfig c, const std::string& field) {
    try {
      c.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  AmodalCentroidConfig c;
  c.min_view_concentration = 1.5;
  expectField(c, "min_view_concentration");
  c = {};
  c.min_axis_alignment = -0.1;
  expectField(c, "min_axis_alignment");
  c = {};
  c.max_oversize_ratio = 0.9;
  expectField(c, "max_oversize_ratio");
  c = {};
  c.min_points = 0;
  expectField(c, "min_points");
  c = {};
  c.yaw_step_deg = 0.0;
  expectField(c, "yaw_step_deg");
  c = {};
  c.extent_trim_fraction = 0.3;
  expectField(c, "extent_trim_fraction");
  // Through the builder's config, too.
  GraphBuilderConfig g;
  g.amodal.yaw_step_deg = 90.0;
  try {
    GraphBuilder b(g, LabelSpace::psg());
    ADD_FAILURE() << "builder accepted yaw_step_deg 90";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("yaw_step_deg"), std::string::npos) << e.what();
  }
}

TEST(AmodalCentroid, VoxelCentresReadTheVoxelSizeOffTheHull) {
  const auto o = test::objectOfVoxels(1, 0, test::voxelBlock({10, -4, 2}, 3, 2, 1));
  const auto c = voxelCentres(o);
  ASSERT_EQ(c.size(), 6u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& k = o.voxels[i];
    const Vec3 expected = (Vec3(k.x, k.y, k.z) + Vec3::Constant(0.5)) * test::kTestVoxel;
    EXPECT_LT((c[i] - expected).norm(), 1e-12);
  }
  EXPECT_TRUE(voxelCentres(Object3D{}).empty());
}

// The builder's hook: a car seen from behind in three keyframes. Off: the node centroid is the
// box centre of the rear shell; on: it moves back by about half the car's length.
using VoxelIndex = test::VoxelObjectIndex;

TEST(AmodalCentroid, GraphBuilderOptionMovesOnlyPriorClassNodes) {
  const auto& labels = LabelSpace::psg();
  const ClassId car = labels.requireClass("car");
  const ClassId bench = labels.requireClass("bench");
  constexpr double kVoxel = test::kTestVoxel;
  // Car rear shell: x = 10.00..10.10 m (2 voxels deep), y = -0.8..0.8 m, z = 0.3..1.5 m.
  const auto car_voxels = test::voxelBlock({200, -16, 6}, 2, 32, 24);
  // A bench (no size prior) seen from the same side: x 6.0..6.1, y 3..4.5.
  const auto bench_voxels = test::voxelBlock({120, 60, 0}, 2, 30, 10);
  VoxelIndex index(kVoxel);
  index.add(test::objectOfVoxels(1, car, car_voxels));
  index.add(test::objectOfVoxels(2, bench, bench_voxels));

  auto run = [&](bool amodal) {
    GraphBuilderConfig cfg;
    cfg.amodal_centroids = amodal;
    GraphBuilder b(cfg, labels);
    for (KeyframeId k = 1; k <= 3; ++k) {
      const Isometry3 T_world_sensor(Eigen::Translation3d(0.5 * static_cast<double>(k), 0, 1.7));
      PanopticGraph2D psg;
      psg.segments.push_back(Segment{1, car, 0.9f, true});
      psg.segments.push_back(Segment{2, bench, 0.9f, true});
      LabeledCloud cloud;
      for (const auto& [id, seg, cls] : {std::tuple{ObjectId{1}, SegmentId{1}, car},
                                         std::tuple{ObjectId{2}, SegmentId{2}, bench}}) {
        for (const auto& p_W : voxelCentres(index.objects().at(id))) {
          cloud.points.push_back({(T_world_sensor.inverse() * p_W).cast<float>(), seg, cls, 0.9f});
        }
      }
      b.addKeyframe(b.makeRecord(k, 0.1 * static_cast<double>(k), T_world_sensor, cloud, psg),
                    index, k == 1 ? std::vector<ObjectId>{1, 2} : std::vector<ObjectId>{}, {}, {});
    }
    b.finalize(index);
    return b.graph();
  };
  const SceneGraph off = run(false), on = run(true);
  ASSERT_EQ(off.objects().size(), 2u);
  ASSERT_EQ(on.objects().size(), 2u);
  const Vec3 box_centre = index.objects().at(1).aabb.center();
  EXPECT_LT((off.objects().at(1).centroid - box_centre).norm(), 1e-9);
  const Vec3 shift = on.objects().at(1).centroid - off.objects().at(1).centroid;
  // Observed depth: voxel centres 10.025 and 10.075 (0.05 m); missing 3.83 m, half of it behind.
  EXPECT_NEAR(shift.x(), 0.5 * (carPrior().length_m - 0.05), 0.03);
  EXPECT_NEAR(shift.y(), 0.0, 0.03);
  EXPECT_DOUBLE_EQ(shift.z(), 0.0);
  // The box stays the observed box; the bench has no prior and does not move.
  EXPECT_EQ(on.objects().at(1).aabb.min, off.objects().at(1).aabb.min);
  EXPECT_EQ(on.objects().at(1).aabb.max, off.objects().at(1).aabb.max);
  EXPECT_EQ(on.objects().at(2).centroid, off.objects().at(2).centroid);
}

TEST(AmodalCentroid, GraphBuilderRejectsPriorsForUnknownClasses) {
  auto table = std::make_shared<ClassSizeTable>();
  table->set("hovercraft", ClassSizePrior{5.0, 2.5, 1.5, "made up for the test"});
  GraphBuilderConfig cfg;
  cfg.amodal_centroids = true;
  cfg.class_sizes = table;
  try {
    GraphBuilder b(cfg, LabelSpace::psg());
    ADD_FAILURE() << "accepted a prior for a class the label space does not have";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hovercraft"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("class_sizes"), std::string::npos) << e.what();
  }
  cfg.amodal_centroids = false;  // the table is only read when the option is on
  EXPECT_NO_THROW(GraphBuilder(cfg, LabelSpace::psg()));
}

}  // namespace
}  // namespace g2n
