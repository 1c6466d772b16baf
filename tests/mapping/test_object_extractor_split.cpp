// The extractor's segment split (object_split.hpp): same-class objects joined in the map stay
// apart when keyframes see them as separate segments; one object seen as two touching segments
// stays one.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "g2n/mapping/object_extractor.hpp"
#include "g2n/mapping/object_split.hpp"
#include "mapping/map_test_support.hpp"

namespace g2n {
namespace {

using ::testing::HasSubstr;

std::vector<const Object3D*> objectsOf(const ObjectExtractor& ex, ClassId c) {
  std::vector<const Object3D*> out;
  for (const auto& [id, o] : ex.objects()) {
    if (o.class_id == c) out.push_back(&o);
  }
  std::sort(out.begin(), out.end(),
            [](const Object3D* a, const Object3D* b) { return a->centroid.x() < b->centroid.x(); });
  return out;
}

// Two chairs 0.6 m apart (segments 11, 12) and a one-voxel bar of chair voxels on the floor
// between them (a stray third segment, 13) that joins them in same-class connectivity.
std::vector<test::SceneBox> bridgedChairs(const LabelSpace& labels, SegmentId a, SegmentId b) {
  const ClassId chair = labels.requireClass("chair");
  return {
      {Vec3(-3, -3, -0.1), Vec3(3, 3, 0.0), labels.requireClass("floor-other-merged"), 0.9f, 1},
      {Vec3(-0.8, -0.2, 0.0), Vec3(-0.3, 0.2, 0.6), chair, 0.9f, a},
      {Vec3(0.3, -0.2, 0.0), Vec3(0.8, 0.2, 0.6), chair, 0.9f, b},
      {Vec3(-0.3, -0.025, 0.0), Vec3(0.3, 0.025, 0.05), chair, 0.9f, 13},
  };
}

std::vector<Isometry3> views() { return test::orbit(Vec3(0, 0, 0.3), 2.2, 1.2, 10, 0.3, M_PI); }

TEST(ObjectExtractorSplit, SameClassObjectsJoinedByAOneVoxelBridgeStayTwo) {
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const auto frames = test::renderFrames(bridgedChairs(labels, 11, 12), views(), labels, 200, 150);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);

  ObjectExtractorConfig off;
  off.split_segments = false;
  ObjectExtractor joined(off, labels);
  joined.rebuild(map);
  ASSERT_EQ(objectsOf(joined, chair).size(), 1u)
      << "the bar must join the chairs without the split";

  ObjectExtractor split(ObjectExtractorConfig{}, labels);
  split.rebuild(map);
  const auto chairs = objectsOf(split, chair);
  ASSERT_EQ(chairs.size(), 2u);
  EXPECT_NEAR(chairs[0]->centroid.x(), -0.55, 0.1);
  EXPECT_NEAR(chairs[1]->centroid.x(), 0.55, 0.1);
  // Each chair's own voxels all went to it.
  for (const VoxelKey& k : chairs[0]->voxels) EXPECT_LT(map.centerOf(k).x(), 0.35);
  for (const VoxelKey& k : chairs[1]->voxels) EXPECT_GT(map.centerOf(k).x(), -0.35);

  // Incremental, keyframe by keyframe, equals the full pass.
  test::expectIncrementalEqualsFull(frames, ObjectExtractorConfig{}, split.objects());
}

TEST(ObjectExtractorSplit, LoopClosureGivesTheSameSplitAsAFreshBuild) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(bridgedChairs(labels, 11, 12), views(), labels, 200, 150);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  ObjectExtractor ex(ObjectExtractorConfig{}, labels);
  const auto corrections = test::integrateDrifted(map, ex, frames, 0.04, 5);
  // Half of the keyframes first, then the rest, then one taken out and put back.
  std::map<KeyframeId, Isometry3> first, second;
  for (const auto& [id, T] : corrections) (id % 2 ? first : second)[id] = T;
  map.applyPoseUpdates(first);
  ex.update(map);
  map.applyPoseUpdates(second);
  ex.update(map);
  map.deintegrate(frames[3].id);
  ex.update(map);
  map.integrate(frames[3].id, frames[3].T_world_camera, frames[3].cloud);
  ex.update(map);

