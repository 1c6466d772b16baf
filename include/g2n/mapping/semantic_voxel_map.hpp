#pragma once
// The semantic voxel map (DESIGN.md §1, §4): a sparse hash of voxels, each fusing the labels of
// every observation that fell in it (Bayesian, confusion model - see label_fusion.hpp), plus a
// per-keyframe contribution log so any keyframe can be taken out again exactly, or moved when a
// loop closure corrects its pose.
//
// Exactness. All per-voxel state is integer sums (fixed-point class weights, keyframe counts,
// instance-split counts), so integrate / deintegrate commute and undo each other bit-exactly.
// Each keyframe keeps its labeled points, quantised in the sensor frame to
// point_quantum_m (int16 per axis + a segment index; delta-coded in ~3 bytes a point, see
// point_log.hpp) - quantised on the first integration as well, so re-integrating with a
// corrected pose gives exactly what a fresh build with that pose gives. Subsampling is decided
// at projection time (LabelProjectorConfig).
//
// Footprint. One 24-byte VoxelData per occupied voxel in a spatially blocked table (4x4x4 blocks,
// voxel_block_table.hpp): up to kInlineLabels class weights held inline (the heaviest classes,
// ties to the lower id, in ascending id order, so the layout is canonical whatever the order of
// integration and the classes a voxel keeps seeing need no side-table lookup), a keyframe count
// and flags. A voxel that has seen more classes keeps the rest in an overflow side table: nothing
// is evicted, the posterior stays exact. memoryBytes() counts all of it, including
// block headers and unused run capacity.
//
// Instance evidence (for splitting touching same-class instances). When a keyframe's dominant
// segment in voxel u and in a 26-neighbour v are two different segments of the same thing class,
// the pair (u, v) gets one "split" count from that keyframe. Counts live in a side table with
// entries only along instance boundaries, add and subtract like everything else, and the
// ObjectExtractor cuts the edge u-v when enough keyframes say so (object_extractor.hpp).

#include <bit>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/label_space.hpp"
#include "g2n/core/transform.hpp"
#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/huge_page_allocator.hpp"
#include "g2n/mapping/label_fusion.hpp"
#include "g2n/mapping/label_projector.hpp"
#include "g2n/mapping/voxel_block_table.hpp"
#include "g2n/mapping/voxel_key.hpp"

namespace g2n {

struct SemanticVoxelMapConfig {
  double voxel_size_m = 0.05;  // 5 cm indoors; 0.1-0.2 outdoors
  double p_correct = 0.7;      // probability that a 2D label is right
  bool scale_by_score = true;  // weight each observation by its segment's score
  // Sensor-frame quantisation of the stored points; 0 = voxel_size_m / 16. int16 per axis, so the
  // stored range is +-32767 quanta (+-102 m at 5 cm); points beyond are dropped and counted.
  double point_quantum_m = 0.0;
  // Record instance-split evidence between neighbouring voxels (see above).
  bool record_instance_evidence = true;

  double pointQuantum() const {
    return point_quantum_m > 0.0 ? point_quantum_m : voxel_size_m / 16.0;
  }
  // Throws std::invalid_argument naming the field.
  void validate() const;
};

struct VoxelLabel {
  ClassId class_id = kNoClass;     // posterior argmax (ties: lower class id)
  double probability = 0.0;        // its posterior probability
  std::uint32_t observations = 0;  // number of keyframes that observed the voxel
  double weight = 0.0;             // total observation weight (points x score), in observations
};

// What one integrate() call did.
struct IntegrationStats {
  std::size_t points_in = 0;
  std::size_t points_stored = 0;
  std::size_t points_out_of_range = 0;  // beyond the int16 quantisation range or the key range
  std::size_t voxels_touched = 0;
};

class SemanticVoxelMap;

// The voxels changed since the last clearDirty(): touched by an integration, a de-integration or a
// pose update, including voxels that were removed (no observations left). Each key appears once.
class DirtyVoxelSet {
 public:
  std::size_t size() const { return keys_.size(); }
  bool empty() const { return keys_.empty(); }
  bool contains(const VoxelKey& key) const;
  std::vector<VoxelKey>::const_iterator begin() const { return keys_.begin(); }
  std::vector<VoxelKey>::const_iterator end() const { return keys_.end(); }
  const std::vector<VoxelKey>& keys() const { return keys_; }

