#pragma once
// Objects built from voxel keys the way the extractor builds them (hull = the voxels' cubes,
// centroid = mean voxel centre), for the graph tests that need real voxels.

#include <algorithm>
#include <map>
#include <optional>
#include <vector>

#include "g2n/graph/graph_builder.hpp"
#include "g2n/mapping/object3d.hpp"
#include "g2n/mapping/voxel_key.hpp"

namespace g2n::test {

constexpr double kTestVoxel = 0.05;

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

}  // namespace g2n::test
