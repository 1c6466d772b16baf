#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "g2n/mapping/object_extractor.hpp"
#include "mapping/map_test_support.hpp"

namespace g2n {
namespace {

using ::testing::HasSubstr;

const Object3D* findByClassNear(const std::map<ObjectId, Object3D>& objects, ClassId c,
                                const Vec3& p, double radius) {
  for (const auto& [id, o] : objects) {
    if (o.class_id == c && (o.centroid - p).norm() < radius) return &o;
  }
  return nullptr;
}

TEST(ObjectExtractor, SeparatedSameClassBoxesBecomeSeparateObjects) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto boxes = test::roomBoxes(labels);
  const auto frames = test::renderFrames(boxes, test::roomPoses(8), labels);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);
  ObjectExtractor ex(ObjectExtractorConfig{}, labels);
  const ObjectUpdate upd = ex.update(map);
  EXPECT_TRUE(map.dirtyVoxels().empty());
  const ClassId chair = labels.requireClass("chair");
  std::size_t chairs = 0;
  for (const auto& [id, o] : ex.objects()) chairs += o.class_id == chair ? 1 : 0;
  EXPECT_EQ(chairs, 2u);
  const Object3D* left = findByClassNear(ex.objects(), chair, Vec3(-1.0, -0.1, 0.3), 0.15);
  const Object3D* right = findByClassNear(ex.objects(), chair, Vec3(1.0, -0.1, 0.3), 0.15);
  ASSERT_NE(left, nullptr);
  ASSERT_NE(right, nullptr);
  EXPECT_NE(left->id, right->id);
  // Walls and floors are not objects; the table and couch are.
  for (const auto& [id, o] : ex.objects()) {
    EXPECT_NE(labels.className(o.class_id), "floor-other-merged");
    EXPECT_NE(labels.className(o.class_id), "wall-other-merged");
  }
  EXPECT_NE(
      findByClassNear(ex.objects(), labels.requireClass("dining table"), Vec3(0, 1.1, 0.5), 0.3),
      nullptr);
  EXPECT_NE(findByClassNear(ex.objects(), labels.requireClass("couch"), Vec3(0.1, -1.3, 0.3), 0.3),
            nullptr);
  EXPECT_EQ(upd.added.size(), ex.objects().size());
  // Fields: AABB around the box (voxel-aligned), keyframes, confidence.
  EXPECT_LE(left->aabb.min.x(), -1.2 + 1e-9);
  EXPECT_GE(left->aabb.max.x(), -0.8 - 0.05);
  EXPECT_TRUE(left->aabb.contains(left->centroid));
  EXPECT_GT(left->confidence, 0.9);
  EXPECT_LE(left->confidence, 1.0);
  EXPECT_GE(left->observation_count, 4u);
  EXPECT_EQ(left->observation_count, left->keyframes.size());
  EXPECT_TRUE(std::is_sorted(left->keyframes.begin(), left->keyframes.end()));
  EXPECT_EQ(left->first_seen, left->keyframes.front());
  EXPECT_EQ(left->last_seen, left->keyframes.back());
  EXPECT_TRUE(std::is_sorted(left->voxels.begin(), left->voxels.end()));
  for (const VoxelKey& k : left->voxels) EXPECT_EQ(ex.objectAt(k), left->id);
  EXPECT_FALSE(ex.objectAt(map.keyOf(Vec3(2.0, 2.0, -0.05))).has_value());  // floor
}

