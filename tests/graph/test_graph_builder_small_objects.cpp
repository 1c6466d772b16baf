// GraphBuilder small-object evidence: 2D "cup on table" relations kept on the large object when the
// cup has no 3D object, following merges and loop closures, equal to a fresh finalize().
#include <gtest/gtest.h>

#include <random>

#include "g2n/graph/graph_builder.hpp"
#include "graph/box_objects.hpp"

namespace g2n {
namespace {

using BoxIndex = test::BoxObjectIndex;

std::vector<Vec3> grid(const Vec3& lo, const Vec3& hi, int n) {
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) out.push_back(lo + ((i + 0.5) / n) * (hi - lo));
  return out;
}

struct Seg {
  ClassId class_id;
  std::vector<Vec3> points_W;
};

// Segments with their points (pose T_world_sensor), and relations (subject, object, predicate).
KeyframeRecord record(const GraphBuilder& b, KeyframeId id, const Isometry3& T_world_sensor,
                      const std::vector<Seg>& segs,
                      const std::vector<std::tuple<std::size_t, std::size_t, PredicateId>>& rels) {
  PanopticGraph2D psg;
  LabeledCloud cloud;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const auto seg = static_cast<SegmentId>(i + 1);
    psg.segments.push_back(Segment{seg, segs[i].class_id, 0.9f, true});
    for (const auto& p : segs[i].points_W) {
      cloud.points.push_back(
          {(T_world_sensor.inverse() * p).cast<float>(), seg, segs[i].class_id, 0.9f});
    }
  }
  for (const auto& [s, o, p] : rels) psg.relations.push_back(Relation2D{s, o, p, 0.8f});
  return b.makeRecord(id, 0.1 * static_cast<double>(id), T_world_sensor, cloud, psg);
}

class SmallObjects : public ::testing::Test {
 protected:
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId table = labels.requireClass("dining table");
  const ClassId chair = labels.requireClass("chair");
  const ClassId cup = labels.requireClass("cup");
  const ClassId laptop = labels.requireClass("laptop");
  const PredicateId on = labels.requirePredicate("on");
  const PredicateId beside = labels.requirePredicate("beside");
  // A table at x 0…1, a chair at x 2…2.5; the cup's points float above the table, where no object
  // is (a cup under min_voxels).
  std::vector<Vec3> table_pts = grid(Vec3(0.1, 0.1, 0.1), Vec3(0.9, 0.9, 0.7), 40);
  std::vector<Vec3> chair_pts = grid(Vec3(2.1, 0.1, 0.1), Vec3(2.4, 0.4, 0.4), 40);
  std::vector<Vec3> cup_pts = grid(Vec3(0.4, 0.4, 0.85), Vec3(0.5, 0.5, 0.95), 8);

  GraphBuilderConfig config(bool on_off) const {
    GraphBuilderConfig c;
    c.small_object_evidence = on_off;
    c.small_evidence_min_support = 2;
    return c;
  }
  // cup on table, cup beside chair (a cup is small: both count); chair beside table is a relation
  // between two objects, not evidence.
  KeyframeRecord frame(const GraphBuilder& b, KeyframeId id,
                       const Isometry3& T = Isometry3::Identity()) const {
    return record(b, id, T, {{table, table_pts}, {cup, cup_pts}, {chair, chair_pts}},
                  {{1, 0, on}, {1, 2, beside}, {2, 0, beside}});
  }
};

TEST_F(SmallObjects, TwoDRelationsOfASmallSegmentWithoutObjectAreKeptOnTheLargeObject) {
  GraphBuilder b(config(true), labels);
  BoxIndex index;
  index.add(1, table, Vec3(0, 0, 0), Vec3(1, 1, 0.8));
  index.add(2, chair, Vec3(2, 0, 0), Vec3(2.5, 0.5, 0.5));
  b.addKeyframe(frame(b, 1), index, {1, 2}, {}, {});
  b.addKeyframe(frame(b, 2), index, {}, {}, {});
  EXPECT_EQ(b.smallObjectSupport(1, cup, on), 2u);
  EXPECT_EQ(b.smallObjectSupport(2, cup, beside), 2u);
  EXPECT_EQ(b.smallObjectSupport(1, chair, beside), 0u) << "a chair is not a small object";
  const ObjectNode* t = b.graph().findObject(1);
  ASSERT_TRUE(t);
  ASSERT_EQ(t->small_objects.size(), 1u);
  EXPECT_EQ(t->small_objects[0].class_name, "cup");
  EXPECT_EQ(t->small_objects[0].predicate_name, "on");
  EXPECT_EQ(t->small_objects[0].support, 2u);
  ASSERT_TRUE(b.graph().findObject(2));
  ASSERT_EQ(b.graph().findObject(2)->small_objects.size(), 1u);
  EXPECT_EQ(b.graph().findObject(2)->small_objects[0].predicate_name, "beside");
  // Nothing about the cup reaches the relation edges (it has no node).
  for (const auto& r : b.graph().relations()) {
    EXPECT_TRUE(b.graph().findObject(r.subject) && b.graph().findObject(r.object));
  }
}