  const test::FreshBuild fresh(frames, labels);
  EXPECT_TRUE(test::snapshot(map) == test::snapshot(fresh.map));
  test::expectSameObjects(ex.objects(), fresh.extractor.objects(), 1e-6);
  EXPECT_EQ(objectsOf(fresh.extractor, labels.requireClass("chair")).size(), 2u);
  // And a full pass of the corrected map agrees.
  ObjectExtractor full(ObjectExtractorConfig{}, labels);
  full.rebuild(map);
  test::expectSameObjects(full.objects(), fresh.extractor.objects(), 1e-6);
}

// One batch correcting every keyframe: the map is rebuilt from its logs (split evidence
// included), and the incremental extractor still ends with the fresh build's objects.
TEST(ObjectExtractorSplit, RebuildingLoopClosureGivesTheSameSplitAsAFreshBuild) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(bridgedChairs(labels, 11, 12), views(), labels, 200, 150);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  ObjectExtractor ex(ObjectExtractorConfig{}, labels);
  const auto corrections = test::integrateDrifted(map, ex, frames, 0.04, 5);
  ASSERT_GT(map.numSplitEdges(), 0u);
  map.applyPoseUpdates(corrections);
  ex.update(map);

  const test::FreshBuild fresh(frames, labels);
  EXPECT_TRUE(test::snapshot(map) == test::snapshot(fresh.map));
  test::expectSameObjects(ex.objects(), fresh.extractor.objects(), 1e-6);
  EXPECT_EQ(objectsOf(ex, labels.requireClass("chair")).size(), 2u);
}

// The split's per-keyframe lookup points into the extractor's own witnesses: a copy, used after
// the original is gone, must not read the original's (ASan catches a stale pointer here).
TEST(ObjectExtractorSplit, ACopiedExtractorSplitsAsTheOriginal) {
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const auto frames = test::renderFrames(bridgedChairs(labels, 11, 12), views(), labels, 200, 150);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  std::optional<ObjectExtractor> original(std::in_place, ObjectExtractorConfig{}, labels);
  for (const auto& f : frames) {
    map.integrate(f.id, f.T_world_camera, f.cloud);
    original->update(map);
  }
  ASSERT_EQ(objectsOf(*original, chair).size(), 2u);
  ObjectExtractor copy = *original;
  const std::map<ObjectId, Object3D> before = original->objects();
  original.reset();
  copy.rebuild(map);
  test::expectSameObjects(copy.objects(), before);
}

TEST(ObjectExtractorSplit, OneObjectSeenAsTwoTouchingSegmentsStaysOne) {
  // One chair whose mask every keyframe cuts in two (segments 11 | 12 at x = 0): the two
  // segments touch in 3D, so they are one object's pieces, not two objects.
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const std::vector<test::SceneBox> boxes = {
      {Vec3(-3, -3, -0.1), Vec3(3, 3, 0.0), labels.requireClass("floor-other-merged"), 0.9f, 1},
      {Vec3(-0.3, -0.2, 0.0), Vec3(0.0, 0.2, 0.6), chair, 0.9f, 11},
      {Vec3(0.0, -0.2, 0.0), Vec3(0.3, 0.2, 0.6), chair, 0.9f, 12},
  };
  const auto frames = test::renderFrames(boxes, views(), labels, 200, 150);
  SemanticVoxelMapConfig mc;
  mc.record_instance_evidence = false;  // the contact-edge split would cut this pair
  SemanticVoxelMap map(mc, labels);
  for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);
  ObjectExtractor ex(ObjectExtractorConfig{}, labels);
  ex.rebuild(map);
  EXPECT_EQ(objectsOf(ex, chair).size(), 1u);
}

TEST(ObjectExtractorSplit, OneKeyframeAloneDoesNotCut) {
  // The bridged chairs, but only one keyframe shows them as two segments (the others as one
  // segment, 11): fewer keyframes than segment_min_support agree, so they stay one object.
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const auto poses = views();
  auto frames = test::renderFrames(bridgedChairs(labels, 11, 11), poses, labels, 200, 150);
  const auto two =
      test::renderFrames(bridgedChairs(labels, 11, 12), {poses[4]}, labels, 200, 150, frames[4].id);
  frames[4] = two[0];
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);
  ObjectExtractor ex(ObjectExtractorConfig{}, labels);
  ex.rebuild(map);
  EXPECT_EQ(objectsOf(ex, chair).size(), 1u);
  ObjectExtractorConfig one;
  one.segment_min_support = 1;
  ObjectExtractor ex1(one, labels);
  ex1.rebuild(map);
  EXPECT_EQ(objectsOf(ex1, chair).size(), 2u);
}

