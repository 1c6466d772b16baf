#pragma once
// The ObjectIndex GraphBuilder reads, over the mapping layer: the extractor's current objects,
// and the object of the voxel that holds a world point. The Graph2Nav facade hands the builder
// one of these; so can anyone who drives the map, extractor and builder by hand.

#include <map>
#include <optional>

#include "g2n/graph/graph_builder.hpp"
#include "g2n/mapping/object_extractor.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"

namespace g2n {

class MapObjectIndex final : public ObjectIndex {
 public:
  // Both must outlive the index.
  MapObjectIndex(const SemanticVoxelMap& map, const ObjectExtractor& extractor)
      : map_(map), extractor_(extractor) {}
  const std::map<ObjectId, Object3D>& objects() const override { return extractor_.objects(); }
  std::optional<ObjectId> objectAt(const Vec3& p_W) const override {
    return extractor_.objectAt(map_.keyOf(p_W));
  }
  // The extractor's change log; voxels are packed keys (no object outside the packable range).
  std::optional<VoxelChanges> voxelChanges() const override {
    return VoxelChanges{extractor_.stepSerial(), extractor_.changedAll(),
                        &extractor_.changedVoxels()};
  }
  std::optional<std::uint64_t> voxelAt(const Vec3& p_W) const override {
    const VoxelKey k = map_.keyOf(p_W);
    if (!PackedVoxelKey::representable(k)) return std::nullopt;
    return PackedVoxelKey::pack(k);
  }
  std::optional<ObjectId> objectOfVoxel(std::uint64_t voxel) const override {
    return extractor_.objectAtPacked(voxel);
  }

 private:
  const SemanticVoxelMap& map_;
  const ObjectExtractor& extractor_;
};

}  // namespace g2n
