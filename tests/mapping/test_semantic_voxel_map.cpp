#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <span>
#include <tuple>

#include "g2n/mapping/semantic_voxel_map.hpp"
#include "mapping/map_test_support.hpp"

namespace g2n {
namespace {

using test::MapSnapshot;
using test::snapshot;
using ::testing::HasSubstr;

LabeledCloud pointCloud(const Vec3f& p, ClassId c, float score = 1.0f, SegmentId seg = 1) {
  LabeledCloud cloud;
  cloud.points.push_back(LabeledPoint{p, seg, c, score});
  return cloud;
}

SemanticVoxelMapConfig unscaled() {
  SemanticVoxelMapConfig cfg;
  cfg.scale_by_score = false;
  return cfg;
}

TEST(SemanticVoxelMap, FusionClosedForm7Chair3Couch) {
  // Confusion model with L classes: P(l|c) = p if l == c, (1-p)/(L-1) otherwise. With a uniform
  // prior the posterior is P(c | obs) = r^{n_c} / sum_k r^{n_k}, r = p (L-1) / (1-p), where the
  // sum runs over all L classes (unobserved ones have n_k = 0). For n_chair = 7, n_couch = 3,
  // p = 0.7:  P(chair) = r^7 / (r^7 + r^3 + (L - 2)).
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMapConfig cfg = unscaled();
  cfg.p_correct = 0.7;
  SemanticVoxelMap map(cfg, labels);
  const ClassId chair = labels.requireClass("chair"), couch = labels.requireClass("couch");
  const Vec3f p(0.51f, 0.52f, 0.53f);
  for (int i = 0; i < 10; ++i) {
    map.integrate(static_cast<KeyframeId>(i), Isometry3::Identity(),
                  pointCloud(p, i < 7 ? chair : couch, 0.3f));
  }
  const double L = static_cast<double>(labels.numClasses());
  const double r = 0.7 * (L - 1.0) / 0.3;
  const double expected = std::pow(r, 7) / (std::pow(r, 7) + std::pow(r, 3) + (L - 2.0));
  const auto label = map.label(map.keyOf(p.cast<double>()));
  ASSERT_TRUE(label.has_value());
  EXPECT_EQ(label->class_id, chair);
  EXPECT_NEAR(label->probability, expected, 1e-12);
  EXPECT_EQ(label->observations, 10u);
  EXPECT_DOUBLE_EQ(label->weight, 10.0);
  const double expected_couch = std::pow(r, 3) / (std::pow(r, 7) + std::pow(r, 3) + (L - 2.0));
  EXPECT_NEAR(map.fusion().probabilityOf(couch, map.classWeights(map.keyOf(p.cast<double>()))),
              expected_couch, 1e-12 * expected_couch);
}

TEST(SemanticVoxelMap, ScoreScalingWeightsObservations) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  const ClassId chair = labels.requireClass("chair"), couch = labels.requireClass("couch");
  const Vec3f p(0.01f, 0.01f, 0.01f);
  map.integrate(1, Isometry3::Identity(), pointCloud(p, chair, 0.25f));
  map.integrate(2, Isometry3::Identity(), pointCloud(p, couch, 0.5f));
  const auto w = map.classWeights(map.keyOf(p.cast<double>()));
  ASSERT_EQ(w.size(), 2u);
  // Fixed point: round(score * 64).
  EXPECT_EQ(w[0], (ClassWeight{chair, 16}));
  EXPECT_EQ(w[1], (ClassWeight{couch, 32}));
  EXPECT_EQ(map.label(map.keyOf(p.cast<double>()))->class_id, couch);
}

TEST(SemanticVoxelMap, ManyClassesOverflowExactlyAndUndo) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMap map(unscaled(), labels);
  const Vec3f p(1.01f, 1.01f, 1.01f);
  // Seven classes in one voxel, out of id order: inline keeps three, the rest overflow.
  const std::vector<int> classes = {40, 3, 77, 12, 3, 5, 100, 12, 60};
  for (std::size_t i = 0; i < classes.size(); ++i) {
    map.integrate(i, Isometry3::Identity(), pointCloud(p, classes[i]));
  }
  const auto w = map.classWeights(map.keyOf(p.cast<double>()));
  const std::vector<ClassWeight> expected = {{3, 128}, {5, 64},  {12, 128}, {40, 64},
                                             {60, 64}, {77, 64}, {100, 64}};
  EXPECT_EQ(w, expected);
  EXPECT_EQ(map.label(map.keyOf(p.cast<double>()))->class_id, 3);  // tie 3/12 -> lower id
  for (std::size_t i = 0; i < classes.size(); ++i) map.deintegrate(i);
  EXPECT_EQ(map.numVoxels(), 0u);
}

