#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "g2n/planning/viewpoint.hpp"
#include "support/test_support.hpp"

namespace g2n::planning {
namespace {

ViewTarget box(ObjectId id, Vec2 min, Vec2 max) {
  ViewTarget t;
  t.id = id;
  t.min = min;
  t.max = max;
  return t;
}

// 10 m × 10 m at 0.1 m; `wall` cells (x in [x0, x1], y in [y0, y1]) block sight and motion.
struct Room {
  NavGrid free_space{Vec2::Zero(), 0.1, 100, 100};
  NavGrid sight{Vec2::Zero(), 0.1, 100, 100};
  void block(double x0, double x1, double y0, double y1) {
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < 100; ++x) {
        const Vec2 c = sight.centerOf(x, y);
        if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) {
          sight.setBlocked(x, y, true);
          free_space.setBlocked(x, y, true);
        }
      }
  }
};

TEST(SeesFootprint, ClearLineInRange) {
  Room r;
  const ViewTarget t = box(1, Vec2(5, 5), Vec2(5.4, 5.4));
  EXPECT_TRUE(seesFootprint(r.sight, Vec2(3, 5.2), t, 2.5));
  EXPECT_FALSE(seesFootprint(r.sight, Vec2(1, 5.2), t, 2.5));  // 4 m from the footprint
}

TEST(SeesFootprint, WallBlocksButOwnCellsDoNot) {
  Room r;
  r.block(4.0, 4.2, 3.0, 7.0);
  const ViewTarget t = box(1, Vec2(5, 5), Vec2(5.4, 5.4));
  EXPECT_FALSE(seesFootprint(r.sight, Vec2(3, 5.2), t, 2.5));
  // The object's own (obstacle) cells never hide it.
  Room own;
  own.block(5.0, 5.4, 5.0, 5.4);
  EXPECT_TRUE(seesFootprint(own.sight, Vec2(3, 5.2), t, 2.5));
}

TEST(RankViewpoints, PrefersAPointThatSeesTheWholeGroup) {
  // A table with a chair to its right behind a short wall: from the robot's side (left) only the
  // table shows; from above both do.
  Room r;
  r.block(5.9, 6.0, 3.0, 5.6);
  const ViewTarget table = box(1, Vec2(4.5, 4.5), Vec2(5.5, 5.5));
  const ViewTarget chair = box(2, Vec2(6.3, 4.8), Vec2(6.7, 5.2));
  r.block(4.5, 5.5, 4.5, 5.5);
  r.block(6.3, 6.7, 4.8, 5.2);
  const Vec2 robot(2.0, 5.0);
  ViewpointConfig c;
  const auto ranked = rankViewpoints(r.free_space, r.sight, {table, chair}, robot, c);
  ASSERT_FALSE(ranked.empty());
  const Viewpoint& best = ranked.front();
  ASSERT_EQ(best.sees.size(), 2u);
  EXPECT_TRUE(best.sees_anchor);
  EXPECT_TRUE(seesFootprint(r.sight, best.xy, chair, c.max_view_m));
  // The nearest candidate to the robot does not see the chair, and is ranked lower.
  const Viewpoint* nearest = &ranked.front();
  for (const auto& v : ranked)
    if ((v.xy - robot).norm() < (nearest->xy - robot).norm()) nearest = &v;
  EXPECT_EQ(std::count(nearest->sees.begin(), nearest->sees.end(), ObjectId{2}), 0);
  EXPECT_GT((best.xy - robot).norm(), (nearest->xy - robot).norm());
}

TEST(RankViewpoints, MemberRangeLimitsWhatAGroupStopSees) {
  // A table and a chair 2.4 m apart in an open room: with the default ranges some standing point
  // sees both; with members counted only within 0.3 m of the eye none does (every candidate
  // stands at least 0.8 m off the footprints), and the anchor is still seen.
  Room r;
  const ViewTarget table = box(1, Vec2(4.5, 4.5), Vec2(5.5, 5.5));
  const ViewTarget chair = box(2, Vec2(7.9, 4.8), Vec2(8.3, 5.2));
  ViewpointConfig c;
  const auto wide = rankViewpoints(r.free_space, r.sight, {table, chair}, Vec2(2, 5), c);
  ASSERT_FALSE(wide.empty());
  EXPECT_EQ(wide.front().sees.size(), 2u);
  c.member_view_m = 0.3;
  EXPECT_DOUBLE_EQ(c.memberViewRange(), 0.3);
  const auto narrow = rankViewpoints(r.free_space, r.sight, {table, chair}, Vec2(2, 5), c);
  ASSERT_EQ(narrow.size(), wide.size());
  for (const auto& v : narrow) {
    EXPECT_LE(v.sees.size(), 1u);
    if (v.sees_anchor) {
      EXPECT_EQ(v.sees.front(), ObjectId{1});
    }
  }
  EXPECT_TRUE(narrow.front().sees_anchor);
  EXPECT_DOUBLE_EQ(ViewpointConfig{}.memberViewRange(), ViewpointConfig{}.max_view_m);
}

TEST(RankViewpoints, SingleObjectTakesTheNearestFreeRingPoint) {
  Room r;
  const ViewTarget t = box(7, Vec2(5, 5), Vec2(6, 6));
  const Vec2 robot(1.0, 5.5);
  const auto ranked = rankViewpoints(r.free_space, r.sight, {t}, robot, ViewpointConfig{});
  ASSERT_FALSE(ranked.empty());
  EXPECT_EQ(ranked.front().sees, std::vector<ObjectId>{7});
  // On the first ring (a closer look beats a shorter drive), on the robot's side.
  EXPECT_LT(ranked.front().xy.x(), 5.0);
  EXPECT_NEAR((ranked.front().xy - t.center()).norm(), t.radius() + 0.8, 1e-9);
}

TEST(RankViewpoints, BlockedCandidatesAreDroppedAndEmptyInputGivesNothing) {
  Room r;
  r.block(0, 10, 0, 10);  // no free cell anywhere
  const ViewTarget t = box(1, Vec2(5, 5), Vec2(5.4, 5.4));
  EXPECT_TRUE(rankViewpoints(r.free_space, r.sight, {t}, Vec2(1, 1), ViewpointConfig{}).empty());
  Room open;
  EXPECT_TRUE(
      rankViewpoints(open.free_space, open.sight, {}, Vec2(1, 1), ViewpointConfig{}).empty());
}

TEST(ViewpointConfig, RejectsBadFields) {
  auto expectBad = [](auto edit, const std::string& field) {
    test::expectInvalidField<ViewpointConfig>(edit, field);
  };
  expectBad([](ViewpointConfig& c) { c.standoff_m = 0; }, "standoff_m");
  expectBad([](ViewpointConfig& c) { c.ring_extra_m.clear(); }, "ring_extra_m");
  expectBad([](ViewpointConfig& c) { c.ring_extra_m = {-1.0}; }, "ring_extra_m");
  expectBad([](ViewpointConfig& c) { c.headings = 2; }, "headings");
  expectBad([](ViewpointConfig& c) { c.max_view_m = -1; }, "max_view_m");
  expectBad([](ViewpointConfig& c) { c.member_view_m = -0.5; }, "member_view_m");
  expectBad([](ViewpointConfig& c) { c.travel_weight = -1; }, "travel_weight");
}

}  // namespace
}  // namespace g2n::planning
