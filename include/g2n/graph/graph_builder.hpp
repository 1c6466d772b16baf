#pragma once
// GraphBuilder (DESIGN §1): per keyframe, 2D segments → 3D objects, the label check against the
// fused objects, relation evidence per (subject object, predicate, object object), 3D geometric
// relations and their fusion with the 2D votes, and the region hierarchy. Owns the SceneGraph.
//
// Association: each segment keeps a deterministic subsample of its labeled points (sensor frame).
// At its keyframe's pose every sample votes for the object holding its voxel; the segment goes to
// the majority object when it has at least min_overlap_points votes and min_overlap_fraction of the
// samples, else it stays unassociated (counted).
//
// Label check (temporal consistency): when the associated object's fused class is confident
// (confidence >= label_check_min_confidence and >= label_check_min_observations keyframes) and
// differs from the segment's 2D class, the segment takes the object's class; relations that use
// the segment then count for the corrected object (they are keyed by objects).
//
// Evidence: per keyframe the set of visible objects (those with an associated segment) and the
// voted triplets (max score per triplet and keyframe). Support = keyframes voting a triplet,
// co-visibility = keyframes where both objects were visible, confidence = support / co-visibility.
// Evidence is keyed by keyframe, so it follows the objects: when objects are removed (merged),
// shrink (split) or keyframes move (loop closure), the keyframes concerned are re-associated and
// their evidence re-added. finalize() re-derives everything against the final objects and poses,
// so the final graph depends only on the final map (loop-closure equivalence).
//
// Relation source (`relations`):
//   2d     top voted predicate per ordered pair (support >= min_support, confidence >=
//          min_confidence).
//   3d     geometry only (GeometricRelations), top predicate per ordered pair by priority
//          in > on > over > in front of > beside.
//   fused  2D votes that geometry does not rule out ("no on without contact"); near-ties
//          (confidence within tie_margin) go to the predicate geometry confirms; confirmed ones get
//          source "fused" and confidence 1-(1-c2d)(1-cgeo); pairs with no surviving vote get the
//          geometric predicates listed in geometry_only_predicates (source "3d").
// Small-object evidence (small_object_evidence, off by default): a 2D relation whose subject is a
// segment of a small thing class (not a large class) and whose object segment is associated with
// an object is kept as (object, small class, predicate) votes, keyed by keyframe like the relation
// votes, so it follows merges, splits and loop closures the same way. It does not need the small
// segment to have a 3D object of its own: a cup of 1–3 voxels stays below the extractor's
// min_voxels (or its samples fall on the table it stands on), yet "cup on table" is what SayNav's
// per-object lines say. Large nodes list their (class, predicate) pairs with at least
// small_evidence_min_support keyframes in ObjectNode::small_objects.
// no_fusion (the single-keyframe baseline): no label check, and each pair's relation comes from
// the latest keyframe in which both objects were visible (confidence = that keyframe's score).

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "g2n/core/panoptic_graph.hpp"
#include "g2n/graph/amodal_centroid.hpp"
#include "g2n/graph/class_sizes.hpp"
#include "g2n/graph/footprint_grid.hpp"
#include "g2n/graph/geometric_relations.hpp"
#include "g2n/graph/object_box.hpp"
#include "g2n/graph/regions.hpp"
#include "g2n/graph/scene_graph.hpp"
#include "g2n/mapping/label_projector.hpp"

namespace g2n {

// What the builder needs from the mapping side: the current objects and which object holds a
// world point. Adapted from ObjectExtractor + SemanticVoxelMap in the pipeline; tests fake it.
class ObjectIndex {
 public:
  virtual ~ObjectIndex() = default;
  virtual const std::map<ObjectId, Object3D>& objects() const = 0;
  virtual std::optional<ObjectId> objectAt(const Vec3& p_W) const = 0;

