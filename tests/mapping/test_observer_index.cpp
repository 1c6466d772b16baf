// The voxel map's observer index (keyframesObserving) against a brute-force answer that
// re-projects every keyframe's stored points, after random integrate / de-integrate / pose-update
// sequences; and against one single-keyframe map per keyframe.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <random>
#include <tuple>
#include <vector>

#include "g2n/mapping/semantic_voxel_map.hpp"
#include "mapping/map_test_support.hpp"

namespace g2n {
namespace {

// Random probe sets: single voxels, runs of neighbours (one block), scattered sets in any order,
// voxels no keyframe saw.
std::vector<std::vector<VoxelKey>> probeSets(const SemanticVoxelMap& map, std::mt19937& rng) {
  std::vector<VoxelKey> all;
  map.forEachVoxel([&](const VoxelKey& k, const VoxelLabel&) { all.push_back(k); });
  std::sort(all.begin(), all.end());
  std::vector<std::vector<VoxelKey>> sets;
  if (all.empty()) return sets;
  std::uniform_int_distribution<std::size_t> pick(0, all.size() - 1);
  for (int i = 0; i < 12; ++i) sets.push_back({all[pick(rng)]});
  for (int i = 0; i < 6; ++i) {
    const VoxelKey c = all[pick(rng)];
    std::vector<VoxelKey> run;
    for (int d = -2; d <= 2; ++d) run.push_back(VoxelKey{c.x, c.y, c.z + d});
    sets.push_back(run);
  }
  for (int i = 0; i < 6; ++i) {
    std::vector<VoxelKey> scattered;
    for (int j = 0; j < 40; ++j) scattered.push_back(all[pick(rng)]);
    if (i % 2 == 0) std::sort(scattered.begin(), scattered.end());
    sets.push_back(scattered);
  }
  sets.push_back({VoxelKey{5000, 5000, 5000}, all.front()});
  sets.push_back({});
  return sets;
}

Isometry3 nudged(const Isometry3& T, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.12, 0.12);
  Isometry3 out = T;
  out.translation() += Vec3(u(rng), u(rng), 0.5 * u(rng));
  out.linear() = (Eigen::AngleAxisd(u(rng), Vec3::UnitZ()) * T.linear()).eval();
  return out;
}

TEST(ObserverIndex, MatchesBruteForceAfterRandomIntegrateDeintegrateAndPoseUpdates) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(14), labels);
  for (const unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
    std::map<KeyframeId, Isometry3> pose;  // what the map should hold
    std::size_t checks = 0;
    for (int step = 0; step < 40; ++step) {
      const int op = std::uniform_int_distribution<int>(0, 9)(rng);
      const auto& f = frames[std::uniform_int_distribution<std::size_t>(0, frames.size() - 1)(rng)];
      if (op < 5 && !pose.count(f.id)) {
        const Isometry3 T = op == 0 ? nudged(f.T_world_camera, rng) : f.T_world_camera;
        map.integrate(f.id, T, f.cloud);
        pose[f.id] = T;
      } else if (op < 7 && pose.count(f.id)) {
        map.deintegrate(f.id);
        pose.erase(f.id);
      } else if (!pose.empty()) {
        // A batch moving up to four keyframes, some of them twice over the run.
        std::map<KeyframeId, Isometry3> batch;
        for (const auto& [id, T] : pose) {
          if (std::uniform_int_distribution<int>(0, 2)(rng) == 0 && batch.size() < 4) {
            batch[id] = nudged(T, rng);
          }
        }
        map.applyPoseUpdates(batch);
        for (const auto& [id, T] : batch) pose[id] = T;
      }
      ASSERT_EQ(map.numKeyframes(), pose.size());
      for (const auto& probe : probeSets(map, rng)) {
        const auto expected = map.keyframesObservingBruteForce(probe);
        ASSERT_EQ(map.keyframesObserving(probe), expected)
            << "seed " << seed << " step " << step << " probe of " << probe.size();
        ++checks;
      }
    }
    EXPECT_GT(checks, 500u);
    // Everything out again: no keyframe observes anything.
    for (const auto& [id, T] : pose) map.deintegrate(id);
    const VoxelKey k = frames.front().cloud.points.empty()
                           ? VoxelKey{}
                           : map.keyOf(frames.front().cloud.points.front().p_S.cast<double>());
    EXPECT_TRUE(map.keyframesObserving(std::span<const VoxelKey>(&k, 1)).empty());
  }
}

// Brute force itself against one map per keyframe: a keyframe observes a voxel iff its own map
// holds it.
TEST(ObserverIndex, BruteForceMatchesSingleKeyframeMaps) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(5), labels);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  std::vector<std::unique_ptr<SemanticVoxelMap>> single;
  for (const auto& f : frames) {
    map.integrate(f.id, f.T_world_camera, f.cloud);
    single.push_back(std::make_unique<SemanticVoxelMap>(SemanticVoxelMapConfig{}, labels));
    single.back()->integrate(f.id, f.T_world_camera, f.cloud);
  }
  std::size_t n = 0;
  map.forEachVoxel([&](const VoxelKey& k, const VoxelLabel&) {
    if (++n % 97 != 0) return;
    std::vector<KeyframeId> expected;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (single[i]->label(k)) expected.push_back(frames[i].id);
    }
    const std::span<const VoxelKey> one(&k, 1);
    EXPECT_EQ(map.keyframesObservingBruteForce(one), expected);
    EXPECT_EQ(map.keyframesObserving(one), expected);
  });
  EXPECT_GT(n, 1000u);
}