// forEachVoxelClass gives labelOf's argmax for every voxel (inline and overflow voxels, ties).
TEST(SemanticVoxelMap, VoxelClassIsTheLabelArgmax) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMap map(unscaled(), labels);
  std::mt19937 rng(23);
  for (KeyframeId id = 0; id < 300; ++id) {
    LabeledCloud cloud;
    for (int i = 0; i < 40; ++i) {
      const Vec3f p(0.05f * static_cast<float>(rng() % 6), 0.05f * static_cast<float>(rng() % 6),
                    0.02f);
      cloud.points.push_back(
          LabeledPoint{p, static_cast<SegmentId>(1 + i % 3), static_cast<ClassId>(rng() % 9)});
    }
    map.integrate(id, Isometry3::Identity(), cloud);
  }
  std::size_t n = 0, overflowing = 0;
  map.forEachVoxelClass([&](const VoxelKey& k, ClassId c) {
    EXPECT_EQ(c, map.label(k)->class_id);
    overflowing += map.classWeights(k).size() > SemanticVoxelMap::kInlineLabels ? 1 : 0;
    ++n;
  });
  EXPECT_EQ(n, map.numVoxels());
  EXPECT_GT(overflowing, 0u);
  const std::vector<ClassWeight> tie = {{4, 64}, {2, 64}, {7, 0}};
  EXPECT_EQ(LabelFusion::argmax(tie), 2);
  EXPECT_EQ(LabelFusion::argmax({}), kNoClass);
}

// reserveFrame only sizes scratch: the same keyframes give the same map, and keyframesObserving
// (which sorts each footprint by radix) agrees with a brute-force scan of the footprints.
TEST(SemanticVoxelMap, ReserveFrameChangesNothingAndObservingMatchesBruteForce) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(6), labels);
  SemanticVoxelMap a(SemanticVoxelMapConfig{}, labels), b(SemanticVoxelMapConfig{}, labels);
  b.reserveFrame(frames.front().cloud.points.size());
  for (const auto& f : frames) {
    a.integrate(f.id, f.T_world_camera, f.cloud);
    b.integrate(f.id, f.T_world_camera, f.cloud);
  }
  EXPECT_TRUE(snapshot(a) == snapshot(b));
  // A probe set: every 50th voxel of the map, sorted; and one voxel no keyframe saw.
  std::vector<VoxelKey> all;
  a.forEachVoxel([&](const VoxelKey& k, const VoxelLabel&) { all.push_back(k); });
  std::sort(all.begin(), all.end());
  std::vector<VoxelKey> probe;
  for (std::size_t i = 0; i < all.size(); i += 50) probe.push_back(all[i]);
  ASSERT_GT(probe.size(), 10u);
  std::vector<std::unique_ptr<SemanticVoxelMap>> single;  // one map per keyframe
  for (const auto& f : frames) {
    single.push_back(std::make_unique<SemanticVoxelMap>(SemanticVoxelMapConfig{}, labels));
    single.back()->integrate(f.id, f.T_world_camera, f.cloud);
  }
  for (std::size_t start = 0; start < probe.size(); start += 7) {
    const std::span<const VoxelKey> some(probe.data() + start, 1);
    std::vector<KeyframeId> expected;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (single[i]->label(some[0])) expected.push_back(frames[i].id);
    }
    EXPECT_EQ(a.keyframesObserving(some), expected) << "probe " << start;
  }
  EXPECT_EQ(a.keyframesObserving(probe).size(), frames.size());
  const VoxelKey far{5000, 5000, 5000};
  EXPECT_TRUE(a.keyframesObserving(std::span<const VoxelKey>(&far, 1)).empty());
}

TEST(SemanticVoxelMap, IntegrateThenDeintegrateEveryKeyframeLeavesAnEmptyMap) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(8), labels);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);
  EXPECT_GT(map.numVoxels(), 1000u);
  std::vector<KeyframeId> order = map.keyframes();
  std::mt19937 rng(7);
  std::shuffle(order.begin(), order.end(), rng);
  for (const KeyframeId id : order) map.deintegrate(id);
  EXPECT_EQ(map.numVoxels(), 0u);
  EXPECT_EQ(map.numSplitEdges(), 0u);
  EXPECT_TRUE(map.keyframes().empty());
  EXPECT_TRUE(snapshot(map).voxels.empty());
}

