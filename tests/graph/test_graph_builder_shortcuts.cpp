// GraphBuilder's shortcuts (the kept score sums, the skipped geometry of vote-less disjoint pairs,
// the per-axis partner bound) against the same builder without them, on random sequences of
// objects that grow, shrink, change class, leave and come, keyframes with random 2D relations and
// moved keyframes, over an index that logs voxel changes (vote caches): every node, relation and
// record after every step must be the same, to the bit.
#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "g2n/graph/graph_builder.hpp"
#include "g2n/mapping/voxel_key.hpp"
#include "graph/voxel_objects.hpp"

namespace g2n {
namespace {

// Objects by id and voxel owners; objects can be replaced and removed. It logs the voxels whose
// owner changed in each step (step()), so the builder keeps vote caches.
class MutableVoxelIndex final : public ObjectIndex {
 public:
  void set(const Object3D& o) {
    remove(o.id);
    objects_[o.id] = o;
    for (const auto& k : o.voxels) {
      owner_[k] = o.id;
      changed_.insert(k);
    }
  }
  void remove(ObjectId id) {
    const auto it = objects_.find(id);
    if (it == objects_.end()) return;
    for (const auto& k : it->second.voxels) {
      owner_.erase(k);
      changed_.insert(k);
    }
    objects_.erase(it);
    hidden_.erase(id);
  }
  // Ends a step: publishes the voxels whose owner may have changed since the last one.
  void step() {
    ++serial_;
    log_.clear();
    for (const auto& k : changed_) {
      const auto now = owner_.find(k);
      const ObjectId o = now == owner_.end() ? 0 : now->second;
      if (published_[k] != o) log_.push_back(ids_.pack(k));  // only real owner changes
      published_[k] = o;
    }
    changed_.clear();
  }
  std::optional<VoxelChanges> voxelChanges() const override {
    return VoxelChanges{serial_, false, &log_};
  }
  std::optional<std::uint64_t> voxelAt(const Vec3& p_W) const override {
    return ids_.pack(voxelKeyOf(p_W, 1.0 / test::kTestVoxel));
  }
  std::optional<ObjectId> objectOfVoxel(std::uint64_t voxel) const override {
    const auto it = owner_.find(ids_.unpack(voxel));
    if (it == owner_.end()) return std::nullopt;
    return it->second;
  }
  // The object leaves objects() but keeps its voxels (a cluster the extractor does not list),
  // until reveal().
  void hide(ObjectId id) {
    if (const auto it = objects_.find(id); it != objects_.end()) {
      hidden_.insert(*it);
      objects_.erase(it);
    }
  }
  void reveal(ObjectId id) {
    if (const auto it = hidden_.find(id); it != hidden_.end()) {
      objects_.insert(*it);
      hidden_.erase(it);
    }
  }
  bool hidden(ObjectId id) const { return hidden_.count(id) > 0; }
  const std::map<ObjectId, Object3D>& objects() const override { return objects_; }
  std::optional<ObjectId> objectAt(const Vec3& p_W) const override {
    const auto it = owner_.find(voxelKeyOf(p_W, 1.0 / test::kTestVoxel));
    if (it == owner_.end()) return std::nullopt;
    return it->second;
  }

