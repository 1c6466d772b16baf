// COCO panoptic, PSG annotation and OpenPSG prediction files, boxes -> masks, PLY meshes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/box_masks.hpp"
#include "g2n/io/coco_panoptic.hpp"
#include "g2n/io/image_io.hpp"
#include "g2n/io/openpsg.hpp"
#include "g2n/io/ply_mesh.hpp"
#include "g2n/io/psg_annotations.hpp"
#include "support/test_support.hpp"

namespace {

using namespace g2n;
namespace fs = std::filesystem;
using test::TempDir;
using test::writeText;
using ::testing::HasSubstr;

// `text` with the first `from` replaced by `to` (fails the test when `from` is absent).
std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at == std::string::npos) return text;
  return std::string(text).replace(at, from.size(), to);
}

using ::g2n::test::errorOf;

// --------------------------------------------------------------------------- COCO, real sample

TEST(CocoPanopticReal, DecodedAreasEqualTheJsonAreasForBothImages) {
  G2N_REQUIRE_SHARED_DATA("coco_panoptic_sample", dir);
  const auto& labels = LabelSpace::psg();
  const auto file =
      io::readCocoPanopticJson(dir / "sample_data" / "panoptic_examples.json", labels);
  ASSERT_EQ(file.annotations.size(), 2u);
  std::size_t checked = 0;
  for (const auto& ann : file.annotations) {
    const PanopticGraph2D g =
        io::loadCocoPanopticGraph(ann, dir / "sample_data" / "panoptic_examples", labels);
    EXPECT_EQ(g.segment_ids.width(), ann.width);
    const auto areas = io::segmentAreas(g.segment_ids);
    ASSERT_FALSE(ann.segments.empty());
    for (const auto& s : ann.segments) {
      const auto it = areas.find(s.id);
      ASSERT_NE(it, areas.end()) << ann.file_name << " segment " << s.id;
      EXPECT_EQ(it->second, s.area) << ann.file_name << " segment " << s.id;
      ++checked;
    }
    // Every non-void pixel belongs to a listed segment (validate(check_pixels) passed in load).
    EXPECT_EQ(areas.size(), ann.segments.size() + (areas.count(0) ? 1 : 0));
  }
  EXPECT_EQ(checked, 18u + 32u);
}

TEST(CocoPanopticReal, SparseCategoryIdsMapThroughTheCategoryList) {
  G2N_REQUIRE_SHARED_DATA("coco_panoptic_sample", dir);
  const auto& labels = LabelSpace::psg();
  const auto file = io::readCocoPanopticJson(dir / "sample_data" / "panoptic_examples.json", labels,
                                             dir / "panoptic_coco_categories.json");
  ASSERT_EQ(file.categories.size(), labels.numClasses());
  // PSG order = COCO panoptic categories sorted by id: the rank is the class index.
  auto sorted = file.categories;
  std::sort(sorted.begin(), sorted.end(), [](auto& a, auto& b) { return a.id < b.id; });
  for (std::size_t r = 0; r < sorted.size(); ++r) {
    EXPECT_EQ(sorted[r].class_id, static_cast<ClassId>(r)) << sorted[r].name;
    EXPECT_EQ(sorted[r].is_thing, labels.isThing(sorted[r].class_id)) << sorted[r].name;
  }
  for (const auto& c : file.categories) {
    if (c.id == 1) {
      EXPECT_EQ(c.class_id, labels.requireClass("person"));
    }
    if (c.id == 92) {
      EXPECT_EQ(c.class_id, labels.requireClass("banner"));
    }
  }
}

// ----------------------------------------------------------------------- COCO, synthetic files