TEST_F(SmallObjects, NeedMinSupportKeyframes) {
  GraphBuilder b(config(true), labels);
  BoxIndex index;
  index.add(1, table, Vec3(0, 0, 0), Vec3(1, 1, 0.8));
  index.add(2, chair, Vec3(2, 0, 0), Vec3(2.5, 0.5, 0.5));
  b.addKeyframe(frame(b, 1), index, {1, 2}, {}, {});
  b.addKeyframe(record(b, 2, Isometry3::Identity(), {{table, table_pts}}, {}), index, {}, {}, {});
  EXPECT_EQ(b.smallObjectSupport(1, cup, on), 1u);
  ASSERT_TRUE(b.graph().findObject(1));
  EXPECT_TRUE(b.graph().findObject(1)->small_objects.empty()) << "one keyframe is not enough";
}

TEST_F(SmallObjects, OffLeavesTheGraphAsWithout) {
  GraphBuilder with(config(true), labels), without(config(false), labels);
  BoxIndex index;
  index.add(1, table, Vec3(0, 0, 0), Vec3(1, 1, 0.8));
  index.add(2, chair, Vec3(2, 0, 0), Vec3(2.5, 0.5, 0.5));
  for (auto* b : {&with, &without}) {
    b->addKeyframe(frame(*b, 1), index, {1, 2}, {}, {});
    b->addKeyframe(frame(*b, 2), index, {}, {}, {});
  }
  EXPECT_EQ(without.smallObjectSupport(1, cup, on), 0u);
  ASSERT_EQ(with.graph().objects().size(), without.graph().objects().size());
  for (const auto& [id, n] : without.graph().objects()) {
    EXPECT_TRUE(n.small_objects.empty());
    const ObjectNode* w = with.graph().findObject(id);
    ASSERT_TRUE(w);
    EXPECT_EQ(w->centroid, n.centroid);
    EXPECT_EQ(w->observations, n.observations);
  }
  ASSERT_EQ(with.graph().relations().size(), without.graph().relations().size());
  for (std::size_t i = 0; i < with.graph().relations().size(); ++i) {
    EXPECT_EQ(with.graph().relations()[i].predicate, without.graph().relations()[i].predicate);
    EXPECT_EQ(with.graph().relations()[i].support, without.graph().relations()[i].support);
  }
}

TEST_F(SmallObjects, ASmallSupportAndASmallObjectWithItsOwnClassCountAsTheRuleSays) {
  // "cup beside laptop" says nothing about the table the laptop stands on; a cup whose samples
  // fall on the table (absorbed: the table is its majority object) still counts for the table.
  GraphBuilder b(config(true), labels);
  BoxIndex index;
  index.add(1, table, Vec3(0, 0, 0), Vec3(1, 1, 1.0));
  const auto laptop_pts = grid(Vec3(0.6, 0.6, 0.85), Vec3(0.8, 0.8, 0.9), 8);
  for (KeyframeId k = 1; k <= 2; ++k) {
    b.addKeyframe(record(b, k, Isometry3::Identity(),
                         {{table, table_pts}, {cup, cup_pts}, {laptop, laptop_pts}},
                         {{1, 2, beside}, {2, 0, on}}),
                  index, k == 1 ? std::vector<ObjectId>{1} : std::vector<ObjectId>{}, {}, {});
  }
  EXPECT_EQ(b.smallObjectSupport(1, cup, beside), 0u);
  EXPECT_EQ(b.smallObjectSupport(1, laptop, on), 2u);
  ASSERT_TRUE(b.graph().findObject(1));
  ASSERT_EQ(b.graph().findObject(1)->small_objects.size(), 1u);
  EXPECT_EQ(b.graph().findObject(1)->small_objects[0].class_name, "laptop");
}