  // The part of the set a reader of a few classes needs (SemanticVoxelMap::watchClasses()): the
  // dirty voxels whose fused class was one of the watched classes at the last clearDirty(), or
  // became one since. Packed keys, in the order they qualified; a voxel that left the watched
  // classes and came back is listed twice. It may also hold voxels no longer of a watched class.
  // Complete only when watchedComplete(): the classes were set before this set's first voxel.
  const std::vector<std::uint64_t>& watchedKeys() const { return watched_keys_; }
  bool watchedComplete() const { return watched_complete_; }
  // Per class id, non-zero for a watched class (empty: none).
  const std::vector<std::uint8_t>& watchedClasses() const { return watched_classes_; }

 private:
  friend class SemanticVoxelMap;
  mutable const SemanticVoxelMap* map_ = nullptr;
  std::vector<VoxelKey> keys_;
  std::unordered_set<std::uint64_t> removed_;  // packed keys of dirty voxels no longer present
  std::vector<std::uint64_t> watched_keys_;
  std::vector<std::uint8_t> watched_classes_;
  bool watched_complete_ = false;
};

class SemanticVoxelMap {
 public:
  static constexpr int kInlineLabels = 3;
  static constexpr std::uint16_t kNoSlotClass = 0xFFFF;

  // Per-voxel storage (exposed for the extractor and tests; use the accessors).
  struct VoxelData {
    std::uint16_t cls[kInlineLabels] = {kNoSlotClass, kNoSlotClass, kNoSlotClass};
    // Bit 0: kOverflow. Bits 1-15: the dirty epoch - the voxel is dirty iff it equals the map's
    // current epoch (0: never marked), so clearDirty() is one increment, not a pass over the
    // dirty voxels (a cache miss each in a large map).
    std::uint16_t flags = 0;
    std::uint32_t w[kInlineLabels] = {0, 0, 0};
    std::uint32_t keyframes = 0;  // number of keyframes that observed it
    static constexpr std::uint16_t kOverflow = 1;
    static constexpr int kEpochShift = 1;
    static constexpr std::uint16_t kMaxEpoch = 0x7FFF;
  };
  static_assert(sizeof(VoxelData) == 24);

  // Throws std::invalid_argument when the config is invalid or the label space does not fit
  // (2 <= numClasses() <= 65535).
  SemanticVoxelMap(const SemanticVoxelMapConfig& config, const LabelSpace& labels);

  const SemanticVoxelMapConfig& config() const { return config_; }
  const LabelSpace& labels() const { return *labels_; }
  const LabelFusion& fusion() const { return fusion_; }

  // Adds a keyframe's labeled points (sensor frame) at pose T_world_sensor. Throws
  // std::invalid_argument, leaving the map unchanged, on a duplicate id, an invalid pose, a point
  // with an unknown class, a non-finite coordinate or a score outside [0, 1]; std::overflow_error
  // (map unchanged) if a voxel weight would overflow 32 bits.
  void integrate(KeyframeId id, const Isometry3& T_world_sensor, const LabeledCloud& cloud);
  // Removes exactly what integrate(id, ...) added (at the keyframe's current pose). Throws
  // std::invalid_argument on an unknown id.
  void deintegrate(KeyframeId id);
  // Moves keyframes to corrected poses (loop closure): each is taken out at its old pose and put
  // back at the new one. All-or-nothing: every entry is validated first (known id, valid pose);
  // on error nothing changes.
  void applyPoseUpdates(const std::map<KeyframeId, Isometry3>& T_world_sensor_new);

  // Sizes (and maps in) the per-keyframe scratch buffers for frames of up to `points` labeled
  // points, so that the first keyframes do not pay for growing them (rehashes, copies, page
  // faults). Optional: integrate() grows whatever is short. Changes no map state.
  void reserveFrame(std::size_t points);
  // Room for `voxels` voxels in the voxel table's pool (up to one 8 MiB chunk), mapped in now.
  void reserveVoxels(std::size_t voxels) { voxels_.reservePool(voxels); }

