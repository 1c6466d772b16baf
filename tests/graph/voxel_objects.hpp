#pragma once
// Objects built from voxel keys the way the extractor builds them (hull = the voxels' cubes,
// centroid = mean voxel centre), for the graph tests that need real voxels.

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/graph/graph_builder.hpp"
#include "g2n/graph/scene_graph.hpp"
#include "g2n/mapping/object3d.hpp"
#include "g2n/mapping/voxel_key.hpp"

namespace g2n::test {

constexpr double kTestVoxel = 0.05;

// Voxel ids for a test ObjectIndex (16 bits an axis), remembering each key so that
// objectOfVoxel() can map an id back.
class VoxelIds {
 public:
  std::uint64_t pack(const VoxelKey& k) const {
    const std::uint64_t v = (static_cast<std::uint64_t>(static_cast<std::uint16_t>(k.x)) << 32) |
                            (static_cast<std::uint64_t>(static_cast<std::uint16_t>(k.y)) << 16) |
                            static_cast<std::uint16_t>(k.z);
    keys_[v] = k;
    return v;
  }
  const VoxelKey& unpack(std::uint64_t v) const { return keys_.at(v); }

 private:
  mutable std::map<std::uint64_t, VoxelKey> keys_;
};

// The nx × ny × nz voxels starting at `lo`.
inline std::vector<VoxelKey> voxelBlock(VoxelKey lo, int nx, int ny, int nz) {
  std::vector<VoxelKey> out;
  for (int x = 0; x < nx; ++x)
    for (int y = 0; y < ny; ++y)
      for (int z = 0; z < nz; ++z) out.push_back({lo.x + x, lo.y + y, lo.z + z});
  return out;
}

inline Object3D objectOfVoxels(ObjectId id, ClassId class_id, std::vector<VoxelKey> voxels) {
  Object3D o;
  o.id = id;
  o.class_id = class_id;
  o.confidence = 0.9;
  std::sort(voxels.begin(), voxels.end());
  o.voxels = std::move(voxels);
  VoxelKey lo = o.voxels.front(), hi = lo;
  Vec3 sum = Vec3::Zero();
  for (const auto& k : o.voxels) {
    lo = {std::min(lo.x, k.x), std::min(lo.y, k.y), std::min(lo.z, k.z)};
    hi = {std::max(hi.x, k.x), std::max(hi.y, k.y), std::max(hi.z, k.z)};
    sum += (Vec3(k.x, k.y, k.z) + Vec3::Constant(0.5)) * kTestVoxel;
  }
  o.aabb.min = Vec3(lo.x, lo.y, lo.z) * kTestVoxel;
  o.aabb.max = Vec3(hi.x + 1, hi.y + 1, hi.z + 1) * kTestVoxel;
  o.centroid = sum / static_cast<double>(o.voxels.size());
  o.observation_count = 5;
  return o;
}

// The ObjectIndex the graph builder asks: objects by id, and which object owns the voxel of a
// point.
class VoxelObjectIndex final : public ObjectIndex {
 public:
  explicit VoxelObjectIndex(double voxel = kTestVoxel) : voxel_(voxel) {}
  void add(const Object3D& o) {
    objects_[o.id] = o;
    for (const auto& k : o.voxels) owner_[k] = o.id;
  }
  const std::map<ObjectId, Object3D>& objects() const override { return objects_; }
  std::optional<ObjectId> objectAt(const Vec3& p_W) const override {
    const auto it = owner_.find(voxelKeyOf(p_W, 1.0 / voxel_));
    if (it == owner_.end()) return std::nullopt;
    return it->second;
  }

 private:
  double voxel_;
  std::map<ObjectId, Object3D> objects_;
  std::map<VoxelKey, ObjectId> owner_;
};

// Every `every`-th voxel centre of `o`: the labeled points a keyframe would project onto it.
inline std::vector<Vec3> voxelCentres(const Object3D& o, std::size_t every = 1) {
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < o.voxels.size(); i += every) {
    const auto& k = o.voxels[i];
    out.push_back((Vec3(k.x, k.y, k.z) + Vec3::Constant(0.5)) * kTestVoxel);
  }
  return out;
}

// The graph after `keyframes` identical keyframes that each see objects 1 and 2 of `index` as
// segments 1 and 2 (points: every `every`-th voxel centre) and whose 2D graph says
// "segment 1 <predicate> segment 2", then finalize().
inline SceneGraph pairGraph(const GraphBuilderConfig& config, const LabelSpace& labels,
                            const VoxelObjectIndex& index, PredicateId predicate_2d,
                            std::size_t every = 1, KeyframeId keyframes = 3) {
  const Object3D& subject = index.objects().at(1);
  const Object3D& object = index.objects().at(2);
  GraphBuilder builder(config, labels);
  for (KeyframeId k = 1; k <= keyframes; ++k) {
    PanopticGraph2D psg;
    psg.segments.push_back(Segment{1, subject.class_id, 0.9f, true});
    psg.segments.push_back(Segment{2, object.class_id, 0.9f, true});
    psg.relations.push_back(Relation2D{0, 1, predicate_2d, 0.8f});
    LabeledCloud cloud;
    for (const auto& p : voxelCentres(subject, every)) {
      cloud.points.push_back({p.cast<float>(), 1, subject.class_id, 0.9f});
    }
    for (const auto& p : voxelCentres(object, every)) {
      cloud.points.push_back({p.cast<float>(), 2, object.class_id, 0.9f});
    }
    builder.addKeyframe(builder.makeRecord(k, 0.1 * k, Isometry3::Identity(), cloud, psg), index,
                        k == 1 ? std::vector<ObjectId>{1, 2} : std::vector<ObjectId>{}, {}, {});
  }
  builder.finalize(index);
  return builder.graph();
}

}  // namespace g2n::test
