#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "eval/eval_fixtures.hpp"
#include "g2n/eval/evaluation.hpp"
#include "g2n/io/atomic_file.hpp"
#include "g2n/io/graph_json.hpp"
#include "support/test_support.hpp"

namespace g2n::eval {
namespace {

using test::edge;
using test::gtObject;
using test::gtRelation;
using test::node;

io::GroundTruth groundTruth() {
  io::GroundTruth gt;
  gt.regions = {{1, "room", "office", {{-2, -2}, {4, -2}, {4, 2}, {-2, 2}}}};
  gt.objects = {gtObject(1, "chair", {0, 0, 0.5}, true, 1),
                gtObject(2, "dining table", {1, 0, 0.4}, true, 1),
                gtObject(3, "tv", {1, 0, 1.0}, true, 1)};
  gt.relations = {gtRelation(1, "beside", 2), gtRelation(3, "on", 2)};
  return gt;
}

SceneGraph graph() {
  SceneGraph g;
  g.setRegions(
      {{5, RegionKind::kRoom, "office", {{-2, -2}, {4, -2}, {4, 2}, {-2, 2}}, {10, 11, 12}}}, {});
  g.upsertObject(node(10, "chair", {0.2, 0, 0.5}, 5));
  g.upsertObject(node(11, "dining table", {1, 0.1, 0.4}, 5));
  g.upsertObject(node(12, "tv", {1, 0, 1.0}, 5));
  g.setRelations({edge(10, "beside", 11), edge(12, "over", 11)});
  return g;
}

std::vector<KeyframeObservations> observations() {
  KeyframeObservations kf;
  kf.keyframe = 0;
  kf.segments = {{1, 56, 56, 10, Vec3(0.6, 0, 0.5), 40},
                 {2, 60, 60, 11, Vec3(1.3, 0, 0.4), 90},
                 {3, 62, 62, 12, std::nullopt, 0}};
  kf.relations = {{10, 11, 1, 0.8}};  // chair "in front of" table: wrong
  return {kf};
}

// Keyframe 0's 2D graph on true instances: chair "in front of" table (wrong); the tv appears
// but has no relation (wrong).
std::vector<KeyframeRelations2D> keyframes2d() { return {{0, {1, 2, 3}, {{1, 2, 1, 0.8}}, {}}}; }

TEST(Evaluation, ReportCombinesAllParts) {
  const auto r = evaluate(groundTruth(), graph(), observations(), std::nullopt, {},
                          LabelSpace::psg(), keyframes2d());
  EXPECT_EQ(r.environment, Environment::kIndoor);
  EXPECT_FALSE(r.visibility_filtered);
  EXPECT_DOUBLE_EQ(r.objects.gate_m, 1.0);
  EXPECT_EQ(r.objects.matched, 3u);
  EXPECT_DOUBLE_EQ(r.relations.accuracy, 0.5);
  EXPECT_DOUBLE_EQ(r.regions.object_region_accuracy, 1.0);
  ASSERT_TRUE(r.single_image);
  EXPECT_NEAR(r.single_image->centroid_error.mean, (0.6 + 0.3) / 2.0, 1e-12);
  ASSERT_TRUE(r.single_frame_2d);
  EXPECT_DOUBLE_EQ(r.single_frame_2d->accuracy, 0.0);
  // Both pairs appear in keyframe 0: the graph has 1 of 2.
  EXPECT_EQ(r.single_frame_2d->coobserved, 2u);
  EXPECT_DOUBLE_EQ(*r.relation_accuracy_on_coobserved, 0.5);
  EXPECT_EQ(r.paired_objects, 2u);
  EXPECT_NEAR(r.paired_graph_error_m, (0.2 + 0.1) / 2.0, 1e-12);

  const auto j = toJson(r);
  for (const auto* pointer : {"/objects/centroid_error_m/mean", "/objects/precision",
                              "/objects/recall", "/relations/accuracy", "/relations/precision",
                              "/relations/recall", "/baselines/single_image/centroid_error_m/mean",
                              "/baselines/single_frame_2d/relations/accuracy",
                              "/regions/object_region_accuracy", "/regions/connection_recall"}) {
    ASSERT_TRUE(j.contains(nlohmann::json::json_pointer(pointer))) << pointer;
    EXPECT_TRUE(j[nlohmann::json::json_pointer(pointer)].is_number()) << pointer;
  }
  const std::string text = formatReport(r);
  EXPECT_NE(text.find("single image baseline"), std::string::npos);
  EXPECT_NE(text.find("2D graph baseline"), std::string::npos);
}

TEST(Evaluation, FrameTruthWithPixelsDropsObjectsNoKeyframeShows) {
  // Object 3 (the tv) is in no keyframe's true image, 1 and 2 are in two: the tv leaves recall and
  // its relation is no longer evaluated. Without pixel counts the same frames filter nothing.
  auto kfs = keyframes2d();
  kfs.push_back(kfs[0]);
  kfs[1].frame = 1;
  for (auto& kf : kfs) {
    kf.visible = {1, 2};
    kf.pixels = {{1, 4000}, {2, 4000}};
  }
  const auto r =
      evaluate(groundTruth(), graph(), observations(), std::nullopt, {}, LabelSpace::psg(), kfs);
  EXPECT_TRUE(r.visibility_filtered);
  EXPECT_TRUE(r.occlusion_filtered);
  EXPECT_EQ(r.objects.gt_objects, 2u);
  EXPECT_EQ(r.relations.gt_relations, 1u);
  EXPECT_EQ(toJson(r)["occlusion_filtered"], true);
  for (auto& kf : kfs) kf.pixels.clear();
  const auto old =
      evaluate(groundTruth(), graph(), observations(), std::nullopt, {}, LabelSpace::psg(), kfs);
  EXPECT_FALSE(old.occlusion_filtered);
  EXPECT_EQ(old.objects.gt_objects, 3u);
  EXPECT_EQ(old.relations.gt_relations, 2u);
}

TEST(Evaluation, OutdoorGateAndNoObservations) {
  auto gt = groundTruth();
  gt.regions[0].kind = "area";
  const auto r = evaluate(gt, graph(), std::nullopt, std::nullopt);
  EXPECT_EQ(r.environment, Environment::kOutdoor);
  EXPECT_DOUBLE_EQ(r.objects.gate_m, 2.0);
  EXPECT_FALSE(r.single_image);
  EXPECT_FALSE(r.single_frame_2d);
  const auto j = toJson(r);
  EXPECT_TRUE(j["baselines"]["single_image"].is_null());
  EXPECT_TRUE(j["baselines"]["single_frame_2d"].is_null());
}

TEST(Evaluation, MismatchedIdsAreNamed) {
  auto gt = groundTruth();
  gt.relations.push_back(gtRelation(1, "on", 99));
  try {
    evaluate(gt, graph(), std::nullopt, std::nullopt);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gt/relations.json: relations[2].object: instance 99"),
              std::string::npos)
        << e.what();
  }
  auto obs = observations();
  obs[0].segments[0].object = 42;
  EXPECT_THROW(evaluate(groundTruth(), graph(), obs, std::nullopt), std::runtime_error);
  EvalConfig bad;
  bad.gate_m = -1.0;
  EXPECT_THROW(evaluate(groundTruth(), graph(), std::nullopt, std::nullopt, bad),
               std::invalid_argument);
  EvalConfig bad_pixels;
  bad_pixels.appear_min_pixels = 0;
  try {
    bad_pixels.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("EvalConfig.appear_min_pixels: must be >= 1, got 0"),
              std::string::npos)
        << e.what();
  }
}

