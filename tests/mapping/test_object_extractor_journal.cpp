// The map's keyframe journal and the extractor's use of it: syncKeyframes() takes only the new
// journal entries while nothing was removed or moved, and must then know exactly the keyframes a
// full walk would find.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "g2n/mapping/object_extractor.hpp"
#include "mapping/map_test_support.hpp"

namespace g2n {
namespace {

TEST(SemanticVoxelMapJournal, ListsAddsInOrderAndCountsRemovalsAndMoves) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(4), labels);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  EXPECT_TRUE(map.keyframesAdded().empty());
  for (auto it = frames.rbegin(); it != frames.rend(); ++it)
    map.integrate(it->id, it->T_world_camera, it->cloud);
  EXPECT_EQ(map.keyframesAdded(), (std::vector<KeyframeId>{4, 3, 2, 1}));
  EXPECT_EQ(map.keyframeEdits(), 0u);
  // A failed integrate (duplicate id) adds nothing.
  EXPECT_THROW(map.integrate(2, frames[1].T_world_camera, frames[1].cloud), std::invalid_argument);
  EXPECT_EQ(map.keyframesAdded().size(), 4u);
  // A bitwise unchanged pose moves nothing; a changed one is an edit.
  map.applyPoseUpdates({{3, frames[2].T_world_camera}});
  EXPECT_EQ(map.keyframeEdits(), 0u);
  map.applyPoseUpdates({{3, test::drifted(frames[2].T_world_camera, 0.02, 7)}});
  EXPECT_EQ(map.keyframeEdits(), 1u);
  map.deintegrate(2);
  EXPECT_EQ(map.keyframeEdits(), 2u);
  map.integrate(2, frames[1].T_world_camera, frames[1].cloud);
  EXPECT_EQ(map.keyframesAdded(), (std::vector<KeyframeId>{4, 3, 2, 1, 2}));
  // Copies keep the instance id; every constructed map has its own.
  const SemanticVoxelMap copy = map;
  EXPECT_EQ(copy.instanceId(), map.instanceId());
  const SemanticVoxelMap other(SemanticVoxelMapConfig{}, labels);
  EXPECT_NE(other.instanceId(), map.instanceId());
}

// Two tables (segments 21, 22) joined by a low bar of table voxels (segment 23): one component
// that only the segment split cuts, which reads the witnesses of the keyframes syncKeyframes()
// reports as new.
std::vector<test::SceneBox> bridgedTables(const LabelSpace& labels) {
  const ClassId table = labels.requireClass("dining table");
  return {
      {Vec3(-3, -3, -0.1), Vec3(3, 3, 0.0), labels.requireClass("floor-other-merged"), 0.9f, 1},
      {Vec3(-1.0, -0.3, 0.0), Vec3(-0.35, 0.3, 0.7), table, 0.9f, 21},
      {Vec3(0.35, -0.3, 0.0), Vec3(1.0, 0.3, 0.7), table, 0.9f, 22},
      {Vec3(-0.35, -0.05, 0.0), Vec3(0.35, 0.05, 0.1), table, 0.9f, 23},
  };
}

// Random edits (adds in any id order, removals, re-adds of a removed id, pose changes) with an
// update after each: the objects, keyframe lists included, equal a fresh full clustering.
void expectRandomEditsMatchRebuilds(const std::vector<test::SceneFrame>& frames, unsigned seed) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  ObjectExtractor ex(ObjectExtractorConfig{}, labels);
  std::mt19937 rng(seed);
  std::vector<std::size_t> order(frames.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<std::size_t> in;  // frames in the map
  for (int step = 0; step < 28; ++step) {
    const int action = static_cast<int>(rng() % 6);
    if ((action < 3 || in.size() < 2) && !order.empty()) {
      in.push_back(order.back());
      map.integrate(frames[order.back()].id, frames[order.back()].T_world_camera,
                    frames[order.back()].cloud);
      order.pop_back();
    } else if (action == 3 && !in.empty()) {
      const std::size_t pick = rng() % in.size();
      map.deintegrate(frames[in[pick]].id);
      order.insert(order.begin(), in[pick]);  // may come back later
      in.erase(in.begin() + static_cast<std::ptrdiff_t>(pick));
    } else if (!in.empty()) {
      const std::size_t f = in[rng() % in.size()];
      map.applyPoseUpdates({{frames[f].id, test::drifted(frames[f].T_world_camera, 0.03, step)}});
    }
    ex.update(map);
    SCOPED_TRACE("step " + std::to_string(step));
    ObjectExtractor fresh(ObjectExtractorConfig{}, labels);
    fresh.rebuild(map);
    test::expectSameObjects(ex.objects(), fresh.objects(), 1e-9);
  }
}

TEST(ObjectExtractorJournal, RandomKeyframeEditsMatchAFreshRebuild) {
  const LabelSpace& labels = LabelSpace::psg();
  expectRandomEditsMatchRebuilds(
      test::renderFrames(test::roomBoxes(labels), test::roomPoses(12), labels), 11);
}

TEST(ObjectExtractorJournal, RandomKeyframeEditsMatchAFreshRebuildWithSegmentSplits) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames =
      test::renderFrames(bridgedTables(labels),
                         test::orbit(Vec3(0, 0, 0.35), 2.4, 1.3, 12, 0.3, M_PI), labels, 200, 150);
  // The scene needs the split: without it the tables are one object.
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);
  ObjectExtractorConfig off;
  off.split_segments = false;
  ObjectExtractor joined(off, labels), split(ObjectExtractorConfig{}, labels);
  joined.rebuild(map);
  split.rebuild(map);
  const ClassId table = labels.requireClass("dining table");
  auto tables = [&](const ObjectExtractor& e) {
    std::size_t n = 0;
    for (const auto& [id, o] : e.objects()) n += o.class_id == table ? 1 : 0;
    return n;
  };
  ASSERT_EQ(tables(joined), 1u);
  ASSERT_EQ(tables(split), 2u);
  for (const unsigned seed : {3u, 4u}) expectRandomEditsMatchRebuilds(frames, seed);
}

// One extractor switched between two maps (a copy that then diverges), rebuilt on each and then
// updated with one more keyframe: it must follow the map it is given, not the journal of the
// one before (the journal is read only for the map, and the map instance, it last walked).
TEST(ObjectExtractorJournal, SwitchingMapsFollowsTheMapGiven) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto frames = test::renderFrames(test::roomBoxes(labels), test::roomPoses(12), labels);
  auto add = [&](SemanticVoxelMap& m, std::size_t i) {
    m.integrate(frames[i].id, frames[i].T_world_camera, frames[i].cloud);
  };
  SemanticVoxelMap a(SemanticVoxelMapConfig{}, labels);
  ObjectExtractor ex(ObjectExtractorConfig{}, labels);
  for (std::size_t i = 0; i < 4; ++i) add(a, i);
  ex.update(a);
  SemanticVoxelMap b = a;
  for (std::size_t i = 4; i < 8; ++i) add(b, i);
  add(a, 8);
  std::size_t next_a = 9, next_b = 10;
  for (SemanticVoxelMap* m : {&b, &a, &b}) {
    ex.rebuild(*m);
    m->clearDirty();
    add(*m, m == &a ? next_a++ : next_b++);
    ex.update(*m);
    ObjectExtractor fresh(ObjectExtractorConfig{}, labels);
    fresh.rebuild(*m);
    test::expectSameObjects(ex.objects(), fresh.objects(), 1e-9);
  }
}

}  // namespace
}  // namespace g2n