TEST_F(SmallObjects, FollowMergesAndLoopClosuresAndEqualAFreshFinalize) {
  // The table is first two objects (1: left half, 3: right half); keyframes see it from the left
  // half. Then 1 is merged into 3 (3 grows over the whole table). Then a loop closure moves
  // keyframe 2 by +3 m in x, onto a second table (4): its evidence moves there.
  GraphBuilder b(config(true), labels);
  BoxIndex index;
  index.add(1, table, Vec3(0, 0, 0), Vec3(0.5, 1, 0.8));
  index.add(3, table, Vec3(0.5, 0, 0), Vec3(1, 1, 0.8));
  index.add(2, chair, Vec3(2, 0, 0), Vec3(2.5, 0.5, 0.5));
  index.add(4, table, Vec3(3, 0, 0), Vec3(4, 1, 0.8));
  table_pts = grid(Vec3(0.1, 0.1, 0.1), Vec3(0.4, 0.9, 0.7), 40);
  for (KeyframeId k = 1; k <= 3; ++k) {
    b.addKeyframe(frame(b, k), index,
                  k == 1 ? std::vector<ObjectId>{1, 2, 3, 4} : std::vector<ObjectId>{}, {}, {});
  }
  EXPECT_EQ(b.smallObjectSupport(1, cup, on), 3u);
  EXPECT_EQ(b.smallObjectSupport(3, cup, on), 0u);

  index.remove(1);
  index.add(3, table, Vec3(0, 0, 0), Vec3(1, 1, 0.8));
  b.addKeyframe(record(b, 4, Isometry3::Identity(), {{chair, chair_pts}}, {}), index, {}, {3}, {1});
  EXPECT_EQ(b.smallObjectSupport(1, cup, on), 0u);
  EXPECT_EQ(b.smallObjectSupport(3, cup, on), 3u);
  ASSERT_TRUE(b.graph().findObject(3));
  ASSERT_EQ(b.graph().findObject(3)->small_objects.size(), 1u);
  EXPECT_EQ(b.graph().findObject(3)->small_objects[0].support, 3u);

  Isometry3 moved = Isometry3::Identity();
  moved.translation() = Vec3(3, 0, 0);
  b.applyPoseUpdates({{2, moved}}, index, {}, {}, {});
  EXPECT_EQ(b.smallObjectSupport(3, cup, on), 2u);
  EXPECT_EQ(b.smallObjectSupport(4, cup, on), 1u);
  ASSERT_TRUE(b.graph().findObject(3));
  EXPECT_EQ(b.graph().findObject(3)->small_objects[0].support, 2u);

  // Incremental bookkeeping = re-deriving everything from the final map and poses.
  const auto incremental = b.graph().objects();
  b.finalize(index);
  for (const auto& [id, n] : b.graph().objects()) {
    const auto it = incremental.find(id);
    ASSERT_NE(it, incremental.end());
    EXPECT_EQ(it->second.small_objects, n.small_objects) << "object " << id;
  }
  EXPECT_EQ(b.smallObjectSupport(3, cup, on), 2u);
  EXPECT_EQ(b.smallObjectSupport(4, cup, on), 1u);
}

TEST_F(SmallObjects, RandomMergesAndPoseUpdatesEqualAFreshFinalize) {
  // Property: whatever the order of keyframes, merges and pose updates, the incremental evidence
  // equals finalize()'s.
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> shift(-0.6, 0.6);
    GraphBuilderConfig c = config(true);
    c.small_evidence_min_support = 1;
    GraphBuilder b(c, labels);
    BoxIndex index;
    index.add(1, table, Vec3(0, 0, 0), Vec3(0.5, 1, 0.8));
    index.add(3, table, Vec3(0.5, 0, 0), Vec3(1, 1, 0.8));
    index.add(2, chair, Vec3(2, 0, 0), Vec3(2.5, 0.5, 0.5));
    std::vector<ObjectId> added{1, 2, 3};
    bool merged = false;
    for (KeyframeId k = 1; k <= 8; ++k) {
      Isometry3 T = Isometry3::Identity();
      T.translation() = Vec3(shift(rng), 0, 0);
      std::vector<ObjectId> updated, removed;
      if (!merged && rng() % 3 == 0) {
        index.remove(1);
        index.add(3, table, Vec3(0, 0, 0), Vec3(1, 1, 0.8));
        updated = {3};
        removed = {1};
        merged = true;
      }
      b.addKeyframe(frame(b, k, T), index, added, updated, removed);
      added.clear();
      if (k > 2 && rng() % 2 == 0) {
        Isometry3 U = Isometry3::Identity();
        U.translation() = Vec3(shift(rng), 0, 0);
        b.applyPoseUpdates({{static_cast<KeyframeId>(1 + rng() % k), U}}, index, {}, {}, {});
      }
    }
    std::map<ObjectId, std::vector<SmallObjectEvidence>> incremental;
    for (const auto& [id, n] : b.graph().objects()) incremental[id] = n.small_objects;
    std::map<ObjectId, std::uint32_t> support;
    for (const ObjectId id : {1, 2, 3}) support[id] = b.smallObjectSupport(id, cup, on);
    b.finalize(index);
    for (const auto& [id, n] : b.graph().objects()) {
      EXPECT_EQ(incremental[id], n.small_objects) << "seed " << seed << " object " << id;
    }
    for (const ObjectId id : {1, 2, 3}) {
      EXPECT_EQ(support[id], b.smallObjectSupport(id, cup, on)) << "seed " << seed;
    }
  }
}

TEST(SmallObjectsConfig, MinSupportZeroIsRejectedNamingTheField) {
  GraphBuilderConfig c;
  c.small_evidence_min_support = 0;
  try {
    GraphBuilder b(c, LabelSpace::psg());
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("small_evidence_min_support"), std::string::npos);
  }
}

}  // namespace
}  // namespace g2n