TEST(ObjectExtractor, IdsStayStableAndIncrementalEqualsFullReclustering) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto boxes = test::roomBoxes(labels);
  const auto frames = test::renderFrames(boxes, test::roomPoses(12), labels);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  ObjectExtractor ex(ObjectExtractorConfig{}, labels);
  std::map<ObjectId, std::pair<ClassId, Vec3>> first_seen_at;
  for (const auto& f : frames) {
    map.integrate(f.id, f.T_world_camera, f.cloud);
    ex.update(map);
    // An object that was substantial when it appeared keeps its id, near the same place, as more
    // frames arrive (small early pieces may legitimately merge into it and give up their ids).
    for (const auto& [id, o] : ex.objects()) {
      if (o.voxels.size() >= 100) first_seen_at.emplace(id, std::make_pair(o.class_id, o.centroid));
    }
    for (const auto& [id, first] : first_seen_at) {
      const Object3D* o = ex.object(id);
      ASSERT_NE(o, nullptr) << "object " << id << " lost after keyframe " << f.id;
      EXPECT_EQ(o->class_id, first.first);
      Aabb grown = o->aabb;
      grown.min -= Vec3::Constant(0.1);
      grown.max += Vec3::Constant(0.1);
      EXPECT_TRUE(grown.contains(first.second)) << "object " << id << " moved away";
    }
    // Incremental result == a fresh extractor's full clustering of the same map.
    ObjectExtractor fresh(ObjectExtractorConfig{}, labels);
    fresh.rebuild(map);
    test::expectSameObjects(ex.objects(), fresh.objects());
  }
  // A full rebuild keeps the ids and reports nothing changed.
  const auto before = ex.objects();
  const ObjectUpdate again = ex.rebuild(map);
  EXPECT_TRUE(again.empty());
  ASSERT_EQ(ex.objects().size(), before.size());
  for (const auto& [id, o] : before) EXPECT_EQ(ex.object(id)->voxels, o.voxels);
  // Removing keyframes updates incrementally too.
  for (KeyframeId id = 1; id <= 6; ++id) map.deintegrate(id);
  const ObjectUpdate upd = ex.update(map);
  EXPECT_FALSE(upd.empty());
  ObjectExtractor fresh(ObjectExtractorConfig{}, labels);
  fresh.rebuild(map);
  test::expectSameObjects(ex.objects(), fresh.objects());
  for (const auto& [id, o] : ex.objects()) {
    EXPECT_GE(o.first_seen, 7u);
  }
}

TEST(ObjectExtractor, LoopClosureGivesTheSameObjectsAsAFreshBuild) {
  const LabelSpace& labels = LabelSpace::psg();
  const auto boxes = test::roomBoxes(labels);
  const auto truth = test::roomPoses(10);
  const auto frames = test::renderFrames(boxes, truth, labels);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  ObjectExtractor ex(ObjectExtractorConfig{}, labels);
  const auto corrections = test::integrateDrifted(map, ex, frames, 0.05, 3);
  map.applyPoseUpdates(corrections);
  ex.update(map);
  const test::FreshBuild fresh(frames, labels);
  EXPECT_TRUE(test::snapshot(map) == test::snapshot(fresh.map));
  test::expectSameObjects(ex.objects(), fresh.extractor.objects(), 1e-6);
  EXPECT_GE(fresh.extractor.objects().size(), 4u);
}

TEST(ObjectExtractor, TouchingSameClassInstancesAreSplitBy2DEvidence) {
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  // Two chairs side by side, touching along x = 0; distinct 2D instances (segments 11 and 12).
  std::vector<test::SceneBox> boxes = {
      {Vec3(-3, -3, -0.1), Vec3(3, 3, 0.0), labels.requireClass("floor-other-merged"), 0.9f, 1},
      {Vec3(-0.5, -0.2, 0.0), Vec3(0.0, 0.2, 0.6), chair, 0.9f, 11},
      {Vec3(0.0, -0.2, 0.0), Vec3(0.5, 0.2, 0.6), chair, 0.9f, 12},
  };
  // Views from the front and back half-circles see the contact line between the two.
  const auto poses = test::orbit(Vec3(0, 0, 0.3), 2.0, 1.0, 10, 0.2, 2.0 * M_PI);
  const auto frames = test::renderFrames(boxes, poses, labels, 200, 150);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);
  EXPECT_GT(map.numSplitEdges(), 0u);

  ObjectExtractor split(ObjectExtractorConfig{}, labels);
  split.rebuild(map);
  std::vector<const Object3D*> chairs;
  for (const auto& [id, o] : split.objects()) {
    if (o.class_id == chair) chairs.push_back(&o);
  }
  ASSERT_EQ(chairs.size(), 2u);
  std::sort(chairs.begin(), chairs.end(),
            [](const Object3D* a, const Object3D* b) { return a->centroid.x() < b->centroid.x(); });
  EXPECT_LT(chairs[0]->centroid.x(), -0.1);
  EXPECT_GT(chairs[1]->centroid.x(), 0.1);

  ObjectExtractorConfig no_split;
  no_split.split_instances = false;
  ObjectExtractor merged(no_split, labels);
  merged.rebuild(map);
  std::size_t merged_chairs = 0;
  for (const auto& [id, o] : merged.objects()) merged_chairs += o.class_id == chair ? 1 : 0;
  EXPECT_EQ(merged_chairs, 1u);

  // Incremental equals full with splitting on, too.
  test::expectIncrementalEqualsFull(frames, ObjectExtractorConfig{}, split.objects());
}