TEST(SemanticVoxelMap, IntegrationOrderDoesNotMatter) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(6), labels);
  SemanticVoxelMap a(SemanticVoxelMapConfig{}, labels), b(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) a.integrate(f.id, f.T_world_camera, f.cloud);
  for (auto it = frames.rbegin(); it != frames.rend(); ++it) {
    b.integrate(it->id, it->T_world_camera, it->cloud);
  }
  EXPECT_TRUE(snapshot(a) == snapshot(b));
  // And taking one out equals never putting it in.
  SemanticVoxelMap c(SemanticVoxelMapConfig{}, labels);
  for (std::size_t i = 1; i < frames.size(); ++i) {
    c.integrate(frames[i].id, frames[i].T_world_camera, frames[i].cloud);
  }
  a.deintegrate(frames[0].id);
  EXPECT_TRUE(snapshot(a) == snapshot(c));
}

// Integration has a fast path (SSE2 lanes where available) and a careful per-point path taken
// when a point is out of the quantisation range; both must give the same map, and de-integration
// (which re-keys the stored points) must undo either exactly.
TEST(SemanticVoxelMap, FastAndCarefulIntegrationPathsAgree) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(4), labels);
  SemanticVoxelMap fast(SemanticVoxelMapConfig{}, labels),
      careful(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) {
    fast.integrate(f.id, f.T_world_camera, f.cloud);
    LabeledCloud with_far_point = f.cloud;
    ASSERT_FALSE(with_far_point.points.empty());
    LabeledPoint far = with_far_point.points.back();
    far.p_S = Vec3f(0.0f, 0.0f, 5000.0f);  // beyond +-32767 quanta of 3.125 mm
    with_far_point.points.push_back(far);
    careful.integrate(f.id, f.T_world_camera, with_far_point);
    EXPECT_EQ(careful.lastIntegrationStats().points_out_of_range, 1u);
    EXPECT_EQ(careful.storedPoints(f.id), fast.storedPoints(f.id));
  }
  EXPECT_TRUE(snapshot(fast) == snapshot(careful));
  for (const auto& f : frames) {
    fast.deintegrate(f.id);
    careful.deintegrate(f.id);
  }
  EXPECT_EQ(fast.numVoxels(), 0u);
  EXPECT_EQ(careful.numVoxels(), 0u);
}

// A frame's aggregate equals plain per-voxel sums when points revisit thousands of (voxel,
// segment) pairs in a scattered order: runs of one to three points, far more pairs than the
// aggregation's run cache holds (2048, direct-mapped), so it hits, misses and evicts; voxels with
// several segments of one class and of different classes.
TEST(SemanticVoxelMap, AggregateEqualsPlainSumsWhenRunsRevisitManyVoxels) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  const double v = map.voxelSize();
  const ClassId classes[] = {labels.requireClass("chair"), labels.requireClass("couch"),
                             labels.requireClass("chair"),
                             labels.requireClass("floor-other-merged")};
  const float scores[] = {0.9f, 0.5f, 0.3f, 1.0f};
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> cell(0, 39), zcell(0, 4), seg(0, 3), len(1, 3);
  LabeledCloud cloud;
  std::map<std::tuple<int, int, int>, std::map<ClassId, std::uint32_t>> expected;
  while (cloud.points.size() < 60000) {
    const int x = cell(rng), y = cell(rng), z = zcell(rng), s = seg(rng);
    // Voxel centres: quantisation cannot move a point across a voxel boundary.
    const Vec3f p(static_cast<float>((x + 0.5) * v), static_cast<float>((y + 0.5) * v),
                  static_cast<float>((z + 0.5) * v));
    for (int k = len(rng); k > 0; --k) {
      cloud.points.push_back(LabeledPoint{p, static_cast<SegmentId>(s + 1), classes[s], scores[s]});
      expected[{x, y, z}][classes[s]] += map.fusion().observationWeight(scores[s]);
    }
  }
  map.integrate(1, Isometry3::Identity(), cloud);
  ASSERT_EQ(map.numVoxels(), expected.size());
  for (const auto& [xyz, weights] : expected) {
    const auto [x, y, z] = xyz;
    std::vector<ClassWeight> want;
    for (const auto& [c, w] : weights) want.push_back(ClassWeight{c, w});
    EXPECT_EQ(map.classWeights(VoxelKey{x, y, z}), want) << x << " " << y << " " << z;
    EXPECT_EQ(map.label(VoxelKey{x, y, z})->observations, 1u);
  }
  // Taking it out again (the log's decoded points, aggregated the same way) empties the map.
  map.deintegrate(1);
  EXPECT_EQ(map.numVoxels(), 0u);
}

