#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "g2n/mapping/flat_key_map.hpp"

namespace g2n {
namespace {

// FlatPairMap against std::map on random inserts, increments, finds and erasures over a small key
// space (long probe runs, wrap-around, growth and backward-shift deletion all happen), then
// forEach lists exactly the reference's entries and erasing everything empties the table.
TEST(FlatPairMap, MatchesStdMapUnderRandomInsertFindErase) {
  FlatPairMap<std::uint32_t> table;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::uint32_t> ref;
  std::mt19937_64 rng(11);
  auto randomPair = [&] {
    const VoxelKey a{static_cast<int>(rng() % 16) - 8, static_cast<int>(rng() % 16) - 8,
                     static_cast<int>(rng() % 4)};
    const VoxelKey b{a.x + static_cast<int>(rng() % 2), a.y + static_cast<int>(rng() % 3) - 1,
                     a.z + static_cast<int>(rng() % 3) - 1};
    return std::pair{PackedVoxelKey::pack(a), PackedVoxelKey::pack(b)};
  };
  for (int i = 0; i < 300000; ++i) {
    const auto [a, b] = randomPair();
    switch (rng() % 4) {
      case 0:
        EXPECT_EQ(table.erase(a, b), ref.erase({a, b}) == 1);
        break;
      case 1: {
        const std::uint32_t* v = table.find(a, b);
        const auto it = ref.find({a, b});
        ASSERT_EQ(v != nullptr, it != ref.end());
        if (v != nullptr) {
          EXPECT_EQ(*v, it->second);
        }
        break;
      }
      default: {
        auto [v, inserted] = table.findOrInsert(a, b);
        EXPECT_EQ(inserted, ref.count({a, b}) == 0);
        if (inserted) {
          EXPECT_EQ(*v, 0u);
        }
        *v += 1;
        ref[{a, b}] += 1;
      }
    }
    ASSERT_EQ(table.size(), ref.size());
  }
  std::size_t n = 0;
  table.forEach([&](std::uint64_t a, std::uint64_t b, std::uint32_t v) {
    const auto it = ref.find({a, b});
    ASSERT_NE(it, ref.end());
    EXPECT_EQ(it->second, v);
    ++n;
  });
  EXPECT_EQ(n, ref.size());
  EXPECT_GT(table.memoryBytes(), 0u);
  for (const auto& [k, v] : ref) EXPECT_TRUE(table.erase(k.first, k.second));
  EXPECT_TRUE(table.empty());
  EXPECT_EQ(table.find(randomPair().first, randomPair().second), nullptr);
  table.clear();
  EXPECT_EQ(table.memoryBytes(), 0u);
}

// (a, b) and (b, a) are different keys (the voxel map stores a < b, but the table must not
// confuse them), and the same a with different b too.
TEST(FlatPairMap, KeysAreOrderedPairs) {
  FlatPairMap<std::uint32_t> table;
  *table.findOrInsert(1, 2).first = 7;
  *table.findOrInsert(2, 1).first = 8;
  *table.findOrInsert(1, 3).first = 9;
  EXPECT_EQ(*table.find(1, 2), 7u);
  EXPECT_EQ(*table.find(2, 1), 8u);
  EXPECT_EQ(*table.find(1, 3), 9u);
  EXPECT_EQ(table.find(3, 1), nullptr);
  EXPECT_TRUE(table.erase(1, 2));
  EXPECT_FALSE(table.erase(1, 2));
  EXPECT_EQ(*table.find(2, 1), 8u);
  EXPECT_EQ(table.size(), 2u);
}

// Backward-shift erasure with the pair key, on hand-built collisions: a probe run that wraps
// from the last slot to the first holds three keys of one home, then a key of the next home
// displaced by them; erasing the run's first key must pull each later key back towards its home
// (or a lookup would stop at the hole), and a key sitting at its own home right after a hole must
// stay put (or a lookup from its home would miss it).
TEST(FlatPairMap, EraseKeepsProbeRunsIntact) {
  FlatPairMap<std::uint32_t> table;
  *table.findOrInsert(0, 1).first = 100;  // sizes the table (64 slots, no rehash below)
  const std::size_t n = table.capacity();
  ASSERT_GE(n, 16u);
  const std::size_t last = n - 1;
  ASSERT_FALSE(table.bucketOf(0, 1) >= last - 2 || table.bucketOf(0, 1) <= 4)
      << "the sizing key sits inside the run under test; pick another";
  // Candidate keys (a, a + 1), sorted by home bucket.
  std::map<std::size_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> by_home;
  for (int x = 1; x < 4000; ++x) {
    const std::uint64_t a = PackedVoxelKey::pack(VoxelKey{x, 0, 0});
    by_home[table.bucketOf(a, a + 1)].push_back({a, a + 1});
  }
  ASSERT_GE(by_home[last].size(), 3u);
  ASSERT_GE(by_home[0].size(), 1u);
  ASSERT_GE(by_home[last - 2].size(), 1u);
  ASSERT_GE(by_home[last - 1].size(), 1u);
  const auto k1 = by_home[last][0], k2 = by_home[last][1], k3 = by_home[last][2];
  const auto k4 = by_home[0][0];  // home 0, displaced to slot 2 by k2 and k3
  const auto m1 = by_home[last - 2][0], m2 = by_home[last - 1][0];
  std::uint32_t v = 1;
  for (const auto& k : {k1, k2, k3, k4, m1, m2}) *table.findOrInsert(k.first, k.second).first = v++;
  ASSERT_EQ(table.size(), 7u);
  ASSERT_EQ(table.capacity(), n);
  auto value = [&](const std::pair<std::uint64_t, std::uint64_t>& k) -> std::uint32_t {
    const std::uint32_t* p = table.find(k.first, k.second);
    return p == nullptr ? 0u : *p;
  };
  // Slots: last-2 m1, last-1 m2, last k1, 0 k2, 1 k3, 2 k4. Take m1 out: m2 is at its home and
  // must not move into m1's slot.
  EXPECT_TRUE(table.erase(m1.first, m1.second));
  EXPECT_EQ(value(m2), 6u);
  EXPECT_EQ(value(k1), 1u);
  // Take k1 out: k2, k3 (home last) and k4 (home 0) move back one slot, across the wrap.
  EXPECT_TRUE(table.erase(k1.first, k1.second));
  EXPECT_FALSE(table.erase(k1.first, k1.second));
  EXPECT_EQ(value(k1), 0u);
  EXPECT_EQ(value(k2), 2u);
  EXPECT_EQ(value(k3), 3u);
  EXPECT_EQ(value(k4), 4u);
  EXPECT_EQ(value(m2), 6u);
  // Take the middle of the run out: k4 stays reachable from its home.
  EXPECT_TRUE(table.erase(k3.first, k3.second));
  EXPECT_EQ(value(k2), 2u);
  EXPECT_EQ(value(k4), 4u);
  EXPECT_EQ(value({0, 1}), 100u);
  EXPECT_EQ(table.size(), 4u);
}

}  // namespace
}  // namespace g2n