// A run directory and a sequence with gt/ on disk, as `graph2nav eval` sees them.
struct RunOnDisk {
  g2n::test::TempDir dir;
  std::filesystem::path run, gt;
  RunOnDisk() : run(dir / "run"), gt(dir / "seq" / "gt") {
    std::filesystem::create_directories(run);
    std::filesystem::create_directories(gt);
    io::writeGraphJson(run / "graph.json", graph(), LabelSpace::psg());
    io::writeFileAtomic(run / "observations.jsonl", formatObservations(observations()));
    auto truth = groundTruth();
    truth.poses.push_back({0, 0.0, makePose(-3, 0, 1, -0.5, 0.5, -0.5, 0.5)});  // looks along +x
    truth.poses.push_back({1, 0.5, makePose(-3, 0.1, 1, -0.5, 0.5, -0.5, 0.5)});
    io::writeGroundTruth(gt, truth);
    io::SequenceInfo info;
    info.num_frames = 2;
    io::writeSequenceInfo(dir / "seq", info);
  }
};

TEST(EvaluateRun, ReadsFilesAndFiltersByView) {
  RunOnDisk d;
  const auto r = evaluateRun(d.run, d.gt);
  EXPECT_TRUE(r.visibility_filtered);
  EXPECT_EQ(r.objects.gt_objects, 3u);
  EXPECT_EQ(r.objects.matched, 3u);
  ASSERT_TRUE(r.single_image);
  EXPECT_EQ(r.single_image->objects, 2u);
  // Trailing slash on the gt directory finds the same sequence.json.
  EXPECT_TRUE(evaluateRun(d.run, d.gt.string() + "/").visibility_filtered);
}

void expectRunError(const RunOnDisk& d, const std::string& needle) {
  try {
    evaluateRun(d.run, d.gt);
    FAIL() << "no error, expected " << needle;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(EvaluateRun, BadFilesAreNamed) {
  {
    RunOnDisk d;
    std::filesystem::remove(d.run / "graph.json");
    expectRunError(d, "graph.json: file not found");
  }
  {
    RunOnDisk d;
    io::writeFileAtomic(d.run / "graph.json", "{\"format\": ");
    expectRunError(d, "graph.json");
  }
  {
    RunOnDisk d;
    io::writeFileAtomic(d.run / "observations.jsonl", "{\"keyframe\": 0, \"segments\": 3}\n");
    expectRunError(d, "observations.jsonl:1: segments: expected an array");
  }
  {
    RunOnDisk d;
    io::writeFileAtomic(d.run / "observations.jsonl",
                        "{\"keyframe\": 4, \"segments\": [{\"segment\": 1, \"class_id\": 56, "
                        "\"object\": 77, \"centroid\": [0, 0, 0]}]}\n");
    expectRunError(d, "keyframe 4: segments[0].object: object 77 is not in graph.json");
  }
  {
    RunOnDisk d;
    std::filesystem::remove(d.gt / "objects.json");
    expectRunError(d, "objects.json");
  }
  {
    RunOnDisk d;
    EXPECT_THROW(evaluateRun(d.dir / "nope", d.gt), std::runtime_error);
    EXPECT_THROW(evaluateRun(d.run, d.dir / "nope"), std::runtime_error);
  }
}

}  // namespace
}  // namespace g2n::eval
