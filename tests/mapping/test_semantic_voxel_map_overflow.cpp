#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "g2n/mapping/semantic_voxel_map.hpp"

namespace g2n {
namespace {

// Voxels with many classes (inline slots, the overflow slot's own room and its heap array, in
// both directions) against a plain per-voxel std::map of class sums: random single-point
// keyframes integrated and de-integrated in random order, classWeights() and label() checked
// after every step, and the map empty again at the end.
TEST(SemanticVoxelMapOverflow, ManyClassesMatchPlainSumsUnderRandomIntegrateDeintegrate) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMapConfig cfg;
  cfg.scale_by_score = false;
  SemanticVoxelMap map(cfg, labels);
  const std::vector<Vec3f> points = {
      {1.01f, 1.01f, 1.01f}, {1.06f, 1.01f, 1.01f}, {2.01f, 0.51f, 0.26f}};
  // keyframe id -> (point index, class)
  std::map<KeyframeId, std::pair<std::size_t, ClassId>> live;
  std::mt19937_64 rng(17);
  KeyframeId next = 0;
  auto expected = [&](std::size_t p) {
    std::map<ClassId, std::uint32_t> sums;
    for (const auto& [id, pc] : live) {
      if (pc.first == p) sums[pc.second] += LabelFusion::kWeightUnit;
    }
    std::vector<ClassWeight> out;
    for (const auto& [c, w] : sums) out.push_back(ClassWeight{c, w});
    return out;
  };
  std::size_t max_classes = 0;
  for (int step = 0; step < 3000; ++step) {
    // Grow for a while, then shrink, then grow again: lists cross every size both ways.
    const bool growing = (step / 500) % 2 == 0;
    const bool add = live.empty() || (growing ? rng() % 5 != 0 : rng() % 5 == 0);
    if (add) {
      const std::size_t p = rng() % points.size();
      const auto c = static_cast<ClassId>(rng() % 14 * 9);
      LabeledCloud cloud;
      cloud.points.push_back(LabeledPoint{points[p], 1, c, 1.0f});
      map.integrate(next, Isometry3::Identity(), cloud);
      live[next++] = {p, c};
    } else {
      auto it = live.begin();
      std::advance(it, static_cast<long>(rng() % live.size()));
      map.deintegrate(it->first);
      live.erase(it);
    }
    for (std::size_t p = 0; p < points.size(); ++p) {
      const VoxelKey k = map.keyOf(points[p].cast<double>());
      const std::vector<ClassWeight> want = expected(p);
      ASSERT_EQ(map.classWeights(k), want) << "step " << step << " voxel " << p;
      max_classes = std::max(max_classes, want.size());
      const auto l = map.label(k);
      ASSERT_EQ(l.has_value(), !want.empty());
      if (l) {
        EXPECT_EQ(l->class_id, LabelFusion::argmax(want));
      }
    }
  }
  EXPECT_GT(max_classes, SemanticVoxelMap::kInlineLabels + 4);
  for (const auto& [id, pc] : live) map.deintegrate(id);
  EXPECT_EQ(map.numVoxels(), 0u);
}

}  // namespace
}  // namespace g2n