  bool contains(KeyframeId id) const { return keyframes_.count(id) != 0; }
  std::optional<Isometry3> pose(KeyframeId id) const;
  std::vector<KeyframeId> keyframes() const;  // ascending
  std::size_t numKeyframes() const { return keyframes_.size(); }
  // Keyframe journal, for callers that mirror the keyframe set (the object extractor) without a
  // walk over every keyframe per step: the ids integrate() added, in the order it added them
  // (removed ones stay listed), and a count of de-integrations and pose changes. While the count
  // stands still, the keyframes now are those of any earlier moment, at the same poses, plus the
  // journal's entries after it.
  const std::vector<KeyframeId>& keyframesAdded() const { return keyframes_added_; }
  std::uint64_t keyframeEdits() const { return keyframe_edits_; }
  // Unique per constructed map (copies keep it): with the address, tells a journal reader that a
  // map now at an address it knew is another map.
  std::uint64_t instanceId() const { return instance_id_; }
  std::size_t storedPoints(KeyframeId id) const;  // 0 for unknown ids
  const IntegrationStats& lastIntegrationStats() const { return last_stats_; }

  std::size_t numVoxels() const { return voxels_.size(); }
  double voxelSize() const { return config_.voxel_size_m; }
  VoxelKey keyOf(const Vec3& p_W) const { return voxelKeyOf(p_W, inv_voxel_size_); }
  Vec3 centerOf(const VoxelKey& key) const { return voxelCenter(key, config_.voxel_size_m); }

  // Posterior argmax + probability; nullopt when the voxel was never observed (or is empty now).
  std::optional<VoxelLabel> label(const VoxelKey& key) const;
  // The exact fused state: every observed class with its fixed-point weight, ascending class id.
  std::vector<ClassWeight> classWeights(const VoxelKey& key) const;
  // f(const VoxelKey&, const VoxelLabel&) for every occupied voxel, in unspecified order.
  template <typename F>
  void forEachVoxel(F&& f) const {
    voxels_.forEach([&](std::uint64_t packed, const VoxelData& d) {
      f(PackedVoxelKey::unpack(packed), labelOf(packed, d));
    });
  }

  // f(const VoxelKey&, ClassId) for every occupied voxel with its posterior argmax (the class_id
  // forEachVoxel gives), in unspecified order: no probability computed, so a pass over the whole
  // map (regions) costs a table walk, not an exp() per label.
  template <typename F>
  void forEachVoxelClass(F&& f) const {
    voxels_.forEach([&](std::uint64_t packed, const VoxelData& d) {
      f(PackedVoxelKey::unpack(packed), classOf(packed, d));
    });
  }

  // Number of keyframes whose instance evidence separates voxels a and b (26-neighbours).
  std::uint32_t splitEvidence(const VoxelKey& a, const VoxelKey& b) const;
  // f(const VoxelKey& a, const VoxelKey& b, std::uint32_t count) for every recorded pair (a < b),
  // in unspecified order.
  template <typename F>
  void forEachSplitEdge(F&& f) const {
    split_edges_.forEach([&](std::uint64_t a, std::uint64_t b, std::uint32_t count) {
      f(PackedVoxelKey::unpack(a), PackedVoxelKey::unpack(b), count);
    });
  }
  std::size_t numSplitEdges() const { return split_edges_.size(); }
  // f(a, b, count) as forEachSplitEdge, for the recorded pairs that have `v` as an end: a probe of
  // v's 26 neighbours, only for voxels that end some pair (the map counts each voxel's pairs), so
  // the cost does not grow with the number of pairs in the map.
  template <typename F>
  void forEachSplitEdgeOf(const VoxelKey& v, F&& f) const {
    forEachEdgeOf(split_ends_, v, f);
  }
  // Pairs with a count of at least this are "strong" (see forEachStrongSplitEdgeOf).
  static constexpr std::uint32_t kStrongSplitKeyframes = 2;
  // forEachSplitEdgeOf, for the pairs whose count is at least kStrongSplitKeyframes. A map seen
  // for long collects many pairs that one keyframe's boundary noise separated once (five in six
  // on a 2,000-keyframe tour); a reader that needs two keyframes' evidence skips them.
  template <typename F>
  void forEachStrongSplitEdgeOf(const VoxelKey& v, F&& f) const {
    forEachEdgeOf(strong_split_ends_, v, f);
  }