TEST(SemanticVoxelMap, LoopClosureEqualsFreshBuildWithCorrectedPoses) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto boxes = test::roomBoxes(labels);
  const auto truth = test::roomPoses(10);
  const auto frames = test::renderFrames(boxes, truth, labels);
  SemanticVoxelMap drifted_map(SemanticVoxelMapConfig{}, labels);
  std::map<KeyframeId, Isometry3> corrections;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Isometry3 T_drift =
        test::drifted(frames[i].T_world_camera, 0.04 * i, static_cast<int>(i));
    drifted_map.integrate(frames[i].id, T_drift, frames[i].cloud);
    corrections[frames[i].id] = frames[i].T_world_camera;
  }
  SemanticVoxelMap fresh(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) fresh.integrate(f.id, f.T_world_camera, f.cloud);
  ASSERT_FALSE(snapshot(drifted_map) == snapshot(fresh));
  // Two batches, as a SLAM back end would send them.
  std::map<KeyframeId, Isometry3> first, second;
  for (const auto& [id, T] : corrections) (id % 2 ? first : second).emplace(id, T);
  drifted_map.applyPoseUpdates(first);
  drifted_map.applyPoseUpdates(second);
  EXPECT_TRUE(snapshot(drifted_map) == snapshot(fresh));
  EXPECT_EQ(drifted_map.numVoxels(), fresh.numVoxels());
  for (const auto& [id, T] : corrections) EXPECT_TRUE(drifted_map.pose(id)->isApprox(T, 0.0));
}

// A batch that moves most of the map is applied by rebuilding it from the keyframe logs: the
// result is the state of moving each keyframe (and of a fresh build), the dirty set lists every
// voxel held before or after, bitwise unchanged poses are no-ops, and the map goes on working
// (de-integration, further moves, the observer index).
TEST(SemanticVoxelMap, RebuildingBatchEqualsKeyframeMovesAndFreshBuild) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(10), labels);
  std::map<KeyframeId, Isometry3> drifted, truth;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    drifted[frames[i].id] =
        i < 2 ? frames[i].T_world_camera
              : test::drifted(frames[i].T_world_camera, 0.04 * i, static_cast<int>(i));
    truth[frames[i].id] = frames[i].T_world_camera;
  }
  SemanticVoxelMap rebuilt(SemanticVoxelMapConfig{}, labels),
      moved(SemanticVoxelMapConfig{}, labels), fresh(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) {
    rebuilt.integrate(f.id, drifted.at(f.id), f.cloud);
    moved.integrate(f.id, drifted.at(f.id), f.cloud);
    fresh.integrate(f.id, f.T_world_camera, f.cloud);
  }
  const MapSnapshot before = snapshot(rebuilt);
  ASSERT_FALSE(before == snapshot(fresh));
  rebuilt.clearDirty();
  rebuilt.applyPoseUpdates(truth);  // all ten, the first two bitwise unchanged: a rebuild
  for (const auto& [id, T] : truth) moved.applyPoseUpdates({{id, T}});  // one by one: moves
  EXPECT_TRUE(snapshot(rebuilt) == snapshot(fresh));
  EXPECT_TRUE(snapshot(moved) == snapshot(fresh));
  for (const auto& [k, w, n] : before.voxels) EXPECT_TRUE(rebuilt.dirtyVoxels().contains(k));
  std::vector<VoxelKey> now;
  rebuilt.forEachVoxel([&](const VoxelKey& k, const VoxelLabel&) { now.push_back(k); });
  for (const auto& k : now) EXPECT_TRUE(rebuilt.dirtyVoxels().contains(k));
  EXPECT_EQ(std::set<VoxelKey>(rebuilt.dirtyVoxels().begin(), rebuilt.dirtyVoxels().end()).size(),
            rebuilt.dirtyVoxels().size());  // each key once
  // The observer index was rebuilt too.
  for (std::size_t i = 0; i < now.size(); i += 97) {
    const std::span<const VoxelKey> probe(&now[i], std::min<std::size_t>(5, now.size() - i));
    EXPECT_EQ(rebuilt.keyframesObserving(probe), rebuilt.keyframesObservingBruteForce(probe));
  }
  // Unchanged poses only: nothing happens, nothing is dirty.
  rebuilt.clearDirty();
  rebuilt.applyPoseUpdates(truth);
  EXPECT_TRUE(rebuilt.dirtyVoxels().empty());
  // Back to the drifted poses (another rebuild), then take keyframes out.
  rebuilt.applyPoseUpdates(drifted);
  EXPECT_TRUE(snapshot(rebuilt) == before);
  for (const auto& f : frames) {
    rebuilt.deintegrate(f.id);
    if (f.id % 2 == 0) fresh.deintegrate(f.id);
  }
  EXPECT_EQ(rebuilt.numVoxels(), 0u);
  EXPECT_EQ(rebuilt.numSplitEdges(), 0u);
  EXPECT_GT(fresh.numVoxels(), 0u);
}

