// The map's dirty set across many clearDirty() calls (more than a 14-bit counter holds): a cleared
// voxel never turns dirty by itself, touched ones do, markAllDirty and removals are listed. The
// watched part of the set (watchClasses()) holds every dirty voxel of a watched class now or at
// the last clear, through integrations, de-integrations, pose moves and rebuilds.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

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

// Property: after any mix of edits, watchedKeys() covers every dirty voxel whose class is watched
// now or was at the last clear (and lists only dirty voxels); completeness follows the rules of
// watchClasses().
TEST(VoxelMapDirty, WatchedKeysCoverEveryDirtyVoxelOfAWatchedClass) {
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const ClassId table = labels.requireClass("table");
  const ClassId wall = labels.requireClass("wall-other-merged");
  const ClassId floor = labels.requireClass("floor-other-merged");
  std::vector<std::uint8_t> watched(labels.numClasses(), 0);
  watched[static_cast<std::size_t>(chair)] = 1;
  watched[static_cast<std::size_t>(table)] = 1;
  auto isWatchedClass = [&](ClassId c) { return c == chair || c == table; };

  std::mt19937 rng(77);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  // A few voxels painted by keyframes of random classes: their fused class flips back and forth
  // between watched and unwatched ones as keyframes come, go and move.
  auto randomCloud = [&]() {
    LabeledCloud cloud;
    std::uniform_int_distribution<int> coord(0, 5), pick(0, 3);
    const ClassId classes[] = {chair, table, wall, floor};
    for (int i = 0; i < 12; ++i) {
      const float x = (static_cast<float>(coord(rng)) + 0.5f) * 0.05f;
      const float y = (static_cast<float>(coord(rng)) + 0.5f) * 0.05f;
      cloud.points.push_back(LabeledPoint{Vec3f(x, y, 0.025f), 1, classes[pick(rng)], 1.0f});
    }
    return cloud;
  };
  auto classesNow = [&] {
    std::map<std::uint64_t, ClassId> out;
    map.forEachVoxelClass([&](const VoxelKey& k, ClassId c) { out[PackedVoxelKey::pack(k)] = c; });
    return out;
  };

  EXPECT_FALSE(map.dirtyVoxels().watchedComplete());
  map.watchClasses(watched);  // nothing dirty yet: complete at once
  EXPECT_TRUE(map.dirtyVoxels().watchedComplete());
  std::map<std::uint64_t, ClassId> at_clear;  // the classes at the last clear
  KeyframeId next = 1;
  std::size_t checked_listed = 0, checked_left = 0;
  for (int step = 0; step < 300; ++step) {
    SCOPED_TRACE("step " + std::to_string(step));
    const auto ids = map.keyframes();
    const int edits = 1 + std::uniform_int_distribution<int>(0, 2)(rng);
    for (int e = 0; e < edits; ++e) {
      const int action = std::uniform_int_distribution<int>(0, 9)(rng);
      if (action <= 4 || ids.size() < 3) {
        map.integrate(next++, Isometry3::Identity(), randomCloud());
      } else if (action <= 6) {
        const auto now = map.keyframes();
        map.deintegrate(now[std::uniform_int_distribution<std::size_t>(0, now.size() - 1)(rng)]);
      } else if (action <= 8) {
        // One keyframe moved (a move), or all of them (a rebuild from the logs).
        std::map<KeyframeId, Isometry3> moves;
        const auto now = map.keyframes();
        for (const KeyframeId id : now) {
          if (action == 8 || moves.empty()) {
            Isometry3 T = Isometry3::Identity();
            T.translation() = Vec3(0.05 * std::uniform_int_distribution<int>(-1, 1)(rng), 0, 0);
            moves[id] = T;
          }
        }
        map.applyPoseUpdates(moves);
      } else {
        map.markAllDirty();
      }
    }
    const DirtyVoxelSet& dirty = map.dirtyVoxels();
    ASSERT_TRUE(dirty.watchedComplete());
    const std::set<std::uint64_t> listed(dirty.watchedKeys().begin(), dirty.watchedKeys().end());
    for (const std::uint64_t k : listed) EXPECT_TRUE(dirty.contains(PackedVoxelKey::unpack(k)));
    const auto now = classesNow();
    for (const VoxelKey& key : dirty.keys()) {
      const std::uint64_t k = PackedVoxelKey::pack(key);
      const auto n = now.find(k);
      const auto c = at_clear.find(k);
      const bool watched_now = n != now.end() && isWatchedClass(n->second);
      const bool watched_before = c != at_clear.end() && isWatchedClass(c->second);
      if (watched_now || watched_before) {
        EXPECT_EQ(listed.count(k), 1u) << "dirty voxel of a watched class not listed";
        ++(watched_now ? checked_listed : checked_left);
      }
    }
    // Now and then the classes change mid-way: incomplete until the next clear.
    if (step % 50 == 49) {
      std::vector<std::uint8_t> other = watched;
      other[static_cast<std::size_t>(wall)] = 1;
      map.watchClasses(other);
      EXPECT_FALSE(map.dirtyVoxels().watchedComplete());
      map.clearDirty();
      EXPECT_TRUE(map.dirtyVoxels().watchedComplete());
      map.watchClasses(watched);
      EXPECT_TRUE(map.dirtyVoxels().watchedComplete());  // nothing dirty: complete at once
    } else {
      map.watchClasses(watched);  // the same classes: nothing changes
      EXPECT_TRUE(map.dirtyVoxels().watchedComplete());
      map.clearDirty();
    }
    EXPECT_TRUE(map.dirtyVoxels().watchedKeys().empty());
    at_clear = classesNow();
  }
  // The walk met both kinds many times: voxels of a watched class now, and voxels that left one.
  EXPECT_GT(checked_listed, 200u);
  EXPECT_GT(checked_left, 20u);
}

}  // namespace
}  // namespace g2n