TEST(SplitComponent, CutsALineBetweenTwoSampleSetsAndNeedsSupport) {
  // 30 voxels in a row along x; witnesses hold samples at both ends.
  std::vector<std::uint64_t> keys;
  for (int x = 0; x < 30; ++x) keys.push_back(PackedVoxelKey::pack(x, 0, 0));
  std::vector<std::uint32_t> left = {0, 1, 2, 3, 4, 5}, right = {24, 25, 26, 27, 28, 29};
  SegmentSplitRule rule;
  std::vector<std::uint32_t> part;
  // One keyframe: below min_support (2).
  EXPECT_EQ(splitComponent(keys, {SplitWitness{7, left, right}}, rule, part), 1u);
  EXPECT_EQ(std::count(part.begin(), part.end(), 0u), 30);
  const std::vector<SplitWitness> two = {SplitWitness{7, left, right},
                                         SplitWitness{9, right, left}};
  ASSERT_EQ(splitComponent(keys, two, rule, part), 2u);
  for (int x = 0; x < 30; ++x) EXPECT_EQ(part[x], x < 15 ? 0u : 1u) << x;
  // Deterministic: the same input gives the same parts.
  std::vector<std::uint32_t> again;
  splitComponent(keys, two, rule, again);
  EXPECT_EQ(part, again);
  // Too few samples inside: no cut.
  rule.min_samples = 7;
  EXPECT_EQ(splitComponent(keys, two, rule, part), 1u);
}

TEST(SplitComponent, DisagreeingWitnessesDoNotCut) {
  std::vector<std::uint64_t> keys;
  for (int x = 0; x < 30; ++x) keys.push_back(PackedVoxelKey::pack(x, 0, 0));
  // Keyframe 1 separates the two ends; keyframe 2 separates the middle from the ends - its
  // segments straddle any cut keyframe 1 suggests, and vice versa.
  const std::vector<SplitWitness> w = {
      SplitWitness{1, {0, 1, 2, 3, 4, 5}, {24, 25, 26, 27, 28, 29}},
      SplitWitness{2, {12, 13, 14, 15, 16, 17}, {0, 1, 2, 27, 28, 29}},
  };
  std::vector<std::uint32_t> part;
  EXPECT_EQ(splitComponent(keys, w, SegmentSplitRule{}, part), 1u);
}

TEST(SplitComponent, SamplesApartUsesTheChebyshevGap) {
  const std::vector<std::uint64_t> a = {PackedVoxelKey::pack(0, 0, 0)};
  EXPECT_FALSE(samplesApart(a, {PackedVoxelKey::pack(2, 1, -2)}, 2));
  EXPECT_TRUE(samplesApart(a, {PackedVoxelKey::pack(3, 0, 0)}, 2));
  EXPECT_TRUE(samplesApart(a, {PackedVoxelKey::pack(-1, 3, 0)}, 2));
}

TEST(ObjectExtractorSplit, ConfigErrorsNameTheField) {
  const LabelSpace& labels = LabelSpace::psg();
  auto expectError = [&](ObjectExtractorConfig c, const std::string& field) {
    try {
      ObjectExtractor ex(c, labels);
      ADD_FAILURE() << "no error for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(field));
    }
  };
  ObjectExtractorConfig c;
  c.segment_samples = 0;
  expectError(c, "segment_samples");
  c = {};
  c.segment_min_samples = 0;
  expectError(c, "segment_min_samples");
  c = {};
  c.segment_gap_voxels = -1;
  expectError(c, "segment_gap_voxels");
  c = {};
  c.segment_min_support = 0;
  expectError(c, "segment_min_support");
  c = {};
  c.segment_majority = 0.5;
  expectError(c, "segment_majority");
  c.segment_majority = std::nan("");
  expectError(c, "segment_majority");
}

}  // namespace
}  // namespace g2n
