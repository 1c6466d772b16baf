// GraphBuilder's vote cache against a hand-made tracking index: a keyframe re-associated after
// its object shrank counts again exactly when a voxel of its samples changed object - reported in
// the step's log, or possibly changed in a step the builder missed.
#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <random>
#include <set>
#include <vector>

#include "g2n/graph/graph_builder.hpp"
#include "g2n/mapping/voxel_key.hpp"
#include "graph/box_objects.hpp"
#include "graph/voxel_objects.hpp"

namespace g2n {
namespace {

// Voxel owners by key, with a step serial and a change log the test writes.
class TrackingIndex final : public ObjectIndex {
 public:
  void set(const Object3D& o) {
    objects_[o.id] = o;
    for (const auto& k : o.voxels) owner_[k] = o.id;
  }
  void forget(const VoxelKey& k) { owner_.erase(k); }
  // Ends a step; `changed` is what the log reports (the test may leave voxels out of it).
  void step(const std::vector<VoxelKey>& changed, std::uint64_t serial_increment = 1) {
    serial_ += serial_increment;
    log_.clear();
    for (const auto& k : changed) log_.push_back(ids_.pack(k));
  }
  const std::map<ObjectId, Object3D>& objects() const override { return objects_; }
  std::optional<ObjectId> objectAt(const Vec3& p_W) const override {
    return objectOfVoxel(*voxelAt(p_W));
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

 private:
  std::map<ObjectId, Object3D> objects_;
  std::map<VoxelKey, ObjectId> owner_;
  test::VoxelIds ids_;
  std::uint64_t serial_ = 1;
  std::vector<std::uint64_t> log_;
};

using test::singleSegmentRecord;

// Voxel centres of a block, as points.
std::vector<Vec3> centres(const std::vector<VoxelKey>& keys) {
  std::vector<Vec3> out;
  out.reserve(keys.size());
  for (const auto& k : keys)
    out.emplace_back((Vec3(k.x, k.y, k.z) + Vec3::Constant(0.5)) * test::kTestVoxel);
  return out;
}

// Keyframe 1 sees chair 1 (a 4x4x2 block); then the chair's upper half becomes chair 2 and
// chair 1 shrinks to the lower half. With `log_the_change` the step reports the moved voxels;
// without it the step is one the builder missed (serial + 2, empty log). Either way keyframe 1's
// re-association must count again; returns its segment's object after that.
std::optional<ObjectId> afterSplit(bool log_the_change) {
  const auto& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  GraphBuilderConfig cfg;
  cfg.min_views = 1;
  GraphBuilder b(cfg, labels);
  TrackingIndex index;
  const auto all = test::voxelBlock({0, 0, 0}, 4, 4, 4);
  const auto lower = test::voxelBlock({0, 0, 0}, 4, 4, 1);
  const auto upper = test::voxelBlock({0, 0, 1}, 4, 4, 3);
  index.set(test::objectOfVoxels(1, chair, all));
  index.step({});
  b.addKeyframe(singleSegmentRecord(b, 1, chair, centres(all)), index, {1}, {}, {});
  EXPECT_EQ(b.keyframes().at(1).segments.at(0).object, std::optional<ObjectId>(1));

  index.set(test::objectOfVoxels(1, chair, lower));
  index.set(test::objectOfVoxels(2, chair, upper));
  if (log_the_change) {
    index.step(upper);
  } else {
    index.step({}, 2);
  }
  // Keyframe 2 sees nothing; chair 1 shrank, so keyframe 1 is re-associated.
  b.addKeyframe(singleSegmentRecord(b, 2, chair, {Vec3(9, 9, 9)}), index, {2}, {1}, {});
  EXPECT_GE(b.stats().reassociated_keyframes, 1u);
  return b.keyframes().at(1).segments.at(0).object;
}

TEST(GraphBuilderVoteCache, LoggedChangeRecountsTheKeyframe) {
  EXPECT_EQ(afterSplit(true), std::optional<ObjectId>(2));
}

TEST(GraphBuilderVoteCache, MissedStepRecountsEveryKeyframe) {
  EXPECT_EQ(afterSplit(false), std::optional<ObjectId>(2));
}

TEST(GraphBuilderVoteCache, UnchangedVoxelsReuseTheVotes) {
  const auto& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  GraphBuilderConfig cfg;
  cfg.min_views = 1;
  GraphBuilder b(cfg, labels);
  TrackingIndex index;
  const auto block = test::voxelBlock({0, 0, 0}, 4, 4, 4);
  auto with_extra = block;
  with_extra.push_back({5, 0, 0});  // a voxel of chair 1 that no sample of keyframe 1 is in
  index.set(test::objectOfVoxels(1, chair, with_extra));
  index.set(test::objectOfVoxels(3, chair, test::voxelBlock({20, 0, 0}, 4, 4, 4)));
  index.step({});
  b.addKeyframe(singleSegmentRecord(b, 1, chair, centres(block)), index, {1, 3}, {}, {});
  // Chair 1 loses that voxel (the log names it): keyframe 1 is re-associated from its cached
  // votes.
  index.forget({5, 0, 0});
  index.set(test::objectOfVoxels(1, chair, block));
  index.step({{5, 0, 0}});
  const std::size_t before = b.stats().associations_from_cache;
  b.addKeyframe(singleSegmentRecord(b, 2, chair, {Vec3(9, 9, 9)}), index, {}, {1}, {});
  EXPECT_EQ(b.stats().associations_from_cache, before + 1);
  EXPECT_EQ(b.keyframes().at(1).segments.at(0).object, std::optional<ObjectId>(1));
}

// Random owner changes of a few voxels per step (logged), new keyframes of three segments
// sharing voxels, and keyframes moved by whole voxels: the builder that moves cached votes per
// changed voxel associates every segment as the one that counts every sample each time.
TEST(GraphBuilderVoteCache, MovedVotesEqualRecountsUnderRandomChanges) {
  const auto& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const ClassId table = labels.requireClass("dining table");
  const std::map<ObjectId, ClassId> class_of{{1, chair}, {2, chair}, {3, table}, {4, chair}};
  GraphBuilderConfig cfg;
  cfg.min_views = 1;
  cfg.min_overlap_points = 2;
  GraphBuilder tracked(cfg, labels), plain(cfg, labels);
  TrackingIndex index;
  const test::UntrackedIndex plain_index(index);
  std::mt19937 rng(5);
  const auto grid = test::voxelBlock({0, 0, 0}, 6, 6, 3);
  std::map<VoxelKey, ObjectId> owner;  // 0: none
  for (const auto& k : grid) owner[k] = 1 + static_cast<ObjectId>(k.x / 2 + (k.y >= 3 ? 1 : 0));
  for (auto& [k, o] : owner) o = std::min<ObjectId>(o, 4);
  // Each object keeps one voxel, so none disappears.
  const std::map<ObjectId, VoxelKey> anchor{
      {1, {0, 0, 0}}, {2, {2, 0, 0}}, {3, {4, 0, 0}}, {4, {4, 4, 0}}};
  std::map<ObjectId, std::size_t> size_before;
  auto publish = [&](const std::vector<VoxelKey>& changed) {
    std::map<ObjectId, std::vector<VoxelKey>> voxels;
    for (const auto& [k, o] : owner) {
      if (o == 0) {
        index.forget(k);
      } else {
        voxels[o].push_back(k);
      }
    }
    for (const auto& [o, v] : voxels) index.set(test::objectOfVoxels(o, class_of.at(o), v));
    index.step(changed);
    std::vector<ObjectId> updated;
    for (const auto& [o, v] : voxels) {
      if (size_before[o] != v.size()) updated.push_back(o);
      size_before[o] = v.size();
    }
    return updated;
  };
  // (Returns a Vec3, not an Eigen expression that would refer to the temporary inside.)
  auto centre = [](const VoxelKey& k) -> Vec3 {
    return (Vec3(k.x, k.y, k.z) + Vec3::Constant(0.5)) * test::kTestVoxel;
  };
  std::map<KeyframeId, Isometry3> poses;
  publish({});
  for (KeyframeId id = 1; id <= 40; ++id) {
    std::vector<VoxelKey> changed;
    for (int i = 0; i < 6; ++i) {
      const VoxelKey k = grid[rng() % grid.size()];
      if (k == anchor.at(1) || k == anchor.at(2) || k == anchor.at(3) || k == anchor.at(4))
        continue;
      owner[k] = rng() % 5;
      changed.push_back(k);
    }
    const std::vector<ObjectId> updated = publish(changed);
    // A keyframe of three segments (chair, chair, table) over random voxels, at a pose shifted
    // by whole voxels.
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(static_cast<double>(rng() % 3), 0, 0) * test::kTestVoxel;
    PanopticGraph2D psg;
    psg.segments = {Segment{1, chair, 0.9f, true}, Segment{2, chair, 0.9f, true},
                    Segment{3, table, 0.9f, true}};
    LabeledCloud cloud;
    for (int s = 0; s < 3; ++s) {
      for (int n = 0; n < 24; ++n) {
        const Vec3 p_W = centre(grid[rng() % grid.size()]) - T.translation();
        cloud.points.push_back({p_W.cast<float>(), static_cast<SegmentId>(s + 1),
                                psg.segments[static_cast<std::size_t>(s)].class_id, 0.9f});
      }
    }
    const auto record = tracked.makeRecord(id, 0.1 * static_cast<double>(id), T, cloud, psg);
    tracked.addKeyframe(record, index, {}, updated, {});
    plain.addKeyframe(record, plain_index, {}, updated, {});
    poses[id] = T;
    if (id % 5 == 0) {
      // Move an earlier keyframe one voxel along y.
      const KeyframeId k = 1 + rng() % id;
      poses[k].translation().y() += test::kTestVoxel;
      tracked.applyPoseUpdates({{k, poses[k]}}, index, {}, {}, {});
      plain.applyPoseUpdates({{k, poses[k]}}, plain_index, {}, {}, {});
    }
    SCOPED_TRACE("keyframe " + std::to_string(id));
    for (const auto& [k, r] : plain.keyframes()) {
      const KeyframeRecord& t = tracked.keyframes().at(k);
      ASSERT_EQ(t.visible, r.visible) << "keyframe " << k;
      for (std::size_t i = 0; i < r.segments.size(); ++i)
        EXPECT_EQ(t.segments[i].object, r.segments[i].object) << "keyframe " << k << " seg " << i;
    }
  }
  // The test is only as good as the work it makes: re-associations from moved votes happened.
  EXPECT_GT(tracked.stats().reassociated_keyframes, 40u);
}

}  // namespace
}  // namespace g2n