TEST(SemanticVoxelMap, DirtySetTracksTouchedAndRemovedVoxels) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMap map(unscaled(), labels);
  const ClassId chair = labels.requireClass("chair");
  LabeledCloud cloud;
  cloud.points.push_back(LabeledPoint{Vec3f(0.01f, 0.01f, 0.01f), 1, chair, 1.0f});
  cloud.points.push_back(LabeledPoint{Vec3f(0.02f, 0.02f, 0.02f), 1, chair, 1.0f});  // same voxel
  cloud.points.push_back(LabeledPoint{Vec3f(0.26f, 0.01f, 0.01f), 1, chair, 1.0f});
  map.integrate(1, Isometry3::Identity(), cloud);
  EXPECT_EQ(map.dirtyVoxels().size(), 2u);
  EXPECT_TRUE(map.dirtyVoxels().contains(VoxelKey{0, 0, 0}));
  EXPECT_TRUE(map.dirtyVoxels().contains(VoxelKey{5, 0, 0}));
  EXPECT_FALSE(map.dirtyVoxels().contains(VoxelKey{1, 0, 0}));
  map.clearDirty();
  EXPECT_TRUE(map.dirtyVoxels().empty());
  EXPECT_FALSE(map.dirtyVoxels().contains(VoxelKey{0, 0, 0}));
  map.integrate(2, Isometry3::Identity(), pointCloud(Vec3f(0.01f, 0.01f, 0.01f), chair));
  EXPECT_EQ(map.dirtyVoxels().size(), 1u);
  map.deintegrate(1);  // voxel (5,0,0) disappears, (0,0,0) changes
  EXPECT_EQ(map.numVoxels(), 1u);
  EXPECT_EQ(map.dirtyVoxels().size(), 2u);
  EXPECT_TRUE(map.dirtyVoxels().contains(VoxelKey{5, 0, 0}));
  EXPECT_FALSE(map.label(VoxelKey{5, 0, 0}).has_value());
  map.integrate(3, Isometry3::Identity(), pointCloud(Vec3f(0.26f, 0.01f, 0.01f), chair));
  EXPECT_EQ(map.dirtyVoxels().size(), 2u);  // re-created, listed once
}

TEST(SemanticVoxelMap, BadInputThrowsOneClearErrorAndLeavesTheMapUnchanged) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(3), labels);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);
  const MapSnapshot before = snapshot(map);
  const auto poses_before =
      std::vector<std::optional<Isometry3>>{map.pose(1), map.pose(2), map.pose(3)};

  // Duplicate id.
  EXPECT_THAT([&] { map.integrate(1, Isometry3::Identity(), frames[0].cloud); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("keyframe 1 is already")));
  // NaN pose.
  Isometry3 nan_pose = Isometry3::Identity();
  nan_pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { map.integrate(9, nan_pose, frames[0].cloud); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("keyframe 9")));
  // Unknown class id in a point (the last one, so a partial integration would show).
  LabeledCloud bad = frames[0].cloud;
  bad.points.back().class_id = 999;
  EXPECT_THAT([&] { map.integrate(10, Isometry3::Identity(), bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("unknown class id 999")));
  // Non-finite point.
  bad = frames[0].cloud;
  bad.points.back().p_S.x() = std::numeric_limits<float>::infinity();
  EXPECT_THAT([&] { map.integrate(11, Isometry3::Identity(), bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("non-finite")));
  // Pose update naming an unknown keyframe, alongside a valid one.
  std::map<KeyframeId, Isometry3> upd = {{1, Isometry3::Identity()}, {77, Isometry3::Identity()}};
  EXPECT_THAT([&] { map.applyPoseUpdates(upd); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("unknown keyframe 77")));
  // Pose update with a NaN pose, alongside a valid one.
  upd = {{1, Isometry3::Identity()}, {2, nan_pose}};
  EXPECT_THAT([&] { map.applyPoseUpdates(upd); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("keyframe 2")));
  // Non-rigid pose.
  Isometry3 scaled = Isometry3::Identity();
  scaled.linear() *= 2.0;
  upd = {{3, scaled}};
  EXPECT_THROW(map.applyPoseUpdates(upd), std::invalid_argument);
  // Unknown keyframe to de-integrate.
  EXPECT_THAT([&] { map.deintegrate(42); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("unknown keyframe 42")));

  EXPECT_TRUE(snapshot(map) == before);
  EXPECT_EQ(map.keyframes(), (std::vector<KeyframeId>{1, 2, 3}));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(map.pose(i + 1)->isApprox(*poses_before[i], 0.0));
}

TEST(SemanticVoxelMap, ConfigValidationNamesTheField) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMapConfig cfg;
  cfg.voxel_size_m = -1;
  EXPECT_THAT([&] { SemanticVoxelMap m(cfg, labels); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("voxel_size_m")));
  cfg = {};
  cfg.p_correct = 1.0;
  EXPECT_THAT([&] { SemanticVoxelMap m(cfg, labels); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("p_correct")));
  cfg.p_correct = 0.005;  // below 1/L: a label would be evidence against itself
  EXPECT_THAT([&] { SemanticVoxelMap m(cfg, labels); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("p_correct")));
  cfg = {};
  cfg.point_quantum_m = 1.0;
  EXPECT_THAT([&] { SemanticVoxelMap m(cfg, labels); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("point_quantum_m")));
}

