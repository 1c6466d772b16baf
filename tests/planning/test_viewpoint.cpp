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

// The table-and-chair room of PrefersAPointThatSeesTheWholeGroup: from the robot's side only the
// table shows, from above both do.
struct TableAndChair {
  Room r;
  ViewTarget table = box(1, Vec2(4.5, 4.5), Vec2(5.5, 5.5));
  ViewTarget chair = box(2, Vec2(6.3, 4.8), Vec2(6.7, 5.2));
  Vec2 robot{2.0, 5.0};
  TableAndChair() {
    r.block(5.9, 6.0, 3.0, 5.6);
    r.block(4.5, 5.5, 4.5, 5.5);
    r.block(6.3, 6.7, 4.8, 5.2);
  }
};

TEST(RankViewpoints, WeighCoverageTradesAFarGroupViewForTheChairsPriorMass) {
  // A bottle: the table is where it is likely (0.30), the chair hardly (0.03): the near point that
  // sees only the table is worth more per second than driving round the wall to see both.
  // A backpack: the chair carries 0.35, the table 0.08: seeing both pays for the detour.
  TableAndChair s;
  ViewpointConfig c;
  c.weigh_coverage = true;
  auto first = [&](double table_w, double chair_w) {
    ViewTarget t = s.table, ch = s.chair;
    t.weight = table_w;
    ch.weight = chair_w;
    const auto ranked = rankViewpoints(s.r.free_space, s.r.sight, {t, ch}, s.robot, c);
    EXPECT_FALSE(ranked.empty());
    return ranked.empty() ? Viewpoint{} : ranked.front();
  };
  const Viewpoint bottle = first(0.30, 0.03);
  EXPECT_EQ(bottle.sees, std::vector<ObjectId>{1});
  EXPECT_NEAR(bottle.mass, 0.30, 1e-12);
  const Viewpoint backpack = first(0.08, 0.35);
  EXPECT_EQ(backpack.sees, (std::vector<ObjectId>{1, 2}));
  EXPECT_NEAR(backpack.mass, 0.43, 1e-12);
  EXPECT_GT((backpack.xy - s.robot).norm(), (bottle.xy - s.robot).norm());
  // The bottle's choice is the best of all candidates by the stated rule, computed by hand.
  const auto all = rankViewpoints(s.r.free_space, s.r.sight, {s.table, s.chair}, s.robot, c);
  auto rate = [&](const Viewpoint& v, double table_w, double chair_w) {
    double mass = 0.0;
    for (const ObjectId id : v.sees) mass += id == 1 ? table_w : chair_w;
    return mass / (v.score / c.speed_mps + c.look_time_s * static_cast<double>(v.sees.size()));
  };
  for (const auto& v : all) {
    if (!v.sees_anchor) continue;
    EXPECT_LE(rate(v, 0.30, 0.03), rate(bottle, 0.30, 0.03) + 1e-12);
    EXPECT_LE(rate(v, 0.08, 0.35), rate(backpack, 0.08, 0.35) + 1e-12);
  }
}

TEST(RankViewpoints, WeighCoverageKeepsTheOrderOfAOneObjectStop) {
  // One object, or one object in two fragments: the weighed rule ranks as the coverage rule does
  // (every stop without relations is such a stop).
  TableAndChair s;
  ViewTarget half_a = box(1, Vec2(4.5, 4.5), Vec2(5.0, 5.5));
  ViewTarget half_b = box(3, Vec2(5.0, 4.5), Vec2(5.5, 5.5));
  half_b.part_of_anchor = true;
  half_a.weight = half_b.weight = 0.15;
  for (const auto& targets :
       {std::vector<ViewTarget>{s.table}, std::vector<ViewTarget>{half_a, half_b}}) {
    ViewpointConfig plain, weighed;
    weighed.weigh_coverage = true;
    const auto a = rankViewpoints(s.r.free_space, s.r.sight, targets, s.robot, plain);
    const auto b = rankViewpoints(s.r.free_space, s.r.sight, targets, s.robot, weighed);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_FALSE(a.empty());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].xy, b[i].xy) << i;
      EXPECT_EQ(a[i].sees, b[i].sees) << i;
    }
  }
}

TEST(Inspects, WholeFootprintCreditNeedsTheFarCornerInRange) {
  // A 3 m long counter as a further member of a group, its near end 1 m from the eye: by its
  // nearest point it is in the 2.5 m range, by its far corner (about 4 m) not. The anchor, and a
  // fragment of it, are credited by the nearest point either way.
  Room r;
  const Vec2 eye(1.0, 5.0);
  ViewTarget counter = box(4, Vec2(2.0, 4.8), Vec2(5.0, 5.2));
  ViewpointConfig c;
  EXPECT_TRUE(inspects(r.sight, eye, counter, false, c));
  c.member_whole_footprint = true;
  EXPECT_FALSE(inspects(r.sight, eye, counter, false, c));
  EXPECT_TRUE(inspects(r.sight, eye, counter, true, c));
  counter.part_of_anchor = true;
  EXPECT_TRUE(inspects(r.sight, eye, counter, false, c));
  // A chair-sized member whose whole footprint is in range still counts.
  const ViewTarget chair = box(5, Vec2(2.0, 4.8), Vec2(2.4, 5.2));
  EXPECT_TRUE(inspects(r.sight, eye, chair, false, c));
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
  expectBad([](ViewpointConfig& c) { c.speed_mps = 0; }, "speed_mps");
  expectBad([](ViewpointConfig& c) { c.look_time_s = -1; }, "look_time_s");
  expectBad([](ViewpointConfig& c) { c.group_look_fraction = 2; }, "group_look_fraction");
  expectBad([](ViewpointConfig& c) { c.ring_extra_m.clear(); }, "ring_extra_m");
  expectBad([](ViewpointConfig& c) { c.ring_extra_m = {-1.0}; }, "ring_extra_m");
  expectBad([](ViewpointConfig& c) { c.headings = 2; }, "headings");
  expectBad([](ViewpointConfig& c) { c.max_view_m = -1; }, "max_view_m");
  expectBad([](ViewpointConfig& c) { c.member_view_m = -0.5; }, "member_view_m");
  expectBad([](ViewpointConfig& c) { c.travel_weight = -1; }, "travel_weight");
}

}  // namespace
}  // namespace g2n::planning
