#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>

#include "g2n/graph/object_box.hpp"
#include "graph/voxel_objects.hpp"

namespace g2n {
namespace {

constexpr double kVoxel = test::kTestVoxel;
using test::voxelBlock;

Object3D objectOf(std::vector<VoxelKey> voxels) {
  return test::objectOfVoxels(1, kNoClass, std::move(voxels));
}

void expectBox(const Aabb& b, const Vec3& min, const Vec3& max) {
  EXPECT_TRUE(b.min.isApprox(min, 1e-9)) << b.min.transpose() << " vs " << min.transpose();
  EXPECT_TRUE(b.max.isApprox(max, 1e-9)) << b.max.transpose() << " vs " << max.transpose();
}

TEST(ObjectBox, ZeroTrimIsTheHull) {
  auto v = voxelBlock({-4, 2, 0}, 6, 5, 4);
  v.push_back({30, 2, 0});
  const Object3D o = objectOf(v);
  const Aabb b = trimmedBox(o, 0.0);
  expectBox(b, o.aabb.min, o.aabb.max);
}

TEST(ObjectBox, BleedRowBeyondTheBulkIsLeftOut) {
  // A 1.0 x 0.5 x 0.4 m table top of voxels, plus a thin row of mislabelled voxels 0.4 m beyond
  // its +x face (0.25 % of the voxels): the hull reaches the row, the trimmed box stays on the
  // table. (3 % of 1604 voxels is 48, less than one 80-voxel x layer of the table, so no face of
  // the table itself is trimmed away.)
  auto v = voxelBlock({-10, -5, 0}, 20, 10, 8);
  const std::size_t bulk = v.size();
  for (int y = 0; y < 4; ++y) v.push_back({17, -5 + y, 3});
  ASSERT_LT(static_cast<double>(v.size() - bulk) / static_cast<double>(v.size()), 0.03);
  const Object3D o = objectOf(v);
  EXPECT_NEAR(o.aabb.max.x(), 18 * kVoxel, 1e-9);
  const Aabb b = trimmedBox(o, 0.03);
  EXPECT_NEAR(b.max.x(), 10 * kVoxel, 1e-9);  // the table's own face
  EXPECT_NEAR(b.min.x(), -10 * kVoxel, 1e-9);
  EXPECT_NEAR(b.min.y(), -5 * kVoxel, 1e-9);
  EXPECT_NEAR(b.max.y(), 5 * kVoxel, 1e-9);
  EXPECT_NEAR(b.min.z(), 0.0, 1e-9);
  EXPECT_NEAR(b.max.z(), 8 * kVoxel, 1e-9);
}

TEST(ObjectBox, SmallObjectsKeepTheirHull) {
  auto v = voxelBlock({0, 0, 0}, 2, 2, 2);
  v.push_back({9, 0, 0});
  const Object3D o = objectOf(v);
  const Aabb b = trimmedBox(o, 0.25);
  expectBox(b, o.aabb.min, o.aabb.max);
}

TEST(ObjectBox, BoxStaysInsideTheHull) {
  std::vector<VoxelKey> v;
  for (int i = 0; i < 200; ++i) v.push_back({(i * 37) % 23 - 11, (i * 11) % 17, (i * 7) % 5});
  const Object3D o = objectOf(v);
  for (const double t : {0.01, 0.05, 0.1, 0.25}) {
    const Aabb b = trimmedBox(o, t);
    EXPECT_TRUE((b.min.array() >= o.aabb.min.array() - 1e-12).all()) << t;
    EXPECT_TRUE((b.max.array() <= o.aabb.max.array() + 1e-12).all()) << t;
    EXPECT_TRUE((b.max.array() > b.min.array()).all()) << t;
  }
}

// The definition, by sorting each axis's coordinates.
Aabb sortedReferenceBox(const Object3D& o, double trim_fraction) {
  const std::size_t n = o.voxels.size();
  const auto trim = static_cast<std::size_t>(trim_fraction * static_cast<double>(n));
  if (trim == 0 || n < 20 || o.voxels.empty()) return o.aabb;
  Aabb box;
  for (int a = 0; a < 3; ++a) {
    std::vector<std::int32_t> c(n);
    for (std::size_t i = 0; i < n; ++i) {
      const VoxelKey& k = o.voxels[i];
      c[i] = a == 0 ? k.x : a == 1 ? k.y : k.z;
    }
    std::sort(c.begin(), c.end());
    const auto [first_it, last_it] = std::minmax_element(c.begin(), c.end());
    const std::int32_t first = *first_it, last = *last_it;
    const double voxel = (o.aabb.max[a] - o.aabb.min[a]) / static_cast<double>(last - first + 1);
    box.min[a] = o.aabb.min[a] + voxel * (c[trim] - first);
    box.max[a] = o.aabb.min[a] + voxel * (c[n - 1 - trim] - first + 1);
  }
  return box;
}

TEST(ObjectBox, EqualsTheSortedQuantilesOnDenseAndSparseObjects) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<VoxelKey> v;
    const int n = 20 + static_cast<int>(rng() % 600);
    // Dense blobs (histogram path) and, every fourth trial, a few voxels far away (the spans
    // exceed a few times n: selection path).
    const int side = 3 + static_cast<int>(rng() % 12);
    for (int i = 0; i < n; ++i) {
      v.push_back({static_cast<int>(rng() % side) - 40, static_cast<int>(rng() % side) + 7,
                   static_cast<int>(rng() % (side / 2 + 1))});
    }
    if (trial % 4 == 0) {
      for (int i = 0; i < 3; ++i) v.push_back({static_cast<int>(rng() % 100000), -5000, 900});
    }
    const Object3D o = objectOf(v);
    for (const double t : {0.01, 0.03, 0.1, 0.25}) {
      const Aabb b = trimmedBox(o, t), ref = sortedReferenceBox(o, t);
      ASSERT_EQ(b.min, ref.min) << "trial " << trial << " trim " << t;
      ASSERT_EQ(b.max, ref.max) << "trial " << trial << " trim " << t;
    }
  }
}

TEST(ObjectBox, FractionOutsideRangeThrows) {
  const Object3D o = objectOf(voxelBlock({0, 0, 0}, 4, 4, 4));
  EXPECT_THROW(trimmedBox(o, -0.01), std::invalid_argument);
  EXPECT_THROW(trimmedBox(o, 0.3), std::invalid_argument);
}

}  // namespace
}  // namespace g2n