  // For the extractor's segment split (object_split.hpp): the thing segments of keyframe `id`
  // whose class has at least two segments in it, each with the voxels (current pose) of up to
  // `max_per_segment` of its stored points, evenly spaced in stored order, sorted and unique.
  // Empty for an unknown id. Defined in segment_samples.cpp.
  struct SegmentSample {
    SegmentId segment = kVoidSegment;
    ClassId class_id = kNoClass;
    std::vector<std::uint64_t> voxels;  // packed keys
  };
  std::vector<SegmentSample> sameClassSegmentSamples(KeyframeId id,
                                                     std::size_t max_per_segment) const;

  // Keyframes that contributed to at least one of `voxels` (any order), ascending by id. From the
  // observer index (below): the cost is the query's blocks times the keyframes that saw each
  // block, not the number of keyframes in the map.
  std::vector<KeyframeId> keyframesObserving(std::span<const VoxelKey> voxels) const;
  // The same answer by testing every keyframe's footprint (kept for tests and benchmarks).
  std::vector<KeyframeId> keyframesObservingBruteForce(std::span<const VoxelKey> voxels) const;

  // Change feed for a reader that mirrors the voxels at its own pace (the region grid): the keys
  // (VoxelBlockTable::blockOf) of the blocks an integration, de-integration or pose move touched
  // since the last clearChangedBlocks(), each once, including blocks emptied since. Kept per
  // block, not per voxel: a keyframe touches a few thousand blocks, and the block is stamped where
  // the observer index already holds it. After a pose update that rebuilt the map from its logs,
  // changedBlocksReset() is true and the list is incomplete: re-read the whole map.
  const std::vector<std::uint64_t>& changedBlocks() const { return changed_blocks_; }
  bool changedBlocksReset() const { return changed_reset_; }
  void clearChangedBlocks();

  const DirtyVoxelSet& dirtyVoxels() const {
    dirty_.map_ = this;  // refreshed here so copies / moves of the map stay consistent
    return dirty_;
  }
  void clearDirty();
  // Marks every occupied voxel dirty (e.g. to force a full incremental pass).
  void markAllDirty();
  // Keeps dirtyVoxels().watchedKeys() for these classes (per class id, non-zero = watched; ids
  // past the end are not watched): a reader that only cares about voxels of a few classes - the
  // object extractor, about object classes - then reads those instead of every dirty floor and
  // wall voxel (most of a keyframe's dirty set, a cache miss each). The list is complete from the
  // next clearDirty() on, or at once when nothing is dirty now; the same classes again change
  // nothing.
  void watchClasses(const std::vector<std::uint8_t>& classes);

  // Everything the map holds: voxel table + overflow + split evidence + keyframe logs.
  std::size_t memoryBytes() const;
  // Voxel state only (table including its empty slots, overflow labels): the per-voxel figure.
  std::size_t voxelMemoryBytes() const;
  // Keyframe logs only (stored points, segment tables, voxel footprints).
  std::size_t keyframeMemoryBytes() const;

  // Raw access for the extractor.
  const VoxelBlockTable<VoxelData>& voxelTable() const { return voxels_; }
  VoxelLabel labelOf(std::uint64_t packed, const VoxelData& d) const;
  // labelOf(packed, d).class_id, without the probability.
  ClassId classOf(std::uint64_t packed, const VoxelData& d) const;
  // classWeights() of the voxel with packed key `packed` and data `d` (its entry in
  // voxelTable()), into `out`: no second table lookup, no allocation once `out` has grown.
  void classWeightsOf(std::uint64_t packed, const VoxelData& d,
                      std::vector<ClassWeight>& out) const {
    gatherWeights(packed, d, out);
  }