struct CocoFixture {
  TempDir tmp;
  fs::path json = tmp / "panoptic_val.json";
  fs::path png_dir = tmp / "panoptic_val";
  CocoFixture() {
    SegmentIdImage ids(4, 3, 0);
    ids(0, 0) = 0x0A0B0C;
    ids(1, 0) = 0x0A0B0C;
    ids(3, 2) = 77;
    io::writePanopticPng(png_dir / "000000000042.png", ids);
    writeText(json, R"({
      "images": [{"id": 42, "file_name": "000000000042.jpg", "width": 4, "height": 3}],
      "annotations": [{"image_id": 42, "file_name": "000000000042.png", "segments_info": [
        {"id": 658188, "category_id": 1, "iscrowd": 0, "area": 2},
        {"id": 77, "category_id": 184, "iscrowd": 0, "area": 1}]}],
      "categories": [{"id": 1, "name": "person", "isthing": 1},
                     {"id": 184, "name": "tree-merged", "isthing": 0}]})");
  }
};

TEST(CocoPanoptic, SyntheticFileDecodes) {
  CocoFixture fx;
  const auto& L = LabelSpace::psg();
  const auto file = io::readCocoPanopticJson(fx.json, L);
  const auto g = io::loadCocoPanopticGraph(file.annotations[0], fx.png_dir, L);
  ASSERT_EQ(g.segments.size(), 2u);
  EXPECT_EQ(g.segments[0].id, 0x0A0B0Cu);
  EXPECT_EQ(g.segments[0].class_id, L.requireClass("person"));
  EXPECT_EQ(g.segments[1].class_id, L.requireClass("tree-merged"));
  EXPECT_FALSE(g.segments[1].is_thing);
  EXPECT_EQ(g.segment_ids(1, 0), 0x0A0B0Cu);
}

TEST(CocoPanoptic, BadInputNamesFileAndField) {
  CocoFixture fx;
  const auto& L = LabelSpace::psg();
  std::string text = io::readFile(fx.json);
  writeText(fx.json, replaced(text, "\"category_id\": 184", "\"category_id\": 185"));
  std::string e = errorOf([&] { io::readCocoPanopticJson(fx.json, L); });
  EXPECT_THAT(e, HasSubstr("panoptic_val.json"));
  EXPECT_THAT(e, HasSubstr("annotations[0].segments_info[1].category_id"));
  writeText(fx.json, replaced(text, "tree-merged", "unicorn"));
  EXPECT_THAT(errorOf([&] { io::readCocoPanopticJson(fx.json, L); }),
              HasSubstr("categories[1].name"));
  writeText(fx.json, "{\"annotations\": [");
  EXPECT_THAT(errorOf([&] { io::readCocoPanopticJson(fx.json, L); }), HasSubstr("malformed JSON"));
  // A pixel id that segments_info does not list; a PNG of the wrong size; a corrupt PNG.
  writeText(fx.json, replaced(text, "\"id\": 77,", "\"id\": 78,"));
  const auto file = io::readCocoPanopticJson(fx.json, L);
  e = errorOf([&] { io::loadCocoPanopticGraph(file.annotations[0], fx.png_dir, L); });
  EXPECT_THAT(e, HasSubstr("000000000042.png"));
  EXPECT_THAT(e, HasSubstr("77"));
  writeText(fx.json, text);
  io::writePanopticPng(fx.png_dir / "000000000042.png", SegmentIdImage(5, 3, 0));
  const auto file2 = io::readCocoPanopticJson(fx.json, L);
  EXPECT_THAT(errorOf([&] { io::loadCocoPanopticGraph(file2.annotations[0], fx.png_dir, L); }),
              HasSubstr("images[].width x height says 4x3"));
  writeText(fx.png_dir / "000000000042.png", "garbage");
  EXPECT_THAT(errorOf([&] { io::loadCocoPanopticGraph(file2.annotations[0], fx.png_dir, L); }),
              HasSubstr("cannot decode"));
}

// -------------------------------------------------------------------------------------- PSG

