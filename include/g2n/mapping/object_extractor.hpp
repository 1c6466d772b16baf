#pragma once
// Objects from the voxel map (DESIGN.md §1, §4): connected components of voxels whose fused
// class agrees, for the classes that form objects (every thing class plus configured stuff
// classes such as door, shelf, cabinet, table, tree, fence, building; walls, floors, roads and
// grass do not).
//
// Connectivity: voxels u, v of the same class are linked when their Chebyshev distance is at most
// tolerance_voxels. Instance evidence (semantic_voxel_map.hpp) refines this: the edge u-v is
// "cut" when splitEvidence(u, v) >= min_split_keyframes and >= split_fraction * min(keyframes
// observing u, keyframes observing v); the ends of cut edges are boundary voxels. Two boundary
// voxels never link, and a boundary voxel links only to direct 26-neighbours. So the layers of
// boundary voxels on both sides of a contact between two touching instances separate them even
// where single edges lack evidence; each boundary voxel still joins its own side through its
// non-boundary neighbours. (A one-voxel-thin instance made only of boundary voxels falls apart
// into fragments - the price of not bridging.)
//
// Incremental update: only objects touching the dirty region (dirty voxels and everything within
// the tolerance (+1 with instance splitting) of them) are re-clustered; the result is the same
// partition a full re-clustering gives. Ids stay stable: each new component takes the id of the
// previous object it overlaps most (each previous id goes to at most one component - the one
// overlapping it most); others get fresh ids, never reused.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/object3d.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"

namespace g2n {

struct ObjectExtractorConfig {
  int tolerance_voxels = 1;    // link distance (Chebyshev, in voxels)
  std::size_t min_voxels = 8;  // smaller components form no object
  bool things_are_objects = true;
  // Stuff classes that form objects (exact or short names). Names of the default list that the
  // label space lacks are skipped; any other unknown name is an error.
  std::vector<std::string> stuff_object_classes = defaultStuffObjectClasses();
  // Classes that never form objects even if listed above / things.
  std::vector<std::string> excluded_classes;
  // Voxels whose posterior probability is below this do not take part.
  double min_probability = 0.0;
  // Instance splitting (see above).
  bool split_instances = true;
  std::uint32_t min_split_keyframes = 2;
  double split_fraction = 0.5;

  static const std::vector<std::string>& defaultStuffObjectClasses();
  // Throws std::invalid_argument naming the field.
  void validate() const;
};

struct ObjectUpdate {
  std::vector<ObjectId> added, updated, removed;  // each ascending
  bool empty() const { return added.empty() && updated.empty() && removed.empty(); }
};

class ObjectExtractor {
 public:
  // Throws std::invalid_argument on an invalid config or an unknown class name.
  ObjectExtractor(const ObjectExtractorConfig& config, const LabelSpace& labels);

  const ObjectExtractorConfig& config() const { return config_; }
  bool isObjectClass(ClassId c) const {
    return c >= 0 && static_cast<std::size_t>(c) < object_class_.size() &&
           object_class_[static_cast<std::size_t>(c)];
  }

  // Re-clusters the map's dirty region and clears it.
  ObjectUpdate update(SemanticVoxelMap& map);
  // Full re-clustering of the whole map (ids matched against the current objects). Does not
  // touch the map's dirty set.
  ObjectUpdate rebuild(const SemanticVoxelMap& map);

  const std::map<ObjectId, Object3D>& objects() const { return objects_; }
  std::optional<ObjectId> objectAt(const VoxelKey& key) const;
  const Object3D* object(ObjectId id) const;

 private:
  struct Fragment {
    std::vector<VoxelKey> voxels;  // a component below min_voxels, kept for incremental growth
  };
  ObjectUpdate recluster(const SemanticVoxelMap& map, const std::vector<std::uint64_t>* seeds);

  ObjectExtractorConfig config_;
  const LabelSpace* labels_;
  std::vector<bool> object_class_;
  std::map<ObjectId, Object3D> objects_;
  std::map<ObjectId, Fragment> fragments_;
  FlatKeyMap<ObjectId> voxel_object_;  // packed voxel key -> object (or fragment) id
  ObjectId next_id_ = 1;
  std::uint64_t next_fragment_id_ = 1;
  // Scratch tables reused across updates (a fresh table per keyframe cost page faults + zeroing).
  FlatKeyMap<std::uint8_t> region_scratch_;
  FlatKeyMap<std::uint32_t> index_scratch_;
};

}  // namespace g2n