 private:
  struct StoredPoint {
    std::int16_t x, y, z;
    std::uint16_t segment;  // index into KeyframeLog::segments
  };
  struct StoredSegment {
    SegmentId id = kVoidSegment;
    ClassId class_id = kNoClass;
    std::uint32_t weight = 0;
    bool is_thing = false;
  };
  // A run of consecutive stored points with the same segment index.
  struct SegmentRun {
    std::uint32_t count;
    std::uint16_t segment;
  };
  struct KeyframeLog {
    Isometry3 T_world_sensor = Isometry3::Identity();
    std::vector<StoredSegment> segments;
    // The stored points, in order, delta-coded (src/mapping/point_log.hpp: ~3 bytes a point
    // instead of 8) with their segment indices as runs. In the map's log arena (4 KiB pages): a
    // keyframe's log is new memory, written once in full, and on this project's VMs new memory
    // costs 0.4-5 ms a MB to map in - the fewer bytes the cheaper.
    std::vector<std::uint8_t, ArenaAllocator<std::uint8_t>> coords;
    std::vector<SegmentRun> runs;
    std::size_t num_points = 0;
    // The observer index's blocks this keyframe has an entry in (at its current pose), and its
    // observer slot (kNoObserverSlot until first integrated).
    std::vector<std::uint32_t> observer_blocks;
    std::uint32_t observer_slot = kNoObserverSlot;
  };
  static constexpr std::uint32_t kNoObserverSlot = 0xFFFFFFFFu;

  // Observer index: for each 4x4x4 block of the map, the keyframes whose footprint (voxels they
  // contributed to at their current pose) meets it, each with the mask of the block's voxels it
  // touched, so queries are exact per voxel. A keyframe holds a dense slot; de-integrating it
  // bumps the slot's generation, which kills its entries at once (a pose update re-adds them
  // under the new generation). Dead entries are dropped when a block holds more than twice its
  // live entries, so each block's list stays within 2x the keyframes that see it now.
  struct ObserverEntry {
    std::uint32_t slot;
    std::uint32_t generation;
    std::uint64_t mask;
  };
  struct BlockObservers {
    std::vector<ObserverEntry> entries;
    std::uint32_t live = 0;
    std::uint32_t change_epoch = 0;  // == change_epoch_: listed in changed_blocks_
  };
  // Lists a block in the change feed unless it is listed already.
  void noteChanged(BlockObservers& b, std::uint64_t block_key) {
    if (b.change_epoch == change_epoch_) return;
    b.change_epoch = change_epoch_;
    changed_blocks_.push_back(block_key);
  }
  std::uint32_t acquireObserverSlot(KeyframeId id);
  void releaseObserverSlot(std::uint32_t slot);
  // Entries for the frame's footprint (local_blocks_ after applying it) / kills them.
  void addObservers(KeyframeLog& log);
  void removeObservers(KeyframeLog& log);
  // A voxel's classes beyond the inline ones, ascending: up to kSmall held in the overflow
  // table's slot itself (key + list = one 64-byte slot, so a lookup is one cache miss and no heap
  // block), more in a heap array. Voxels seen by many keyframes collect stray classes, so this
  // table and its lookups grow along a tour.
  class OverflowClasses {
   public:
    static constexpr std::uint32_t kSmall = 3;
    std::size_t size() const { return n_; }
    bool empty() const { return n_ == 0; }
    ClassWeight* begin() { return n_ <= kSmall ? small_ : big_.data(); }
    ClassWeight* end() { return begin() + n_; }
    const ClassWeight* begin() const { return n_ <= kSmall ? small_ : big_.data(); }
    const ClassWeight* end() const { return begin() + n_; }
    const ClassWeight& front() const { return *begin(); }
    void insert(std::size_t pos, const ClassWeight& cw);
    void erase(std::size_t pos);
    std::size_t heapBytes() const { return big_.capacity() * sizeof(ClassWeight); }

   private:
    std::uint32_t n_ = 0;
    ClassWeight small_[kSmall];     // the classes while n_ <= kSmall
    std::vector<ClassWeight> big_;  // all of them while n_ > kSmall
  };
  static_assert(sizeof(OverflowClasses) == 56);  // + the 8-byte key: one 64-byte slot
  // One voxel's contribution from one keyframe, before it is applied to the map.
  struct LocalVoxel {
    std::uint64_t key;
    std::uint32_t first;  // first LocalContribution of the voxel
    std::uint32_t count;  // number of contributions (distinct segments)
  };
  struct LocalContribution {
    std::uint16_t segment;
    std::uint32_t weight;
    std::uint32_t next;  // next contribution of the same voxel, or kNone
  };

