#include <gtest/gtest.h>

#include <algorithm>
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
    out.reserve(sums.size());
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

// The slot layout is a function of the weights: the kInlineLabels classes of highest rank
// (heavier first, ties to the lower id) inline in ascending id order, the rest in the overflow.
// One voxel reaches the same weights along two random paths - different integration orders, and
// on the second path keyframes that come and go again (so classes are demoted and promoted both
// ways) - and both must end in the same inline slots, the ranked ones.
TEST(SemanticVoxelMapOverflow, InlineSlotsHoldTheHeaviestClassesWhateverThePath) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMapConfig cfg;
  cfg.scale_by_score = false;
  const Vec3f point{1.01f, 1.01f, 1.01f};
  std::mt19937_64 rng(5);
  auto slots = [&](const SemanticVoxelMap& map) {
    const VoxelKey k = map.keyOf(point.cast<double>());
    const SemanticVoxelMap::VoxelData* d = map.voxelTable().find(PackedVoxelKey::pack(k));
    EXPECT_NE(d, nullptr);
    std::vector<ClassWeight> out;
    for (int i = 0; d != nullptr && i < SemanticVoxelMap::kInlineLabels; ++i) {
      if (d->cls[i] != SemanticVoxelMap::kNoSlotClass)
        out.push_back(ClassWeight{static_cast<ClassId>(d->cls[i]), d->w[i]});
    }
    return out;
  };
  for (int trial = 0; trial < 40; ++trial) {
    // 4-9 classes with 1-6 keyframes each: many equal weights, so ties decide often.
    std::vector<ClassId> views;
    const int num_classes = 4 + static_cast<int>(rng() % 6);
    for (int c = 0; c < num_classes; ++c) {
      const auto cls = static_cast<ClassId>(rng() % 130);
      for (int v = static_cast<int>(rng() % 6); v >= 0; --v) views.push_back(cls);
    }
    SemanticVoxelMap a(cfg, labels), b(cfg, labels);
    KeyframeId next = 0;
    auto add = [&](SemanticVoxelMap& map, ClassId c) {
      LabeledCloud cloud;
      cloud.points.push_back(LabeledPoint{point, 1, c, 1.0f});
      map.integrate(next, Isometry3::Identity(), cloud);
      return next++;
    };
    std::shuffle(views.begin(), views.end(), rng);
    for (const ClassId c : views) add(a, c);
    std::shuffle(views.begin(), views.end(), rng);
    std::vector<KeyframeId> extra;
    for (const ClassId c : views) {
      add(b, c);
      if (rng() % 2 == 0) extra.push_back(add(b, static_cast<ClassId>(rng() % 130)));
      if (!extra.empty() && rng() % 3 == 0) {
        b.deintegrate(extra.back());
        extra.pop_back();
      }
    }
    for (const KeyframeId id : extra) b.deintegrate(id);

    const VoxelKey k = a.keyOf(point.cast<double>());
    std::vector<ClassWeight> ranked = a.classWeights(k);
    ASSERT_EQ(b.classWeights(k), ranked);
    std::sort(ranked.begin(), ranked.end(), [](const ClassWeight& x, const ClassWeight& y) {
      return x.weight != y.weight ? x.weight > y.weight : x.class_id < y.class_id;
    });
    ranked.resize(std::min<std::size_t>(ranked.size(), SemanticVoxelMap::kInlineLabels));
    std::sort(ranked.begin(), ranked.end(),
              [](const ClassWeight& x, const ClassWeight& y) { return x.class_id < y.class_id; });
    EXPECT_EQ(slots(a), ranked) << "trial " << trial;
    EXPECT_EQ(slots(b), ranked) << "trial " << trial;
    // forEachVoxelClass reads the argmax from the inline slots alone.
    for (const SemanticVoxelMap* m : {&a, &b}) {
      std::size_t seen = 0;
      m->forEachVoxelClass([&](const VoxelKey&, ClassId c) {
        EXPECT_EQ(c, LabelFusion::argmax(m->classWeights(k))) << "trial " << trial;
        ++seen;
      });
      EXPECT_EQ(seen, 1u);
    }
  }
}

}  // namespace
}  // namespace g2n
