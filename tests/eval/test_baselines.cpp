#include <gtest/gtest.h>

#include <map>

#include "eval/eval_fixtures.hpp"
#include "g2n/eval/baselines.hpp"
#include "g2n/eval/keyframe_relations_2d.hpp"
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
  expectError(ok + "\n{\"keyframe\": 1, \"segm", ":2: malformed JSON");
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

// Keyframes of the 2D graph on true instances (chair 1, table 2, tv 3).
std::vector<KeyframeRelations2D> keyframes2d() {
  const auto& labels = LabelSpace::psg();
  const PredicateId beside = *labels.predicateId("beside");
  const PredicateId front = *labels.predicateId("in front of");
  const PredicateId on = *labels.predicateId("on");
  return {
      // 0: chair beside table (right); table "on" tv: the tv relation swapped (wrong).
      {0, {1, 2, 3}, {{1, 2, beside, 0.7}, {2, 3, on, 0.6}}, {}},
      // 1: top label of chair-table is "in front of" (wrong), "beside" reversed scores lower.
      {1, {1, 2}, {{1, 2, front, 0.9}, {2, 1, beside, 0.5}}, {}},
      // 2: only the chair appears: not a judgement.
      {2, {1}, {}, {}},
      // 3: both appear but the 2D graph missed the table: no label, wrong.
      {3, {1, 2}, {{1, 0, beside, 0.8}}, {}},
      // 4: "beside" is symmetric: reversed is right.
      {4, {1, 2, 7}, {{2, 1, beside, 0.6}}, {}},
  };
}

TEST(Baselines, SingleFrame2dAveragesOverKeyframesWhereBothAppear) {
  const auto s = scene();
  const auto b = singleFrameRelationBaseline(keyframes2d(), s.relations);
  // chair beside table: keyframes 0, 1, 3, 4 show both; right in 0 and 4 -> 0.5.
  // tv on table: keyframe 0 only, subject and object swapped: wrong -> 0.0.
  EXPECT_EQ(b.gt_relations, 2u);
  EXPECT_EQ(b.coobserved, 2u);
  EXPECT_EQ(b.keyframe_judgements, 5u);
  EXPECT_EQ(b.keyframes_without_label, 1u);
  EXPECT_DOUBLE_EQ(b.per_relation_accuracy.at(0), 0.5);
  EXPECT_DOUBLE_EQ(b.per_relation_accuracy.at(1), 0.0);
  EXPECT_DOUBLE_EQ(b.accuracy, 0.25);
  EXPECT_DOUBLE_EQ(b.per_predicate_accuracy.at("beside"), 0.5);
  // The fused graph has both right.
  EXPECT_DOUBLE_EQ(s.relations.accuracy, 1.0);
}

TEST(Baselines, SingleFrame2dCountsWhyEachJudgementWasWrong) {
  const auto s = scene();
  const auto b = singleFrameRelationBaseline(keyframes2d(), s.relations);
  ASSERT_EQ(b.per_relation.size(), 2u);
  // chair beside table: right in 0 and 4, "in front of" on top in 1, table missed in 3.
  const auto& chair = b.per_relation.at(0);
  EXPECT_EQ(chair.keyframes, 4u);
  EXPECT_EQ(chair.right, 2u);
  EXPECT_EQ(chair.wrong_predicate, 1u);
  EXPECT_EQ(chair.without_label, 1u);
  EXPECT_EQ(chair.wrong_direction, 0u);
  // tv on table: "on" with subject and object swapped.
  const auto& tv = b.per_relation.at(1);
  EXPECT_EQ(tv.keyframes, 1u);
  EXPECT_EQ(tv.right, 0u);
  EXPECT_EQ(tv.wrong_direction, 1u);
  EXPECT_EQ(tv.wrong_predicate + tv.without_label, 0u);
  for (const auto& [index, c] : b.per_relation) {
    EXPECT_EQ(c.right + c.without_label + c.wrong_predicate + c.wrong_direction, c.keyframes);
    EXPECT_DOUBLE_EQ(b.per_relation_accuracy.at(index),
                     static_cast<double>(c.right) / static_cast<double>(c.keyframes));
  }
}

TEST(Baselines, SingleFrame2dSkipsRelationsNeverInViewTogether) {
  const auto s = scene();
  const std::vector<KeyframeRelations2D> kfs = {{0, {1, 3}, {}, {}}, {1, {2}, {}, {}}};
  const auto b = singleFrameRelationBaseline(kfs, s.relations);
  EXPECT_EQ(b.coobserved, 0u);
  EXPECT_EQ(b.keyframe_judgements, 0u);
  EXPECT_DOUBLE_EQ(b.accuracy, 0.0);
}