  // Stored point (quanta) -> packed key fields at a pose, in single precision around the pose:
  // field_a = int(((r[3a] qx + r[3a+1] qy) + r[3a+2] qz) + c[a]) + base[a], where c carries the
  // sub-voxel part of the translation plus a bias that keeps the sum positive (truncation is
  // floor) and base the integer part, the packing offset -kMin and minus the bias. `inside`: every
  // representable stored point lands inside the key range (then no per-point range test).
  struct QuantaToVoxels {
    float r[9];
    float c[3];
    std::int64_t base[3];
    bool inside;
  };
  // The run of consecutive points in one voxel and segment, while aggregating.
  struct AggregateCursor {
    std::uint64_t key = PackedVoxelKey::kEmpty;
    std::uint32_t voxel = ~0u;
    std::uint16_t segment = 0;
    std::uint32_t contrib = ~0u;
    std::uint32_t pending = 0;  // weight of the run not yet added to local_contribs_[contrib]
  };

  // Validates and quantises the cloud into a log and, in the same pass, aggregates the stored
  // points at T_world_sensor into local_voxels_ / local_contribs_ (as aggregate(log) would).
  KeyframeLog makeLog(const Isometry3& T_world_sensor, const LabeledCloud& cloud,
                      IntegrationStats& stats) const;
  template <bool kCheckRange>
  void quantiseAndAggregate(const LabeledCloud& cloud, const QuantaToVoxels& qv, KeyframeLog& log,
                            IntegrationStats& stats, std::size_t* dropped) const;
  // On success the frame's points are also encoded into frame_coords_ (log.runs set), their byte
  // count in *encoded_bytes.
  bool quantiseAndAggregateFast(const LabeledCloud& cloud, const QuantaToVoxels& qv,
                                KeyframeLog& log, IntegrationStats& stats,
                                std::size_t* encoded_bytes) const;
  QuantaToVoxels quantaToVoxels(const Isometry3& T_world_sensor) const;
  void resetAggregate() const;
  void addToAggregate(AggregateCursor& cur, std::uint64_t key, std::uint16_t seg,
                      std::uint32_t w) const;
  void finishAggregate(const AggregateCursor& cur) const;
  // Aggregates the log's points at its pose into local_voxels_ / local_contribs_.
  void aggregate(const KeyframeLog& log, std::size_t* out_of_range) const;
  // The point loop of aggregate().
  template <bool kCheckRange>
  void aggregatePoints(const KeyframeLog& log, const QuantaToVoxels& qv,
                       std::size_t* dropped) const;
  // Index into local_voxels_ of a key of this keyframe, or kNone.
  std::uint32_t findLocal(std::uint64_t packed) const;
  // Applies the first `count` voxels of local_voxels_ with sign +1 / -1. Returns false (after
  // undoing itself) on overflow.
  bool applyAggregate(const KeyframeLog& log, int sign, std::size_t count);
  void applySplitEvidence(const KeyframeLog& log, int sign);
  // Adds weight w of class c; false, leaving the voxel unchanged, when the class's weight would
  // overflow 32 bits (one pass over the slots: no separate test that looked the overflow up too).
  bool addToVoxel(std::uint64_t packed, VoxelData& d, ClassId c, std::uint32_t w);
  void subtractFromVoxel(std::uint64_t packed, VoxelData& d, ClassId c, std::uint32_t w);
  void markDirty(std::uint64_t packed, VoxelData& d);
  // markDirty with isWatched(d) already known (applyAggregate has it from before the change).
  void markDirty(std::uint64_t packed, VoxelData& d, bool watched);
  void markRemoved(std::uint64_t packed, const VoxelData& d);
  // The voxel's fused class is watched (watchClasses()).
  bool isWatched(const VoxelData& d) const {
    const ClassId c = classOf(0, d);
    const auto& w = dirty_.watched_classes_;
    return c >= 0 && static_cast<std::size_t>(c) < w.size() && w[static_cast<std::size_t>(c)] != 0;
  }
  void gatherWeights(std::uint64_t packed, const VoxelData& d, std::vector<ClassWeight>& out) const;
  // [aggregate unless already aggregated] + apply (+) + record footprint
  void integrateLog(KeyframeLog& log, bool aggregated = false, std::size_t dropped = 0);
  void deintegrateLog(KeyframeLog& log);  // aggregate + apply (-)

  friend class DirtyVoxelSet;