TEST(PsgAnnotations, NotebookSampleDecodesToThePrintedTriplets) {
  const fs::path sample =
      fs::path(G2N_SOURCE_DIR) / ".." / "shared" / "reference" / "psg_sample_from_notebook.json";
  if (!fs::exists(sample)) GTEST_SKIP() << "shared/reference/psg_sample_from_notebook.json absent";
  const auto& L = LabelSpace::psg();
  const auto file = io::readPsgAnnotations(sample, L);
  ASSERT_EQ(file.records.size(), 1u);
  const auto& r = file.records[0];
  EXPECT_EQ(r.image_id, "107902");
  ASSERT_EQ(r.segments.size(), 7u);
  EXPECT_EQ(r.segments[2].class_id, L.requireClass("umbrella"));
  ASSERT_EQ(r.relations.size(), 6u);
  // psg_format.md §2.3: [0, 6, 14] is "person standing on grass-merged".
  bool found = false;
  for (const auto& rel : r.relations) {
    if (L.className(r.segments[rel.subject].class_id) == "person" &&
        L.className(r.segments[rel.object].class_id) == "grass-merged" &&
        L.predicateName(rel.predicate) == "standing on") {
      found = true;
    }
  }
  EXPECT_TRUE(found);
}

struct PsgFixture {
  TempDir tmp;
  fs::path json = tmp / "psg.json";
  PsgFixture() {
    SegmentIdImage ids(4, 2, 5);
    ids(3, 1) = 9;
    io::writePanopticPng(tmp / "seg" / "000003.png", ids);
    // The file's own class list in a different order than PSG's: mapped by name.
    writeText(json,
              R"({"thing_classes": ["chair", "person"], "stuff_classes": ["wall-other-merged"],
      "predicate_classes": ["beside", "on"],
      "data": [{"image_id": "3", "file_name": "a.jpg", "width": 4, "height": 2,
                "pan_seg_file_name": "seg/000003.png",
                "segments_info": [{"id": 5, "category_id": 1, "iscrowd": 0, "isthing": 1, "area": 7},
                                  {"id": 9, "category_id": 2, "iscrowd": 0, "isthing": 0, "area": 1}],
                "relations": [[0, 1, 1]]}]})");
  }
};

TEST(PsgAnnotations, ClassAndPredicateListsMapByName) {
  PsgFixture fx;
  const auto& L = LabelSpace::psg();
  const auto file = io::readPsgAnnotations(fx.json, L);
  ASSERT_EQ(file.records.size(), 1u);
  const auto g = io::loadPsgRecordGraph(file.records[0], fx.tmp.path(), L, fx.json);
  EXPECT_EQ(g.segments[0].class_id, L.requireClass("person"));
  EXPECT_EQ(g.segments[1].class_id, L.requireClass("wall-other-merged"));
  ASSERT_EQ(g.relations.size(), 1u);
  EXPECT_EQ(g.relations[0].predicate, L.requirePredicate("on"));
}

TEST(PsgAnnotations, BadInputNamesTheField) {
  PsgFixture fx;
  const auto& L = LabelSpace::psg();
  const std::string text = io::readFile(fx.json);
  writeText(fx.json, replaced(text, "[[0, 1, 1]]", "[[0, 2, 1]]"));
  std::string e = errorOf([&] { io::readPsgAnnotations(fx.json, L); });
  EXPECT_THAT(e, HasSubstr("psg.json"));
  EXPECT_THAT(e, HasSubstr("data[0].relations[0]"));
  EXPECT_THAT(e, HasSubstr("0-based"));
  writeText(fx.json, replaced(text, "[[0, 1, 1]]", "[[0, 1, 2]]"));
  EXPECT_THAT(errorOf([&] { io::readPsgAnnotations(fx.json, L); }),
              HasSubstr("data[0].relations[0][2]"));
  writeText(fx.json, replaced(text, "\"category_id\": 2", "\"category_id\": 3"));
  EXPECT_THAT(errorOf([&] { io::readPsgAnnotations(fx.json, L); }),
              HasSubstr("data[0].segments_info[1].category_id"));
  writeText(fx.json, replaced(text, "\"pan_seg_file_name\"", "\"pan_seg\""));
  EXPECT_THAT(errorOf([&] { io::readPsgAnnotations(fx.json, L); }),
              HasSubstr("data[0].pan_seg_file_name' is missing"));
}

