// `graph2nav eval` and `graph2nav paper-tables` flags, with good and bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/graph_json.hpp"
#include "g2n/io/sequence.hpp"
#include "support/test_support.hpp"

namespace g2n {
namespace {

namespace fs = std::filesystem;

io::GtObject gtObject(std::uint64_t instance, const std::string& cls, const Vec3& c) {
  const auto& labels = LabelSpace::psg();
  io::GtObject o;
  o.instance = instance;
  o.class_id = labels.requireClass(cls);
  o.class_name = labels.className(o.class_id);
  o.centroid = c;
  o.aabb = {c - Vec3::Constant(0.3), c + Vec3::Constant(0.3)};
  o.is_large = true;
  return o;
}

ObjectNode node(ObjectId id, const std::string& cls, const Vec3& c) {
  const auto& labels = LabelSpace::psg();
  ObjectNode n;
  n.id = id;
  n.class_id = labels.requireClass(cls);
  n.class_name = labels.className(n.class_id);
  n.name = labels.shortName(n.class_id) + "_" + std::to_string(id);
  n.centroid = c;
  n.aabb = {c - Vec3::Constant(0.3), c + Vec3::Constant(0.3)};
  n.is_large = true;
  n.observations = 3;
  return n;
}

// A run directory and a ground truth with a chair beside a table.
struct Fixture {
  test::TempDir dir;
  fs::path run = dir / "run";
  fs::path gt = dir / "seq" / "gt";
  Fixture() {
    fs::create_directories(run);
    fs::create_directories(gt);
    const auto& labels = LabelSpace::psg();
    io::GroundTruth truth;
    truth.objects = {gtObject(1, "chair", {0, 0, 0.5}), gtObject(2, "dining table", {1, 0, 0.4})};
    truth.relations = {{1, labels.requirePredicate("beside"), "beside", 2}};
    io::writeGroundTruth(gt, truth);
    SceneGraph g;
    g.upsertObject(node(5, "chair", {0.1, 0, 0.5}));
    g.upsertObject(node(6, "dining table", {1.2, 0, 0.4}));
    RelationEdge e;
    e.subject = 5;
    e.object = 6;
    e.predicate = labels.requirePredicate("beside");
    e.predicate_name = "beside";
    e.confidence = 0.9;
    g.setRelations({e});
    io::writeGraphJson(run / "graph.json", g, labels);
    io::writeFileAtomic(
        run / "observations.jsonl",
        R"({"keyframe": 0, "stamp": 0, "segments": [{"segment": 1, "class_id": 56, "object": 5, )"
        R"("centroid": [0.4, 0, 0.5], "points": 10}, {"segment": 2, "class_id": 60, "object": 6, )"
        R"("centroid": [1, 0, 0.4], "points": 10}], "relations": [{"subject_object": 5, )"
        R"("object_object": 6, "predicate_id": 2, "score": 0.8}]})"
        "\n");
    // The sequence's 2D graph of keyframe 0 (chair beside table) and what the simulator knows
    // about it: the 2D-graph baseline's inputs.
    const fs::path seq = gt.parent_path();
    io::SequenceInfo info;
    info.num_frames = 1;
    io::writeSequenceInfo(seq, info);
    PanopticGraph2D psg;
    psg.segments = {Segment{1, labels.requireClass("chair"), 0.9f, true},
                    Segment{2, labels.requireClass("dining table"), 0.9f, true}};
    psg.segment_ids = SegmentIdImage(4, 2, 1);
    psg.segment_ids(3, 1) = 2;
    psg.relations = {Relation2D{0, 1, labels.requirePredicate("beside"), 0.8f}};
    io::writePsgFrame(seq, 0, psg, labels);
    io::writeFileAtomic(gt / "frames.jsonl",
                        "{\"frame\": 0, \"visible\": [1, 2], \"segments\": [1, 2]}\n");
  }
  std::string args() const { return "--run '" + run.string() + "' --gt '" + gt.string() + "'"; }
};

TEST(EvalCli, JsonHasTheDocumentedKeys) {
  Fixture f;
  const auto r = test::runCli("eval " + f.args() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto j = nlohmann::json::parse(r.stdout_text);
  EXPECT_NEAR(j["objects"]["centroid_error_m"]["mean"].get<double>(), 0.15, 1e-9);
  EXPECT_DOUBLE_EQ(j["objects"]["precision"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["objects"]["recall"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["relations"]["accuracy"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["relations"]["precision"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["relations"]["recall"].get<double>(), 1.0);
  EXPECT_NEAR(j["baselines"]["single_image"]["centroid_error_m"]["mean"].get<double>(), 0.2, 1e-9);
  EXPECT_DOUBLE_EQ(j["baselines"]["single_frame_2d"]["relations"]["accuracy"].get<double>(), 1.0);
}

TEST(EvalCli, TablesByDefaultAndFlagsChangeTheResult) {
  Fixture f;
  const auto r = test::runCli("eval " + f.args());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("Relations"), std::string::npos);
  EXPECT_NE(r.stdout_text.find("single image baseline"), std::string::npos);
  // A tight gate leaves the table (0.2 m off) unmatched.
  const auto tight = test::runCli("eval " + f.args() + " --json --gate-m 0.15");
  ASSERT_EQ(tight.exit_code, 0) << tight.stderr_text;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(tight.stdout_text)["objects"]["recall"].get<double>(),
                   0.5);
  const auto all = test::runCli("eval " + f.args() + " --json --objects all --strict-classes");
  ASSERT_EQ(all.exit_code, 0) << all.stderr_text;
  EXPECT_EQ(nlohmann::json::parse(all.stdout_text)["selection"], "all");
  EXPECT_EQ(test::runCli("eval " + f.args() + " --min-views 3").exit_code, 0);
}

void expectError(const std::string& args, const std::string& needle) {
  const auto r = test::runCli(args);
  EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.stderr_text;
  EXPECT_NE(r.stderr_text.find(needle), std::string::npos) << args << "\n" << r.stderr_text;
}

TEST(EvalCli, BadInputGivesOneClearError) {
  Fixture f;
  EXPECT_EQ(test::runCli("eval --gt '" + f.gt.string() + "'").exit_code, 2);    // --run missing
  EXPECT_EQ(test::runCli("eval --run '" + f.run.string() + "'").exit_code, 2);  // --gt missing
  expectError("eval --run '" + (f.dir / "nope").string() + "' --gt '" + f.gt.string() + "'",
              "run directory not found");
  expectError("eval --run '" + f.run.string() + "' --gt '" + (f.dir / "nope").string() + "'",
              "ground-truth directory not found");
  expectError("eval " + f.args() + " --objects some", "--objects: expected 'large' or 'all'");
  expectError("eval " + f.args() + " --gate-m -1", "--gate-m");
  expectError("eval " + f.args() + " --min-views 0", "--min-views");
  EXPECT_EQ(test::runCli("eval " + f.args() + " --gate-m abc").exit_code, 2);

  io::writeFileAtomic(f.run / "observations.jsonl", "{\"keyframe\": 0, \"segments\": [}\n");
  expectError("eval " + f.args(), "observations.jsonl:1: malformed JSON");
  io::writeFileAtomic(f.run / "observations.jsonl",
                      "{\"keyframe\": 3, \"segments\": [{\"segment\": 1, \"class_id\": 56, "
                      "\"object\": 99, \"centroid\": [0, 0, 0]}]}\n");
  expectError("eval " + f.args(), "keyframe 3: segments[0].object: object 99 is not in graph.json");
  fs::remove(f.run / "observations.jsonl");
  EXPECT_EQ(test::runCli("eval " + f.args()).exit_code, 0);  // baselines are optional

  io::writeFileAtomic(f.run / "graph.json", "{\"format\": \"graph2nav/1\", \"objects\": 3}");
  expectError("eval " + f.args(), "graph.json");
  fs::remove(f.run / "graph.json");
  expectError("eval " + f.args(), "graph.json: file not found");
  Fixture g;
  io::writeFileAtomic(g.gt / "relations.json", "{\"relations\": [{\"subject\": 1}]}");
  expectError("eval " + g.args(), "relations.json");

  Fixture h;
  io::writeFileAtomic(h.gt / "frames.jsonl", "{\"frame\": 0, \"visible\": [1, 2]}\n");
  expectError("eval " + h.args(), "frames.jsonl:1: segments: missing");
  io::writeFileAtomic(h.gt / "frames.jsonl",
                      "{\"frame\": 0, \"visible\": [1, 2], \"segments\": [1]}\n");
  expectError("eval " + h.args(),
              "000000.json: frame 0 has 2 segments but gt/frames.jsonl lists 1");
  io::writeFileAtomic(h.gt / "frames.jsonl",
                      "{\"frame\": 7, \"visible\": [1, 2], \"segments\": [1, 2]}\n");
  expectError("eval " + h.args(), "000007.json");
  fs::remove(h.gt / "frames.jsonl");
  const auto no_frames = test::runCli("eval " + h.args() + " --json");
  ASSERT_EQ(no_frames.exit_code, 0) << no_frames.stderr_text;  // the 2D baseline is optional
  EXPECT_TRUE(
      nlohmann::json::parse(no_frames.stdout_text)["baselines"]["single_frame_2d"].is_null());
}

TEST(PaperTablesCli, BadFlags) {
  test::TempDir dir;
  EXPECT_EQ(test::runCli("paper-tables").exit_code, 2);  // --out missing
  const std::string out = " --out '" + (dir / "out").string() + "'";
  expectError("paper-tables" + out + " --env moon", "unknown environment 'moon'");
  expectError("paper-tables" + out + " --length-m -5", "--length-m");
  expectError("paper-tables" + out + " --objects few", "--objects");
  EXPECT_EQ(test::runCli("paper-tables" + out + " --seed x").exit_code, 2);
  expectError("paper-tables" + out + " --threads -2", "--threads: must be >= 0");
  EXPECT_FALSE(fs::exists(dir / "out" / "report.md"));
}

}  // namespace
}  // namespace g2n
