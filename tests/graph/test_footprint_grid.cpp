// FootprintGrid against a brute-force scan: after random inserts, moves and erasures, a query
// must return every box within reach of it along both x and y (what the graph's near-enough test
// needs), each id once, and only ids that are in the grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

#include "g2n/graph/footprint_grid.hpp"

namespace g2n {
namespace {

Aabb randomBox(std::mt19937& rng) {
  std::uniform_real_distribution<double> at(-30.0, 30.0), size(0.0, 3.0), big(0.0, 14.0);
  std::bernoulli_distribution large(0.05);
  Aabb b;
  b.min = Vec3(at(rng), at(rng), 0.0);
  const double sx = large(rng) ? big(rng) : size(rng), sy = size(rng);
  b.max = b.min + Vec3(sx, sy, 1.0);
  return b;
}

// The per-axis gaps of two footprints are both within reach.
bool withinReach(const Aabb& a, const Aabb& b, double reach) {
  const double dx = std::max({0.0, a.min.x() - b.max.x(), b.min.x() - a.max.x()});
  const double dy = std::max({0.0, a.min.y() - b.max.y(), b.min.y() - a.max.y()});
  return dx <= reach && dy <= reach;
}

TEST(FootprintGrid, QueriesFindEveryBoxWithinReachUnderRandomChanges) {
  for (const double cell : {0.7, 4.0}) {
    std::mt19937 rng(7);
    const double reach = 1.0;
    FootprintGrid grid(cell, reach);
    std::map<ObjectId, Aabb> truth;
    std::uniform_int_distribution<ObjectId> pick(1, 300);
    std::uniform_int_distribution<int> op(0, 9);
    for (int step = 0; step < 4000; ++step) {
      const ObjectId id = pick(rng);
      const int o = op(rng);
      if (o < 6) {
        Aabb b = randomBox(rng);
        // Some boxes exactly reach away from another (the rounding edge of the margin).
        if (o == 5 && !truth.empty()) {
          const Aabb& other = truth.begin()->second;
          const double w = b.max.x() - b.min.x();
          b.min.x() = other.max.x() + reach;
          b.max.x() = b.min.x() + w;
        }
        grid.set(id, b);
        truth[id] = b;
      } else if (o < 8) {
        grid.erase(id);
        truth.erase(id);
      }
      ASSERT_EQ(grid.size(), truth.size());
      if (step % 20 != 0) continue;
      const Aabb q = randomBox(rng);
      std::vector<ObjectId> got;
      grid.candidates(q, got);
      ASSERT_TRUE(std::is_sorted(got.begin(), got.end()));
      ASSERT_EQ(std::adjacent_find(got.begin(), got.end()), got.end()) << "an id twice";
      for (const ObjectId g : got) ASSERT_TRUE(truth.count(g)) << "erased id " << g;
      for (const auto& [tid, b] : truth) {
        if (!withinReach(q, b, reach)) continue;
        ASSERT_TRUE(std::binary_search(got.begin(), got.end(), tid))
            << "step " << step << ": box " << tid << " within reach but not returned";
        ASSERT_EQ(grid.box(tid)->min, b.min);
      }
    }
  }
}

TEST(FootprintGrid, RejectsBadArgumentsAndBoxes) {
  EXPECT_THROW(FootprintGrid(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(FootprintGrid(4.0, -1.0), std::invalid_argument);
  EXPECT_THROW(FootprintGrid(std::nan(""), 1.0), std::invalid_argument);
  FootprintGrid grid(4.0, 1.0);
  Aabb b;
  b.max = Vec3(std::numeric_limits<double>::infinity(), 1.0, 1.0);
  EXPECT_THROW(grid.set(3, b), std::invalid_argument);
  EXPECT_EQ(grid.box(3), nullptr);
  EXPECT_EQ(grid.size(), 0u);
}

}  // namespace
}  // namespace g2n
