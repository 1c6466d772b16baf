// GraphBuilder: which objects enter the graph (views = keyframes whose 2D segment was associated
// with the object) and which object a segment is associated with (same class preferred).
#include <gtest/gtest.h>

#include "g2n/graph/graph_builder.hpp"
#include "graph/box_objects.hpp"

namespace g2n {
namespace {

using BoxIndex = test::BoxObjectIndex;
using test::singleSegmentRecord;

std::vector<Vec3> grid(const Vec3& lo, const Vec3& hi, int n) {
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) / n;
    out.push_back(lo + t * (hi - lo));
  }
  return out;
}

TEST(GraphBuilderViews, ObjectsNeedMinViewsKeyframesWithAnAssociatedSegment) {
  const auto& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  GraphBuilderConfig cfg;
  cfg.min_views = 2;
  GraphBuilder b(cfg, labels);
  BoxIndex index;
  index.add(1, chair, Vec3(0, 0, 0), Vec3(1, 1, 1));      // the chair the segments see
  index.add(2, chair, Vec3(1.5, 0, 0), Vec3(1.8, 1, 1));  // a piece no segment picks (bleed)
  const auto on_chair = grid(Vec3(0.1, 0.1, 0.1), Vec3(0.9, 0.9, 0.9), 40);

  b.addKeyframe(singleSegmentRecord(b, 1, chair, on_chair), index, {1, 2}, {}, {});
  EXPECT_EQ(b.viewCount(1), 1u);
  EXPECT_TRUE(b.graph().objects().empty()) << "one view is not enough";

  b.addKeyframe(singleSegmentRecord(b, 2, chair, on_chair), index, {}, {}, {});
  EXPECT_EQ(b.viewCount(1), 2u);
  EXPECT_EQ(b.viewCount(2), 0u);
  ASSERT_EQ(b.graph().objects().size(), 1u);
  EXPECT_TRUE(b.graph().objects().count(1));

  b.finalize(index);
  ASSERT_EQ(b.graph().objects().size(), 1u);
  EXPECT_TRUE(b.graph().objects().count(1));

  // With min_views = 0 every object is in the graph.
  GraphBuilderConfig all = cfg;
  all.min_views = 0;
  GraphBuilder b0(all, labels);
  b0.addKeyframe(singleSegmentRecord(b0, 1, chair, on_chair), index, {1, 2}, {}, {});
  EXPECT_EQ(b0.graph().objects().size(), 2u);
}

TEST(GraphBuilderViews, SegmentPrefersAnObjectOfItsOwnClass) {
  const auto& labels = LabelSpace::psg();
  const ClassId shelf = labels.requireClass("shelf");
  const ClassId book = labels.requireClass("book");
  GraphBuilderConfig cfg;
  cfg.min_views = 1;
  GraphBuilder b(cfg, labels);
  BoxIndex index;
  index.add(1, shelf, Vec3(0, 0, 0), Vec3(1, 1, 1));
  index.add(2, book, Vec3(1, 0, 0), Vec3(1.2, 1, 1));
  // A book mask: 60 % of its points on shelf voxels, 40 % on the book's.
  auto pts = grid(Vec3(0.1, 0.5, 0.5), Vec3(0.9, 0.5, 0.5), 30);
  const auto on_book = grid(Vec3(1.05, 0.5, 0.5), Vec3(1.15, 0.5, 0.5), 20);
  pts.insert(pts.end(), on_book.begin(), on_book.end());
  b.addKeyframe(singleSegmentRecord(b, 1, book, pts), index, {1, 2}, {}, {});
  const auto& seg = b.keyframes().at(1).segments.at(0);
  ASSERT_TRUE(seg.object.has_value());
  EXPECT_EQ(*seg.object, 2u);
  EXPECT_FALSE(seg.corrected);

  // Too few samples on the book (below min_overlap_fraction): the majority object wins.
  auto mostly_shelf = grid(Vec3(0.1, 0.5, 0.5), Vec3(0.9, 0.5, 0.5), 45);
  const auto few = grid(Vec3(1.05, 0.5, 0.5), Vec3(1.15, 0.5, 0.5), 5);
  mostly_shelf.insert(mostly_shelf.end(), few.begin(), few.end());
  b.addKeyframe(singleSegmentRecord(b, 2, book, mostly_shelf), index, {}, {}, {});
  const auto& seg2 = b.keyframes().at(2).segments.at(0);
  ASSERT_TRUE(seg2.object.has_value());
  EXPECT_EQ(*seg2.object, 1u);
}

}  // namespace
}  // namespace g2n
