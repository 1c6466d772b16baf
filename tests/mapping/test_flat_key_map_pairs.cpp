#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <random>
#include <utility>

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

}  // namespace
}  // namespace g2n