// ---------------------------------------------------------------------------------- OpenPSG

struct OpenPsgFixture {
  TempDir tmp;
  fs::path dir = tmp / "submission";
  OpenPsgFixture() {
    SegmentIdImage ids(3, 2, 0);
    ids(0, 0) = 0x102030;
    ids(2, 1) = 0x405060;
    io::writePanopticPng(dir / "panseg" / "0.png", ids);
    // 1-based labels: category 1 = person (0), 57 = chair (56); predicate 4 = "on" (3).
    writeText(dir / "relation.json",
              R"([{"relations": [[0, 1, 4], [1, 0, 3]], "pan_seg_file_name": "0.png",
                   "segments_info": [{"id": 1056816, "category_id": 1},
                                     {"id": 4214880, "category_id": 57}]}])");
  }
};

TEST(OpenPsg, OneBasedLabelsBecomeZeroBased) {
  OpenPsgFixture fx;
  const auto& L = LabelSpace::psg();
  const auto preds = io::readOpenPsgPredictions(fx.dir / "relation.json", L);
  ASSERT_EQ(preds.size(), 1u);
  const auto g = io::loadOpenPsgGraph(preds[0], fx.dir / "panseg", L);
  EXPECT_EQ(g.segments[0].id, 0x102030u);
  EXPECT_EQ(g.segments[0].class_id, L.requireClass("person"));
  EXPECT_EQ(g.segments[1].class_id, L.requireClass("chair"));
  ASSERT_EQ(g.relations.size(), 2u);
  EXPECT_EQ(g.relations[0].predicate, L.requirePredicate("on"));
  EXPECT_EQ(g.relations[1].predicate, L.requirePredicate("beside"));
  EXPECT_EQ(io::readOpenPsgPredictions(fx.dir / "relation.json", L, 1)[0].relations.size(), 1u);
}

TEST(OpenPsg, ZeroBasedLabelsByMistakeAreAnError) {
  OpenPsgFixture fx;
  const auto& L = LabelSpace::psg();
  writeText(fx.dir / "relation.json",
            R"([{"relations": [[0, 1, 0]], "pan_seg_file_name": "0.png",
                 "segments_info": [{"id": 1056816, "category_id": 1}, {"id": 4214880, "category_id": 2}]}])");
  std::string e = errorOf([&] { io::readOpenPsgPredictions(fx.dir / "relation.json", L); });
  EXPECT_THAT(e, HasSubstr("relation.json"));
  EXPECT_THAT(e, HasSubstr("[0].relations[0][2]"));
  EXPECT_THAT(e, HasSubstr("1-based"));
  writeText(fx.dir / "relation.json",
            R"([{"relations": [], "pan_seg_file_name": "0.png",
                 "segments_info": [{"id": 1056816, "category_id": 0}]}])");
  EXPECT_THAT(errorOf([&] { io::readOpenPsgPredictions(fx.dir / "relation.json", L); }),
              HasSubstr("[0].segments_info[0].category_id"));
  writeText(fx.dir / "relation.json", R"({"relations": []})");
  EXPECT_THAT(errorOf([&] { io::readOpenPsgPredictions(fx.dir / "relation.json", L); }),
              HasSubstr("must be a list"));
}

// ------------------------------------------------------------------------------ boxes -> masks

