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
// Incremental update, cost in proportion to what changed. The extractor keeps, per clustered
// voxel, the state it was clustered with (class, cut flag, weight, probability, keyframe count).
// A dirty voxel whose class and cut flag are unchanged changes no link: its object's exact
// integer sums (weights, weighted key coordinates, quantised probabilities) are patched in O(1)
// and the object is not re-clustered. Only "topology" voxels (joined, left, changed class, or
// changed cut flag - decided from the split edges that touch dirty voxels) re-cluster the old
// clusters within the tolerance of them; the result is the same partition, centroids and
// confidences a full re-clustering gives. Keyframe sets: while keyframes are only added, an
// object's set is its old set plus the new keyframes that raised a voxel's keyframe count, plus
// an exact query for voxels new to the object; after a de-integration or a pose change the sets
// of touched objects are recomputed exactly. Ids stay stable: each new component takes the id of
// the previous object it overlaps most (each previous id goes to at most one component - the one
// overlapping it most); others get fresh ids, never reused.
//
// What an update reads: not the whole dirty set (mostly floor and wall voxels) but the map's list
// of dirty voxels whose class is, or was at the last update, an object class
// (SemanticVoxelMap::watchClasses(), set by watch() or by update() itself; an update before any
// watch() reads every dirty voxel). Cut flags look only at the split edges backed by
// kStrongSplitKeyframes keyframes when min_split_keyframes allows (weaker edges are never cut and
// cannot change a flag).
//
// Centroid = observation-weighted mean of voxel centres and confidence = mean posterior
// probability, both from integer sums (probabilities rounded to 2^-32), so they do not depend
// on the order in which voxels were added and removed.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/object3d.hpp"
#include "g2n/mapping/object_split.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"
#include "g2n/mapping/voxel_block_table.hpp"

namespace g2n {

struct ObjectExtractorConfig {
  int tolerance_voxels = 1;    // link distance (Chebyshev, in voxels)
  std::size_t min_voxels = 8;  // smaller components form no object
  // Per-class exceptions to min_voxels (PSG class names → minimum, >= 1): small things such as
  // cups and mice are only a few voxels of a coarse map. Empty by default.
  std::map<std::string, std::size_t> min_voxels_by_class;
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
  // Segment split (object_split.hpp): a component is cut where separated same-class segments of
  // one keyframe show two instances, when segment_min_support keyframes agree with the cut.
  bool split_segments = true;
  std::size_t segment_samples = 64;       // stored points sampled per segment
  std::size_t segment_min_samples = 6;    // samples of each segment inside a part to count
  int segment_gap_voxels = 2;             // two segments are apart beyond this (Chebyshev)
  std::uint32_t segment_min_support = 2;  // keyframes agreeing with a cut
  double segment_majority = 0.75;         // share of a segment's samples on its side to agree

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
           object_class_[static_cast<std::size_t>(c)] != 0;
  }

  // Re-clusters the map's dirty region and clears it.
  ObjectUpdate update(SemanticVoxelMap& map);
  // Has the map list the dirty voxels of this extractor's object classes from now on
  // (SemanticVoxelMap::watchClasses), which update() then reads instead of the whole dirty set.
  // update() sets it itself for the next call; calling this on the empty map also spares the
  // first update the whole set.
  void watch(SemanticVoxelMap& map) const { map.watchClasses(object_class_); }
  // Full re-clustering of the whole map (ids matched against the current objects). Does not
  // touch the map's dirty set.
  ObjectUpdate rebuild(const SemanticVoxelMap& map);

  const std::map<ObjectId, Object3D>& objects() const { return objects_; }
  std::optional<ObjectId> objectAt(const VoxelKey& key) const;
  // objectAt() of a packed key (PackedVoxelKey).
  std::optional<ObjectId> objectAtPacked(std::uint64_t packed_key) const;

  // Change log of objectAt(), for callers that cache what it answered (the graph builder's
  // association votes). Every update() / rebuild() call is one step; changedVoxels() lists the
  // packed keys whose objectAt() answer the last step changed (joined, left or moved between
  // objects; fragments count as no object), unless changedAll() says the step was a full
  // re-clustering, after which any answer may have changed.
  std::uint64_t stepSerial() const { return step_serial_; }
  const std::vector<std::uint64_t>& changedVoxels() const { return changed_voxels_; }
  bool changedAll() const { return changed_all_; }
  const Object3D* object(ObjectId id) const;

 private:
  __extension__ typedef __int128 Int128;
  __extension__ typedef unsigned __int128 UInt128;

