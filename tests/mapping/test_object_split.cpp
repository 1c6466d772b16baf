// The segment split's building blocks (object_split.hpp) against simple references on random
// inputs: the row-run adjacency must give exactly the lists a brute-force distance test gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>

#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/object_split.hpp"

namespace g2n {
namespace {

// Every other voxel within Chebyshev distance tol, ascending index (O(n^2)).
void bruteAdjacency(const std::vector<std::uint64_t>& keys, int tol,
                    std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& adj) {
  start.assign(keys.size() + 1, 0);
  adj.clear();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const VoxelKey a = PackedVoxelKey::unpack(keys[i]);
    for (std::size_t j = 0; j < keys.size(); ++j) {
      if (j == i) continue;
      const VoxelKey b = PackedVoxelKey::unpack(keys[j]);
      const int d = std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
      if (d <= tol) adj.push_back(static_cast<std::uint32_t>(j));
    }
    start[i + 1] = static_cast<std::uint32_t>(adj.size());
  }
}

// Up to n distinct keys in a cube of `extent` voxels from `origin`, moved inside the key range.
std::vector<std::uint64_t> randomKeys(std::mt19937& rng, std::size_t n, int extent,
                                      VoxelKey origin) {
  const auto fit = [extent](std::int32_t v) {
    return std::min(v, PackedVoxelKey::kMax - extent + 1);
  };
  origin = VoxelKey{fit(origin.x), fit(origin.y), fit(origin.z)};
  std::uniform_int_distribution<int> c(0, extent - 1);
  std::vector<std::uint64_t> keys;
  for (std::size_t i = 0; i < n; ++i) {
    keys.push_back(PackedVoxelKey::pack(origin.x + c(rng), origin.y + c(rng), origin.z + c(rng)));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

TEST(SplitAdjacency, MatchesBruteForceOnRandomVoxels) {
  std::mt19937 rng(5);
  // Dense and sparse clouds, negative coordinates and the edges of the packed key range (rows
  // at x or y = kMin / kMax have no neighbour rows beyond them).
  const VoxelKey origins[] = {{0, 0, 0},
                              {-37, 12, -5},
                              {PackedVoxelKey::kMin, PackedVoxelKey::kMin, PackedVoxelKey::kMin},
                              {PackedVoxelKey::kMax, PackedVoxelKey::kMax, PackedVoxelKey::kMax},
                              {PackedVoxelKey::kMin, PackedVoxelKey::kMax, 0}};
  for (const VoxelKey& origin : origins) {
    for (const int extent : {6, 12, 25}) {
      for (const int tol : {1, 2, 3}) {
        const auto keys = randomKeys(rng, 600, extent, origin);
        std::vector<std::uint32_t> start, adj, ref_start, ref_adj;
        splitAdjacency(keys, tol, start, adj);
        bruteAdjacency(keys, tol, ref_start, ref_adj);
        EXPECT_EQ(start, ref_start) << "extent " << extent << " tol " << tol;
        EXPECT_EQ(adj, ref_adj) << "extent " << extent << " tol " << tol;
      }
    }
  }
}

TEST(SplitAdjacency, EmptyAndSingleVoxel) {
  std::vector<std::uint32_t> start, adj;
  splitAdjacency({}, 1, start, adj);
  EXPECT_EQ(start, std::vector<std::uint32_t>{0});
  EXPECT_TRUE(adj.empty());
  splitAdjacency({PackedVoxelKey::pack(3, 4, 5)}, 1, start, adj);
  EXPECT_EQ(start, (std::vector<std::uint32_t>{0, 0}));
  EXPECT_TRUE(adj.empty());
}

}  // namespace
}  // namespace g2n
