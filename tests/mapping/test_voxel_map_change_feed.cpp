// The map's block change feed (changedBlocks): after integrations, de-integrations and pose moves
// it lists exactly the blocks of the voxels those touched (the dirty set's blocks), each once,
// until clearChangedBlocks(); a pose update that rebuilds the map from its logs says so instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include "g2n/mapping/semantic_voxel_map.hpp"

namespace g2n {
namespace {

using Table = VoxelBlockTable<SemanticVoxelMap::VoxelData>;

LabeledCloud randomCloud(std::mt19937& rng, ClassId a, ClassId b) {
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  LabeledCloud cloud;
  for (int p = 0; p < 300; ++p) {
    const bool odd = p % 2 != 0;
    cloud.points.push_back(LabeledPoint{Vec3f(u(rng), u(rng), 0.3f * u(rng)),
                                        static_cast<SegmentId>(odd ? 2 : 1), odd ? a : b, 0.9f});
  }
  return cloud;
}

Isometry3 shifted(double x) {
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(x, 0.5 * x, 0.0);
  return T;
}

// The feed equals the blocks of the dirty voxels, each listed once; then both are cleared.
void expectFeedIsDirtyBlocks(SemanticVoxelMap& map, const char* when) {
  SCOPED_TRACE(when);
  std::set<std::uint64_t> dirty;
  for (const VoxelKey& k : map.dirtyVoxels()) dirty.insert(Table::blockOf(PackedVoxelKey::pack(k)));
  const auto& feed = map.changedBlocks();
  EXPECT_FALSE(map.changedBlocksReset());
  EXPECT_EQ(std::set<std::uint64_t>(feed.begin(), feed.end()), dirty);
  EXPECT_EQ(feed.size(), dirty.size());  // no block twice
  map.clearDirty();
  map.clearChangedBlocks();
  EXPECT_TRUE(map.changedBlocks().empty());
}

TEST(VoxelMapChangeFeed, ListsTheTouchedBlocksOnce) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMapConfig config;
  config.voxel_size_m = 0.05;
  SemanticVoxelMap map(config, labels);
  const ClassId chair = labels.requireClass("chair");
  const ClassId floor = labels.requireClass("floor-wood");
  std::mt19937 rng(7);
  for (KeyframeId id = 1; id <= 6; ++id) {
    map.integrate(id, shifted(0.1 * static_cast<double>(id)), randomCloud(rng, chair, floor));
    if (id % 2 == 0) expectFeedIsDirtyBlocks(map, "integrations");
  }
  map.deintegrate(3);
  expectFeedIsDirtyBlocks(map, "a de-integration");
  // A keyframe integrated and taken out again between two reads: its blocks stay listed, once.
  map.integrate(7, shifted(2.0), randomCloud(rng, chair, floor));
  map.deintegrate(7);
  expectFeedIsDirtyBlocks(map, "in and out again");
  map.applyPoseUpdates({{2, shifted(-1.0)}});  // one of five: moved
  expectFeedIsDirtyBlocks(map, "a pose move");
  // Most keyframes: rebuilt from the logs; the feed cannot list the blocks that emptied.
  map.applyPoseUpdates(
      {{1, shifted(1.0)}, {2, shifted(1.1)}, {4, shifted(1.2)}, {5, shifted(1.3)}});
  EXPECT_TRUE(map.changedBlocksReset());
  map.clearChangedBlocks();
  EXPECT_FALSE(map.changedBlocksReset());
  map.clearDirty();
  map.integrate(8, shifted(0.0), randomCloud(rng, chair, floor));
  expectFeedIsDirtyBlocks(map, "after the rebuild");
}

}  // namespace
}  // namespace g2n