TEST(SemanticVoxelMap, KeysCentresAndFootprint) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(4), labels);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);
  EXPECT_EQ(map.keyOf(Vec3(0.07, -0.01, 0.0)), (VoxelKey{1, -1, 0}));
  EXPECT_TRUE(map.centerOf(VoxelKey{1, -1, 0}).isApprox(Vec3(0.075, -0.025, 0.025)));
  // Every point of a keyframe lands in a voxel the map holds, observed by that keyframe.
  const auto& f = frames[1];
  std::size_t checked = 0;
  for (std::size_t i = 0; i < f.cloud.points.size(); i += 97) {
    const Vec3 p_W = f.T_world_camera * f.cloud.points[i].p_S.cast<double>();
    const VoxelKey k = map.keyOf(p_W);
    // Quantisation (voxel/16) may move a point across a face; accept the neighbour then.
    bool found = false;
    std::vector<VoxelKey> near;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) near.push_back(VoxelKey{k.x + dx, k.y + dy, k.z + dz});
    for (const VoxelKey& n : near) found = found || map.label(n).has_value();
    EXPECT_TRUE(found);
    ++checked;
  }
  EXPECT_GT(checked, 10u);
  const double per_voxel = static_cast<double>(map.voxelMemoryBytes()) / map.numVoxels();
  EXPECT_LE(per_voxel, 64.0);
  EXPECT_GT(map.keyframeMemoryBytes(), 3 * map.storedPoints(1));  // >= 3 bytes a stored point
  EXPECT_GE(map.memoryBytes(), map.voxelMemoryBytes() + map.keyframeMemoryBytes());
}

// Every key of `ref` is in `table` with its value, and forEach visits exactly `ref`.
template <typename Table>
void expectSameContents(const Table& table,
                        const std::unordered_map<std::uint64_t, std::uint32_t>& ref) {
  EXPECT_EQ(table.size(), ref.size());
  for (const auto& [k, v] : ref) {
    const std::uint32_t* found = table.find(k);
    ASSERT_NE(found, nullptr);
    EXPECT_EQ(*found, v);
  }
  std::size_t n = 0;
  table.forEach([&](std::uint64_t k, std::uint32_t v) {
    EXPECT_EQ(ref.at(k), v);
    ++n;
  });
  EXPECT_EQ(n, ref.size());
}

TEST(FlatKeyMap, MatchesStdUnorderedMapUnderRandomInsertErase) {
  FlatKeyMap<std::uint32_t> flat;
  std::unordered_map<std::uint64_t, std::uint32_t> ref;
  std::mt19937_64 rng(3);
  for (int i = 0; i < 200000; ++i) {
    const std::uint64_t k = PackedVoxelKey::pack(VoxelKey{static_cast<int>(rng() % 40) - 20,
                                                          static_cast<int>(rng() % 40) - 20,
                                                          static_cast<int>(rng() % 8)});
    if (rng() % 3 == 0) {
      EXPECT_EQ(flat.erase(k), ref.erase(k) == 1);
    } else {
      *flat.findOrInsert(k).first += 1;
      ref[k] += 1;
    }
  }
  expectSameContents(flat, ref);
}