 private:
  std::map<ObjectId, Object3D> objects_, hidden_;
  std::map<VoxelKey, ObjectId> owner_;
  std::set<VoxelKey> changed_;
  std::map<VoxelKey, ObjectId> published_;  // owners as of the last step (0: none)
  std::uint64_t serial_ = 0;
  std::vector<std::uint64_t> log_;
  test::VoxelIds ids_;
};

void expectSameGraph(const GraphBuilder& fast, const GraphBuilder& slow) {
  const auto& fo = fast.graph().objects();
  const auto& so = slow.graph().objects();
  ASSERT_EQ(fo.size(), so.size());
  for (auto f = fo.begin(), s = so.begin(); f != fo.end(); ++f, ++s) {
    ASSERT_EQ(f->first, s->first);
    EXPECT_EQ(f->second.class_id, s->second.class_id);
    EXPECT_EQ(f->second.centroid, s->second.centroid);
    EXPECT_EQ(f->second.aabb.min, s->second.aabb.min);
    EXPECT_EQ(f->second.aabb.max, s->second.aabb.max);
  }
  const auto& fr = fast.graph().relations();
  const auto& sr = slow.graph().relations();
  ASSERT_EQ(fr.size(), sr.size());
  for (std::size_t i = 0; i < fr.size(); ++i) {
    SCOPED_TRACE("relation " + std::to_string(i));
    EXPECT_EQ(fr[i].subject, sr[i].subject);
    EXPECT_EQ(fr[i].object, sr[i].object);
    EXPECT_EQ(fr[i].predicate, sr[i].predicate);
    EXPECT_EQ(fr[i].confidence, sr[i].confidence);  // bit for bit, not near
    EXPECT_EQ(fr[i].support, sr[i].support);
    EXPECT_EQ(fr[i].covisible, sr[i].covisible);
    EXPECT_EQ(fr[i].source, sr[i].source);
  }
  for (const auto& [k, r] : slow.keyframes()) {
    const KeyframeRecord& f = fast.keyframes().at(k);
    ASSERT_EQ(f.visible, r.visible) << "keyframe " << k;
    for (std::size_t i = 0; i < r.segments.size(); ++i) {
      EXPECT_EQ(f.segments[i].object, r.segments[i].object) << "keyframe " << k << " seg " << i;
      EXPECT_EQ(f.segments[i].class_id, r.segments[i].class_id) << "keyframe " << k;
      EXPECT_EQ(f.segments[i].corrected, r.segments[i].corrected) << "keyframe " << k;
    }
  }
}

class Shortcuts : public ::testing::TestWithParam<std::tuple<RelationSource, unsigned>> {};

TEST_P(Shortcuts, SameGraphAsTheLongWayUnderRandomChanges) {
  const auto& labels = LabelSpace::psg();
  const std::vector<ClassId> classes{labels.requireClass("chair"),
                                     labels.requireClass("dining table"),
                                     labels.requireClass("cup"), labels.requireClass("bottle")};
  std::vector<PredicateId> predicates;
  for (const char* p : {"on", "beside", "in front of", "in", "over"}) {
    predicates.push_back(*labels.predicateId(p));
  }
  GraphBuilderConfig cfg;
  cfg.relations = std::get<0>(GetParam());
  cfg.min_views = 1;
  cfg.min_overlap_points = 2;
  cfg.label_check_min_observations = 1;
  GraphBuilder fast(cfg, labels), slow(cfg, labels);
  slow.setShortcutsForTest(false);
  MutableVoxelIndex index;
  std::mt19937 rng(std::get<1>(GetParam()));
  auto uniform = [&](int lo, int hi) { return lo + static_cast<int>(rng() % (hi - lo + 1)); };
  // A block of random size at a random place on a 6 m × 6 m floor, standing on the floor or on
  // another block (on / in / over pairs), classes at random.
  struct Block {
    VoxelKey lo;
    int nx, ny, nz;
    ClassId c;
  };
  std::map<ObjectId, Block> blocks;
  ObjectId next_id = 1;
  auto place = [&]() {
    Block b{{uniform(0, 120), uniform(0, 120), 0},
            uniform(2, 30),
            uniform(2, 30),
            uniform(2, 16),
            classes[rng() % classes.size()]};
    if (!blocks.empty() && rng() % 2 == 0) {
      // On (or in) a block already there.
      auto it = blocks.begin();
      std::advance(it, static_cast<long>(rng() % blocks.size()));
      const Block& base = it->second;
      b.lo = {base.lo.x + uniform(0, base.nx - 1), base.lo.y + uniform(0, base.ny - 1),
              base.lo.z + base.nz - uniform(0, 2)};
    }
    return b;
  };
  auto publish = [&](ObjectId id) {
    const Block& b = blocks.at(id);
    std::vector<VoxelKey> voxels;
    for (const auto& k : test::voxelBlock(b.lo, b.nx, b.ny, b.nz)) {
      if (index.objectAt((Vec3(k.x, k.y, k.z) + Vec3::Constant(0.5)) * test::kTestVoxel) ==
          std::nullopt)
        voxels.push_back(k);  // the first block keeps a shared voxel
    }
    if (voxels.empty()) voxels.push_back(b.lo);
    Object3D o = test::objectOfVoxels(id, b.c, voxels);
    o.confidence = 0.5 + 0.1 * static_cast<double>(rng() % 5);
    o.observation_count = 1 + static_cast<std::uint32_t>(rng() % 4);
    index.set(o);
  };
  std::map<KeyframeId, Isometry3> poses;
  std::size_t relations_seen = 0;
  for (KeyframeId id = 1; id <= 60; ++id) {
    std::vector<ObjectId> added, updated, removed;
    const int changes = uniform(0, 3);
    for (int i = 0; i < changes || blocks.size() < 6; ++i) {
      const unsigned what = rng() % 6;
      if (blocks.size() < 6 || what == 0) {
        const ObjectId o = next_id++;
        blocks[o] = place();
        publish(o);
        added.push_back(o);
        continue;
      }
      auto it = blocks.begin();
      std::advance(it, static_cast<long>(rng() % blocks.size()));
      const ObjectId o = it->first;
      Block& b = it->second;
      if (index.hidden(o)) {
        index.reveal(o);
        added.push_back(o);
        continue;
      }
      if (what == 1 && blocks.size() > 6) {
        index.remove(o);
        blocks.erase(it);
        removed.push_back(o);
        continue;
      }
      if (what == 5 && rng() % 2 == 0) {
        index.hide(o);
        removed.push_back(o);
        continue;
      }
      if (what == 2) {
        b.nx = std::max(1, b.nx - uniform(1, 3));  // shrinks (split): its views re-associate
      } else if (what == 3) {
        b.ny += uniform(1, 4);
      } else if (what == 4) {
        b.c = classes[rng() % classes.size()];
      } else {
        b.lo.x += uniform(-3, 3);
      }
      index.remove(o);
      publish(o);
      updated.push_back(o);  // (a block that lost all its voxels to others keeps one)
    }
    index.step();
    std::sort(updated.begin(), updated.end());
    updated.erase(std::unique(updated.begin(), updated.end()), updated.end());
    // A keyframe from a camera somewhere around the floor that sees 2–5 of the objects (and
    // sometimes calls one of them by another class).
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(uniform(-40, 160), uniform(-40, 160), 20) * test::kTestVoxel;
    PanopticGraph2D psg;
    LabeledCloud cloud;
    const int seen = uniform(2, 5);
    for (int s = 0; s < seen; ++s) {
      // Often the first few objects, so pairs gather votes for several predicates.
      const std::size_t among =
          rng() % 2 ? std::min<std::size_t>(3, index.objects().size()) : index.objects().size();
      auto it = index.objects().begin();
      std::advance(it, static_cast<long>(rng() % among));
      const Object3D& o = it->second;  // (hidden objects are seen through their voxels)
      const ClassId c = rng() % 5 == 0 ? classes[rng() % classes.size()] : o.class_id;
      const auto seg = static_cast<SegmentId>(s + 1);
      psg.segments.push_back(Segment{seg, c, 0.9f, true});
      for (const auto& p : test::voxelCentres(o, 1 + rng() % 3)) {
        cloud.points.push_back({(T.inverse() * p).cast<float>(), seg, c, 0.9f});
      }
    }
    for (int n = uniform(0, 2 * seen); n > 0; --n) {
      const auto a = static_cast<std::uint32_t>(rng() % psg.segments.size());
      const auto b = static_cast<std::uint32_t>(rng() % psg.segments.size());
      if (a == b) continue;
      // Scores from a few values, so equal confidences are broken by the score sums.
      psg.relations.push_back(Relation2D{a, b, predicates[rng() % predicates.size()],
                                         0.3f + 0.1f * static_cast<float>(rng() % 4)});
    }
    const auto record = fast.makeRecord(id, 0.1 * static_cast<double>(id), T, cloud, psg);
    fast.addKeyframe(record, index, added, updated, removed);
    slow.addKeyframe(record, index, added, updated, removed);
    poses[id] = T;
    if (id % 4 == 0) {
      // Move an earlier keyframe: its votes come out of the middle of the keyframe order.
      const KeyframeId k = 1 + rng() % id;
      poses[k].translation().x() += test::kTestVoxel * uniform(-8, 8);
      fast.applyPoseUpdates({{k, poses[k]}}, index, {}, {}, {});
      slow.applyPoseUpdates({{k, poses[k]}}, index, {}, {}, {});
    }
    SCOPED_TRACE("keyframe " + std::to_string(id));
    expectSameGraph(fast, slow);
    if (HasFailure()) return;
    relations_seen += fast.graph().relations().size();
  }
  fast.finalize(index);
  slow.finalize(index);
  expectSameGraph(fast, slow);
  // The comparison is only as good as the graphs it compares: they have relations, and
  // keyframes were re-associated after objects shrank.
  EXPECT_GT(relations_seen, 100u);
  EXPECT_GT(fast.stats().reassociated_keyframes, 20u);
  EXPECT_GT(fast.stats().associations_from_cache, 20u);
}

INSTANTIATE_TEST_SUITE_P(SourcesAndSeeds, Shortcuts,
                         ::testing::Combine(::testing::Values(RelationSource::kFused,
                                                              RelationSource::k3d,
                                                              RelationSource::k2d),
                                            ::testing::Values(11u, 12u, 13u, 14u, 15u)));

}  // namespace
}  // namespace g2n