  // Optional change tracking, so the builder can keep a keyframe's association votes while none
  // of its samples' voxels changed object (a long run re-associates the same keyframes over and
  // over; looking every sample up again grew with the run). An index that tracks returns the
  // changes of its last step from voxelChanges() and implements the two lookups below so that
  // objectAt(p) == (voxelAt(p) ? objectOfVoxel(*voxelAt(p)) : nullopt), where nullopt from
  // voxelAt() means the point can never hold an object. One that does not (the default) is
  // asked objectAt() for every sample of every association.
  struct VoxelChanges {
    std::uint64_t serial = 0;  // steps so far; each step replaces `voxels`
    bool all = false;          // the last step may have changed any voxel's object
    const std::vector<std::uint64_t>* voxels = nullptr;  // voxels whose object the step changed
  };
  virtual std::optional<VoxelChanges> voxelChanges() const { return std::nullopt; }
  virtual std::optional<std::uint64_t> voxelAt(const Vec3& /*p_W*/) const { return std::nullopt; }
  virtual std::optional<ObjectId> objectOfVoxel(std::uint64_t /*voxel*/) const {
    return std::nullopt;
  }
};

struct GraphBuilderConfig {
  RelationSource relations = RelationSource::kFused;
  bool no_fusion = false;
  // association
  std::size_t max_samples_per_segment = 64;
  std::size_t min_overlap_points = 3;
  double min_overlap_fraction = 0.3;
  // label check
  bool label_check = true;
  double label_check_min_confidence = 0.6;
  std::uint32_t label_check_min_observations = 3;
  // 2D relation votes
  std::uint32_t min_support = 1;
  double min_confidence = 0.2;
  double tie_margin = 0.1;
  std::vector<std::string> geometry_only_predicates{"on", "in"};
  GeometricRelationConfig geometry;
  // An object's front (for "in front of") is the mean direction from it to the cameras that saw
  // it, known only when those directions agree: the length of the mean unit vector must reach
  // this (about 0.64 for views spread evenly over a half circle, 0 all around). An object in the
  // middle of a room, seen from every side, has no front, so geometry neither asserts nor vetoes
  // "in front of" for it.
  double front_min_concentration = 0.5;
  // objects in the graph
  std::uint32_t min_observations = 1;
  // Views: keyframes in which a 2D segment was associated with the object (its majority object).
  // An object enters the graph only with at least this many. Voxel clusters that no segment picks
  // (mask bleed onto the floor or a wall behind the object, stray pieces beside the object's main
  // cluster) and one-frame false detections stay out; their voxels remain in the map, so a piece
  // that later becomes a segment's majority object enters then.
  std::uint32_t min_views = 2;
  // Node centroid: the centre of the object's box (true) or the observation-weighted mean of its
  // voxels (false). Voxels cover only the observed surface, so their mean leans towards the side
  // the camera saw; the box centre is the better estimate of the object's (volume) centroid.
  bool centroid_from_aabb = true;
  // Share of an object's voxels left out at each end of each axis for its box (node aabb, the
  // centroid above, size, geometric relations): see graph/object_box.hpp. 0 = the voxel hull.
  double box_trim_fraction = 0.04;
  double large_min_extent_m = 1.0;  // things at least this large (x or y) are large whatever class
  RegionConfig regions;
  // Amodal centroids (graph/amodal_centroid.hpp): the node centroid of an object seen from one
  // side is completed with its class's typical size (config/graph/class_sizes.yaml), moving it
  // away from the sensors by the depth its surface does not cover. The node box stays the observed
  // box. Off by default: indoor objects are seen from several sides and most indoor classes have
  // no prior (Table I indoors does not use it); for LiDAR outdoors see docs/amodal_centroids.md.
  bool amodal_centroids = false;
  AmodalCentroidConfig amodal;
  // Class-size priors for amodal_centroids; null = ClassSizeTable::defaults(). Class names must be
  // in the label space (checked at construction).
  std::shared_ptr<const ClassSizeTable> class_sizes;
  // Small-object evidence on large objects (see above); off: the graph is as without it.
  bool small_object_evidence = false;
  std::uint32_t small_evidence_min_support = 2;  // keyframes; >= 1