// The blocked voxel table against std::unordered_map: random inserts and erasures in a small
// region (blocks fill, grow, shrink and empty), then every value, forEach, and an emptied table
// gives its memory back.
TEST(VoxelBlockTable, MatchesStdUnorderedMapUnderRandomInsertErase) {
  VoxelBlockTable<std::uint32_t> table;
  std::unordered_map<std::uint64_t, std::uint32_t> ref;
  std::mt19937_64 rng(5);
  auto randomKey = [&] {
    return PackedVoxelKey::pack(VoxelKey{static_cast<int>(rng() % 24) - 12,
                                         static_cast<int>(rng() % 24) - 12,
                                         static_cast<int>(rng() % 9) - 4});
  };
  for (int i = 0; i < 200000; ++i) {
    const std::uint64_t k = randomKey();
    if (rng() % 3 == 0) {
      EXPECT_EQ(table.erase(k), ref.erase(k) == 1);
    } else {
      auto [v, inserted] = table.findOrInsert(k);
      EXPECT_EQ(inserted, ref.count(k) == 0);
      *v += 1;
      ref[k] += 1;
    }
  }
  expectSameContents(table, ref);
  for (const auto& [k, v] : ref) EXPECT_TRUE(table.erase(k));
  EXPECT_TRUE(table.empty());
  EXPECT_EQ(table.find(randomKey()), nullptr);
  EXPECT_EQ(table.memoryBytes(), 0u);
}

// A pool of many small chunks (64 values each): runs are cut at chunk ends (the tail goes to the
// free lists), grown runs move across chunks, and a table cleared with clearKeepCapacity() reuses
// its chunks; contents always equal std::unordered_map's, and memory stays bounded.
TEST(VoxelBlockTable, SmallChunksMatchStdUnorderedMap) {
  VoxelBlockTable<std::uint32_t, 64 * sizeof(std::uint32_t)> table;
  std::unordered_map<std::uint64_t, std::uint32_t> ref;
  std::mt19937_64 rng(17);
  auto randomKey = [&] {
    return PackedVoxelKey::pack(VoxelKey{static_cast<int>(rng() % 40) - 20,
                                         static_cast<int>(rng() % 40) - 20,
                                         static_cast<int>(rng() % 10) - 5});
  };
  std::size_t first_round_bytes = 0;
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < 60000; ++i) {
      const std::uint64_t k = randomKey();
      if (rng() % 4 == 0) {
        EXPECT_EQ(table.erase(k), ref.erase(k) == 1);
      } else {
        auto [v, inserted] = table.findOrInsert(k);
        ASSERT_EQ(inserted, ref.count(k) == 0);
        *v += 1;
        ref[k] += 1;
      }
    }
    expectSameContents(table, ref);
    if (round == 0) first_round_bytes = table.memoryBytes();
    // Rebuilt from scratch in the same storage: the chunks are reused, not added to.
    table.clearKeepCapacity();
    ref.clear();
    EXPECT_LE(table.memoryBytes(), 2 * first_round_bytes) << "round " << round;
  }
}

// Lazy chunks (mapped in as runs are cut) hold the same contents as std::unordered_map through
// many chunk additions, erasures and a clear that keeps the storage; a pool reserved for more
// than half a chunk gets the whole chunk.
TEST(VoxelBlockTable, LazyChunksMatchStdUnorderedMap) {
  VoxelBlockTable<std::uint32_t, 64 * sizeof(std::uint32_t)> table;
  table.setLazyChunks(true);
  std::unordered_map<std::uint64_t, std::uint32_t> ref;
  std::mt19937_64 rng(23);
  for (int round = 0; round < 2; ++round) {
    for (int i = 0; i < 40000; ++i) {
      const std::uint64_t k = PackedVoxelKey::pack(VoxelKey{static_cast<int>(rng() % 40) - 20,
                                                            static_cast<int>(rng() % 40) - 20,
                                                            static_cast<int>(rng() % 10) - 5});
      if (rng() % 5 == 0) {
        EXPECT_EQ(table.erase(k), ref.erase(k) == 1);
      } else {
        auto [v, inserted] = table.findOrInsert(k);
        ASSERT_EQ(inserted, ref.count(k) == 0);
        *v += 3;
        ref[k] += 3;
      }
    }
    expectSameContents(table, ref);
    table.clearKeepCapacity();
    ref.clear();
  }
  VoxelBlockTable<std::uint32_t, 64 * sizeof(std::uint32_t)> reserved;
  reserved.reservePool(40);  // more than half of the 64-voxel chunk
  EXPECT_EQ(reserved.memoryBytes(), 64 * sizeof(std::uint32_t));
  VoxelBlockTable<std::uint32_t, 64 * sizeof(std::uint32_t)> small;
  small.reservePool(20);
  EXPECT_EQ(small.memoryBytes(), 20 * sizeof(std::uint32_t));
}

