#include <gtest/gtest.h>

#include <cmath>

#include "g2n/planning/nav_grid.hpp"

namespace {

using namespace g2n;
using namespace g2n::planning;

// 10 m x 6 m at 0.1 m with a wall at x = 5 m that has a gap at y in [4.5, 5.5).
NavGrid wallGrid() {
  NavGrid g(Vec2(0, 0), 0.1, 100, 60);
  for (int y = 0; y < 60; ++y) {
    if (y >= 45 && y < 55) continue;
    for (int x = 49; x <= 51; ++x) g.setBlocked(x, y, true);
  }
  return g;
}

TEST(NavGrid, StraightLineInOpenSpace) {
  NavGrid g(Vec2(0, 0), 0.1, 50, 50);
  const auto p = planGridPath(g, Vec2(0.55, 0.55), Vec2(4.05, 3.05));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->waypoints.size(), 2u);  // smoothed to one segment
  EXPECT_NEAR(p->length_m, std::hypot(3.5, 2.5), 1e-9);
}

TEST(NavGrid, GoesThroughTheDoorGap) {
  const NavGrid g = wallGrid();
  const auto p = planGridPath(g, Vec2(1.05, 1.05), Vec2(9.05, 1.05));
  ASSERT_TRUE(p);
  EXPECT_GT(p->length_m, 8.0 + 2.0);  // must detour up to the gap at y ≈ 5
  bool through_gap = false;
  for (std::size_t i = 1; i < p->waypoints.size(); ++i) {
    EXPECT_TRUE(g.lineFree(p->waypoints[i - 1], p->waypoints[i]));
    through_gap = through_gap || p->waypoints[i].y() > 4.4;
  }
  EXPECT_TRUE(through_gap);
  // Optimal is about two straight legs of sqrt(4^2+3.5^2); A* on 8-connected cells + smoothing
  // stays within a few percent.
  EXPECT_LT(p->length_m, 2 * std::hypot(4.0, 3.9) * 1.05);
}

TEST(NavGrid, UnreachableAndBlockedEnds) {
  NavGrid g = wallGrid();
  for (int y = 45; y < 55; ++y) g.setBlocked(50, y, true);  // close the gap
  EXPECT_FALSE(planGridPath(g, Vec2(1, 1), Vec2(9, 1)));
  // A goal inside an obstacle snaps to the nearest free cell.
  const NavGrid open = wallGrid();
  const auto p = planGridPath(open, Vec2(1, 1), Vec2(5.0, 1.0), 0.5);
  ASSERT_TRUE(p);
  EXPECT_LT(std::abs(p->waypoints.back().x() - 5.0), 0.3);
  EXPECT_FALSE(planGridPath(open, Vec2(-50, -50), Vec2(1, 1), 1.0));
}

TEST(NavGrid, NearestFreeAndBadConstruction) {
  NavGrid g(Vec2(0, 0), 0.5, 4, 4);
  g.setBlocked(1, 1, true);
  const auto f = g.nearestFree(Vec2(0.75, 0.75), 1.0);
  ASSERT_TRUE(f);
  EXPECT_TRUE(g.freeAt(*f));
  EXPECT_THROW(NavGrid(Vec2(0, 0), 0.0, 4, 4), std::invalid_argument);
  EXPECT_THROW(NavGrid(Vec2(0, 0), 0.1, 0, 4), std::invalid_argument);
  EXPECT_THROW(g.setBlocked(4, 0, true), std::out_of_range);
  EXPECT_FALSE(g.freeAt(Vec2(std::nan(""), 0)));
}

TEST(MotionModel, TimesForTurnsMovesAndLookAround) {
  MotionModel m;  // 0.5 m/s, 45 deg/s
  EXPECT_DOUBLE_EQ(m.lookAroundTime(), 8.0);
  EXPECT_NEAR(m.turnTime(M_PI / 2), 2.0, 1e-12);
  EXPECT_NEAR(m.turnTime(-3 * M_PI / 2), 2.0, 1e-12);  // wrapped: the short way
  double yaw = 0;
  // East 1 m (no turn), then north 1 m (90° turn).
  const double t = m.pathTime({Vec2(0, 0), Vec2(1, 0), Vec2(1, 1)}, 0.0, &yaw);
  EXPECT_NEAR(t, 2.0 + 2.0 + 2.0, 1e-9);
  EXPECT_NEAR(yaw, M_PI / 2, 1e-12);
  m.speed_mps = -1;
  EXPECT_THROW(m.validate(), std::invalid_argument);
}

}  // namespace
