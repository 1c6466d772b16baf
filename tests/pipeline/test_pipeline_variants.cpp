// Graph variants over one map: a Graph2Nav carrying one builder per relation source gives, for
// each, the graph and observations of a pipeline of its own - on a drifted run with two pose-update
// batches (one of them moving keyframes back and leaving some poses bitwise unchanged).
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include "g2n/io/graph_json.hpp"
#include "g2n/io/run_output.hpp"
#include "g2n/pipeline/graph2nav.hpp"
#include "pipeline/synthetic_scene.hpp"

namespace g2n {
namespace {

using test::makeTwoRoomScene;
using test::renderFrame;
using test::SyntheticScene;

PipelineConfig testConfig() {
  PipelineConfig c;
  c.map.voxel_size_m = 0.05;
  c.region_interval = 7;  // regions mid-run as well
  return c;
}

SensorRig rigOf(const SyntheticScene& s) {
  SensorRig rig;
  rig.camera = s.intrinsics;
  return rig;
}

Isometry3 drift(std::size_t k) {
  const double a = 0.004 * static_cast<double>(k);
  Isometry3 D = Isometry3::Identity();
  D.linear() = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
  D.translation() = Vec3(0.02 * static_cast<double>(k), -0.01 * static_cast<double>(k), 0);
  return D;
}

// Drifted poses from keyframe 6 on; after keyframe 14 a batch corrects everything so far (the
// first six poses are sent unchanged), after the last a batch corrects the rest. feedStep adds
// keyframe k and the batch that follows it, if any.
void feedStep(Graph2Nav& g, const SyntheticScene& s, std::size_t k) {
  const std::size_t n = s.poses.size();
  const auto f = renderFrame(s, k, LabelSpace::psg());
  const Isometry3 T = k < 6 ? s.poses[k] : drift(k - 5) * s.poses[k];
  g.addKeyframe(test::makeKeyframe(s, k, f, T), f.psg);
  std::map<KeyframeId, Isometry3> batch;
  if (k == 14) {
    for (std::size_t j = 0; j <= 14; ++j) batch[j] = s.poses[j];
  } else if (k + 1 == n) {
    for (std::size_t j = 15; j < n; ++j) batch[j] = s.poses[j];
  }
  g.applyPoseUpdates(batch);
}

std::vector<GraphBuilderConfig> relationVariants() {
  std::vector<GraphBuilderConfig> v;
  for (const auto r : {RelationSource::k2d, RelationSource::k3d, RelationSource::kFused}) {
    GraphBuilderConfig c;
    c.relations = r;
    v.push_back(c);
  }
  v.back().no_fusion = true;  // and a builder-only switch
  return v;
}

TEST(PipelineVariants, SharedMapGivesEachVariantItsOwnPipelinesGraph) {
  const auto scene = makeTwoRoomScene();
  const std::size_t n = scene.poses.size();
  ASSERT_GT(n, 16u);
  const auto variants = relationVariants();
  Graph2Nav shared(testConfig(), rigOf(scene), variants);
  ASSERT_EQ(shared.numGraphs(), variants.size());
  std::vector<std::unique_ptr<Graph2Nav>> alone;
  for (const auto& v : variants) {
    PipelineConfig c = testConfig();
    c.graph = v;
    alone.push_back(std::make_unique<Graph2Nav>(c, rigOf(scene)));
  }
  auto json = [](const SceneGraph& g) { return io::graphToJson(g, LabelSpace::psg()).dump(); };
  // In lockstep: the builders' incremental state (what a live consumer reads between keyframes)
  // must match too, not only what finalize() re-derives.
  for (std::size_t k = 0; k < n; ++k) {
    feedStep(shared, scene, k);
    for (std::size_t v = 0; v < variants.size(); ++v) {
      feedStep(*alone[v], scene, k);
      ASSERT_EQ(json(shared.graph(v)), json(alone[v]->graph()))
          << "variant " << v << " after keyframe " << k;
    }
  }
  shared.finalize();
  for (std::size_t v = 0; v < variants.size(); ++v) {
    alone[v]->finalize();
    ASSERT_GT(alone[v]->graph().objects().size(), 2u);
    EXPECT_EQ(json(shared.graph(v)), json(alone[v]->graph())) << "variant " << v;
    EXPECT_EQ(io::observationsJsonl(shared.builder(v)), io::observationsJsonl(alone[v]->builder()))
        << "variant " << v;
    EXPECT_EQ(shared.builder(v).stats().segments_associated,
              alone[v]->builder().stats().segments_associated);
  }
  // The variants differ where they should (2D votes vs geometry only).
  EXPECT_NE(json(shared.graph(0)), json(shared.graph(1)));
  EXPECT_EQ(&shared.graph(), &shared.graph(0));
}

TEST(PipelineVariants, BadVariantListsAreRejected) {
  const auto scene = makeTwoRoomScene();
  EXPECT_THROW(Graph2Nav(testConfig(), rigOf(scene), std::vector<GraphBuilderConfig>{}),
               std::invalid_argument);
  auto variants = relationVariants();
  variants[1].min_overlap_fraction = 2.0;
  try {
    Graph2Nav g(testConfig(), rigOf(scene), variants);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("graph_variants[1]"), std::string::npos) << e.what();
  }
  Graph2Nav g(testConfig(), rigOf(scene), relationVariants());
  EXPECT_THROW((void)g.graph(3), std::out_of_range);
}

}  // namespace
}  // namespace g2n
