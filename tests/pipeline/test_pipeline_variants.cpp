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
// first six poses are sent unchanged), after the last a batch corrects the rest.
void runDrifted(Graph2Nav& g, const SyntheticScene& s) {
  const auto& labels = LabelSpace::psg();
  const std::size_t n = s.poses.size();
  ASSERT_GT(n, 16u);
  std::map<KeyframeId, Isometry3> first, second;
  for (std::size_t k = 0; k < n; ++k) {
    const Isometry3 T = k < 6 ? s.poses[k] : drift(k - 5) * s.poses[k];
    const auto f = renderFrame(s, k, labels);
    const Keyframe kf = test::makeKeyframe(s, k, f, T);
    g.addKeyframe(kf, f.psg);
    (k <= 14 ? first : second)[kf.id] = s.poses[k];
    if (k == 14) g.applyPoseUpdates(first);
  }
  g.applyPoseUpdates(second);
  g.finalize();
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
  const auto variants = relationVariants();
  Graph2Nav shared(testConfig(), rigOf(scene), variants);
  runDrifted(shared, scene);
  ASSERT_EQ(shared.numGraphs(), variants.size());
  for (std::size_t v = 0; v < variants.size(); ++v) {
    PipelineConfig c = testConfig();
    c.graph = variants[v];
    Graph2Nav alone(c, rigOf(scene));
    runDrifted(alone, scene);
    ASSERT_GT(alone.graph().objects().size(), 2u);
    EXPECT_EQ(io::graphToJson(shared.graph(v), LabelSpace::psg()).dump(),
              io::graphToJson(alone.graph(), LabelSpace::psg()).dump())
        << "variant " << v;
    EXPECT_EQ(io::observationsJsonl(shared.builder(v)), io::observationsJsonl(alone.builder()))
        << "variant " << v;
    EXPECT_EQ(shared.builder(v).stats().segments_associated,
              alone.builder().stats().segments_associated);
  }
  // The variants differ where they should (2D votes vs geometry only).
  EXPECT_NE(io::graphToJson(shared.graph(0), LabelSpace::psg()).dump(),
            io::graphToJson(shared.graph(1), LabelSpace::psg()).dump());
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