TEST(ObjectExtractor, ToleranceBridgesGapsAndMinVoxelsDropsSpecks) {
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  SemanticVoxelMapConfig mcfg;
  mcfg.scale_by_score = false;
  SemanticVoxelMap map(mcfg, labels);
  LabeledCloud cloud;
  auto add = [&](int x, int y, int z) {
    cloud.points.push_back(LabeledPoint{
        Vec3f((x + 0.5f) * 0.05f, (y + 0.5f) * 0.05f, (z + 0.5f) * 0.05f), 1, chair, 1});
  };
  for (int x = 0; x < 5; ++x) add(x, 0, 0);   // 5 voxels
  for (int x = 7; x < 12; ++x) add(x, 0, 0);  // 5 voxels, gap of 1 empty voxel at 5..6? (2)
  add(30, 30, 30);                            // a speck
  map.integrate(1, Isometry3::Identity(), cloud);

  ObjectExtractorConfig cfg;
  cfg.min_voxels = 3;
  ObjectExtractor t1(cfg, labels);
  t1.rebuild(map);
  EXPECT_EQ(t1.objects().size(), 2u);
  cfg.tolerance_voxels = 3;
  ObjectExtractor t3(cfg, labels);
  t3.rebuild(map);
  ASSERT_EQ(t3.objects().size(), 1u);
  EXPECT_EQ(t3.objects().begin()->second.voxels.size(), 10u);
  EXPECT_FALSE(t3.objectAt(VoxelKey{30, 30, 30}).has_value());
  // The speck grows into an object incrementally.
  LabeledCloud more;
  for (int z = 31; z < 34; ++z) {
    more.points.push_back(
        LabeledPoint{Vec3f(30.5f * 0.05f, 30.5f * 0.05f, (z + 0.5f) * 0.05f), 1, chair, 1});
  }
  map.integrate(2, Isometry3::Identity(), more);
  ObjectExtractor inc(cfg, labels);
  inc.rebuild(map);  // baseline
  map.clearDirty();
  map.deintegrate(2);
  inc.update(map);
  EXPECT_EQ(inc.objects().size(), 1u);
  map.integrate(3, Isometry3::Identity(), more);
  const ObjectUpdate upd = inc.update(map);
  EXPECT_EQ(upd.added.size(), 1u);
  EXPECT_EQ(inc.objects().size(), 2u);
  EXPECT_TRUE(inc.objectAt(VoxelKey{30, 30, 30}).has_value());
}