TEST(Baselines, SingleFrame2dCountsKeyframesWhereBothObjectsHaveEnoughPixels) {
  const auto s = scene();
  auto kfs = keyframes2d();
  // Keyframe 0 (right) sees the table small, keyframe 1 (wrong) sees both large; keyframes 3 and
  // 4 keep no pixel counts (an older frames.jsonl) and are judged on "visible" alone.
  kfs[0].pixels = {{1, 5000}, {2, 900}, {3, 3000}};
  kfs[1].pixels = {{1, 5000}, {2, 1024}};
  kfs[2].pixels = {{1, 5000}};
  const auto b = singleFrameRelationBaseline(kfs, s.relations, 1024);
  EXPECT_EQ(b.appear_min_pixels, 1024);
  EXPECT_EQ(b.keyframes_without_pixels, 2u);
  // chair beside table: keyframes 1, 3, 4; right in 4 -> 1/3. tv on table: keyframe 0 no longer
  // counts (table below 1024 px): not co-observed.
  EXPECT_EQ(b.coobserved, 1u);
  EXPECT_EQ(b.keyframe_judgements, 3u);
  EXPECT_DOUBLE_EQ(b.per_relation_accuracy.at(0), 1.0 / 3.0);
  EXPECT_EQ(b.per_relation_accuracy.count(1), 0u);
  // With a threshold of 1 pixel every visible keyframe counts again, as before.
  const auto all = singleFrameRelationBaseline(kfs, s.relations, 1);
  EXPECT_EQ(all.keyframe_judgements, 5u);
  EXPECT_DOUBLE_EQ(all.accuracy, 0.25);
}

TEST(FrameTruth, ParsesPixelCountsInTheOrderOfVisible) {
  const auto f = parseFrameTruth(
      "{\"frame\": 4, \"visible\": [7, 3], \"pixels\": [1500, 60], \"segments\": [7]}\n"
      "{\"frame\": 5, \"visible\": [3], \"segments\": []}\n",
      "frames.jsonl");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].pixels, (std::map<std::uint64_t, int>{{7, 1500}, {3, 60}}));
  EXPECT_TRUE(f[1].pixels.empty());
  PanopticGraph2D g;
  g.segments.resize(1);
  EXPECT_EQ(relationsOnInstances(f[0], g, "psg/000004.json").pixels, f[0].pixels);
}

TEST(FrameTruth, ParsesAndMapsSegmentsToInstances) {
  const auto f = parseFrameTruth(
      "{\"frame\": 4, \"visible\": [3, 7], \"segments\": [7, 0, 3]}\n\n"
      "{\"frame\": 5, \"visible\": [], \"segments\": []}\n",
      "frames.jsonl");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].frame, 4u);
  EXPECT_EQ(f[0].visible, (std::set<std::uint64_t>{3, 7}));
  EXPECT_EQ(f[0].segment_instances, (std::vector<std::uint64_t>{7, 0, 3}));
  PanopticGraph2D g;
  g.segments.resize(3);
  g.relations = {Relation2D{2, 0, 3, 0.75f}, Relation2D{1, 2, 2, 0.5f}};
  const auto k = relationsOnInstances(f[0], g, "psg/000004.json");
  ASSERT_EQ(k.relations.size(), 2u);
  EXPECT_EQ(k.relations[0].subject, 3u);
  EXPECT_EQ(k.relations[0].object, 7u);
  EXPECT_EQ(k.relations[0].predicate, 3);
  EXPECT_DOUBLE_EQ(k.relations[0].score, 0.75);
  EXPECT_EQ(k.relations[1].subject, 0u);  // a hallucinated segment
  g.segments.resize(2);
  EXPECT_THROW(relationsOnInstances(f[0], g, "psg/000004.json"), std::runtime_error);
}

TEST(FrameTruth, BadLinesNameFileLineAndField) {
  auto message = [](const std::string& text) {
    try {
      parseFrameTruth(text, "gt/frames.jsonl");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{\"frame\": 1, \"visible\": []}").find("gt/frames.jsonl:1: segments: missing"),
            std::string::npos);
  EXPECT_NE(message("\n{\"frame\": 1, \"visible\": [-2], \"segments\": []}")
                .find("gt/frames.jsonl:2: visible[0]: expected a non-negative integer"),
            std::string::npos);
  EXPECT_NE(message("{\"frame\": 1, \"visible\": 3, \"segments\": []}")
                .find("visible: expected an array"),
            std::string::npos);
  EXPECT_NE(message("{frame").find("gt/frames.jsonl:1: malformed JSON"), std::string::npos);
  EXPECT_NE(message("{\"frame\": 1, \"visible\": [2, 3], \"pixels\": [40], \"segments\": []}")
                .find("gt/frames.jsonl:1: pixels: has 1 entries but visible has 2"),
            std::string::npos);
  EXPECT_NE(message("{\"frame\": 1, \"visible\": [2], \"pixels\": [-4], \"segments\": []}")
                .find("gt/frames.jsonl:1: pixels[0]: expected a non-negative integer"),
            std::string::npos);
  EXPECT_NE(message("{\"frame\": 1, \"visible\": [2], \"pixels\": 4, \"segments\": []}")
                .find("gt/frames.jsonl:1: pixels: expected an array"),
            std::string::npos);
  EXPECT_NE(message("{\"visible\": [], \"segments\": []}").find("frame: missing"),
            std::string::npos);
  EXPECT_NE(message("[1]").find("expected a JSON object"), std::string::npos);
}

}  // namespace
}  // namespace g2n::eval
