// End to end on an analytic two-room world: objects, relations, regions, label check, loop-closure
// equivalence, bad input.
#include <gtest/gtest.h>

#include <cmath>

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
  c.region_interval = 0;
  return c;
}

SensorRig rigOf(const SyntheticScene& s) {
  SensorRig rig;
  rig.camera = s.intrinsics;
  return rig;
}

// Runs the whole scene; `poses` replaces the true poses (drift), `updates` applied at the end.
void runScene(Graph2Nav& g, const SyntheticScene& s, const std::vector<Isometry3>& poses) {
  const auto& labels = LabelSpace::psg();
  for (std::size_t k = 0; k < s.poses.size(); ++k) {
    const auto f = renderFrame(s, k, labels);
    g.addKeyframe(test::makeKeyframe(s, k, f, poses[k]), f.psg);
  }
}

const ObjectNode* findNear(const SceneGraph& g, const std::string& cls, const Vec3& c, double tol) {
  const ObjectNode* best = nullptr;
  double best_d = tol;
  for (const auto& [id, o] : g.objects()) {
    if (o.class_name != cls) continue;
    const double d = (o.centroid - c).norm();
    if (d <= best_d) best_d = d, best = &o;
  }
  return best;
}

bool hasRelation(const SceneGraph& g, ObjectId s, const std::string& pred, ObjectId o) {
  for (const auto& r : g.relations()) {
    if (r.subject == s && r.object == o && r.predicate_name == pred) return true;
  }
  return false;
}

class SyntheticPipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new SyntheticScene(makeTwoRoomScene());
    pipeline_ = new Graph2Nav(testConfig(), rigOf(*scene_));
    runScene(*pipeline_, *scene_, scene_->poses);
    pipeline_->finalize();
  }
  static void TearDownTestSuite() {
    delete pipeline_;
    delete scene_;
  }
  static SyntheticScene* scene_;
  static Graph2Nav* pipeline_;
};
SyntheticScene* SyntheticPipeline::scene_ = nullptr;
Graph2Nav* SyntheticPipeline::pipeline_ = nullptr;

TEST_F(SyntheticPipeline, FindsLargeObjectsWithClassAndCentroid) {
  const auto& g = pipeline_->graph();
  std::size_t large = 0, found = 0;
  for (const auto& b : scene_->boxes) {
    if (!b.large) continue;
    ++large;
    const auto* o = findNear(g, b.class_name, b.center(), 0.3);
    if (o) {
      ++found;
      EXPECT_TRUE(o->is_large) << b.class_name;
    } else {
      ADD_FAILURE() << "no " << b.class_name << " within 0.3 m of the box centre";
    }
  }
  EXPECT_GE(static_cast<double>(found), 0.9 * static_cast<double>(large));
  if (HasFailure()) {
    for (const auto& [id, o] : g.objects()) {
      std::printf("  %s c=(%.2f %.2f %.2f) min=(%.2f %.2f %.2f) max=(%.2f %.2f %.2f) n=%zu\n",
                  o.name.c_str(), o.centroid.x(), o.centroid.y(), o.centroid.z(), o.aabb.min.x(),
                  o.aabb.min.y(), o.aabb.min.z(), o.aabb.max.x(), o.aabb.max.y(), o.aabb.max.z(),
                  o.voxel_count);
    }
    for (const auto& [id, r] : g.regions()) {
      std::printf("  region %s c=(%.2f %.2f) area=%.1f\n", r.name.c_str(), r.centroid.x(),
                  r.centroid.y(), r.area_m2);
    }
  }
}

TEST_F(SyntheticPipeline, RecoversTrueRelations) {
  const auto& g = pipeline_->graph();
  for (const auto& r : scene_->relations) {
    const auto& s = scene_->boxes[r.subject];
    const auto& o = scene_->boxes[r.object];
    const auto* so = findNear(g, s.class_name, s.center(), 0.3);
    const auto* oo = findNear(g, o.class_name, o.center(), 0.3);
    ASSERT_TRUE(so && oo) << s.class_name << " / " << o.class_name;
    EXPECT_TRUE(hasRelation(g, so->id, r.predicate, oo->id))
        << so->name << " " << r.predicate << " " << oo->name;
    // Evidence: every keyframe voting also saw both.
    const auto& b = pipeline_->builder();
    const auto p = LabelSpace::psg().requirePredicate(r.predicate);
    EXPECT_GT(b.support(so->id, p, oo->id), 0u);
    EXPECT_LE(b.support(so->id, p, oo->id), b.covisibility(so->id, oo->id));
  }
}