  void validate() const;  // throws std::invalid_argument naming the field
};

// One 2D segment of one keyframe, as the builder keeps it.
struct SegmentRecord {
  SegmentId segment = kVoidSegment;
  ClassId class_2d = kNoClass;  // the 2D graph's class
  ClassId class_id = kNoClass;  // after the label check
  float score = 0.0f;
  bool is_thing = true;
  std::uint32_t points = 0;        // labeled points of the segment
  Vec3 centroid_S = Vec3::Zero();  // mean of those points, sensor frame
  std::vector<Vec3f> samples_S;    // deterministic subsample used for association
  std::optional<ObjectId> object;
  bool corrected = false;
};

struct KeyframeRecord {
  KeyframeId id = 0;
  double stamp = 0.0;
  Isometry3 T_world_sensor = Isometry3::Identity();
  std::vector<SegmentRecord> segments;  // order of the 2D graph's segments
  std::vector<Relation2D> relations;    // indices into segments
  std::vector<ObjectId> visible;        // associated objects, ascending, unique
};

struct GraphBuilderStats {
  std::size_t keyframes = 0;
  std::size_t segments = 0;
  std::size_t segments_associated = 0;
  std::size_t segments_unassociated = 0;
  std::size_t labels_corrected = 0;
  std::size_t relations_2d = 0;            // 2D relations seen
  std::size_t relations_2d_used = 0;       // whose both segments were associated (distinct objects)
  std::size_t reassociated_keyframes = 0;  // keyframe re-associations after object/pose changes
  // Associations whose votes came from the keyframe's vote cache (none of its samples' voxels
  // had changed object). Diagnostics only: not exported, since it depends on the index kind.
  std::size_t associations_from_cache = 0;
};

class GraphBuilder {
 public:
  GraphBuilder(const GraphBuilderConfig& config, const LabelSpace& labels);

  // Builds the record of one keyframe from its labeled points and 2D graph (sensor frame).
  // Throws std::invalid_argument when the cloud names a segment the graph does not list or the
  // graph's relations are out of range.
  KeyframeRecord makeRecord(KeyframeId id, double stamp, const Isometry3& T_world_sensor,
                            const LabeledCloud& cloud, const PanopticGraph2D& psg) const;

  // Adds a keyframe (after the map and objects were updated with it). `changes` are the object
  // ids the extractor reported for this step (added / updated / removed).
  void addKeyframe(KeyframeRecord record, const ObjectIndex& index,
                   const std::vector<ObjectId>& added, const std::vector<ObjectId>& updated,
                   const std::vector<ObjectId>& removed);
  // Moves keyframes (loop closure) after the map and objects were updated.
  void applyPoseUpdates(const std::map<KeyframeId, Isometry3>& T_world_sensor_new,
                        const ObjectIndex& index, const std::vector<ObjectId>& added,
                        const std::vector<ObjectId>& updated, const std::vector<ObjectId>& removed);
  // Re-derives associations, evidence, nodes and relations from scratch.
  void finalize(const ObjectIndex& index);
  // Recomputes regions from the fused voxels (in key order) and assigns objects to them.
  void updateRegions(const std::vector<RegionVoxel>& voxels, double voxel_size);
  // The same from the voxels' cells (RegionSegmenter::rasterize or a RegionGrid), which must be
  // cells of regionSegmenter().
  void updateRegions(const RegionCellGrid& cells);
  const RegionSegmenter& regionSegmenter() const { return regions_; }

  const SceneGraph& graph() const { return graph_; }
  SceneGraph& graph() { return graph_; }
  const std::map<KeyframeId, KeyframeRecord>& keyframes() const { return records_; }
  const GraphBuilderStats& stats() const { return stats_; }
  const GraphBuilderConfig& config() const { return config_; }
  const LabelSpace& labels() const { return labels_; }

  // Evidence lookups (tests, diagnostics).
  std::uint32_t covisibility(ObjectId a, ObjectId b) const;
  // Keyframes in which a segment was associated with the object.
  std::uint32_t viewCount(ObjectId id) const { return views(id); }
  // Tests: every object's views list its keyframes ascending with the camera (x, y) of their
  // records now, and every cached front equals the front recomputed from the records (by the
  // records_ lookups the cache replaces) at the centroid it was cached for.
  bool viewsConsistent() const;
  std::uint32_t support(ObjectId subject, PredicateId p, ObjectId object) const;
  // Tests: false makes the builder take the long way wherever it has a shortcut that must not
  // change any result (the kept score sums, the skipped geometry of vote-less disjoint pairs,
  // the per-axis partner bound), so a test can compare the two.
  void setShortcutsForTest(bool on) { shortcuts_ = on; }
  // Keyframes whose 2D graph put a segment of `small_class` in relation `p` to the object
  // (small_object_evidence; 0 when off).
  std::uint32_t smallObjectSupport(ObjectId object, ClassId small_class, PredicateId p) const;