  // What the extractor remembers of each clustered voxel (objects and fragments).
  struct VoxelState {
    ObjectId id = 0;                  // object, or fragment (kFragmentBit set)
    std::uint64_t weight = 0;         // fixed-point total observation weight
    std::uint32_t probability_q = 0;  // posterior of class_id, scaled to 2^32 - 1
    std::uint32_t keyframes = 0;      // keyframes observing the voxel
    std::uint16_t class_id = 0;
    std::uint8_t cut = 0;  // an end of an active cut edge
    // Low 32 bits of the step_serial_ of the last update() that listed the voxel as dirty or as
    // a seed (in the struct's padding): lets step 4 skip the dirty-index and seed-set probes for
    // the clean voxels of re-clustered objects. A match is only a hint (checked by the probe).
    std::uint32_t mark = 0;
  };
  static_assert(sizeof(VoxelState) == 32);
  // A voxel taking part in clustering.
  struct CVoxel {
    std::uint64_t key;
    ObjectId old_id;  // cluster it belonged to before (0: none)
    std::uint64_t weight;
    std::uint32_t keyframes;
    std::uint32_t probability_q;
    std::uint16_t class_id;
    std::uint8_t cut;
    std::uint8_t grew;  // more keyframes observe it than at the last update
  };
  // Exact sums over an object's voxels.
  struct ObjectSums {
    UInt128 w = 0;
    Int128 wx = 0, wy = 0, wz = 0;
    UInt128 probability_q = 0;
  };
  struct Fragment {
    std::vector<VoxelKey> voxels;  // a component below min_voxels, kept for incremental growth
  };
  struct KnownKeyframe {
    KeyframeId id;
    Isometry3 T_world_sensor;
  };
  struct KeyframeDelta {
    std::vector<KeyframeId> added;  // integrated since the last update / rebuild
    bool removed_or_moved = false;  // any de-integrated or moved
  };
  // A dirty voxel as the map has it now.
  struct DirtyRecord {
    CVoxel rec;
    bool takes_part;
  };

  // A map block in the full pass (blocks sorted by key).
  struct ScanBlock {
    std::uint64_t key;   // block key (VoxelBlockTable::blockOf)
    std::uint64_t mask;  // occupied voxels
    const SemanticVoxelMap::VoxelData* run;
  };
  // What the full pass found in a block: its object voxels, and where each of its 16 (x, y)
  // columns of 4 voxels starts in vox_ (the key-order traversal visits them apart).
  struct ScanOut {
    std::uint64_t object_mask;
    std::uint64_t state_mask;  // the block in voxel_state_ before this pass
    const VoxelState* state_run;
    std::uint32_t column_start[16];
  };
  // Direct-mapped memo of the posterior of the argmax class for a voxel's inline weights: the
  // same weights give bit-identical probabilities, and maps repeat a few weight patterns a lot.
  struct ProbabilityMemo {
    std::uint32_t w[SemanticVoxelMap::kInlineLabels];
    std::uint8_t count;  // inline classes present; 0 = unused entry
    std::uint8_t best;   // slot of the argmax
    double p;
  };
  static constexpr std::size_t kProbabilityMemoBits = 9;

  // The voxel's clustering record when it takes part (object class, probability high enough).
  bool makeRecord(const SemanticVoxelMap& map, std::uint64_t key,
                  const SemanticVoxelMap::VoxelData& d, CVoxel& out);
  bool makeRecordOverflow(const SemanticVoxelMap& map, std::uint64_t key,
                          const SemanticVoxelMap::VoxelData& d, CVoxel& out);
  static void fillRecord(std::uint64_t key, std::uint64_t weight, std::uint32_t keyframes,
                         double probability, ClassId class_id, CVoxel& out);
  double memoProbability(const LabelFusion& fusion, const ClassWeight* weights, int count,
                         int best);
  // Full pass: the records of every taking-part voxel into vox_, in key order, straight from the
  // map's blocks (sorted by block key, each visited column by column) - no sort of voxel records.
  // Fills scan_ / scan_out_ for scannedIndex() and the state rebuild in recluster().
  void scanFull(const SemanticVoxelMap& map);
  // Index in vox_ of a packed key after scanFull(), or kNone when it takes no part.
  std::uint32_t scannedIndex(std::uint64_t key) const;
  KeyframeDelta syncKeyframes(const SemanticVoxelMap& map);
  // Re-clusters `vox` (closed under links; every old cluster in old_ids complete) and replaces
  // the old clusters; full = the whole map.
  // full: vox is vox_ as scanFull() left it (already in key order).
  // left: the voxels of the old clusters that are not in vox (their states are erased).
  void recluster(const SemanticVoxelMap& map, std::vector<CVoxel>& vox,
                 const std::vector<ObjectId>& old_ids, const std::vector<std::uint64_t>& left,
                 bool full, bool exact_keyframes, const KeyframeDelta& delta, ObjectUpdate& result);
  void finishObject(Object3D& obj, const ObjectSums& sums, double voxel_size) const;
  ObjectUpdate rebuildImpl(const SemanticVoxelMap& map);

