#include <gtest/gtest.h>

#include "eval/eval_fixtures.hpp"
#include "g2n/eval/region_metrics.hpp"
#include "g2n/eval/relation_metrics.hpp"

namespace g2n::eval {
namespace {

using test::edge;
using test::gtObject;
using test::gtRelation;
using test::node;

// A table with two chairs and a tv on it; chair 1 beside the table, chair 2 in front of it.
io::GroundTruth tableScene() {
  io::GroundTruth gt;
  gt.objects = {
      gtObject(1, "dining table", {0, 0, 0.4}), gtObject(2, "chair", {-1, 0, 0.5}),
      gtObject(3, "chair", {0, -1, 0.5}),       gtObject(4, "tv", {0, 0, 1.0}),
      gtObject(5, "couch", {5, 0, 0.4}),        gtObject(6, "floor-wood", {0, 0, 0}, false)};
  gt.relations = {gtRelation(2, "beside", 1), gtRelation(3, "in front of", 1),
                  gtRelation(4, "on", 1), gtRelation(5, "beside", 1),
                  gtRelation(1, "on", 6)};  // with the floor: not evaluated (not large)
  return gt;
}

SceneGraph tableGraph() {
  SceneGraph g;
  g.upsertObject(node(10, "dining table", {0, 0, 0.4}));
  g.upsertObject(node(11, "chair", {-1, 0, 0.5}));
  g.upsertObject(node(12, "chair", {0, -1, 0.5}));
  g.upsertObject(node(13, "tv", {0, 0, 1.0}));
  g.upsertObject(node(14, "floor-wood", {0, 0, 0}));
  g.upsertObject(node(15, "bed", {9, 9, 0.4}));  // a false object
  return g;
}

struct Evaluated {
  ObjectMetrics objects;
  RelationMetrics relations;
};

Evaluated run(const io::GroundTruth& gt, const SceneGraph& g) {
  ObjectMatchConfig c;
  c.gate_m = 1.0;
  Evaluated e;
  e.objects = evaluateObjects(gt, g, c, std::nullopt);
  std::set<std::uint64_t> gt_ids;
  for (const auto& o : gt.objects) {
    if (isEvaluatedGtObject(o, c.selection, LabelSpace::psg())) gt_ids.insert(o.instance);
  }
  std::set<ObjectId> est_ids;
  for (const auto& [id, o] : g.objects()) {
    if (isEvaluatedEstimate(o, c.selection, LabelSpace::psg())) est_ids.insert(id);
  }
  e.relations = evaluateRelations(gt, g, e.objects, gt_ids, est_ids);
  return e;
}

TEST(RelationMetrics, WrongPredicateSwappedAndMissedObject) {
  SceneGraph g = tableGraph();
  g.setRelations({
      edge(10, "beside", 11),  // beside is symmetric: reversed is right
      edge(12, "beside", 10),  // wrong predicate (truth: in front of)
      edge(10, "on", 13),      // swapped subject/object: wrong
      edge(15, "beside", 10),  // a false object: reported, judged wrong
      edge(10, "on", 14),      // with the floor: not judged
  });
  const auto e = run(tableScene(), g);
  const auto& r = e.relations;
  ASSERT_EQ(r.gt_relations, 4u);      // the floor relation is not evaluated
  EXPECT_EQ(r.gt_pairs_matched, 3u);  // the couch is missed
  EXPECT_EQ(r.correct, 1u);
  EXPECT_DOUBLE_EQ(r.accuracy, 0.25);
  EXPECT_DOUBLE_EQ(r.recall, 0.25);
  EXPECT_TRUE(r.outcomes[0].correct);
  EXPECT_EQ(r.outcomes[0].label, "beside (reversed)");
  EXPECT_FALSE(r.outcomes[1].correct);
  EXPECT_EQ(r.outcomes[1].label, "beside");
  EXPECT_FALSE(r.outcomes[2].correct);
  EXPECT_EQ(r.outcomes[2].label, "on (reversed)");
  EXPECT_FALSE(r.outcomes[3].subject);  // couch unmatched
  EXPECT_FALSE(r.outcomes[3].label);
  EXPECT_EQ(r.reported, 5u);
  EXPECT_EQ(r.reported_judged, 4u);
  EXPECT_EQ(r.reported_unjudged, 1u);
  EXPECT_EQ(r.reported_correct, 1u);
  EXPECT_DOUBLE_EQ(r.precision, 0.25);
  EXPECT_EQ(r.per_predicate.at("on").gt, 1u);
  EXPECT_EQ(r.per_predicate.at("beside").gt, 2u);
  EXPECT_EQ(r.per_predicate.at("beside").correct, 1u);
}

TEST(RelationMetrics, PerfectGraph) {
  auto gt = tableScene();
  SceneGraph g = tableGraph();
  g.upsertObject(node(16, "couch", {5, 0, 0.4}));
  g.setRelations({edge(11, "beside", 10), edge(12, "in front of", 10), edge(13, "on", 10),
                  edge(16, "beside", 10)});
  const auto r = run(gt, g).relations;
  EXPECT_DOUBLE_EQ(r.accuracy, 1.0);
  EXPECT_DOUBLE_EQ(r.recall, 1.0);
  EXPECT_DOUBLE_EQ(r.precision, 1.0);
}

TEST(RelationMetrics, TopLabelDecidesAccuracyAnyLabelCountsForRecall) {
  SceneGraph g = tableGraph();
  // The tv-table pair carries two relations; the more confident one is the pair's label.
  g.setRelations({edge(13, "beside", 10, 0.9), edge(13, "on", 10, 0.6)});
  auto r = run(tableScene(), g).relations;
  EXPECT_FALSE(r.outcomes[2].correct);
  EXPECT_TRUE(r.outcomes[2].found);
  EXPECT_EQ(r.found, 1u);
  EXPECT_EQ(r.correct, 0u);
  // Two true relations for one pair: the two most confident labels both count.
  auto gt = tableScene();
  gt.relations.push_back(gtRelation(4, "beside", 1));
  r = run(gt, g).relations;
  EXPECT_EQ(r.correct, 2u);
}

TEST(RegionMetrics, PolygonHelpers) {
  const std::vector<Vec2> square = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const std::vector<Vec2> right_half = {{1, 0}, {3, 0}, {3, 2}, {1, 2}};
  EXPECT_TRUE(pointInPolygon({1, 1}, square));
  EXPECT_FALSE(pointInPolygon({3, 1}, square));
  EXPECT_NEAR(polygonOverlapFraction(square, right_half), 0.5, 0.03);
  EXPECT_NEAR(polygonOverlapFraction(square, square), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(polygonOverlapFraction({{0, 0}, {1, 1}}, square), 0.0);
}

TEST(RegionMetrics, ObjectsInRightRegionAndDoorRecall) {
  io::GroundTruth gt;
  gt.regions = {{1, "room", "office", {{0, 0}, {5, 0}, {5, 5}, {0, 5}}},
                {2, "room", "kitchen", {{5, 0}, {10, 0}, {10, 5}, {5, 5}}}};
  gt.objects = {gtObject(1, "chair", {1, 1, 0.5}, true, 1),
                gtObject(2, "chair", {6, 1, 0.5}, true, 2),
                gtObject(3, "chair", {4.8, 4, 0.5}, true, 1)};
  gt.doors = {{0, 1, 2, {5, 2.5, 1}}, {0, 2, 1, {5, 4.5, 1}}};
  SceneGraph g;
  // Graph regions slightly off the truth; the chair near the wall lands in the wrong one.
  g.setRegions({{7, RegionKind::kRoom, "a", {{0, 0}, {4.7, 0}, {4.7, 5}, {0, 5}}, {}},
                {8, RegionKind::kRoom, "b", {{4.7, 0}, {10, 0}, {10, 5}, {4.7, 5}}, {}}},
               {{7, 8, "door", std::nullopt, {4.8, 2.3, 1}}});
  g.upsertObject(node(10, "chair", {1, 1, 0.5}, 7));
  g.upsertObject(node(11, "chair", {6, 1, 0.5}, 8));
  g.upsertObject(node(12, "chair", {4.8, 4, 0.5}, 8));
  ObjectMatchConfig c;
  const auto objects = evaluateObjects(gt, g, c, std::nullopt);
  const auto m = evaluateRegions(gt, g, objects, 1.5);
  EXPECT_EQ(m.region_map.at(7), 1u);
  EXPECT_EQ(m.region_map.at(8), 2u);
  EXPECT_EQ(m.gt_regions_covered, 2u);
  EXPECT_EQ(m.objects_judged, 3u);
  EXPECT_EQ(m.objects_in_right_region, 2u);
  EXPECT_EQ(m.connections_found, 1u);  // the second door has no connection near it
  EXPECT_DOUBLE_EQ(m.connection_recall, 0.5);
}

}  // namespace
}  // namespace g2n::eval