// Property: after any sequence of integrations, de-integrations, pose updates and forced dirty
// sets, the incremental result equals a fresh full clustering of the same map (same voxel sets,
// classes, exact centroids and confidences, keyframe sets), and the reported changes are
// consistent with the objects before and after.
TEST(ObjectExtractor, RandomDirtySetsIncrementalEqualsFull) {
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const ClassId couch = labels.requireClass("couch");
  const ClassId floor = labels.requireClass("floor-other-merged");
  // (min_split_keyframes 2: cut flags from the strong edges alone while keyframes are only added.)
  for (const auto& [split, min_split] :
       {std::pair{true, 1u}, std::pair{true, 2u}, std::pair{false, 1u}}) {
    for (const int tol : {1, 2}) {
      SCOPED_TRACE("split " + std::to_string(split) + " min_split_keyframes " +
                   std::to_string(min_split) + " tolerance " + std::to_string(tol));
      std::mt19937 rng(1234u + static_cast<unsigned>(tol) + (split ? 100u : 0u) + 10u * min_split);
      SemanticVoxelMapConfig mcfg;
      SemanticVoxelMap map(mcfg, labels);
      ObjectExtractorConfig cfg;
      cfg.split_instances = split;
      cfg.tolerance_voxels = tol;
      cfg.min_voxels = 4;
      cfg.min_split_keyframes = min_split;
      ObjectExtractor ex(cfg, labels);
      // Random blobs: each keyframe paints a few boxes of voxels; two chair "instances" (segments
      // 11 and 12) meet at x = 10 so instance evidence appears.
      auto randomCloud = [&]() {
        LabeledCloud cloud;
        std::uniform_int_distribution<int> coord(0, 20), len(1, 5), pick(0, 9);
        const int boxes = 1 + pick(rng) % 4;
        for (int b = 0; b < boxes; ++b) {
          const int x0 = coord(rng), y0 = coord(rng) / 2, z0 = coord(rng) / 4;
          const int lx = len(rng), ly = len(rng), lz = len(rng);
          const int kind = pick(rng);
          for (int x = x0; x < x0 + lx; ++x) {
            for (int y = y0; y < y0 + ly; ++y) {
              for (int z = z0; z < z0 + lz; ++z) {
                ClassId c = chair;
                SegmentId seg = x < 10 ? 11 : 12;
                if (kind >= 7) c = couch, seg = 20;
                if (kind == 9) c = floor, seg = 1;
                cloud.points.push_back(
                    LabeledPoint{Vec3f((x + 0.5f) * 0.05f, (y + 0.5f) * 0.05f, (z + 0.5f) * 0.05f),
                                 seg, c, 0.5f + 0.05f * static_cast<float>(kind)});
              }
            }
          }
        }
        return cloud;
      };
      std::map<ObjectId, Object3D> before;
      std::set<ObjectId> ever;
      KeyframeId next_kf = 1;
      for (int step = 0; step < 60; ++step) {
        SCOPED_TRACE("step " + std::to_string(step));
        const auto ids = map.keyframes();
        const int action = std::uniform_int_distribution<int>(0, 9)(rng);
        if (action <= 5 || ids.size() < 2) {
          const int n = 1 + (action == 5 ? 1 : 0);  // sometimes two keyframes per update
          for (int i = 0; i < n; ++i)
            map.integrate(next_kf++, Isometry3::Identity(), randomCloud());
        } else if (action <= 7) {
          map.deintegrate(ids[std::uniform_int_distribution<std::size_t>(0, ids.size() - 1)(rng)]);
        } else if (action == 8) {
          Isometry3 T = Isometry3::Identity();
          T.translation() = Vec3(0.05 * std::uniform_int_distribution<int>(-2, 2)(rng), 0.0, 0.0);
          map.applyPoseUpdates(
              {{ids[std::uniform_int_distribution<std::size_t>(0, ids.size() - 1)(rng)], T}});
        } else {
          map.markAllDirty();
        }
        const ObjectUpdate upd = ex.update(map);
        EXPECT_TRUE(map.dirtyVoxels().empty());
        ObjectExtractor fresh(cfg, labels);
        fresh.rebuild(map);
        test::expectSameObjects(ex.objects(), fresh.objects());
        // Reported changes: added are new ids, removed were there and are gone, the rest kept.
        for (const ObjectId id : upd.added) {
          EXPECT_EQ(ever.count(id), 0u) << "id " << id << " reused";
          EXPECT_NE(ex.object(id), nullptr);
        }
        for (const ObjectId id : upd.removed) {
          EXPECT_EQ(before.count(id), 1u);
          EXPECT_EQ(ex.object(id), nullptr);
        }
        for (const auto& [id, o] : ex.objects()) {
          ever.insert(id);
          const bool added = std::binary_search(upd.added.begin(), upd.added.end(), id);
          const bool updated = std::binary_search(upd.updated.begin(), upd.updated.end(), id);
          if (added) continue;
          ASSERT_EQ(before.count(id), 1u) << "id " << id << " appeared without being added";
          const Object3D& b = before.at(id);
          const bool same = b.voxels == o.voxels && b.centroid == o.centroid &&
                            b.confidence == o.confidence && b.keyframes == o.keyframes;
          EXPECT_EQ(updated, !same) << "object " << id;
        }
        for (const auto& [id, o] : ex.objects()) {
          for (const VoxelKey& k : o.voxels) ASSERT_EQ(ex.objectAt(k), id);
        }
        before = ex.objects();
      }
      EXPECT_GT(ever.size(), 3u);
    }
  }
}

