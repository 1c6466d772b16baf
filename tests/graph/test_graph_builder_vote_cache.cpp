// GraphBuilder's vote cache against a hand-made tracking index: a keyframe re-associated after
// its object shrank counts again exactly when a voxel of its samples changed object - reported in
// the step's log, or possibly changed in a step the builder missed.
#include <gtest/gtest.h>

#include <map>
#include <optional>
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
  void step(std::vector<VoxelKey> changed, std::uint64_t serial_increment = 1) {
    serial_ += serial_increment;
    log_.clear();
    for (const auto& k : changed) log_.push_back(pack(k));
  }
  const std::map<ObjectId, Object3D>& objects() const override { return objects_; }
  std::optional<ObjectId> objectAt(const Vec3& p_W) const override {
    return objectOfVoxel(*voxelAt(p_W));
  }
  std::optional<VoxelChanges> voxelChanges() const override {
    return VoxelChanges{serial_, false, &log_};
  }
  std::optional<std::uint64_t> voxelAt(const Vec3& p_W) const override {
    return pack(voxelKeyOf(p_W, 1.0 / test::kTestVoxel));
  }
  std::optional<ObjectId> objectOfVoxel(std::uint64_t voxel) const override {
    const auto it = owner_.find(unpack_.at(voxel));
    if (it == owner_.end()) return std::nullopt;
    return it->second;
  }

 private:
  std::uint64_t pack(const VoxelKey& k) const {
    const std::uint64_t v = (static_cast<std::uint64_t>(static_cast<std::uint16_t>(k.x)) << 32) |
                            (static_cast<std::uint64_t>(static_cast<std::uint16_t>(k.y)) << 16) |
                            static_cast<std::uint16_t>(k.z);
    unpack_[v] = k;
    return v;
  }
  std::map<ObjectId, Object3D> objects_;
  std::map<VoxelKey, ObjectId> owner_;
  mutable std::map<std::uint64_t, VoxelKey> unpack_;
  std::uint64_t serial_ = 1;
  std::vector<std::uint64_t> log_;
};

using test::singleSegmentRecord;

// Voxel centres of a block, as points.
std::vector<Vec3> centres(const std::vector<VoxelKey>& keys) {
  std::vector<Vec3> out;
  for (const auto& k : keys)
    out.push_back((Vec3(k.x, k.y, k.z) + Vec3::Constant(0.5)) * test::kTestVoxel);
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

}  // namespace
}  // namespace g2n
