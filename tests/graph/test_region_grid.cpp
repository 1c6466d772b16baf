// The incremental region grid (region_grid.hpp) against a from-scratch rasterize(): after random
// class changes, and on a real voxel map after random integrations, de-integrations and pose
// moves (small ones moved, large ones rebuilt from the logs), read through the map's change feed.
// Equal means every cell bit for bit, float height sums included.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <vector>

#include "g2n/graph/region_grid.hpp"

namespace g2n {
namespace {

std::vector<ClassId> classPool(const LabelSpace& labels) {
  std::vector<ClassId> pool;
  for (const char* n : {"floor-wood", "floor-other-merged", "road", "grass-merged",
                        "wall-other-merged", "door-stuff", "ceiling", "chair", "bed"}) {
    pool.push_back(labels.requireClass(n));
  }
  return pool;
}

std::vector<RegionVoxel> sortedVoxels(const std::map<VoxelKey, ClassId>& truth) {
  std::vector<RegionVoxel> out;
  out.reserve(truth.size());
  for (const auto& [k, c] : truth) out.push_back(RegionVoxel{k, c});
  return out;  // std::map: already in key order
}

// Every labeled voxel of the map, in key order (what Graph2Nav::fusedVoxels gives).
std::vector<RegionVoxel> fusedVoxels(const SemanticVoxelMap& map) {
  std::vector<RegionVoxel> out;
  map.forEachVoxelClass([&](const VoxelKey& k, ClassId c) {
    if (c != kNoClass) out.push_back(RegionVoxel{k, c});
  });
  std::sort(out.begin(), out.end(),
            [](const RegionVoxel& a, const RegionVoxel& b) { return a.key < b.key; });
  return out;
}

void expectSameSegmentation(const RegionSegmentation& a, const RegionSegmentation& b) {
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    EXPECT_EQ(a.regions[r].id, b.regions[r].id);
    EXPECT_EQ(a.regions[r].name, b.regions[r].name);
    EXPECT_EQ(a.regions[r].polygon, b.regions[r].polygon);
    EXPECT_EQ(a.regions[r].objects, b.regions[r].objects);
    EXPECT_EQ(a.regions[r].centroid, b.regions[r].centroid);  // bitwise: z from the float sums
    EXPECT_EQ(a.regions[r].area_m2, b.regions[r].area_m2);
  }
  ASSERT_EQ(a.connections.size(), b.connections.size());
  for (std::size_t c = 0; c < a.connections.size(); ++c) {
    EXPECT_EQ(a.connections[c].a, b.connections[c].a);
    EXPECT_EQ(a.connections[c].b, b.connections[c].b);
    EXPECT_EQ(a.connections[c].via, b.connections[c].via);
    EXPECT_EQ(a.connections[c].through, b.connections[c].through);
    EXPECT_EQ(a.connections[c].position, b.connections[c].position);
  }
  EXPECT_EQ(a.object_region, b.object_region);
  EXPECT_EQ(a.free_cells, b.free_cells);
}

class RegionGridRandom : public ::testing::TestWithParam<double> {};

// Random voxels in a 24 x 24 x 12 box (several ground voxels per cell at mixed heights, so a sum
// in another order would differ), changed one at a time: to another class, or out of the map.
TEST_P(RegionGridRandom, EqualsRasterizeAfterRandomChanges) {
  const auto& labels = LabelSpace::psg();
  const double voxel = GetParam();
  const RegionSegmenter seg(RegionConfig{}, labels);
  const auto pool = classPool(labels);
  std::mt19937 rng(20261225);
  std::uniform_int_distribution<int> xy(-12, 11), z(-6, 5), pick(0, static_cast<int>(pool.size()));
  std::map<VoxelKey, ClassId> truth;
  RegionGrid grid(seg, voxel);
  EXPECT_TRUE(grid.cells().empty());
  for (int step = 1; step <= 6000; ++step) {
    const VoxelKey key{xy(rng), xy(rng), z(rng)};
    const int p = pick(rng);  // pool.size(): out of the map
    const ClassId after = p == static_cast<int>(pool.size()) ? kNoClass : pool[p];
    const auto it = truth.find(key);
    const ClassId before = it == truth.end() ? kNoClass : it->second;
    grid.update(key, before, after);
    if (after == kNoClass) {
      truth.erase(key);
    } else {
      truth[key] = after;
    }
    ASSERT_EQ(grid.numVoxels(), truth.size());
    if (step % 500 == 0) {
      const RegionCellGrid want = seg.rasterize(sortedVoxels(truth), voxel);
      ASSERT_EQ(grid.cells(), want) << "step " << step;
    }
  }
  // Everything out again: the empty grid.
  for (const auto& [k, c] : truth) grid.update(k, c, kNoClass);
  EXPECT_EQ(grid.cells(), RegionCellGrid{});
}

INSTANTIATE_TEST_SUITE_P(VoxelSizes, RegionGridRandom, ::testing::Values(0.05, 0.1, 0.2));

TEST(RegionGrid, SegmentsLikeTheVoxelPath) {
  // Two rooms split by a wall with a doorway, built and then partly torn down again.
  const auto& labels = LabelSpace::psg();
  const double voxel = 0.1;
  const RegionSegmenter seg(RegionConfig{}, labels);
  std::map<VoxelKey, ClassId> truth;
  RegionGrid grid(seg, voxel);
  auto put = [&](const VoxelKey& k, ClassId c) {
    const auto it = truth.find(k);
    grid.update(k, it == truth.end() ? kNoClass : it->second, c);
    if (c == kNoClass) {
      truth.erase(k);
    } else {
      truth[k] = c;
    }
  };
  const ClassId floor = labels.requireClass("floor-wood");
  const ClassId wall = labels.requireClass("wall-other-merged");
  for (int x = 0; x < 100; ++x) {
    for (int y = 0; y < 50; ++y) put({x, y, -1}, floor);
  }
  for (int y = 0; y < 50; ++y) {
    if (y >= 20 && y < 30) continue;  // the doorway
    for (int z = 0; z < 20; ++z) put({60, y, z}, wall);
  }
  std::map<ObjectId, ObjectNode> objects;
  ObjectNode bed;
  bed.id = 7;
  bed.class_id = labels.requireClass("bed");
  bed.centroid = Vec3(8, 2, 0.3);
  objects[7] = bed;
  auto check = [&] {
    const RegionSegmentation want = seg.segment(sortedVoxels(truth), voxel, objects);
    const RegionSegmentation got = seg.segment(grid.cells(), objects);
    expectSameSegmentation(got, want);
    return want.regions.size();
  };
  EXPECT_EQ(check(), 2u);
  for (int y = 0; y < 50; ++y) {
    for (int z = 0; z < 20; ++z) put({60, y, z}, kNoClass);  // the wall goes: one room
  }
  EXPECT_EQ(check(), 1u);
}

TEST(RegionGrid, RejectsUnknownClassesAndUncountedVoxels) {
  const auto& labels = LabelSpace::psg();
  const RegionSegmenter seg(RegionConfig{}, labels);
  RegionGrid grid(seg, 0.05);
  EXPECT_THROW(grid.update({0, 0, 0}, kNoClass, 100000), std::invalid_argument);
  EXPECT_EQ(grid.numVoxels(), 0u);
  EXPECT_THROW(grid.update({0, 0, 0}, labels.requireClass("road"), kNoClass), std::logic_error);
  EXPECT_THROW(RegionGrid(seg, 0.0), std::invalid_argument);
  EXPECT_TRUE(grid.sameCells(RegionSegmenter(RegionConfig{}, labels), 0.05));
  RegionConfig coarse;
  coarse.cell_size_m = 0.2;
  EXPECT_FALSE(grid.sameCells(RegionSegmenter(coarse, labels), 0.05));
  RegionConfig no_doors;
  no_doors.door_classes.clear();
  EXPECT_FALSE(grid.sameCells(RegionSegmenter(no_doors, labels), 0.05));
  RegionConfig wider_doors;
  wider_doors.door_max_width_m = 2.0;  // the 2D part only: the same cells
  EXPECT_TRUE(grid.sameCells(RegionSegmenter(wider_doors, labels), 0.05));
}

// A random labeled cloud in the sensor frame: a few segments (one class each), scores of 0 too
// (voxels with weight but no class), points in a 2 m box.
LabeledCloud randomCloud(std::mt19937& rng, const std::vector<ClassId>& pool) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<int> nseg(1, 5), cls(0, static_cast<int>(pool.size()) - 1),
      npts(50, 400), score(0, 4);
  LabeledCloud cloud;
  const int segments = nseg(rng);
  std::vector<ClassId> seg_class(static_cast<std::size_t>(segments) + 1);
  std::vector<float> seg_score(seg_class.size());
  for (std::size_t s = 1; s < seg_class.size(); ++s) {
    seg_class[s] = pool[static_cast<std::size_t>(cls(rng))];
    seg_score[s] = static_cast<float>(score(rng)) / 4.0f;
  }
  const int n = npts(rng);
  for (int p = 0; p < n; ++p) {
    const std::size_t s = 1 + static_cast<std::size_t>(p % segments);
    LabeledPoint lp;
    lp.p_S = Vec3f(u(rng), u(rng), 0.6f * u(rng));
    lp.segment = static_cast<SegmentId>(s);
    lp.class_id = seg_class[s];
    lp.score = seg_score[s];
    cloud.points.push_back(lp);
  }
  return cloud;
}

