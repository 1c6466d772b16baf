#include <gtest/gtest.h>

#include <fstream>

#include "g2n/io/image_io.hpp"
#include "g2n/io/sequence.hpp"
#include "support/test_support.hpp"

namespace g2n::io {
namespace {

namespace fs = std::filesystem;

void expectErrorContaining(const std::function<void()>& f,
                           const std::vector<std::string>& needles) {
  try {
    f();
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    for (const auto& n : needles) {
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos)
          << "'" << n << "' not in: " << e.what();
    }
  }
}

struct SmallSequence {
  SequenceInfo info;
  std::vector<StampedPose> poses;
  PanopticGraph2D psg;
  DepthImage depth;
};

SmallSequence makeSmall() {
  const auto& ls = LabelSpace::psg();
  SmallSequence s;
  s.info.rig.camera.width = 8;
  s.info.rig.camera.height = 6;
  s.info.rig.camera.fx = s.info.rig.camera.fy = 5;
  s.info.rig.camera.cx = 3.5;
  s.info.rig.camera.cy = 2.5;
  s.info.num_frames = 2;
  s.info.world = "unit";
  for (int i = 0; i < 2; ++i) {
    s.poses.push_back({static_cast<KeyframeId>(i), 0.5 * i, makePoseXYYaw(i, 0.5, 1.2, 0.1 * i)});
  }
  s.psg.segment_ids = SegmentIdImage(8, 6, 0);
  for (int u = 0; u < 4; ++u) s.psg.segment_ids(u, 2) = 70000;  // needs all three bytes
  s.psg.segment_ids(7, 5) = 3;
  s.psg.segments = {{70000, ls.requireClass("chair"), 0.75f, true},
                    {3, ls.requireClass("wall-other-merged"), 1.0f, false}};
  s.psg.relations = {{0, 1, ls.requirePredicate("in front of"), 0.5f}};
  s.depth = DepthImage(8, 6, 2.5f);
  s.depth(0, 0) = 0.0f;
  return s;
}

void writeSmall(const fs::path& dir, const SmallSequence& s) {
  writeSequenceInfo(dir, s.info);
  writePoses(dir / "poses.txt", s.poses);
  for (const auto& p : s.poses) {
    writeDepth(dir, p.frame, s.depth, s.info.rig.camera.depth_scale);
    writeRgb(dir, p.frame, RgbImage(8, 6, Rgb8{10, 20, 30}));
    writePsgFrame(dir, p.frame, s.psg, LabelSpace::psg());
  }
  PoseUpdateBatch b;
  b.after_frame = 1;
  b.poses.push_back({0, 0.0, makePoseXYYaw(0.01, 0.5, 1.2, 0.0)});
  writePoseUpdates(dir / "pose_updates.jsonl", {b});
}

TEST(Sequence, RoundTrip) {
  test::TempDir tmp;
  const auto s = makeSmall();
  writeSmall(tmp.path(), s);
  SequenceReader reader(tmp.path());
  ASSERT_EQ(reader.size(), 2u);
  EXPECT_EQ(reader.info().rig.camera, s.info.rig.camera);
  EXPECT_EQ(reader.info().world, "unit");
  const Keyframe kf = reader.keyframe(1);
  EXPECT_EQ(kf.id, 1u);
  EXPECT_NEAR(kf.stamp, 0.5, 1e-12);
  EXPECT_TRUE(kf.T_world_sensor.isApprox(s.poses[1].T_world_sensor, 1e-8));
  EXPECT_FLOAT_EQ(kf.depth(3, 3), 2.5f);
  EXPECT_FLOAT_EQ(kf.depth(0, 0), 0.0f);
  EXPECT_EQ(kf.rgb(2, 2), (Rgb8{10, 20, 30}));
  const PanopticGraph2D g = reader.psg(0);
  EXPECT_EQ(g.segment_ids, s.psg.segment_ids);
  ASSERT_EQ(g.segments.size(), 2u);
  EXPECT_EQ(g.segments[0].id, 70000u);
  EXPECT_FLOAT_EQ(g.segments[0].score, 0.75f);
  ASSERT_EQ(g.relations.size(), 1u);
  EXPECT_EQ(g.relations[0].predicate, LabelSpace::psg().requirePredicate("in front of"));
  ASSERT_EQ(reader.poseUpdates().size(), 1u);
  EXPECT_NEAR(reader.poseUpdates()[0].poses[0].T_world_sensor.translation().x(), 0.01, 1e-9);
  EXPECT_FALSE(reader.groundTruth());
}

TEST(Sequence, CloudRoundTripAndTruncation) {
  test::TempDir tmp;
  const std::vector<Vec3f> pts = {{1, 2, 3}, {-4.5f, 0, 9}};
  writeCloud(tmp.path(), 7, pts);
  EXPECT_EQ(readCloud(tmp.path(), 7), pts);
  std::ofstream(tmp / "cloud/000008.bin", std::ios::binary) << "abcdefghijklmn";
  expectErrorContaining([&] { readCloud(tmp.path(), 8); }, {"000008.bin", "truncated"});
}

TEST(Sequence, GroundTruthRoundTripAndValidation) {
  test::TempDir tmp;
  const auto& ls = LabelSpace::psg();
  GroundTruth gt;
  GtObject chair;
  chair.instance = 5;
  chair.class_name = "chair";
  chair.class_id = ls.requireClass("chair");
  chair.centroid = Vec3(1, 2, 0.4);
  chair.aabb = {Vec3(0.8, 1.8, 0), Vec3(1.2, 2.2, 0.9)};
  chair.region = 1;
  chair.is_large = true;
  GtObject table = chair;
  table.instance = 6;
  table.class_name = "dining table";
  table.class_id = ls.requireClass("dining table");
  gt.objects = {chair, table};
  gt.relations = {{5, ls.requirePredicate("beside"), "beside", 6}};
  gt.regions = {{1, "room", "kitchen", {{0, 0}, {4, 0}, {4, 3}, {0, 3}}}};
  gt.doors = {{0, 1, 1, Vec3(4, 1.5, 1)}};
  writeGroundTruth(tmp.path(), gt);
  const GroundTruth back = readGroundTruth(tmp.path(), ls);
  ASSERT_EQ(back.objects.size(), 2u);
  EXPECT_EQ(back.objects[1].class_id, ls.requireClass("dining table"));
  EXPECT_EQ(back.objects[0].region, std::optional<std::uint64_t>(1));
  ASSERT_EQ(back.relations.size(), 1u);
  EXPECT_EQ(back.relations[0].predicate_name, "beside");
  EXPECT_EQ(back.regions[0].polygon.size(), 4u);
  EXPECT_EQ(back.doors.size(), 1u);

  test::writeText(tmp / "relations.json",
                  R"({"relations": [{"subject": 5, "predicate": "beside", "object": 99}]})");
  expectErrorContaining([&] { readGroundTruth(tmp.path(), ls); },
                        {"relations.json", "relations[0].object", "99"});
  test::writeText(tmp / "objects.json", R"({"objects": [{"instance": 1, "class": "spaceship"}]})");
  expectErrorContaining([&] { readGroundTruth(tmp.path(), ls); },
                        {"objects.json", "objects[0].class", "spaceship"});
}

TEST(Sequence, BadInputNamesFileAndField) {
  const auto s = makeSmall();
  {
    test::TempDir tmp;
    writeSmall(tmp.path(), s);
    test::writeText(tmp / "sequence.json", R"({"format": "g2n-seq/1", "sensor": "sonar"})");
    expectErrorContaining([&] { SequenceReader r(tmp.path()); },
                          {"sequence.json", "sensor", "sonar"});
    test::writeText(tmp / "sequence.json",
                    R"({"format": "g2n-seq/1", "sensor": "rgbd", "camera": {"width": 8}})");
    expectErrorContaining([&] { SequenceReader r(tmp.path()); },
                          {"sequence.json", "camera.height"});
    test::writeText(tmp / "sequence.json", "{not json");
    expectErrorContaining([&] { SequenceReader r(tmp.path()); },
                          {"sequence.json", "malformed JSON"});
  }
  {
    test::TempDir tmp;
    writeSmall(tmp.path(), s);
    test::writeText(tmp / "poses.txt", "0 0 0 0 0 0 0 1\n0.5 1 2 nan 0 0 0 1\n");
    expectErrorContaining([&] { SequenceReader r(tmp.path()); }, {"poses.txt", "line 2"});
    test::writeText(tmp / "poses.txt", "0 0 0 0 0 0 0 1\n0.5 1 2\n");
    expectErrorContaining([&] { SequenceReader r(tmp.path()); },
                          {"poses.txt", "line 2", "8 numbers"});
  }
  {
    test::TempDir tmp;
    writeSmall(tmp.path(), s);
    test::writeText(
        tmp / "pose_updates.jsonl",
        "{\"after_frame\": 1, \"poses\": []}\n{\"after_frame\": 1, \"poses\": [{\"frame\": 0}]}\n");
    expectErrorContaining([&] { SequenceReader r(tmp.path()); },
                          {"pose_updates.jsonl", "line 2", "pose"});
    test::writeText(tmp / "pose_updates.jsonl", "{\"after_frame\": 1,\n");
    expectErrorContaining([&] { SequenceReader r(tmp.path()); },
                          {"pose_updates.jsonl", "line 1", "malformed"});
    test::writeText(
        tmp / "pose_updates.jsonl",
        "{\"after_frame\": 1, \"poses\": [{\"frame\": 9, \"pose\": [0,0,0,0,0,0,1]}]}\n");
    expectErrorContaining([&] { SequenceReader r(tmp.path()); }, {"pose_updates.jsonl", "frame 9"});
  }
  {
    test::TempDir tmp;
    writeSmall(tmp.path(), s);
    SequenceReader r(tmp.path());
    fs::remove(tmp / "psg/000001.json");
    expectErrorContaining([&] { r.psg(1); }, {"000001.json", "not found"});
    test::writeText(
        tmp / "psg/000001.json",
        R"({"segments_info": [{"id": 70000, "category_id": 56}, {"id": 3, "category_id": 130}, {"id": 12, "category_id": 1}], "relations": []})");
    expectErrorContaining([&] { r.psg(1); },
                          {"000001.json", "segments_info[2].id 12", "does not occur"});
    test::writeText(
        tmp / "psg/000001.json",
        R"({"segments_info": [{"id": 70000, "category_id": 56}, {"id": 3, "category_id": 130}], "relations": [[0, 4, 1]]})");
    expectErrorContaining([&] { r.psg(1); }, {"000001.json", "relations[0]", "out of range"});
    test::writeText(tmp / "psg/000001.json",
                    R"({"segments_info": [{"id": 70000, "category_id": 56}], "relations": []})");
    expectErrorContaining([&] { r.psg(1); }, {"000001.json", "pixel id 3"});
    test::writeText(tmp / "psg/000001.json",
                    R"({"segments_info": [{"id": 70000, "category_id": 133}], "relations": []})");
    expectErrorContaining([&] { r.psg(1); }, {"000001.json", "segments_info[0].category_id"});
    test::writeText(tmp / "psg/000001.png", "not a png");
    test::writeText(tmp / "psg/000001.json", R"({"segments_info": [], "relations": []})");
    expectErrorContaining([&] { r.psg(1); }, {"000001.png", "decode"});
    fs::remove(tmp / "depth/000000.png");
    expectErrorContaining([&] { r.keyframe(0); }, {"depth/000000.png", "not found"});
    writeDepthPng16(tmp / "depth/000000.png", DepthImage(4, 4, 1.0f), 1000.0);
    expectErrorContaining([&] { r.keyframe(0); }, {"depth/000000.png", "4x4", "8x6"});
  }
}

TEST(ImageIo, DepthQuantisationAndPanopticIds) {
  test::TempDir tmp;
  DepthImage d(3, 1, 0.0f);
  d(0, 0) = 1.2344f;
  d(1, 0) = std::nanf("");
  d(2, 0) = 100.0f;  // beyond uint16 at mm scale: clamped
  writeDepthPng16(tmp / "d.png", d, 1000.0);
  const DepthImage back = readDepthPng16(tmp / "d.png", 1000.0);
  EXPECT_FLOAT_EQ(back(0, 0), 1.234f);
  EXPECT_FLOAT_EQ(back(1, 0), 0.0f);
  EXPECT_FLOAT_EQ(back(2, 0), 65.535f);
  SegmentIdImage ids(2, 1, 0);
  ids(1, 0) = 16777215u;
  writePanopticPng(tmp / "p.png", ids);
  EXPECT_EQ(readPanopticPng(tmp / "p.png"), ids);
  ids(0, 0) = 16777216u;
  EXPECT_THROW(writePanopticPng(tmp / "q.png", ids), std::invalid_argument);
  EXPECT_FALSE(fs::exists(tmp / "q.png"));
  writeRgbPng(tmp / "rgb.png", RgbImage(2, 2, Rgb8{1, 2, 3}));
  expectErrorContaining([&] { readDepthPng16(tmp / "rgb.png", 1000.0); }, {"rgb.png", "16-bit"});
}

}  // namespace
}  // namespace g2n::io