// Pose updates that move a keyframe back and forth many times keep each block's entry list
// bounded (dead entries are dropped), so the index does not grow with the number of updates.
TEST(ObserverIndex, RepeatedPoseUpdatesDoNotGrowTheIndex) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(4), labels);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);
  std::mt19937 rng(7);
  std::size_t after_first = 0;
  for (int round = 0; round < 30; ++round) {
    std::map<KeyframeId, Isometry3> batch;
    for (const auto& f : frames) {
      batch[f.id] = round % 2 == 0 ? nudged(f.T_world_camera, rng) : f.T_world_camera;
    }
    map.applyPoseUpdates(batch);
    if (round == 3) after_first = map.keyframeMemoryBytes();
  }
  EXPECT_LE(map.keyframeMemoryBytes(), after_first + after_first / 2);  // without dropping: 7x
}

// forEachSplitEdgeOf(v) (the map's index of split-edge ends) lists exactly the pairs of
// forEachSplitEdge that have v as an end, and forEachStrongSplitEdgeOf(v) those of them with a
// count of at least kStrongSplitKeyframes, after random integrate / de-integrate / pose updates of
// two touching same-class instances.
TEST(SplitEdgeIndex, MatchesAWalkOverEveryEdge) {
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const std::vector<test::SceneBox> boxes = {
      {Vec3(-3, -3, -0.1), Vec3(3, 3, 0.0), labels.requireClass("floor-other-merged"), 0.9f, 1},
      {Vec3(-0.5, -0.2, 0.0), Vec3(0.0, 0.2, 0.6), chair, 0.9f, 11},
      {Vec3(0.0, -0.2, 0.0), Vec3(0.5, 0.2, 0.6), chair, 0.9f, 12},
  };
  const auto poses = test::orbit(Vec3(0, 0, 0.3), 2.0, 1.0, 8, 0.2, 2.0 * M_PI);
  const auto frames = test::renderFrames(boxes, poses, labels, 200, 150);
  using Edge = std::tuple<VoxelKey, VoxelKey, std::uint32_t>;
  std::mt19937 rng(11);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  std::map<KeyframeId, Isometry3> pose;
  std::size_t checked = 0, strong = 0;
  for (int step = 0; step < 24; ++step) {
    const auto& f = frames[std::uniform_int_distribution<std::size_t>(0, frames.size() - 1)(rng)];
    const int op = std::uniform_int_distribution<int>(0, 5)(rng);
    if (!pose.count(f.id)) {
      map.integrate(f.id, f.T_world_camera, f.cloud);
      pose[f.id] = f.T_world_camera;
    } else if (op < 2) {
      map.deintegrate(f.id);
      pose.erase(f.id);
    } else {
      std::uniform_real_distribution<double> u(-0.03, 0.03);
      Isometry3 T = pose[f.id];
      T.translation() += Vec3(u(rng), u(rng), u(rng));
      map.applyPoseUpdates({{f.id, T}});
      pose[f.id] = T;
    }
    std::map<VoxelKey, std::vector<Edge>> by_end;  // every edge under both of its ends
    map.forEachSplitEdge([&](const VoxelKey& a, const VoxelKey& b, std::uint32_t n) {
      by_end[a].emplace_back(a, b, n);
      by_end[b].emplace_back(a, b, n);
    });
    std::vector<VoxelKey> probes;
    probes.reserve(by_end.size());
    for (const auto& [end, edges] : by_end) probes.push_back(end);
    map.forEachVoxel([&](const VoxelKey& k, const VoxelLabel&) {
      if (std::uniform_int_distribution<int>(0, 200)(rng) == 0) probes.push_back(k);
    });
    for (const VoxelKey& v : probes) {
      std::vector<Edge> expected = by_end.count(v) ? by_end.at(v) : std::vector<Edge>{};
      std::vector<Edge> got;
      map.forEachSplitEdgeOf(v, [&](const VoxelKey& a, const VoxelKey& b, std::uint32_t n) {
        got.emplace_back(a, b, n);
      });
      std::sort(expected.begin(), expected.end());
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, expected) << "step " << step;
      std::vector<Edge> expected_strong, got_strong;
      for (const Edge& e : expected) {
        if (std::get<2>(e) >= SemanticVoxelMap::kStrongSplitKeyframes) expected_strong.push_back(e);
      }
      map.forEachStrongSplitEdgeOf(v, [&](const VoxelKey& a, const VoxelKey& b, std::uint32_t n) {
        got_strong.emplace_back(a, b, n);
      });
      std::sort(got_strong.begin(), got_strong.end());
      ASSERT_EQ(got_strong, expected_strong) << "step " << step;
      strong += expected_strong.size();
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(strong, 100u);
  EXPECT_GT(map.numSplitEdges(), 0u);
}

}  // namespace
}  // namespace g2n