Isometry3 randomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> t(-1.0, 1.0), yaw(-0.6, 0.6);
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw(rng), Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(t(rng), t(rng), 0.2 * t(rng));
  return T;
}

class RegionGridOnMap : public ::testing::TestWithParam<unsigned> {};

TEST_P(RegionGridOnMap, FollowsTheMapThroughItsChangeFeed) {
  const auto& labels = LabelSpace::psg();
  SemanticVoxelMapConfig config;
  config.voxel_size_m = 0.05;
  SemanticVoxelMap map(config, labels);
  const RegionSegmenter seg(RegionConfig{}, labels);
  const auto pool = classPool(labels);
  std::mt19937 rng(GetParam());
  FusedClassMirror mirror;
  RegionGrid grid(seg, config.voxel_size_m);
  std::vector<VoxelClassChange> changes;
  std::map<KeyframeId, LabeledCloud> clouds;
  KeyframeId next_id = 1;
  int syncs = 0, rebuilds = 0, moves = 0, removals = 0;
  std::uniform_int_distribution<int> op(0, 99);
  for (int step = 0; step < 120; ++step) {
    const int o = op(rng);
    if (o < 55 || map.numKeyframes() < 3) {
      map.integrate(next_id++, randomPose(rng), randomCloud(rng, pool));
    } else if (o < 67) {
      const auto ids = map.keyframes();
      map.deintegrate(ids[std::uniform_int_distribution<std::size_t>(0, ids.size() - 1)(rng)]);
      ++removals;
    } else if (o < 82) {
      // One or two keyframes move (taken out and put back).
      const auto ids = map.keyframes();
      std::map<KeyframeId, Isometry3> batch;
      for (int k = 0; k < 2; ++k) {
        batch[ids[std::uniform_int_distribution<std::size_t>(0, ids.size() - 1)(rng)]] =
            randomPose(rng);
      }
      map.applyPoseUpdates(batch);
      ++moves;
    } else if (o < 86) {
      // Most keyframes move: the map rebuilds itself from its logs.
      std::map<KeyframeId, Isometry3> batch;
      for (const KeyframeId id : map.keyframes()) batch[id] = randomPose(rng);
      map.applyPoseUpdates(batch);
      ++rebuilds;
    }
    if (o % 3 == 0 || step == 119) {
      mirror.sync(map, changes);
      map.clearChangedBlocks();
      grid.update(changes);
      ++syncs;
      const auto voxels = fusedVoxels(map);
      ASSERT_EQ(grid.numVoxels(), voxels.size()) << "step " << step;
      ASSERT_EQ(grid.cells(), seg.rasterize(voxels, config.voxel_size_m)) << "step " << step;
      EXPECT_TRUE(map.changedBlocks().empty());
    }
  }
  EXPECT_GT(syncs, 20);
  EXPECT_GT(moves, 3);
  EXPECT_GT(removals, 3);
  EXPECT_GT(rebuilds, 0);
  // A sync with nothing changed reports nothing.
  mirror.sync(map, changes);
  EXPECT_TRUE(changes.empty());
  // A full pass over an up-to-date mirror reports nothing either.
  mirror.sync(map, changes, /*everything=*/true);
  EXPECT_TRUE(changes.empty());
}

INSTANTIATE_TEST_SUITE_P(Seeds, RegionGridOnMap, ::testing::Values(1u, 2u, 3u, 4u));

}  // namespace
}  // namespace g2n
