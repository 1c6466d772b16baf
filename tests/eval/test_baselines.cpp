#include <gtest/gtest.h>

#include "eval/eval_fixtures.hpp"
#include "g2n/eval/baselines.hpp"
#include "g2n/eval/observations.hpp"

namespace g2n::eval {
namespace {

using test::edge;
using test::gtObject;
using test::gtRelation;
using test::node;

// Chair 1 beside table 2, tv 3 on the table. Graph: chair 10, table 11, tv 12, all matched.
struct Scene {
  io::GroundTruth gt;
  SceneGraph graph;
  ObjectMetrics objects;
  RelationMetrics relations;
};

Scene scene() {
  Scene s;
  s.gt.objects = {gtObject(1, "chair", {0, 0, 0}), gtObject(2, "dining table", {1, 0, 0}),
                  gtObject(3, "tv", {1, 0, 1})};
  s.gt.relations = {gtRelation(1, "beside", 2), gtRelation(3, "on", 2)};
  s.graph.upsertObject(node(10, "chair", {0, 0, 0}));
  s.graph.upsertObject(node(11, "dining table", {1, 0, 0}));
  s.graph.upsertObject(node(12, "tv", {1, 0, 1}));
  s.graph.upsertObject(node(13, "bed", {9, 9, 0}));  // unmatched
  s.graph.setRelations({edge(10, "beside", 11), edge(12, "on", 11)});
  ObjectMatchConfig c;
  s.objects = evaluateObjects(s.gt, s.graph, c, std::nullopt);
  s.relations = evaluateRelations(s.gt, s.graph, s.objects, {1, 2, 3}, {10, 11, 12, 13});
  return s;
}

const char* kObservations =
    R"({"keyframe": 0, "stamp": 0.0, "segments": [)"
    R"({"segment": 1, "class_id": 56, "object": 10, "centroid": [0.5, 0, 0], "points": 50},)"
    R"({"segment": 2, "class_id": 60, "object": 11, "centroid": [1.2, 0, 0], "points": 80},)"
    R"({"segment": 3, "class_id": 62, "object": 12, "centroid": [1, 0, 1.3], "points": 40}],)"
    R"("relations": [{"subject_object": 10, "object_object": 11, "predicate_id": 2, "score": 0.7},)"
    R"({"subject_object": 11, "object_object": 12, "predicate_id": 3, "score": 0.6}]})"
    "\n"
    R"({"keyframe": 1, "stamp": 0.5, "segments": [)"
    R"({"segment": 1, "class_id": 56, "object": 10, "centroid": [0.1, 0, 0], "points": 100},)"
    R"({"segment": 4, "class_id": 56, "object": 10, "centroid": [1.0, 0, 0], "points": 10},)"
    R"({"segment": 2, "class_id": 60, "object": 11, "centroid": [1.0, 0, 0], "points": 80},)"
    R"({"segment": 5, "class_id": 62, "object": 10, "centroid": [0, 0, 0], "points": 5},)"
    R"({"segment": 6, "class_id": 56, "object": null, "centroid": [3, 3, 0], "points": 5},)"
    R"({"segment": 7, "class_id": 59, "object": 13, "centroid": [9, 9, 0], "points": 5}],)"
    R"("relations": [{"subject_object": 10, "object_object": 11, "predicate_id": 1, "score": 0.9},)"
    R"({"subject_object": 11, "object_object": 10, "predicate_id": 2, "score": 0.5}]})"
    "\n\n"
    R"({"keyframe": 2, "stamp": 1.0, "segments": [)"
    R"({"segment": 1, "class_id": 56, "object": 10, "centroid": [0.3, 0, 0], "points": 100}],)"
    R"("relations": []})"
    "\n";

TEST(Observations, ParseAndRoundTrip) {
  const auto& labels = LabelSpace::psg();
  ASSERT_EQ(labels.className(56), "chair");  // the fixture's class ids
  ASSERT_EQ(labels.className(60), "dining table");
  ASSERT_EQ(labels.className(62), "tv");
  ASSERT_EQ(labels.predicateName(2), "beside");
  ASSERT_EQ(labels.predicateName(3), "on");
  const auto obs = parseObservations(kObservations, "observations.jsonl");
  ASSERT_EQ(obs.size(), 3u);
  EXPECT_EQ(obs[1].segments.size(), 6u);
  EXPECT_FALSE(obs[1].segments[4].object);
  EXPECT_EQ(obs[1].relations[1].subject_object, 11u);
  const auto again = parseObservations(formatObservations(obs), "again");
  ASSERT_EQ(again.size(), obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    ASSERT_EQ(again[i].segments.size(), obs[i].segments.size());
    for (std::size_t k = 0; k < obs[i].segments.size(); ++k) {
      EXPECT_EQ(again[i].segments[k].object, obs[i].segments[k].object);
      EXPECT_EQ(again[i].segments[k].centroid, obs[i].segments[k].centroid);
      EXPECT_EQ(again[i].segments[k].points, obs[i].segments[k].points);
    }
    EXPECT_EQ(again[i].relations.size(), obs[i].relations.size());
  }
}

void expectError(const std::string& text, const std::string& needle) {
  try {
    parseObservations(text, "run/observations.jsonl");
    FAIL() << "no error for: " << text;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("run/observations.jsonl"), std::string::npos);
  }
}

TEST(Observations, BadInputNamesLineAndField) {
  const std::string ok = R"({"keyframe": 0, "segments": []})";
  expectError(ok + "\n{\"keyframe\": 1, \"segm", ":2: line: malformed JSON");
  expectError(R"({"segments": []})", ":1: keyframe: missing");
  expectError(R"({"keyframe": -3, "segments": []})", "keyframe: expected a non-negative integer");
  expectError(R"({"keyframe": 0})", "segments: missing");
  expectError(
      R"({"keyframe": 0, "segments": [{"segment": 1, "class_id": 9999, "object": 1, "centroid": [0,0,0]}]})",
      "segments[0].class_id: unknown class id 9999");
  expectError(
      R"({"keyframe": 0, "segments": [{"segment": 1, "class_id": 1, "object": "x", "centroid": [0,0,0]}]})",
      "segments[0].object");
  expectError(
      R"({"keyframe": 0, "segments": [{"segment": 1, "class_id": 1, "object": 2, "centroid": [0,0]}]})",
      "segments[0].centroid: expected [x, y, z]");
  expectError(
      R"({"keyframe": 0, "segments": [], "relations": [{"subject_object": 1, "object_object": 2, "predicate_id": 999}]})",
      "relations[0].predicate_id: unknown predicate id 999");
  expectError(
      R"({"keyframe": 0, "segments": [], "relations": [{"object_object": 2, "predicate_id": 1}]})",
      "relations[0].subject_object: missing");
  expectError("[1, 2]", "expected a JSON object");
  EXPECT_THROW(readObservations("/nonexistent/observations.jsonl"), std::runtime_error);
}

TEST(Observations, UnknownObjectIdsAreNamed) {
  const auto s = scene();
  auto obs = parseObservations(kObservations, "x");
  EXPECT_NO_THROW(checkObservationsAgainstGraph(obs, s.graph, "observations.jsonl"));
  obs[1].relations[0].object_object = 77;
  try {
    checkObservationsAgainstGraph(obs, s.graph, "observations.jsonl");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("keyframe 1: relations[0].object_object: object 77"),
              std::string::npos)
        << e.what();
  }
}

