// The graph builder's vote cache (GraphBuilder::VoteCache): with an index that reports which
// voxels changed object, re-associations reuse the votes of keyframes none of whose samples'
// voxels changed. Property: a builder fed the tracking MapObjectIndex and one fed the same index
// with tracking hidden hold the same records, evidence and graph after every keyframe, pose
// update and finalize.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <vector>

#include "g2n/graph/graph_builder.hpp"
#include "g2n/graph/map_object_index.hpp"
#include "g2n/mapping/label_projector.hpp"
#include "g2n/mapping/object_extractor.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"
#include "g2n/pipeline/graph2nav.hpp"
#include "graph/box_objects.hpp"
#include "pipeline/synthetic_scene.hpp"

namespace g2n {
namespace {

void expectSameRecords(const GraphBuilder& a, const GraphBuilder& b, const std::string& when) {
  ASSERT_EQ(a.keyframes().size(), b.keyframes().size()) << when;
  for (const auto& [id, ra] : a.keyframes()) {
    const KeyframeRecord& rb = b.keyframes().at(id);
    EXPECT_EQ(ra.visible, rb.visible) << when << " keyframe " << id;
    ASSERT_EQ(ra.segments.size(), rb.segments.size());
    for (std::size_t i = 0; i < ra.segments.size(); ++i) {
      EXPECT_EQ(ra.segments[i].object, rb.segments[i].object) << when << " keyframe " << id;
      EXPECT_EQ(ra.segments[i].class_id, rb.segments[i].class_id) << when << " keyframe " << id;
      EXPECT_EQ(ra.segments[i].corrected, rb.segments[i].corrected) << when;
    }
  }
}

void expectSameGraph(const GraphBuilder& a, const GraphBuilder& b, const std::string& when) {
  const SceneGraph& ga = a.graph();
  const SceneGraph& gb = b.graph();
  ASSERT_EQ(ga.objects().size(), gb.objects().size()) << when;
  for (const auto& [id, na] : ga.objects()) {
    const ObjectNode* nb = gb.findObject(id);
    ASSERT_NE(nb, nullptr) << when << " object " << id;
    EXPECT_EQ(na.class_id, nb->class_id) << when;
    EXPECT_EQ(na.centroid, nb->centroid) << when;
    EXPECT_EQ(na.aabb.min, nb->aabb.min) << when;
    EXPECT_EQ(na.aabb.max, nb->aabb.max) << when;
    EXPECT_EQ(na.voxel_count, nb->voxel_count) << when;
    EXPECT_EQ(na.observations, nb->observations) << when;
    EXPECT_EQ(a.viewCount(id), b.viewCount(id)) << when << " object " << id;
  }
  ASSERT_EQ(ga.relations().size(), gb.relations().size()) << when;
  for (std::size_t i = 0; i < ga.relations().size(); ++i) {
    const RelationEdge& ra = ga.relations()[i];
    const RelationEdge& rb = gb.relations()[i];
    EXPECT_EQ(ra.subject, rb.subject) << when;
    EXPECT_EQ(ra.object, rb.object) << when;
    EXPECT_EQ(ra.predicate, rb.predicate) << when;
    EXPECT_EQ(ra.confidence, rb.confidence) << when;
    EXPECT_EQ(ra.support, rb.support) << when;
    EXPECT_EQ(ra.covisible, rb.covisible) << when;
    EXPECT_EQ(ra.source, rb.source) << when;
  }
}

TEST(VoteCache, TrackedAndUntrackedBuildersAgreeThroughKeyframesPoseUpdatesAndFinalize) {
  const auto scene = test::makeTwoRoomScene();
  const auto& labels = LabelSpace::psg();
  PipelineConfig config;
  config.map.voxel_size_m = 0.05;
  LabelProjector projector(config.projector);
  SemanticVoxelMap map(config.map, labels);
  ObjectExtractor extractor(config.objects, labels);
  const MapObjectIndex tracked(map, extractor);
  const test::UntrackedIndex untracked(tracked);
  ASSERT_TRUE(tracked.voxelChanges().has_value());
  ASSERT_FALSE(untracked.voxelChanges().has_value());
  GraphBuilder a(config.graph, labels), b(config.graph, labels);

  // Drifted poses from keyframe 8 on (corrected in two batches below), and the chair called a
  // couch in every third keyframe: objects merge, split, move and change class on the way.
  std::vector<Isometry3> drifted = scene.poses;
  for (std::size_t k = 8; k < drifted.size(); ++k) {
    const double t = static_cast<double>(k - 7);
    Isometry3 D = Isometry3::Identity();
    D.linear() = Eigen::AngleAxisd(0.005 * t, Vec3::UnitZ()).toRotationMatrix();
    D.translation() = Vec3(0.02 * t, -0.015 * t, 0.0);
    drifted[k] = D * scene.poses[k];
  }
  const PinholeCamera camera(scene.intrinsics);
  const std::size_t n = scene.poses.size();
  ASSERT_GE(n, 16u);
  auto correct = [&](std::size_t from, std::size_t to) {
    std::map<KeyframeId, Isometry3> updates;
    for (std::size_t k = from; k < to; ++k) updates[k] = scene.poses[k];
    map.applyPoseUpdates(updates);
    const ObjectUpdate upd = extractor.update(map);
    a.applyPoseUpdates(updates, tracked, upd.added, upd.updated, upd.removed);
    b.applyPoseUpdates(updates, untracked, upd.added, upd.updated, upd.removed);
    expectSameRecords(a, b, "after pose updates " + std::to_string(from));
    expectSameGraph(a, b, "after pose updates " + std::to_string(from));
  };
  for (std::size_t k = 0; k < n; ++k) {
    const auto f = test::renderFrame(scene, k, labels, [&](std::size_t i) {
      const auto& cls = scene.boxes[i].class_name;
      return (cls == "chair" && k % 3 == 1) ? std::string("couch") : cls;
    });
    const Isometry3& T = drifted[k];
    const LabeledCloud cloud = projector.fromDepth(camera, f.depth, f.psg, labels);
    KeyframeRecord record = a.makeRecord(k, 0.5 * static_cast<double>(k), T, cloud, f.psg);
    map.integrate(k, T, cloud);
    const ObjectUpdate upd = extractor.update(map);
    a.addKeyframe(record, tracked, upd.added, upd.updated, upd.removed);
    b.addKeyframe(std::move(record), untracked, upd.added, upd.updated, upd.removed);
    expectSameRecords(a, b, "keyframe " + std::to_string(k));
    expectSameGraph(a, b, "keyframe " + std::to_string(k));
    if (k == n / 2) correct(8, k + 1);
  }
  correct(n / 2 + 1, n);
  a.finalize(tracked);
  b.finalize(untracked);
  expectSameRecords(a, b, "after finalize");
  expectSameGraph(a, b, "after finalize");

  // The property is not vacuous: keyframes were re-associated, and the cache served some.
  EXPECT_EQ(a.stats().reassociated_keyframes, b.stats().reassociated_keyframes);
  EXPECT_GT(a.stats().reassociated_keyframes, 0u);
  EXPECT_GT(a.stats().associations_from_cache, 0u);
  EXPECT_EQ(b.stats().associations_from_cache, 0u);
  EXPECT_FALSE(a.graph().objects().empty());
}

}  // namespace
}  // namespace g2n