// The block-level interface: forEachBlock / findBlock see the same voxels as forEach / find, and
// a table cleared (storage kept) and rebuilt with insertBlock holds the same contents and keeps
// working under random inserts and erasures.
TEST(VoxelBlockTable, BlockInterfaceAgreesWithPerVoxelInterface) {
  using Table = VoxelBlockTable<std::uint32_t>;
  Table table;
  std::unordered_map<std::uint64_t, std::uint32_t> ref;
  std::mt19937_64 rng(11);
  auto randomKey = [&] {
    return PackedVoxelKey::pack(VoxelKey{static_cast<int>(rng() % 30) - 15,
                                         static_cast<int>(rng() % 30) - 15,
                                         static_cast<int>(rng() % 12) - 6});
  };
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t k = randomKey();
    *table.findOrInsert(k).first = static_cast<std::uint32_t>(i);
    ref[k] = static_cast<std::uint32_t>(i);
  }
  // Blocks as (key, mask, values in mask-bit order).
  std::map<std::uint64_t, std::pair<std::uint64_t, std::vector<std::uint32_t>>> blocks;
  std::size_t voxels = 0;
  table.forEachBlock([&](std::uint64_t block, std::uint64_t mask, const std::uint32_t* run) {
    ASSERT_NE(mask, 0u);
    ASSERT_EQ(Table::blockOf(block), block);
    std::vector<std::uint32_t> values;
    for (std::uint64_t m = mask; m != 0; m &= m - 1) {
      const std::uint64_t key = Table::voxelOf(block, static_cast<unsigned>(std::countr_zero(m)));
      ASSERT_EQ(Table::blockOf(key), block);
      EXPECT_EQ(ref.at(key), *run);
      values.push_back(*run++);
    }
    voxels += values.size();
    std::uint64_t found_mask = 0;
    EXPECT_NE(table.findBlock(block, found_mask), nullptr);
    EXPECT_EQ(found_mask, mask);
    blocks[block] = {mask, std::move(values)};
  });
  EXPECT_EQ(voxels, ref.size());
  std::uint64_t absent_mask = 1;
  EXPECT_EQ(table.findBlock(PackedVoxelKey::pack(VoxelKey{400, 400, 400}), absent_mask), nullptr);
  EXPECT_EQ(absent_mask, 0u);

  table.clearKeepCapacity();
  EXPECT_TRUE(table.empty());
  EXPECT_EQ(table.find(ref.begin()->first), nullptr);
  for (const auto& [block, mv] : blocks) {
    std::uint32_t* run = table.insertBlock(block, mv.first);
    std::copy(mv.second.begin(), mv.second.end(), run);
  }
  expectSameContents(table, ref);
  const auto first = *blocks.begin();
  EXPECT_THROW(table.insertBlock(first.first, first.second.first), std::logic_error);
  EXPECT_THROW(table.insertBlock(PackedVoxelKey::pack(VoxelKey{800, 0, 0}), 0),
               std::invalid_argument);
  expectSameContents(table, ref);
  for (int i = 0; i < 50000; ++i) {
    const std::uint64_t k = randomKey();
    if (rng() % 2 == 0) {
      EXPECT_EQ(table.erase(k), ref.erase(k) == 1);
    } else {
      *table.findOrInsert(k).first += 3;
      ref[k] += 3;
    }
  }
  expectSameContents(table, ref);
}

TEST(PackedVoxelKey, RoundTripsAndOrdersLikeVoxelKey) {
  const std::vector<VoxelKey> keys = {
      {-5, 3, 2},
      {-5, 3, -1},
      {0, 0, 0},
      {PackedVoxelKey::kMin, 0, 9},
      {PackedVoxelKey::kMax, PackedVoxelKey::kMax, PackedVoxelKey::kMax},
      {2, -7, 1}};
  for (const VoxelKey& a : keys) {
    EXPECT_EQ(PackedVoxelKey::unpack(PackedVoxelKey::pack(a)), a);
    EXPECT_NE(PackedVoxelKey::pack(a), PackedVoxelKey::kEmpty);
    for (const VoxelKey& b : keys) {
      EXPECT_EQ(a < b, PackedVoxelKey::pack(a) < PackedVoxelKey::pack(b));
    }
  }
  EXPECT_FALSE(PackedVoxelKey::representable(VoxelKey{PackedVoxelKey::kMax + 1, 0, 0}));
}

}  // namespace
}  // namespace g2n
