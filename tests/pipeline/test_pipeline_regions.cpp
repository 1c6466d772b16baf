// Graph2Nav's incremental region updates against regions segmented from scratch (all fused
// voxels) at every update: while the map grows, after pose-update batches that move a few
// keyframes and after one that moves most (the map rebuilds itself), for graph variants that
// share a grid and one with a grid of its own.
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "g2n/pipeline/graph2nav.hpp"
#include "pipeline/synthetic_scene.hpp"

namespace g2n {
namespace {

using test::makeTwoRoomScene;
using test::renderFrame;

void expectRegionsFromScratch(const Graph2Nav& g, std::size_t variant, const char* when) {
  const GraphBuilder& b = g.builder(variant);
  const SceneGraph& graph = g.graph(variant);
  const RegionSegmentation want =
      RegionSegmenter(b.config().regions, g.labels())
          .segment(g.fusedVoxels(), g.map().voxelSize(), graph.objects());
  SCOPED_TRACE(::testing::Message() << when << ", variant " << variant);
  ASSERT_EQ(graph.regions().size(), want.regions.size());
  for (const RegionNode& r : want.regions) {
    const RegionNode* q = graph.findRegion(r.id);
    ASSERT_NE(q, nullptr);
    EXPECT_EQ(q->name, r.name);
    EXPECT_EQ(q->polygon, r.polygon);
    EXPECT_EQ(q->centroid, r.centroid);
    EXPECT_EQ(q->area_m2, r.area_m2);
    EXPECT_EQ(q->objects, r.objects);
  }
  ASSERT_EQ(graph.connections().size(), want.connections.size());
  for (std::size_t c = 0; c < want.connections.size(); ++c) {
    EXPECT_EQ(graph.connections()[c].a, want.connections[c].a);
    EXPECT_EQ(graph.connections()[c].b, want.connections[c].b);
    EXPECT_EQ(graph.connections()[c].position, want.connections[c].position);
  }
  for (const auto& [id, o] : graph.objects()) {
    const auto it = want.object_region.find(id);
    EXPECT_EQ(o.region,
              it == want.object_region.end() ? std::nullopt : std::optional<RegionId>(it->second));
  }
}

TEST(PipelineRegions, IncrementalUpdatesEqualSegmentingTheWholeMap) {
  const auto scene = makeTwoRoomScene();
  const auto& labels = LabelSpace::psg();
  PipelineConfig config;
  config.map.voxel_size_m = 0.05;
  config.region_interval = 0;  // updates driven below
  std::vector<GraphBuilderConfig> variants(3, config.graph);
  variants[1].regions.door_max_width_m = 0.8;  // same cells, other 2D part: shares the grid
  variants[2].regions.cell_size_m = 0.2;       // a grid of its own
  SensorRig rig;
  rig.camera = scene.intrinsics;
  Graph2Nav g(config, rig, variants);
  auto check = [&](const char* when) {
    g.updateRegions();
    for (std::size_t v = 0; v < g.numGraphs(); ++v) expectRegionsFromScratch(g, v, when);
  };
  check("empty map");
  // Drifted poses from keyframe 6 on, corrected in two batches.
  std::vector<Isometry3> drifted = scene.poses;
  std::map<KeyframeId, Isometry3> few, most;
  for (std::size_t k = 6; k < drifted.size(); ++k) {
    Isometry3 D = Isometry3::Identity();
    D.linear() = Eigen::AngleAxisd(0.01 * static_cast<double>(k - 5), Vec3::UnitZ()).matrix();
    D.translation() = Vec3(0.03 * static_cast<double>(k - 5), 0.0, 0.0);
    drifted[k] = D * scene.poses[k];
  }
  for (std::size_t k = 0; k < scene.poses.size(); ++k) {
    const auto f = renderFrame(scene, k, labels);
    g.addKeyframe(test::makeKeyframe(scene, k, f, drifted[k]), f.psg);
    if (k % 3 == 2) check("growing");
    if (k == scene.poses.size() / 2) {
      for (std::size_t m = 6; m <= k && few.size() < 2; ++m) few[m] = scene.poses[m];
      g.applyPoseUpdates(few);  // moves two keyframes
      check("after a small batch");
    }
  }
  for (std::size_t k = 6; k < scene.poses.size(); ++k) most[k] = scene.poses[k];
  g.applyPoseUpdates(most);  // most keyframes: rebuilt from the logs
  check("after a rebuild");
  g.finalize();
  for (std::size_t v = 0; v < g.numGraphs(); ++v) expectRegionsFromScratch(g, v, "finalize");
  EXPECT_FALSE(g.graph().regions().empty());
}

}  // namespace
}  // namespace g2n