 private:
  struct Triplet {
    ObjectId subject, object;
    PredicateId predicate;
    // clang-tidy 14 takes the 0 it synthesises for a defaulted <=> for a null pointer.
    // NOLINTNEXTLINE(modernize-use-nullptr)
    friend auto operator<=>(const Triplet&, const Triplet&) = default;
  };
  struct SmallKey {
    ObjectId object;
    ClassId small_class;
    PredicateId predicate;
    // NOLINTNEXTLINE(modernize-use-nullptr)
    friend auto operator<=>(const SmallKey&, const SmallKey&) = default;
  };
  // The keyframes that viewed an object, ascending, with each one's camera position (x, y) at
  // the pose it was contributed with: frontOf() reads them in place, without a records_ lookup
  // per view, and its answer is kept until the views or the object's centroid change (views grow
  // with the run; a refresh needs the front of every partner of every dirty object).
  struct ObjectViews {
    std::vector<KeyframeId> keyframes;
    std::vector<Vec2> camera_xy;  // parallel to keyframes
    // frontOf() cache: valid while front_known and the centroid's (x, y) equals front_at.
    mutable bool front_known = false;
    mutable Vec2 front_at = Vec2::Zero();
    mutable std::optional<Vec2> front;
    bool insert(KeyframeId k, const Vec2& camera);  // false: already listed
    bool erase(KeyframeId k);                       // false: not listed
  };

  // Per segment: (object, samples in it), objects in no particular order (association takes the
  // largest count, ties to the lower id).
  using SegmentVotes = std::vector<std::pair<ObjectId, std::size_t>>;
  // What association counted for a keyframe, kept while it stays true (tracking indexes only).
  // Each voxel's samples are kept per segment with the object the voxel had when counted, so a
  // logged change of a few voxels moves their samples' votes instead of counting every sample
  // again (a shrinking object sends all its viewing keyframes back to association).
  struct VoteCache {
    Isometry3 T_world_sensor = Isometry3::Identity();  // the pose the voxels were taken at
    std::vector<std::uint64_t> voxels;                 // its samples' voxels, ascending, listed in
                                                       // voxel_keyframes_
    std::vector<ObjectId> owner;           // per voxel: its object when counted (kNoOwner: none)
    std::vector<std::uint32_t> seg_start;  // per voxel: its range in seg_samples (CSR)
    std::vector<std::pair<std::uint32_t, std::uint32_t>> seg_samples;  // (segment, samples)
    std::vector<SegmentVotes> votes;                                   // per segment
    std::vector<std::uint64_t> pending;  // logged changes of its voxels since counted
    bool registered = false;             // voxels are listed in voxel_keyframes_
    bool valid = false;                  // no voxel of `voxels` changed object since counted
    bool recount = true;                 // a change may have been missed: count every sample again
  };
  static constexpr ObjectId kNoOwner = ~ObjectId{0};
  void countVotes(const KeyframeRecord& r, const ObjectIndex& index, VoteCache& c, bool moved);

  void associate(KeyframeRecord& r, const ObjectIndex& index);
  // The votes of r's segments: from the cache when still valid, else counted (and cached).
  const std::vector<SegmentVotes>& votesOf(const KeyframeRecord& r, const ObjectIndex& index);
  // Takes the index's last step of voxel changes: invalidates the caches of the keyframes with a
  // sample in a changed voxel (all of them when a step was missed or changed everything).
  void syncVoxelChanges(const ObjectIndex& index);
  void invalidateAllVotes();
  void contribute(const KeyframeRecord& r, int sign);
  // Objects whose visibility changed (visible before or after) go into `touched`.
  void reassociate(const std::set<KeyframeId>& ids, const ObjectIndex& index,
                   std::set<ObjectId>* touched = nullptr);
  std::uint32_t views(ObjectId id) const;
  std::set<KeyframeId> keyframesOf(const std::vector<ObjectId>& objects) const;
  void noteObjectChanges(const ObjectIndex& index, const std::vector<ObjectId>& added,
                         const std::vector<ObjectId>& updated, const std::vector<ObjectId>& removed,
                         std::set<KeyframeId>& redo);
  void refreshGraph(const ObjectIndex& index, const std::set<ObjectId>& dirty, bool all);
  ObjectNode makeNode(const Object3D& o) const;
  std::vector<RelationEdge> pairRelations(const Object3D& s, const Object3D& o) const;
  // The small-object votes of one keyframe (small_object_evidence), added (+1) or taken out (-1).
  void contributeSmallObjects(const KeyframeRecord& r, int sign);
  std::vector<SmallObjectEvidence> smallObjectsOf(ObjectId id) const;
  // Cached in the object's ObjectViews (see there).
  std::optional<Vec2> frontOf(const Object3D& o) const;
  // The front seen from cameras at these (x, y) positions, of an object centred at centroid_xy.
  std::optional<Vec2> computeFront(const std::vector<Vec2>& cameras_xy,
                                   const Vec2& centroid_xy) const;
  // trimmedBox(o), cached per object until its voxels change.
  const Aabb& boxOf(const Object3D& o) const;
  // The amodal estimate for the object (amodal_centroids), from the keyframes that viewed it.
  AmodalCentroid amodalCentroidOf(const Object3D& o, const Vec3& base_centroid_W) const;

