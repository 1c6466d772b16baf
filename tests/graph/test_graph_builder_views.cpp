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

// The views' camera positions and the cached fronts (frontOf) against the records, after many
// keyframes, object moves (centroid changes) and pose updates.
TEST(GraphBuilderViews, CachedFrontsMatchTheRecordsAfterManyUpdates) {
  const auto& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const ClassId table = labels.requireClass("table-merged");
  GraphBuilderConfig cfg;
  cfg.min_views = 1;
  GraphBuilder b(cfg, labels);
  BoxIndex index;
  index.add(1, table, Vec3(0, 0, 0), Vec3(1.5, 1, 0.75));
  index.add(2, chair, Vec3(1.6, 0, 0), Vec3(2.1, 0.5, 1));
  index.add(3, chair, Vec3(0, 1.1, 0), Vec3(0.5, 1.6, 1));
  std::vector<ObjectId> added{1, 2, 3};
  std::map<KeyframeId, Isometry3> poses;
  for (KeyframeId k = 1; k <= 240; ++k) {
    // Cameras on a circle around the objects, most of them on one side (a front).
    const double a = 0.3 * std::sin(0.37 * static_cast<double>(k)) + (k % 7 == 0 ? 3.0 : 0.0);
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(1.0 + 3.0 * std::cos(a), 0.8 + 3.0 * std::sin(a), 1.2);
    poses[k] = T;
    // Two segments: the table and one of the chairs (their points in the sensor frame).
    const ObjectId chair_id = k % 2 == 0 ? 2 : 3;
    const Object3D& t = index.objects().at(1);
    const Object3D& c = index.objects().at(chair_id);
    PanopticGraph2D psg;
    psg.segments.push_back(Segment{1, table, 0.9f, false});
    psg.segments.push_back(Segment{2, chair, 0.8f, true});
    psg.relations.push_back(Relation2D{1, 0, labels.requirePredicate("beside"), 0.7f});
    LabeledCloud cloud;
    for (const Vec3& p :
         grid(t.aabb.min + Vec3(0.05, 0.05, 0.05), t.aabb.max - Vec3(0.05, 0.05, 0.05), 30))
      cloud.points.push_back({(T.inverse() * p).cast<float>(), 1, table, 0.9f});
    for (const Vec3& p :
         grid(c.aabb.min + Vec3(0.05, 0.05, 0.05), c.aabb.max - Vec3(0.05, 0.05, 0.05), 30))
      cloud.points.push_back({(T.inverse() * p).cast<float>(), 2, chair, 0.8f});
    std::vector<ObjectId> updated;
    if (k % 10 == 0) {  // a chair moves a little: its centroid (the front's origin) changes
      const Object3D moved = index.objects().at(chair_id);
      const Vec3 d(0.01 * static_cast<double>(k % 3), 0.02, 0.0);
      index.add(chair_id, chair, moved.aabb.min + d, moved.aabb.max + d);
      updated.push_back(chair_id);
    }
    b.addKeyframe(b.makeRecord(k, 0.1 * static_cast<double>(k), T, cloud, psg), index, added,
                  updated, {});
    added.clear();
    ASSERT_TRUE(b.viewsConsistent()) << "after keyframe " << k;
    if (k % 25 == 0) {  // a pose-update batch moves some earlier keyframes
      std::map<KeyframeId, Isometry3> update;
      for (KeyframeId j = k - 20; j <= k; j += 4) {
        Isometry3 T2 = poses.at(j);
        T2.translation() += Vec3(0.05 * std::cos(static_cast<double>(j)), 0.1, 0.0);
        poses[j] = T2;
        update[j] = T2;
      }
      b.applyPoseUpdates(update, index, {}, {}, {});
      ASSERT_TRUE(b.viewsConsistent()) << "after the pose update at keyframe " << k;
    }
  }
  EXPECT_GT(b.viewCount(1), 200u);
  EXPECT_FALSE(b.graph().relations().empty());
  b.finalize(index);
  EXPECT_TRUE(b.viewsConsistent());
}

}  // namespace
}  // namespace g2n
