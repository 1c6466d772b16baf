// GraphBuilder: which objects enter the graph (views = keyframes whose 2D segment was associated
// with the object) and which object a segment is associated with (same class preferred).
#include <gtest/gtest.h>

#include "g2n/graph/graph_builder.hpp"

namespace g2n {
namespace {

// Objects as axis-aligned boxes; objectAt answers by box (first match by id).
class BoxIndex final : public ObjectIndex {
 public:
  void add(ObjectId id, ClassId c, const Vec3& lo, const Vec3& hi) {
    Object3D o;
    o.id = id;
    o.class_id = c;
    o.confidence = 0.9;
    o.aabb.min = lo;
    o.aabb.max = hi;
    o.centroid = o.aabb.center();
    o.voxels.resize(10);
    o.observation_count = 5;
    objects_[id] = o;
  }
  const std::map<ObjectId, Object3D>& objects() const override { return objects_; }
  std::optional<ObjectId> objectAt(const Vec3& p_W) const override {
    for (const auto& [id, o] : objects_) {
      if (o.aabb.contains(p_W)) return id;
    }
    return std::nullopt;
  }

 private:
  std::map<ObjectId, Object3D> objects_;
};

// One segment of class `c` whose points are `points_W` (identity pose: sensor = world).
KeyframeRecord record(const GraphBuilder& b, KeyframeId id, ClassId c,
                      const std::vector<Vec3>& points_W) {
  PanopticGraph2D psg;
  psg.segments.push_back(Segment{1, c, 0.9f, true});
  LabeledCloud cloud;
  for (const auto& p : points_W) cloud.points.push_back({p.cast<float>(), 1, c, 0.9f});
  return b.makeRecord(id, 0.1 * static_cast<double>(id), Isometry3::Identity(), cloud, psg);
}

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

  b.addKeyframe(record(b, 1, chair, on_chair), index, {1, 2}, {}, {});
  EXPECT_EQ(b.viewCount(1), 1u);
  EXPECT_TRUE(b.graph().objects().empty()) << "one view is not enough";

  b.addKeyframe(record(b, 2, chair, on_chair), index, {}, {}, {});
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
  b0.addKeyframe(record(b0, 1, chair, on_chair), index, {1, 2}, {}, {});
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
  b.addKeyframe(record(b, 1, book, pts), index, {1, 2}, {}, {});
  const auto& seg = b.keyframes().at(1).segments.at(0);
  ASSERT_TRUE(seg.object.has_value());
  EXPECT_EQ(*seg.object, 2u);
  EXPECT_FALSE(seg.corrected);

  // Too few samples on the book (below min_overlap_fraction): the majority object wins.
  auto mostly_shelf = grid(Vec3(0.1, 0.5, 0.5), Vec3(0.9, 0.5, 0.5), 45);
  const auto few = grid(Vec3(1.05, 0.5, 0.5), Vec3(1.15, 0.5, 0.5), 5);
  mostly_shelf.insert(mostly_shelf.end(), few.begin(), few.end());
  b.addKeyframe(record(b, 2, book, mostly_shelf), index, {}, {}, {});
  const auto& seg2 = b.keyframes().at(2).segments.at(0);
  ASSERT_TRUE(seg2.object.has_value());
  EXPECT_EQ(*seg2.object, 1u);
}

}  // namespace
}  // namespace g2n