  bool shortcuts_ = true;  // see setShortcutsForTest()
  GraphBuilderConfig config_;
  const LabelSpace& labels_;
  GeometricRelations geometry_;
  RegionSegmenter regions_;
  std::set<PredicateId> geometry_only_;
  std::vector<PredicateId> geometric_priority_;
  std::map<ClassId, ClassSizePrior> size_priors_;  // amodal_centroids

  std::map<KeyframeId, KeyframeRecord> records_;
  // A triplet's votes (score per keyframe) and their sum in keyframe order, which pairRelations()
  // needs for every pair it refreshes: summing all keyframes again grew with the run. The sum is
  // kept while votes are only appended (a new keyframe has the largest id, so adding its score
  // last is the same fold); any other change drops it until the next read sums again.
  struct TripletVotes {
    std::map<KeyframeId, float> scores;
    mutable double score_sum = 0.0;
    mutable bool sum_known = true;  // score_sum is the fold of `scores` (true for none)
    void set(KeyframeId k, float score);
    void erase(KeyframeId k);
    double sum(bool kept = true) const;  // kept = false: fold again, whatever is kept
  };
  std::map<Triplet, TripletVotes> votes_;
  std::map<std::pair<ObjectId, ObjectId>, std::set<KeyframeId>> covis_;  // a < b
  std::map<SmallKey, std::map<KeyframeId, float>> small_votes_;          // small_object_evidence
  std::map<ObjectId, std::set<ObjectId>> partners_;  // co-visible objects, both directions
  std::map<ObjectId, ObjectViews> views_;
  std::map<ObjectId, std::size_t> last_voxel_count_;
  std::map<std::pair<ObjectId, ObjectId>, std::vector<RelationEdge>> pair_relations_;
  struct CachedBox {
    std::size_t voxels = 0;
    Aabb hull;
    Vec3 centroid = Vec3::Zero();
    Aabb box;
  };
  mutable std::map<ObjectId, CachedBox> boxes_;
  // The index's objects by footprint, for refreshGraph()'s near-enough scan (kept up to date
  // from the dirty ids of each refresh; footprints_index_ is the index it follows, nullptr: stale).
  FootprintGrid footprints_;
  const ObjectIndex* footprints_index_ = nullptr;
  std::vector<ObjectId> scratch_partners_, scratch_candidates_;
  // fused: the geometry-only predicates all need footprint overlap (on, in), so a pair without
  // a 2D vote and with disjoint footprints has no relation, and geometry need not be evaluated.
  bool geometry_only_needs_overlap_ = false;
  // Vote caches (see VoteCache); used only with an index that tracks voxel changes.
  bool tracking_ = false;
  std::optional<std::uint64_t> seen_serial_;
  std::unordered_map<KeyframeId, VoteCache> vote_cache_;
  std::unordered_map<std::uint64_t, std::vector<KeyframeId>> voxel_keyframes_;
  std::vector<SegmentVotes> scratch_votes_;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> scratch_hits_;  // (voxel, segment)
  RegionSegmentation last_regions_;
  bool have_regions_ = false;
  SceneGraph graph_;
  GraphBuilderStats stats_;
};

}  // namespace g2n
