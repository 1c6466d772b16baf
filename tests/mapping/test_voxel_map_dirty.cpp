// The map's dirty set across many clearDirty() calls (more than a 14-bit counter holds): a cleared
// voxel never turns dirty by itself, touched ones do, markAllDirty and removals are listed.
#include <gtest/gtest.h>

#include <cmath>

#include "g2n/mapping/semantic_voxel_map.hpp"

namespace g2n {
namespace {

LabeledCloud twoPoints(ClassId c) {
  LabeledCloud cloud;
  cloud.points.push_back(LabeledPoint{Vec3f(0.01f, 0.01f, 0.01f), 1, c, 1.0f});
  cloud.points.push_back(LabeledPoint{Vec3f(1.01f, 0.01f, 0.01f), 1, c, 1.0f});
  return cloud;
}

TEST(VoxelMapDirty, ClearDirtyStaysExactOverManyClears) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  const ClassId chair = labels.requireClass("chair");
  const double s = map.voxelSize();
  const VoxelKey a{static_cast<std::int32_t>(std::floor(0.01 / s)), 0, 0};
  const VoxelKey b{static_cast<std::int32_t>(std::floor(1.01 / s)), 0, 0};
  map.integrate(0, Isometry3::Identity(), twoPoints(chair));
  ASSERT_EQ(map.dirtyVoxels().size(), 2u);
  EXPECT_TRUE(map.dirtyVoxels().contains(a));
  EXPECT_TRUE(map.dirtyVoxels().contains(b));
  // Many clears; touch one voxel now and then.
  KeyframeId next = 1;
  for (int i = 0; i < 40000; ++i) {
    map.clearDirty();
    ASSERT_FALSE(map.dirtyVoxels().contains(a)) << "after clear " << i;
    ASSERT_FALSE(map.dirtyVoxels().contains(b)) << "after clear " << i;
    if (i % 7919 == 0) {
      LabeledCloud one;
      one.points.push_back(LabeledPoint{Vec3f(0.01f, 0.01f, 0.01f), 1, chair, 1.0f});
      map.integrate(next++, Isometry3::Identity(), one);
      ASSERT_TRUE(map.dirtyVoxels().contains(a)) << "after clear " << i;
      ASSERT_FALSE(map.dirtyVoxels().contains(b)) << "after clear " << i;
      ASSERT_EQ(map.dirtyVoxels().size(), 1u);
    }
  }
  map.markAllDirty();
  EXPECT_TRUE(map.dirtyVoxels().contains(a));
  EXPECT_TRUE(map.dirtyVoxels().contains(b));
  EXPECT_EQ(map.dirtyVoxels().size(), 2u);
  // A voxel taken out is listed as dirty (removed) until the next clear.
  map.clearDirty();
  map.deintegrate(0);
  EXPECT_TRUE(map.dirtyVoxels().contains(b));
  map.clearDirty();
  EXPECT_FALSE(map.dirtyVoxels().contains(b));
  EXPECT_FALSE(map.dirtyVoxels().contains(a));
}

}  // namespace
}  // namespace g2n