TEST(Baselines, SingleImageIsMeanOverKeyframesOfOneSegmentEach) {
  const auto s = scene();
  const auto obs = parseObservations(kObservations, "x");
  const auto b = singleImageBaseline(obs, s.gt, s.objects,
                                     ClassCompatibility::withSimilarClasses(LabelSpace::psg()));
  // chair: keyframe 0 -> 0.5, keyframe 1 -> the larger segment (0.1; the fragment and the tv-
  // labelled segment do not count), keyframe 2 -> 0.3: mean 0.3.
  EXPECT_NEAR(b.per_object_error.at(1), 0.3, 1e-12);
  EXPECT_NEAR(b.per_object_error.at(2), (0.2 + 0.0) / 2.0, 1e-12);
  EXPECT_NEAR(b.per_object_error.at(3), 0.3, 1e-12);
  EXPECT_EQ(b.objects, 3u);
  EXPECT_EQ(b.views, 6u);
  EXPECT_EQ(b.segments_unassociated, 1u);
  EXPECT_EQ(b.segments_incompatible, 1u);
  EXPECT_NEAR(b.centroid_error.mean, (0.3 + 0.1 + 0.3) / 3.0, 1e-12);
  EXPECT_NEAR(b.per_class.at("chair").mean, 0.3, 1e-12);
}

TEST(Baselines, SingleImageUsesThe2dClassAndSkipsSegmentsWithoutPoints) {
  const auto s = scene();
  const auto obs = parseObservations(
      R"({"keyframe": 0, "segments": [)"
      R"({"segment": 1, "class_id": 56, "class_id_2d": 62, "object": 10, "centroid": [0.5, 0, 0]},)"
      R"({"segment": 2, "class_id": 60, "object": 11, "centroid": null, "points": 0},)"
      R"({"segment": 3, "class_id": 62, "class_id_2d": 62, "object": 12, "centroid": [1, 0, 1]}]})",
      "x");
  ASSERT_FALSE(obs[0].segments[1].centroid);
  const auto b = singleImageBaseline(obs, s.gt, s.objects,
                                     ClassCompatibility::withSimilarClasses(LabelSpace::psg()));
  EXPECT_EQ(b.segments_incompatible, 1u);  // the 2D graph called the chair a tv
  EXPECT_EQ(b.objects, 1u);                // only the tv
  EXPECT_NEAR(b.centroid_error.mean, 0.0, 1e-12);
}

TEST(Baselines, SingleFrame2dAveragesOverCoobservingKeyframes) {
  const auto s = scene();
  const auto obs = parseObservations(kObservations, "x");
  const auto b = singleFrameRelationBaseline(obs, s.relations);
  // chair beside table: keyframe 0 right; keyframe 1's top label is "in front of": wrong;
  // keyframe 2 shows only the chair. -> 0.5
  // tv on table: keyframe 0 only, with the subject and object swapped: wrong. -> 0.0
  EXPECT_EQ(b.gt_relations, 2u);
  EXPECT_EQ(b.coobserved, 2u);
  EXPECT_EQ(b.keyframe_judgements, 3u);
  EXPECT_DOUBLE_EQ(b.per_relation_accuracy.at(0), 0.5);
  EXPECT_DOUBLE_EQ(b.per_relation_accuracy.at(1), 0.0);
  EXPECT_DOUBLE_EQ(b.accuracy, 0.25);
  EXPECT_DOUBLE_EQ(b.per_predicate_accuracy.at("beside"), 0.5);
  // The fused graph has both right.
  EXPECT_DOUBLE_EQ(s.relations.accuracy, 1.0);
}

}  // namespace
}  // namespace g2n::eval