TEST(BoxMasks, NearerBoxesPaintOverFartherOnesAndClipToTheImage) {
  const auto& L = LabelSpace::psg();
  std::vector<io::Box2D> boxes(2);
  boxes[0] = {0, 0, 5, 5, L.requireClass("car"), 1.0f, 30.0};
  boxes[1] = {3, 3, 20, 20, L.requireClass("person"), 0.8f, 10.0};
  const auto g = io::rasterizeBoxes(boxes, 10, 8, L);
  EXPECT_EQ(g.segments.size(), 2u);
  EXPECT_EQ(g.segment_ids(0, 0), 1u);
  EXPECT_EQ(g.segment_ids(4, 4), 2u);  // the person is nearer
  EXPECT_EQ(g.segment_ids(9, 7), 2u);  // clipped, not dropped
  EXPECT_EQ(g.segment_ids(7, 0), kVoidSegment);
  EXPECT_NO_THROW(g.validate(L));
  // Without depths the larger box goes first, so the small one stays visible.
  boxes[0].depth_m.reset();
  boxes[1] = {1, 1, 2, 2, L.requireClass("person"), 0.8f, std::nullopt};
  const auto h = io::rasterizeBoxes(boxes, 10, 8, L);
  EXPECT_EQ(h.segment_ids(1, 1), 2u);
  boxes[1].x2 = 0;
  EXPECT_THAT(errorOf([&] { io::rasterizeBoxes(boxes, 10, 8, L); }), HasSubstr("box 1"));
}

TEST(BoxMasks, KittiTypesAndDetectorJson) {
  const auto& L = LabelSpace::psg();
  EXPECT_EQ(io::kittiTypeClassName("Van"), "car");
  EXPECT_EQ(io::kittiTypeClassName("Cyclist"), "person");
  EXPECT_FALSE(io::kittiTypeClassName("DontCare").has_value());
  TempDir tmp;
  writeText(tmp / "000001.json",
            R"({"detections": [{"bbox": [1, 2, 3, 4], "label": "car", "score": 0.5},
                                                   {"bbox": [0, 0, 1, 1], "class_id": 0}]})");
  const auto boxes = io::readDetectionsJson(tmp / "000001.json", L);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0].class_id, L.requireClass("car"));
  EXPECT_FLOAT_EQ(boxes[0].score, 0.5f);
  writeText(tmp / "000002.json", R"([{"bbox": [1, 2, 3], "label": "car"}])");
  EXPECT_THAT(errorOf([&] { io::readDetectionsJson(tmp / "000002.json", L); }),
              HasSubstr("detections[0].bbox"));
  writeText(tmp / "000003.json", R"([{"bbox": [1, 2, 3, 4], "label": "spaceship"}])");
  EXPECT_THAT(errorOf([&] { io::readDetectionsJson(tmp / "000003.json", L); }),
              HasSubstr("detections[0].label"));
}

// -------------------------------------------------------------------------------------- PLY

TEST(PlyMesh, AsciiAndBinaryAndTruncated) {
  TempDir tmp;
  writeText(tmp / "a.ply",
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
            "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const auto m = io::readPlyMesh(tmp / "a.ply");
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.triangles.size(), 2u);  // the quad is fanned
  {
    std::ofstream out(tmp / "b.ply", std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
           "property float y\nproperty float z\nproperty uchar red\nelement face 1\n"
           "property list uchar int vertex_indices\nend_header\n";
    const float v[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}};
    for (const auto& p : v) {
      out.write(reinterpret_cast<const char*>(p), 12);
      out.put('\x07');
    }
    out.put('\x03');
    const std::int32_t idx[3] = {0, 1, 2};
    out.write(reinterpret_cast<const char*>(idx), 12);
  }
  const auto b = io::readPlyMesh(tmp / "b.ply");
  ASSERT_EQ(b.vertices.size(), 3u);
  EXPECT_FLOAT_EQ(b.vertices[2].y(), 2.0f);
  ASSERT_EQ(b.triangles.size(), 1u);
  const std::string bytes = io::readFile(tmp / "b.ply");
  writeText(tmp / "c.ply", bytes.substr(0, bytes.size() - 5));
  EXPECT_THAT(errorOf([&] { io::readPlyMesh(tmp / "c.ply"); }), HasSubstr("truncated"));
  writeText(tmp / "d.ply", "ply\nformat binary_big_endian 1.0\nend_header\n");
  EXPECT_THAT(errorOf([&] { io::readPlyMesh(tmp / "d.ply"); }), HasSubstr("d.ply:2"));
}

}  // namespace