  SemanticVoxelMapConfig config_;
  const LabelSpace* labels_;
  LabelFusion fusion_;
  double inv_voxel_size_;
  double quantum_;

  VoxelBlockTable<VoxelData> voxels_;
  // Classes 4.. of a voxel, by id. Open addressing: a lookup is one miss for the slot, which holds
  // the first three (a node-based map took three or four: bucket, node before, node, list).
  FlatKeyMap<OverflowClasses> overflow_;
  // (a, b) with a < b (packed keys) -> number of keyframes whose evidence separates them.
  FlatPairMap<std::uint32_t> split_edges_;
  // Packed key -> bit (dx + 1) * 9 + (dy + 1) * 3 + (dz + 1) set for each neighbour it shares a
  // split_edges_ entry with; absent when it ends none.
  FlatKeyMap<std::uint32_t> split_ends_;
  // The same for the entries with a count >= kStrongSplitKeyframes.
  FlatKeyMap<std::uint32_t> strong_split_ends_;
  template <typename F>
  void forEachEdgeOf(const FlatKeyMap<std::uint32_t>& ends, const VoxelKey& v, F&& f) const {
    if (ends.empty() || !PackedVoxelKey::representable(v)) return;
    const std::uint64_t p = PackedVoxelKey::pack(v);
    const std::uint32_t* directions = ends.find(p);
    if (directions == nullptr) return;
    for (std::uint32_t m = *directions; m != 0; m &= m - 1) {
      const int d = std::countr_zero(m);  // (dx + 1) * 9 + (dy + 1) * 3 + (dz + 1)
      const VoxelKey n{v.x + d / 9 - 1, v.y + (d / 3) % 3 - 1, v.z + d % 3 - 1};
      const std::uint64_t q = PackedVoxelKey::pack(n);
      const std::uint64_t a = p < q ? p : q, b = p < q ? q : p;
      // Present whenever its bit is set (the tables change together).
      if (const std::uint32_t* count = split_edges_.find(a, b)) {
        f(PackedVoxelKey::unpack(a), PackedVoxelKey::unpack(b), *count);
      }
    }
  }
  // Sets / clears the bits of edge (ea, eb) in one of the ends tables.
  static void addEnds(FlatKeyMap<std::uint32_t>& ends, std::uint64_t ea, std::uint32_t bit_a,
                      std::uint64_t eb, std::uint32_t bit_b);
  static void removeEnds(FlatKeyMap<std::uint32_t>& ends, std::uint64_t ea, std::uint32_t bit_a,
                         std::uint64_t eb, std::uint32_t bit_b);
  // Where the keyframe logs' buffers live (shared with their allocators). Every keyframe's log is
  // new memory, so in 4 KiB pages: each keyframe then maps its own ~1 MB, where in huge pages one
  // keyframe in two or three mapped a whole 2 MiB extent, 4-7 ms on some VMs (the p95's tail).
  std::shared_ptr<PageArena> log_arena_ =
      std::make_shared<PageArena>(PageArena::kDefaultChunkBytes, PageSize::kSmall);
  std::map<KeyframeId, KeyframeLog> keyframes_;
  std::vector<KeyframeId> keyframes_added_;
  std::uint64_t keyframe_edits_ = 0;
  std::uint64_t instance_id_ = 0;
  mutable DirtyVoxelSet dirty_;
  // Current dirty epoch (see VoxelData::flags), in [1, kMaxEpoch]; after kMaxEpoch, clearDirty()
  // resets every voxel's epoch to 0 (one pass over the map every 32767 calls) and starts at 1.
  std::uint16_t dirty_epoch_ = 1;
  bool isDirty(const VoxelData& d) const {
    return (d.flags >> VoxelData::kEpochShift) == dirty_epoch_;
  }
  void setDirtyFlag(VoxelData& d) const {
    d.flags = static_cast<std::uint16_t>((d.flags & VoxelData::kOverflow) |
                                         (dirty_epoch_ << VoxelData::kEpochShift));
  }
  IntegrationStats last_stats_;