// The full pass (blocks sorted by key, read column by column) against a plain reference: every
// voxel's label from the map, breadth-first components of same-class voxels within the tolerance
// (Chebyshev) over a hash set. Random voxels across many blocks and both signs of every axis,
// some with more classes than the inline slots, tolerance 1 and 2, with and without a minimum
// probability: the same voxel sets, classes, centroids and confidences.
TEST(ObjectExtractor, FullPassEqualsReferenceClusteringOnRandomMaps) {
  const LabelSpace& labels = LabelSpace::psg();
  const std::vector<ClassId> classes = {
      labels.requireClass("chair"), labels.requireClass("couch"), labels.requireClass("bed"),
      labels.requireClass("floor-other-merged"), labels.requireClass("potted plant")};
  const double s = 0.05;
  for (int trial = 0; trial < 6; ++trial) {
    std::mt19937 rng(100 + trial);
    SemanticVoxelMapConfig map_cfg;
    map_cfg.voxel_size_m = s;
    SemanticVoxelMap map(map_cfg, labels);
    LabeledCloud cloud;
    // Clumps of voxels (so components of all sizes form) around random centres.
    for (int clump = 0; clump < 40; ++clump) {
      const int cx = static_cast<int>(rng() % 80) - 40, cy = static_cast<int>(rng() % 80) - 40,
                cz = static_cast<int>(rng() % 30) - 15;
      const ClassId c = classes[rng() % 4];
      const int n = 1 + static_cast<int>(rng() % 60);
      for (int i = 0; i < n; ++i) {
        const VoxelKey k{cx + static_cast<int>(rng() % 7) - 3, cy + static_cast<int>(rng() % 7) - 3,
                         cz + static_cast<int>(rng() % 7) - 3};
        const int classes_here = (rng() % 10 == 0) ? 5 : 1 + static_cast<int>(rng() % 2);
        for (int j = 0; j < classes_here; ++j) {
          const ClassId cj = j == 0 ? c : classes[rng() % classes.size()];
          const Vec3 p = voxelCenter(k, s);
          cloud.points.push_back(LabeledPoint{p.cast<float>(), static_cast<SegmentId>(1 + j), cj,
                                              0.2f + 0.1f * static_cast<float>(rng() % 8)});
        }
      }
    }
    map.integrate(1, Isometry3::Identity(), cloud);

    for (const int tol : {1, 2}) {
      for (const double min_p : {0.0, 0.12}) {
        ObjectExtractorConfig cfg;
        cfg.split_instances = false;
        cfg.tolerance_voxels = tol;
        cfg.min_voxels = 3;
        cfg.min_probability = min_p;
        ObjectExtractor ex(cfg, labels);
        ex.rebuild(map);

        // Reference.
        std::map<VoxelKey, VoxelLabel> taking_part;
        map.forEachVoxel([&](const VoxelKey& k, const VoxelLabel& l) {
          if (ex.isObjectClass(l.class_id) && l.probability >= min_p) taking_part.emplace(k, l);
        });
        std::set<VoxelKey> seen;
        std::set<std::vector<VoxelKey>> expected;
        std::map<std::vector<VoxelKey>, std::pair<Vec3, double>> expected_stats;
        for (const auto& [start, start_label] : taking_part) {
          if (!seen.insert(start).second) continue;
          std::vector<VoxelKey> comp = {start};
          for (std::size_t q = 0; q < comp.size(); ++q) {
            const VoxelKey c = comp[q];
            for (int dx = -tol; dx <= tol; ++dx)
              for (int dy = -tol; dy <= tol; ++dy)
                for (int dz = -tol; dz <= tol; ++dz) {
                  const VoxelKey nk{c.x + dx, c.y + dy, c.z + dz};
                  auto it = taking_part.find(nk);
                  if (it == taking_part.end() || it->second.class_id != start_label.class_id ||
                      seen.count(nk))
                    continue;
                  seen.insert(nk);
                  comp.push_back(nk);
                }
          }
          if (comp.size() < cfg.min_voxels) continue;
          std::sort(comp.begin(), comp.end());
          Vec3 wsum = Vec3::Zero();
          double w = 0.0, p = 0.0;
          for (const VoxelKey& k : comp) {
            const VoxelLabel& l = taking_part.at(k);
            wsum += l.weight * voxelCenter(k, s);
            w += l.weight;
            p += l.probability;
          }
          expected_stats[comp] = {wsum / w, p / static_cast<double>(comp.size())};
          expected.insert(std::move(comp));
        }
        std::set<std::vector<VoxelKey>> got;
        for (const auto& [id, o] : ex.objects()) {
          ASSERT_TRUE(std::is_sorted(o.voxels.begin(), o.voxels.end()));
          got.insert(o.voxels);
          auto it = expected_stats.find(o.voxels);
          if (it == expected_stats.end()) continue;  // reported below as a set mismatch
          EXPECT_EQ(o.class_id, taking_part.at(o.voxels.front()).class_id);
          EXPECT_LT((o.centroid - it->second.first).norm(), 1e-9);
          EXPECT_NEAR(o.confidence, it->second.second, 1e-8);
          for (const VoxelKey& k : o.voxels) ASSERT_EQ(ex.objectAt(k), std::optional(id));
        }
        EXPECT_EQ(got, expected) << "trial " << trial << " tol " << tol << " min_p " << min_p;
        EXPECT_GT(expected.size(), min_p == 0.0 ? 5u : 1u);
        // A second full pass over the same map keeps every id and reports nothing.
        const auto before = ex.objects();
        EXPECT_TRUE(ex.rebuild(map).empty());
        ASSERT_EQ(ex.objects().size(), before.size());
        for (const auto& [id, o] : before) EXPECT_EQ(ex.objects().at(id).voxels, o.voxels);
      }
    }
  }
}

TEST(ObjectExtractor, ConfigErrorsNameTheField) {
  const LabelSpace& labels = LabelSpace::psg();
  ObjectExtractorConfig cfg;
  cfg.tolerance_voxels = 0;
  EXPECT_THAT([&] { ObjectExtractor e(cfg, labels); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("tolerance_voxels")));
  cfg = {};
  cfg.stuff_object_classes = {"shelf", "no-such-class"};
  EXPECT_THAT([&] { ObjectExtractor e(cfg, labels); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("no-such-class")));
  cfg = {};
  cfg.excluded_classes = {"person"};
  ObjectExtractor e(cfg, labels);
  EXPECT_FALSE(e.isObjectClass(labels.requireClass("person")));
  EXPECT_TRUE(e.isObjectClass(labels.requireClass("chair")));
  EXPECT_TRUE(e.isObjectClass(labels.requireClass("door-stuff")));
  EXPECT_FALSE(e.isObjectClass(labels.requireClass("wall-other-merged")));
  EXPECT_FALSE(e.isObjectClass(labels.requireClass("road")));
  EXPECT_FALSE(e.isObjectClass(labels.requireClass("grass-merged")));
}

}  // namespace
}  // namespace g2n
