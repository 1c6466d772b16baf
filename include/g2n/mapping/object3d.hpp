#pragma once

#include <cstdint>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/label_space.hpp"
#include "g2n/core/transform.hpp"
#include "g2n/mapping/voxel_key.hpp"

namespace g2n {

using ObjectId = std::uint64_t;  // stable across updates; never reused

struct Aabb {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  Vec3 size() const { return max - min; }
  Vec3 center() const { return 0.5 * (min + max); }
  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

// One 3D object: a connected component of voxels whose fused class agrees.
struct Object3D {
  ObjectId id = 0;
  ClassId class_id = kNoClass;
  double confidence = 0.0;        // mean posterior probability of class_id over its voxels
  std::vector<VoxelKey> voxels;   // sorted
  Vec3 centroid = Vec3::Zero();   // observation-weighted mean of voxel centres, world frame
  Aabb aabb;                      // of the voxel cubes, world frame
  std::uint32_t observation_count = 0;    // number of keyframes that saw it
  std::vector<KeyframeId> keyframes;      // sorted ids of the keyframes that saw it
  KeyframeId first_seen = 0;
  KeyframeId last_seen = 0;

  Vec3 size() const { return aabb.size(); }
};

}  // namespace g2n