  // Scratch reused across calls (keeps integration allocation-free in steady state).
  // packed key -> index into local_voxels_, by 4x4x4 block as in the map's table: a hash index of
  // the frame's blocks (a few thousand, under 40 % full: it stays in L2) and one 64-entry array
  // per block. Consecutive points and rows revisit the same few blocks, whose arrays stay in L1;
  // a per-voxel hash index of the whole frame (~200k slots) missed the cache on most lookups.
  struct LocalBlock {
    std::uint32_t voxel[64];
    std::uint64_t key;   // block key
    std::uint64_t mask;  // voxels of the block with a slot
  };
  mutable FlatKeyMap<std::uint32_t> local_block_index_{0.4};
  mutable std::vector<LocalBlock> local_blocks_;
  mutable std::uint64_t last_block_key_ = PackedVoxelKey::kEmpty;  // the block looked up last
  mutable std::uint32_t last_block_ = 0;
  // The local_voxels_ slot of a key of this frame (kNone when it has none yet), its block
  // created when missing; valid until the next call.
  std::uint32_t& localSlot(std::uint64_t packed) const;
  // (voxel, segment) -> its LocalVoxel and LocalContribution, direct-mapped: a run of points
  // mostly continues one that a row above started (a voxel spans several rows), and this small
  // table (48 KiB, in L2) finds it without the block, voxel and contribution-chain loads that
  // localSlot() and the chain walk take (the frame's local tables, a few MB, miss L2). Only a
  // shortcut: a miss takes the full path, so the aggregate is the same either way.
  struct RunCacheEntry {
    std::uint64_t key = PackedVoxelKey::kEmpty;
    std::uint32_t voxel = 0;
    std::uint32_t contrib = 0;
    std::uint16_t segment = 0;
  };
  static constexpr int kRunCacheBits = 11;
  static std::size_t runCacheIndex(std::uint64_t key, std::uint16_t seg) {
    return static_cast<std::size_t>(((key ^ (std::uint64_t{seg} << 21)) * 0x9E3779B97F4A7C15ULL) >>
                                    (64 - kRunCacheBits));
  }
  mutable std::vector<RunCacheEntry> run_cache_ =
      std::vector<RunCacheEntry>(std::size_t{1} << kRunCacheBits);
  mutable std::vector<LocalVoxel> local_voxels_;
  mutable std::vector<LocalContribution> local_contribs_;
  mutable std::vector<ClassWeight> scratch_weights_;
  mutable std::vector<std::uint32_t> local_dominant_;   // dominant thing segment per local voxel
  mutable std::vector<std::uint64_t> point_keys_;       // per point, integrate's fast path
  mutable std::vector<std::uint16_t> point_segments_;   // per point, integrate's fast path
  mutable std::vector<std::uint32_t> segment_weights_;  // per stored segment
  // A frame's stored points before encoding, and its encoding (then copied to the log).
  mutable std::vector<StoredPoint> frame_points_;
  mutable std::vector<std::uint8_t> frame_coords_;
  // frame_coords_ with room for n points' code, and log.runs emptied: where an encoding starts.
  std::uint8_t* frameCoordsFor(KeyframeLog& log, std::size_t n) const;
  // Encodes frame_points_[0, n) into frame_coords_ and log.runs; returns the bytes used.
  std::size_t encodeFramePoints(KeyframeLog& log, std::size_t n) const;
  // Copies the first `bytes` of frame_coords_ (n points) into the log's arena buffer.
  void storeFrameCoords(KeyframeLog& log, std::size_t n, std::size_t bytes) const;

  FlatKeyMap<std::uint32_t> observer_index_;  // block key -> index into observer_blocks_
  std::vector<BlockObservers> observer_blocks_;
  // The change feed (changedBlocks()); the epoch is never 0, a new block's stamp.
  std::vector<std::uint64_t> changed_blocks_;
  std::uint32_t change_epoch_ = 1;
  bool changed_reset_ = false;
  std::vector<std::uint32_t> slot_generation_;  // per observer slot
  std::vector<KeyframeId> slot_keyframe_;       // per observer slot (while in use)
  std::vector<std::uint32_t> free_slots_;
  // keyframesObserving's scratch: the query's (block, mask) pairs and a per-slot stamp.
  mutable std::vector<std::pair<std::uint64_t, std::uint64_t>> query_blocks_;
  mutable std::vector<std::uint32_t> query_stamp_;
  mutable std::uint32_t query_epoch_ = 0;
};

}  // namespace g2n
