#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <numeric>
#include <random>

#include "eval/eval_fixtures.hpp"
#include "g2n/eval/assignment.hpp"
#include "g2n/eval/object_metrics.hpp"

namespace g2n::eval {
namespace {

using test::gtObject;
using test::node;

TEST(ErrorStats, MeanMedianMax) {
  const auto odd = ErrorStats::of({0.3, 0.1, 0.2});
  EXPECT_EQ(odd.count, 3u);
  EXPECT_DOUBLE_EQ(odd.mean, 0.2);
  EXPECT_DOUBLE_EQ(odd.median, 0.2);
  EXPECT_DOUBLE_EQ(odd.max, 0.3);
  const auto even = ErrorStats::of({4.0, 1.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(even.median, 2.5);
  EXPECT_EQ(ErrorStats::of({}).count, 0u);
}

TEST(Assignment, PrefersMoreMatchesOverSmallerCost) {
  // Greedy nearest-first would pair row 0 with column 0 (0.3) and leave row 1 alone.
  CostMatrix cost = {{0.3, 0.9}, {0.5, std::nullopt}};
  const auto a = assignMinCost(cost);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0], 1u);
  EXPECT_EQ(a[1], 0u);
}

TEST(Assignment, RectangularAndForbidden) {
  EXPECT_TRUE(assignMinCost({}).empty());
  const auto a = assignMinCost({{std::nullopt, std::nullopt, 0.2}});
  EXPECT_EQ(a[0], 2u);
  const auto b = assignMinCost({{std::nullopt}, {std::nullopt}});
  EXPECT_FALSE(b[0]);
  EXPECT_FALSE(b[1]);
  EXPECT_THROW(assignMinCost({{0.1, 0.2}, {0.1}}), std::invalid_argument);
  EXPECT_THROW(assignMinCost({{-1.0}}), std::invalid_argument);
}

// Property: on random small matrices, the result equals the brute-force optimum of
// (most allowed pairs, then least total cost).
TEST(Assignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t rows = 1 + rng() % 5, cols = 1 + rng() % 5;
    CostMatrix cost(rows, std::vector<std::optional<double>>(cols));
    for (auto& row : cost) {
      for (auto& c : row) {
        if (u(rng) < 0.7) c = u(rng);
      }
    }
    // Brute force over injective maps rows -> cols ∪ {none}.
    std::size_t best_n = 0;
    double best_cost = 0.0;
    std::vector<int> choice(rows, -1);
    std::function<void(std::size_t, std::vector<bool>&, std::size_t, double)> rec =
        [&](std::size_t r, std::vector<bool>& used, std::size_t n, double total) {
          if (r == rows) {
            if (n > best_n || (n == best_n && total < best_cost - 1e-12)) {
              best_n = n;
              best_cost = total;
            }
            return;
          }
          rec(r + 1, used, n, total);
          for (std::size_t c = 0; c < cols; ++c) {
            if (used[c] || !cost[r][c]) continue;
            used[c] = true;
            rec(r + 1, used, n + 1, total + *cost[r][c]);
            used[c] = false;
          }
        };
    std::vector<bool> used(cols, false);
    rec(0, used, 0, 0.0);
    const auto a = assignMinCost(cost);
    std::size_t n = 0;
    double total = 0.0;
    std::vector<bool> seen(cols, false);
    for (std::size_t r = 0; r < rows; ++r) {
      if (!a[r]) continue;
      ASSERT_TRUE(cost[r][*a[r]]) << "forbidden pair chosen";
      ASSERT_FALSE(seen[*a[r]]) << "column used twice";
      seen[*a[r]] = true;
      ++n;
      total += *cost[r][*a[r]];
    }
    EXPECT_EQ(n, best_n) << "trial " << trial;
    EXPECT_NEAR(total, best_cost, 1e-9) << "trial " << trial;
  }
}

TEST(ClassCompatibility, SameAndSimilarClasses) {
  const auto& labels = LabelSpace::psg();
  const auto c = ClassCompatibility::withSimilarClasses(labels);
  const ClassId chair = labels.requireClass("chair");
  EXPECT_TRUE(c.compatible(chair, chair));
  EXPECT_TRUE(c.compatible(chair, labels.requireClass("couch")));
  EXPECT_TRUE(c.compatible(labels.requireClass("couch"), chair));
  EXPECT_FALSE(c.compatible(chair, labels.requireClass("tv")));
  EXPECT_FALSE(ClassCompatibility::strict().compatible(chair, labels.requireClass("couch")));
}

io::GroundTruth threeObjects() {
  io::GroundTruth gt;
  gt.objects = {gtObject(1, "chair", {0, 0, 0.5}), gtObject(2, "dining table", {2, 0, 0.4}),
                gtObject(3, "tv", {2, 0, 1.0}),
                // small and a surface: never evaluated in the default selection
                gtObject(4, "cup", {2, 0.2, 0.8}, false),
                gtObject(5, "floor-wood", {1, 0, 0}, false)};
  return gt;
}

ObjectMatchConfig gate1() {
  ObjectMatchConfig c;
  c.gate_m = 1.0;
  return c;
}

TEST(ObjectMetrics, PerfectGraphHasKnownError) {
  SceneGraph g;
  g.upsertObject(node(10, "chair", {0.3, 0, 0.5}));
  g.upsertObject(node(11, "dining table", {2, 0.4, 0.4}));
  g.upsertObject(node(12, "tv", {2, 0, 1.1}));
  const auto m = evaluateObjects(threeObjects(), g, gate1(), std::nullopt);
  EXPECT_EQ(m.gt_objects, 3u);
  EXPECT_EQ(m.estimated, 3u);
  EXPECT_EQ(m.matched, 3u);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
  EXPECT_DOUBLE_EQ(m.recall, 1.0);
  EXPECT_NEAR(m.centroid_error.mean, (0.3 + 0.4 + 0.1) / 3.0, 1e-12);
  EXPECT_NEAR(m.centroid_error.median, 0.3, 1e-12);
  EXPECT_EQ(m.estimateOf(2), 11u);
  EXPECT_EQ(m.gtOf(12), 3u);
  EXPECT_EQ(m.per_class.at("tv").gt_matched, 1u);
  EXPECT_NEAR(m.per_class.at("tv").error.mean, 0.1, 1e-12);
}

TEST(ObjectMetrics, MissedObjectLowersRecall) {
  SceneGraph g;
  g.upsertObject(node(10, "chair", {0, 0, 0.5}));
  g.upsertObject(node(11, "dining table", {2, 0, 0.4}));
  const auto m = evaluateObjects(threeObjects(), g, gate1(), std::nullopt);
  EXPECT_EQ(m.matched, 2u);
  EXPECT_NEAR(m.recall, 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
  EXPECT_FALSE(m.estimateOf(3));
}

TEST(ObjectMetrics, DuplicateObjectLowersPrecisionOnly) {
  SceneGraph g;
  g.upsertObject(node(10, "chair", {0.1, 0, 0.5}));
  g.upsertObject(node(13, "chair", {-0.4, 0, 0.5}));  // second estimate of the same chair
  g.upsertObject(node(11, "dining table", {2, 0, 0.4}));
  g.upsertObject(node(12, "tv", {2, 0, 1.0}));
  const auto m = evaluateObjects(threeObjects(), g, gate1(), std::nullopt);
  EXPECT_EQ(m.matched, 3u);
  EXPECT_DOUBLE_EQ(m.recall, 1.0);
  EXPECT_NEAR(m.precision, 3.0 / 4.0, 1e-12);
  EXPECT_EQ(m.estimateOf(1), 10u);  // the nearer one
  EXPECT_EQ(m.per_class.at("chair").estimated, 2u);
  EXPECT_EQ(m.per_class.at("chair").estimated_matched, 1u);
}

TEST(ObjectMetrics, GateAndClassCompatibility) {
  SceneGraph g;
  g.upsertObject(node(10, "couch", {0.2, 0, 0.5}));         // similar class: matched
  g.upsertObject(node(11, "dining table", {3.5, 0, 0.4}));  // 1.5 m off: outside the gate
  g.upsertObject(node(12, "bed", {2, 0, 1.0}));             // wrong class for the tv
  const auto m = evaluateObjects(threeObjects(), g, gate1(), std::nullopt);
  EXPECT_EQ(m.matched, 1u);
  EXPECT_EQ(m.estimateOf(1), 10u);
  EXPECT_DOUBLE_EQ(m.class_accuracy, 0.0);
  auto strict = gate1();
  strict.similar_classes = false;
  EXPECT_EQ(evaluateObjects(threeObjects(), g, strict, std::nullopt).matched, 0u);
  auto wide = gate1();
  wide.gate_m = 2.0;
  EXPECT_EQ(evaluateObjects(threeObjects(), g, wide, std::nullopt).matched, 2u);
}

TEST(ObjectMetrics, SelectionAllAddsSmallThingsButNeverSurfaces) {
  SceneGraph g;
  g.upsertObject(node(20, "cup", {2, 0.25, 0.8}));
  g.upsertObject(node(21, "floor-wood", {1, 0, 0}));
  auto all = gate1();
  all.selection = ObjectSelection::kAll;
  const auto m = evaluateObjects(threeObjects(), g, all, std::nullopt);
  EXPECT_EQ(m.gt_objects, 4u);  // chair, table, tv, cup
  EXPECT_EQ(m.estimated, 1u);   // the floor does not count
  EXPECT_EQ(m.estimateOf(4), 20u);
  const auto large = evaluateObjects(threeObjects(), g, gate1(), std::nullopt);
  EXPECT_EQ(large.estimated, 0u);
}

TEST(ObjectMetrics, OutOfViewObjectsLeaveRecallButMayStillMatch) {
  SceneGraph g;
  g.upsertObject(node(10, "chair", {0, 0, 0.5}));
  g.upsertObject(node(12, "tv", {2, 0, 1.0}));
  const std::set<std::uint64_t> in_view = {1, 2};
  const auto m = evaluateObjects(threeObjects(), g, gate1(), in_view);
  EXPECT_EQ(m.gt_objects, 2u);
  EXPECT_EQ(m.gt_out_of_view, 1u);
  EXPECT_EQ(m.matched, 2u);          // the tv still matches (not a false positive)
  EXPECT_EQ(m.matched_in_view, 1u);  // but only the chair counts for recall
  EXPECT_DOUBLE_EQ(m.recall, 0.5);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
}

TEST(Visibility, FrustumRangeAndMinViews) {
  io::GroundTruth gt;
  gt.objects = {gtObject(1, "chair", {0, 0, 3}), gtObject(2, "chair", {0, 0, -3}),
                gtObject(3, "chair", {0, 0, 20}), gtObject(4, "chair", {30, 0, 3})};
  gt.poses.push_back({0, 0.0, Isometry3::Identity()});  // camera at the origin looking along +z
  SensorRig rig;                                        // RGB-D, max depth 10 m
  VisibilityConfig one;
  one.min_views = 1;
  EXPECT_EQ(objectsInView(gt, rig, one), (std::set<std::uint64_t>{1}));
  VisibilityConfig two;
  two.min_views = 2;
  EXPECT_TRUE(objectsInView(gt, rig, two).empty());
  one.max_range_m = 25.0;
  EXPECT_EQ(objectsInView(gt, rig, one), (std::set<std::uint64_t>{1, 3}));
  VisibilityConfig bad;
  bad.min_views = 0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Visibility, LidarRigUsesTheCameraExtrinsics) {
  io::GroundTruth gt;
  gt.objects = {gtObject(1, "car", {3, 0, 0})};
  // LiDAR at the origin (x forward); the camera looks along the LiDAR's +x.
  SensorRig rig;
  rig.kind = SensorKind::kLidarCamera;
  rig.lidar_max_range_m = 40.0;
  Isometry3 T_camera_lidar = Isometry3::Identity();
  T_camera_lidar.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;  // x_L -> z_C
  rig.T_camera_lidar = T_camera_lidar;
  gt.poses.push_back({0, 0.0, Isometry3::Identity()});
  VisibilityConfig one;
  one.min_views = 1;
  EXPECT_EQ(objectsInView(gt, rig, one).size(), 1u);
  gt.objects[0].centroid = {-3, 0, 0};
  EXPECT_TRUE(objectsInView(gt, rig, one).empty());
}

}  // namespace
}  // namespace g2n::eval