  // Segment split evidence (object_split.hpp) of one keyframe (every keyframe has an entry,
  // most with no pairs): its separated same-class segment pairs, with each paired segment's
  // sample voxels at the pose they were taken at.
  struct KeyframeWitnesses {
    Isometry3 T_world_sensor;
    std::vector<std::vector<std::uint64_t>> segments;  // packed keys, ascending
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  };
  // Brings witnesses_ to the map's keyframes and poses; appends to `forced` the clusters (at the
  // state before this update) that held samples of witnesses that came, went or moved.
  // `delta`: what syncKeyframes() just found.
  void syncWitnesses(const SemanticVoxelMap& map, const KeyframeDelta& delta,
                     std::vector<ObjectId>* forced);
  // syncWitnesses() after a removal or a move: drops the witnesses of gone and moved keyframes
  // (their clusters into `forced`), sets reindex, and lists in `added` (ascending) the keyframes
  // to take witnesses of.
  void collectWitnessChanges(const SemanticVoxelMap& map, std::vector<ObjectId>* forced,
                             bool& reindex, std::vector<KeyframeId>& added);
  void addWitnesses(const SemanticVoxelMap& map, std::vector<ObjectId>* forced, bool reindex,
                    const std::vector<KeyframeId>& added);
  void indexWitnesses(KeyframeId id, const KeyframeWitnesses& w);
  void lookupClusters(const KeyframeWitnesses& w, std::vector<ObjectId>& out) const;
  // Cuts the components of `vox` (clusterSorted's comp_) with witnesses; renumbers comp_ in
  // order of first voxel. Returns the new number of components; split_groups_ gets, per cut
  // component, the new component indices of its parts.
  std::size_t splitBySegments(const std::vector<CVoxel>& vox, std::size_t num_comp);
  SegmentSplitRule splitRule() const;

  ObjectExtractorConfig config_;
  const LabelSpace* labels_;
  std::vector<std::uint8_t> object_class_;
  std::vector<std::uint32_t> min_voxels_of_class_;  // per class id; empty: min_voxels for all
  std::map<ObjectId, Object3D> objects_;
  std::map<ObjectId, ObjectSums> sums_;
  std::map<ObjectId, Fragment> fragments_;
  // Packed voxel key -> its cluster and clustered state; blocked like the map, so the full pass
  // reads the old states and writes the new ones a block at a time.
  VoxelBlockTable<VoxelState> voxel_state_;
  std::vector<KnownKeyframe> known_keyframes_;  // ascending id
  // Where known_keyframes_ last matched the map's keyframe journal (keyframesAdded(),
  // keyframeEdits()): lets syncKeyframes() take only the new entries instead of every keyframe.
  const SemanticVoxelMap* synced_map_ = nullptr;
  std::uint64_t synced_instance_ = 0;
  std::uint64_t synced_edits_ = 0;
  std::size_t synced_added_ = 0;
  ObjectId next_id_ = 1;
  std::uint64_t step_serial_ = 0;
  std::vector<std::uint64_t> changed_voxels_;
  bool changed_all_ = false;
  void beginStep();
  std::uint64_t next_fragment_id_ = 1;
  // Scratch reused across updates (a fresh table per keyframe cost page faults + zeroing).
  FlatKeyMap<std::uint32_t> dirty_index_;  // packed key -> index into dirty_
  FlatKeyMap<std::uint8_t> cut_candidates_;
  FlatKeyMap<std::uint8_t> region_;
  std::vector<DirtyRecord> dirty_;
  std::vector<CVoxel> vox_, sort_tmp_;
  std::vector<std::uint32_t> parent_, comp_, comp_of_root_, member_start_, members_;
  std::vector<ClassWeight> weights_;
  std::vector<ScanBlock> scan_, scan_tmp_;
  std::vector<ScanOut> scan_out_;
  std::vector<std::uint32_t> scan_groups_;
  std::vector<ProbabilityMemo> memo_;
  double memo_log_ratio_ = 0.0;  // the fusion the memo holds values of
  std::size_t memo_classes_ = 0;
  std::map<KeyframeId, KeyframeWitnesses> witnesses_;
  SegmentSampleIndex samples_;  // the samples of witnesses_, by voxel
  // The witnesses_ entries with pairs, ascending id (stale: to be rebuilt before use): the split
  // looks up a keyframe per (component, keyframe) and a tree walk of every keyframe's entry was a
  // chain of cache misses each time.
  std::vector<std::pair<KeyframeId, const KeyframeWitnesses*>> paired_;
  bool paired_stale_ = false;
  // The witnesses_ that paired_ points into: a copied or moved extractor rebuilds its own.
  const void* paired_of_ = nullptr;
  // The parts of each cut component share a group: re-clustering one part re-clusters them all
  // (they are linked to each other).
  std::map<ObjectId, std::uint64_t> group_of_;
  std::map<std::uint64_t, std::vector<ObjectId>> group_members_;
  std::uint64_t next_group_ = 1;
  std::vector<std::vector<std::uint32_t>> split_groups_;  // scratch of splitBySegments
};

}  // namespace g2n
