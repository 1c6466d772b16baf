// The pipeline's reused buffers and its fused-voxel export: a reused projection buffer gives the
// same cloud as a fresh one, and fusedVoxels() is every labeled voxel once, in key order, wherever
// the map lies (negative coordinates included).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "g2n/mapping/label_projector.hpp"
#include "g2n/mapping/object_extractor.hpp"
#include "g2n/pipeline/graph2nav.hpp"
#include "mapping/same_objects.hpp"
#include "pipeline/synthetic_scene.hpp"

namespace g2n {
namespace {

bool samePoint(const LabeledPoint& a, const LabeledPoint& b) {
  return a.p_S == b.p_S && a.segment == b.segment && a.class_id == b.class_id && a.score == b.score;
}

TEST(PipelineBuffers, ReusedProjectionBufferMatchesFreshCloud) {
  const auto scene = test::makeTwoRoomScene();
  const auto& labels = LabelSpace::psg();
  const PinholeCamera camera(scene.intrinsics);
  LabelProjectorConfig config;
  config.min_score = 0.5f;  // drops some segments, so the counters differ between frames
  const LabelProjector projector(config);
  LabeledCloud reused;
  // Three views in a row: each time the buffer still holds the previous view's points.
  for (const std::size_t k : {std::size_t{3}, std::size_t{0}, std::size_t{7}}) {
    const auto frame = test::renderFrame(scene, k, labels);
    const LabeledCloud fresh = projector.fromDepth(camera, frame.depth, frame.psg, labels);
    projector.fromDepth(camera, frame.depth, frame.psg, labels, reused);
    ASSERT_EQ(reused.points.size(), fresh.points.size()) << "view " << k;
    EXPECT_TRUE(
        std::equal(reused.points.begin(), reused.points.end(), fresh.points.begin(), samePoint))
        << "view " << k;
    EXPECT_EQ(reused.stats.input, fresh.stats.input);
    EXPECT_EQ(reused.stats.kept, fresh.stats.kept);
    EXPECT_EQ(reused.stats.out_of_range, fresh.stats.out_of_range);
    EXPECT_EQ(reused.stats.void_label, fresh.stats.void_label);
    EXPECT_EQ(reused.stats.low_score, fresh.stats.low_score);
  }
}

TEST(PipelineBuffers, ReusedProjectionBufferStillRejectsUnlistedPixels) {
  const auto scene = test::makeTwoRoomScene();
  const auto& labels = LabelSpace::psg();
  const PinholeCamera camera(scene.intrinsics);
  auto frame = test::renderFrame(scene, 0, labels);
  LabeledCloud reused;
  LabelProjector().fromDepth(camera, frame.depth, frame.psg, labels, reused);
  frame.psg.segment_ids(5, 5) = 999'999;
  frame.depth(5, 5) = 2.0f;
  EXPECT_THROW(LabelProjector().fromDepth(camera, frame.depth, frame.psg, labels, reused),
               std::invalid_argument);
}

// The pipeline's map lists the dirty voxels of the extractor's object classes from its first
// keyframe on, so no update reads the whole dirty set; the objects are those of a full pass.
TEST(PipelineBuffers, MapWatchesTheObjectClassesFromTheStart) {
  const auto scene = test::makeTwoRoomScene();
  const auto& labels = LabelSpace::psg();
  PipelineConfig config;
  config.region_interval = 0;
  SensorRig rig;
  rig.camera = scene.intrinsics;
  Graph2Nav pipeline(config, rig, labels);
  const DirtyVoxelSet& dirty = pipeline.map().dirtyVoxels();
  EXPECT_TRUE(dirty.watchedComplete());
  ASSERT_EQ(dirty.watchedClasses().size(), labels.numClasses());
  for (std::size_t c = 0; c < labels.numClasses(); ++c) {
    EXPECT_EQ(dirty.watchedClasses()[c] != 0,
              pipeline.extractor().isObjectClass(static_cast<ClassId>(c)))
        << labels.className(static_cast<ClassId>(c));
  }
  for (std::size_t k = 0; k < scene.poses.size(); k += 5) {
    const auto f = test::renderFrame(scene, k, labels);
    pipeline.addKeyframe(test::makeKeyframe(scene, k, f, scene.poses[k]), f.psg);
    EXPECT_TRUE(pipeline.map().dirtyVoxels().watchedComplete()) << "keyframe " << k;
  }
  ObjectExtractor fresh(config.objects, labels);
  fresh.rebuild(pipeline.map());
  ASSERT_GT(fresh.objects().size(), 3u);
  test::expectSameObjects(pipeline.extractor().objects(), fresh.objects());
}

class FusedVoxels : public ::testing::TestWithParam<double> {};

TEST_P(FusedVoxels, EveryLabeledVoxelOnceInKeyOrder) {
  const auto scene = test::makeTwoRoomScene();
  const auto& labels = LabelSpace::psg();
  PipelineConfig config;
  config.map.voxel_size_m = 0.05;
  config.region_interval = 0;
  SensorRig rig;
  rig.camera = scene.intrinsics;
  Graph2Nav pipeline(config, rig, labels);
  // The whole trajectory moved by the parameter: the map's keys are negative, mixed or positive.
  Isometry3 shift = Isometry3::Identity();
  shift.translation() = Vec3(GetParam(), -GetParam(), 0.0);
  for (std::size_t k = 0; k < scene.poses.size(); k += 4) {
    const auto f = test::renderFrame(scene, k, labels);
    pipeline.addKeyframe(test::makeKeyframe(scene, k, f, shift * scene.poses[k]), f.psg);
  }
  std::vector<RegionVoxel> expected;
  pipeline.map().forEachVoxel([&](const VoxelKey& key, const VoxelLabel& l) {
    if (l.class_id != kNoClass) expected.push_back(RegionVoxel{key, l.class_id});
  });
  ASSERT_GT(expected.size(), 1000u);
  std::sort(expected.begin(), expected.end(),
            [](const RegionVoxel& a, const RegionVoxel& b) { return a.key < b.key; });
  const auto voxels = pipeline.fusedVoxels();
  ASSERT_EQ(voxels.size(), expected.size());
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    ASSERT_EQ(voxels[i].key, expected[i].key) << "voxel " << i;
    ASSERT_EQ(voxels[i].class_id, expected[i].class_id) << "voxel " << i;
  }
  // Downsampled: every kept key is a multiple of the stride and the order is still strict.
  const auto coarse = pipeline.fusedVoxels(3);
  ASSERT_FALSE(coarse.empty());
  for (std::size_t i = 0; i < coarse.size(); ++i) {
    EXPECT_EQ(((coarse[i].key.x % 3) + 3) % 3, 0);
    EXPECT_EQ(((coarse[i].key.z % 3) + 3) % 3, 0);
    if (i > 0) {
      ASSERT_LT(coarse[i - 1].key, coarse[i].key) << "voxel " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shifts, FusedVoxels, ::testing::Values(0.0, -250.0, 3.0, 1.0e4));

}  // namespace
}  // namespace g2n