TEST_F(SyntheticPipeline, RegionsAreTheRoomsConnectedByTheDoor) {
  const auto& g = pipeline_->graph();
  ASSERT_EQ(g.regions().size(), 2u);
  std::map<std::string, const RegionNode*> by_name;
  for (const auto& [id, r] : g.regions()) by_name[r.name] = &r;
  ASSERT_TRUE(by_name.count("kitchen")) << "regions: " << g.regions().begin()->second.name;
  ASSERT_TRUE(by_name.count("bedroom"));
  EXPECT_EQ(by_name["kitchen"]->kind, RegionKind::kRoom);
  EXPECT_LT(by_name["kitchen"]->centroid.x(), 6.0);
  EXPECT_GT(by_name["bedroom"]->centroid.x(), 6.0);
  ASSERT_EQ(g.connections().size(), 1u);
  const auto& c = g.connections().front();
  EXPECT_EQ(c.via, "door");
  EXPECT_NEAR(c.position.x(), 6.0, 0.4);
  EXPECT_NEAR(c.position.y(), 2.5, 0.4);
  // Objects belong to the room holding their centroid.
  for (const auto& [id, o] : g.objects()) {
    if (!o.is_large) continue;
    ASSERT_TRUE(o.region.has_value()) << o.name;
    const std::string expected = o.centroid.x() < 6.0 ? "kitchen" : "bedroom";
    EXPECT_EQ(g.findRegion(*o.region)->name, expected) << o.name;
  }
  EXPECT_EQ(g.site().regions.size(), 2u);
}

TEST_F(SyntheticPipeline, LatencyStagesRecorded) {
  for (const char* stage : {"projection", "fusion", "extraction", "graph", "total"}) {
    EXPECT_EQ(pipeline_->latency().summary(stage).count, scene_->poses.size()) << stage;
  }
  const auto t = pipeline_->latency().summary("total");
  EXPECT_LE(t.p50_ms, t.p95_ms);
  EXPECT_LE(t.p95_ms, t.max_ms);
  // The same stages on the thread-CPU clock, one sample per keyframe each.
  EXPECT_EQ(pipeline_->cpuLatency().stages(), pipeline_->latency().stages());
  for (const auto& stage : pipeline_->latency().stages()) {
    EXPECT_EQ(pipeline_->cpuLatency().summary(stage).count,
              pipeline_->latency().summary(stage).count)
        << stage;
  }
  const auto c = pipeline_->cpuLatency().summary("total");
  EXPECT_GT(c.max_ms, 0.0);
  EXPECT_LE(c.p50_ms, c.p95_ms);
  EXPECT_LE(c.p95_ms, c.max_ms);
}

// A drifted run corrected by one pose-update batch gives the graph of a run on the true poses.
TEST(SyntheticPipelineLoopClosure, DriftedRunPlusPoseUpdatesEqualsCorrectedRun) {
  const auto scene = makeTwoRoomScene();
  Graph2Nav truth(testConfig(), rigOf(scene));
  runScene(truth, scene, scene.poses);
  truth.finalize();

  std::vector<Isometry3> drifted = scene.poses;
  std::map<KeyframeId, Isometry3> corrections;
  for (std::size_t k = 10; k < drifted.size(); ++k) {
    const double a = 0.004 * static_cast<double>(k - 9);
    Isometry3 D = Isometry3::Identity();
    D.linear() = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
    D.translation() =
        Vec3(0.02 * static_cast<double>(k - 9), -0.01 * static_cast<double>(k - 9), 0);
    drifted[k] = D * scene.poses[k];
    corrections[k] = scene.poses[k];
  }
  Graph2Nav corrected(testConfig(), rigOf(scene));
  runScene(corrected, scene, drifted);
  corrected.applyPoseUpdates(corrections);
  corrected.finalize();

  const auto& a = truth.graph();
  const auto& b = corrected.graph();
  ASSERT_EQ(a.objects().size(), b.objects().size());
  std::map<ObjectId, ObjectId> id_map;  // truth → corrected, by class and centroid
  for (const auto& [id, o] : a.objects()) {
    const auto* m = findNear(b, o.class_name, o.centroid, 1e-6);
    ASSERT_TRUE(m) << o.name;
    EXPECT_EQ(m->voxel_count, o.voxel_count) << o.name;
    EXPECT_EQ(m->observations, o.observations) << o.name;
    EXPECT_EQ(m->is_large, o.is_large);
    id_map[id] = m->id;
  }
  ASSERT_EQ(a.relations().size(), b.relations().size());
  for (const auto& r : a.relations()) {
    bool match = false;
    for (const auto& q : b.relations()) {
      if (q.subject == id_map[r.subject] && q.object == id_map[r.object] &&
          q.predicate == r.predicate) {
        match = true;
        EXPECT_EQ(q.support, r.support);
        EXPECT_EQ(q.covisible, r.covisible);
        EXPECT_NEAR(q.confidence, r.confidence, 1e-9);
        EXPECT_EQ(q.source, r.source);
      }
    }
    EXPECT_TRUE(match) << r.predicate_name;
  }
  ASSERT_EQ(a.regions().size(), b.regions().size());
  for (const auto& [id, r] : a.regions()) {
    const auto* q = b.findRegion(id);
    ASSERT_TRUE(q);
    EXPECT_EQ(q->name, r.name);
    EXPECT_EQ(q->polygon.size(), r.polygon.size());
    EXPECT_EQ(q->objects.size(), r.objects.size());
  }
  EXPECT_EQ(a.connections().size(), b.connections().size());
}

