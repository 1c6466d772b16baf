// Precomputed 2D scene graph files as a PsgModel: matching files to keyframes, each file kind,
// and the errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "g2n/io/image_io.hpp"
#include "g2n/perception/precomputed_psg_model.hpp"
#include "support/test_support.hpp"

namespace {

using namespace g2n;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

using ::g2n::test::errorOf;

Keyframe keyframe(KeyframeId id, int w, int h) {
  Keyframe kf;
  kf.id = id;
  kf.rgb = RgbImage(w, h);
  return kf;
}

TEST(PrecomputedPsgModel, CocoSampleByImageNumber) {
  G2N_REQUIRE_SHARED_DATA("coco_panoptic_sample/sample_data", dir);
  auto model = perception::openPsgFiles(dir / "panoptic_examples.json");  // auto: coco
  EXPECT_EQ(model->size(), 2u);
  EXPECT_TRUE(model->has(142238));
  const PanopticGraph2D g = model->infer(keyframe(142238, 640, 427));
  EXPECT_EQ(g.segments.size(), 18u);
  EXPECT_TRUE(g.relations.empty());
  EXPECT_THAT(errorOf([&] { model->infer(keyframe(5, 640, 427)); }),
              HasSubstr("no 2D scene graph for keyframe 5"));
  const std::string e = errorOf([&] { model->infer(keyframe(439180, 640, 480)); });
  EXPECT_THAT(e, HasSubstr("000000439180.png"));
  EXPECT_THAT(e, HasSubstr("640x480"));
}

TEST(PrecomputedPsgModel, KittiBoxFilesRasteriseAtTheKeyframeSize) {
  test::TempDir tmp;
  test::writeText(tmp / "boxes" / "000004.txt",
                  "Car 0.00 0 1.85 2 1 5 3 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n"
                  "DontCare -1 -1 -10 0 0 1 1 -1 -1 -1 -1000 -1000 -1000 -10\n");
  test::writeText(tmp / "boxes" / "000005.json", R"([{"bbox": [0, 0, 1, 1], "label": "chair"}])");
  auto model = perception::openPsgFiles(tmp / "boxes");
  EXPECT_EQ(model->size(), 2u);
  const auto g = model->infer(keyframe(4, 8, 6));
  ASSERT_EQ(g.segments.size(), 1u);
  EXPECT_EQ(g.segments[0].class_id, LabelSpace::psg().requireClass("car"));
  EXPECT_EQ(g.segment_ids(3, 2), g.segments[0].id);
  EXPECT_EQ(g.segment_ids(7, 5), kVoidSegment);
  EXPECT_EQ(model->infer(keyframe(5, 8, 6)).segments.size(), 1u);
  Keyframe without_image;
  without_image.id = 4;
  EXPECT_THAT(errorOf([&] { model->infer(without_image); }), HasSubstr("no image"));
  test::writeText(tmp / "boxes" / "000006.txt", "Car 0.00 0\n");
  auto model2 = perception::openPsgFiles(tmp / "boxes", "boxes");
  EXPECT_THAT(errorOf([&] { model2->infer(keyframe(6, 8, 6)); }), HasSubstr("000006.txt:1"));
}

TEST(PrecomputedPsgModel, OpenPsgFolderAndPsgJson) {
  test::TempDir tmp;
  SegmentIdImage ids(3, 2, 7);
  io::writePanopticPng(tmp / "sub" / "panseg" / "12.png", ids);
  test::writeText(tmp / "sub" / "relation.json",
                  R"([{"relations": [], "pan_seg_file_name": "12.png",
                       "segments_info": [{"id": 7, "category_id": 1}]}])");
  auto openpsg = perception::openPsgFiles(tmp / "sub");
  EXPECT_EQ(openpsg->infer(keyframe(12, 3, 2)).segments[0].class_id, 0);

  io::writePanopticPng(tmp / "psg" / "000002.png", ids);
  test::writeText(tmp / "psg" / "psg.json",
                  R"({"data": [{"image_id": "2", "pan_seg_file_name": "000002.png",
                      "segments_info": [{"id": 7, "category_id": 4}], "relations": []}]})");
  auto psg = perception::openPsgFiles(tmp / "psg" / "psg.json");
  EXPECT_EQ(psg->infer(keyframe(2, 3, 2)).segments[0].class_id, 4);

  test::writeText(tmp / "psg" / "other.json", R"({"frames": []})");
  EXPECT_THAT(errorOf([&] { perception::openPsgFiles(tmp / "psg" / "other.json"); }),
              HasSubstr("not a COCO panoptic JSON"));
  EXPECT_THAT(errorOf([&] { perception::openPsgFiles(tmp / "psg" / "psg.json", "lmdb"); }),
              HasSubstr("unknown 2D graph file kind 'lmdb'"));
  test::writeText(tmp / "psg" / "noname.json",
                  R"({"data": [{"image_id": "2", "pan_seg_file_name": "abc.png",
                      "segments_info": [], "relations": []}]})");
  EXPECT_THAT(errorOf([&] { perception::openPsgFiles(tmp / "psg" / "noname.json"); }),
              HasSubstr("has no frame number"));
}

}  // namespace