// The 2D graph calls the chair a couch in a third of the keyframes; the fused class corrects it.
TEST(SyntheticPipelineLabelCheck, CorrectsMinorityLabels) {
  const auto scene = makeTwoRoomScene();
  const auto& labels = LabelSpace::psg();
  const auto chair = scene.index("chair");
  for (const bool no_fusion : {false, true}) {
    PipelineConfig cfg = testConfig();
    cfg.graph.no_fusion = no_fusion;
    Graph2Nav g(cfg, rigOf(scene));
    for (std::size_t k = 0; k < scene.poses.size(); ++k) {
      const auto f = renderFrame(scene, k, labels, [&](std::size_t i) {
        return i == chair && k % 3 == 2 ? std::string("couch") : scene.boxes[i].class_name;
      });
      g.addKeyframe(test::makeKeyframe(scene, k, f, scene.poses[k]), f.psg);
    }
    g.finalize();
    const auto* o = findNear(g.graph(), "chair", scene.boxes[chair].center(), 0.3);
    ASSERT_TRUE(o);
    if (no_fusion) {
      EXPECT_EQ(g.builder().stats().labels_corrected, 0u);
    } else {
      EXPECT_GT(g.builder().stats().labels_corrected, 0u);
      for (const auto& [id, r] : g.builder().keyframes()) {
        for (const auto& s : r.segments) {
          if (s.object == o->id) {
            EXPECT_EQ(s.class_id, labels.requireClass("chair"));
          }
        }
      }
    }
  }
}

TEST(SyntheticPipelineBadInput, RejectsBrokenGraphsAndKeepsState) {
  const auto scene = makeTwoRoomScene(80, 60);
  const auto& labels = LabelSpace::psg();
  Graph2Nav g(testConfig(), rigOf(scene));
  auto f = renderFrame(scene, 0, labels);
  const auto kf = test::makeKeyframe(scene, 0, f, scene.poses[0]);

  auto bad_rel = f.psg;
  bad_rel.relations.push_back({0, bad_rel.segments.size() + 3, 0, 0.5f});
  EXPECT_THROW(g.addKeyframe(kf, bad_rel), std::invalid_argument);

  auto unknown_pixel = f.psg;
  unknown_pixel.segment_ids(10, 10) = 4242;  // a pixel id no segment lists
  EXPECT_THROW(g.addKeyframe(kf, unknown_pixel), std::invalid_argument);

  auto bad_pose = kf;
  bad_pose.T_world_sensor.matrix()(0, 0) = std::nan("");
  EXPECT_THROW(g.addKeyframe(bad_pose, f.psg), std::invalid_argument);

  EXPECT_EQ(g.map().numKeyframes(), 0u);
  EXPECT_TRUE(g.graph().objects().empty());
  g.addKeyframe(kf, f.psg);
  EXPECT_THROW(g.addKeyframe(kf, f.psg), std::invalid_argument);  // same id twice
  EXPECT_THROW(g.applyPoseUpdates({{99, Isometry3::Identity()}}), std::invalid_argument);
}

}  // namespace
}  // namespace g2n
