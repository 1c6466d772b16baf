#pragma once
// Object-level evaluation of a scene graph against the simulator's ground truth (gt/objects.json):
// which objects count, matching, centroid error, precision, recall, per class.
//
// Protocol (docs/RESULTS.md "Evaluation protocol"):
//  - Evaluated ground truth: by default the large objects (GtObject::is_large: furniture and
//    outdoor landmarks, SayNav's landmark layer, the kind of object the paper surveyed); with
//    ObjectSelection::kAll also small things. Surfaces (floor, wall, road, grass, ...) never
//    count: they have no meaningful centroid.
//  - Of those, recall counts only objects in view of the trajectory: the centroid lies in the
//    camera frustum, within the sensor's range, for at least `min_views` true poses (occlusion is
//    not modelled, so this errs on the side of counting an object).
//  - Estimates: graph objects of the same kinds (large layer, resp. any non-surface object).
//  - Matching: class-compatible pairs (ClassCompatibility) whose centroids are at most `gate_m`
//    apart; the assignment (assignMinCost) maximises the number of pairs, then minimises the
//    summed distance. A second estimate of the same object (a duplicate) stays unmatched and
//    lowers precision.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/eval/class_compatibility.hpp"
#include "g2n/eval/error_stats.hpp"
#include "g2n/graph/scene_graph.hpp"
#include "g2n/io/sequence.hpp"

namespace g2n::eval {

enum class ObjectSelection { kLarge, kAll };
std::string_view toString(ObjectSelection s);  // "large" | "all"
std::optional<ObjectSelection> objectSelectionFromString(std::string_view s);

// True for ground-truth objects the selection evaluates.
bool isEvaluatedGtObject(const io::GtObject& o, ObjectSelection s, const LabelSpace& labels);
// True for graph objects the selection evaluates.
bool isEvaluatedEstimate(const ObjectNode& o, ObjectSelection s, const LabelSpace& labels);

struct VisibilityConfig {
  int min_views = 2;                  // true poses that must see the centroid
  std::optional<double> max_range_m;  // default: camera max depth (RGB-D) / LiDAR max range
  void validate() const;              // throws std::invalid_argument naming the field
};

// Instances of `gt.objects` whose centroid is in view (see above) from the true poses
// `gt.poses`; poses are of the rig's sensor frame (camera for RGB-D, LiDAR for LiDAR-camera).
std::set<std::uint64_t> objectsInView(const io::GroundTruth& gt, const SensorRig& rig,
                                      const VisibilityConfig& config = {});

struct ObjectMatch {
  std::uint64_t gt_instance = 0;
  ObjectId estimate = 0;
  double error_m = 0.0;     // |estimated centroid - true centroid|
  bool same_class = false;  // exact class (not just compatible)
};

struct ClassObjectStats {
  std::size_t gt = 0;                 // evaluated (in view) ground-truth objects of the class
  std::size_t gt_matched = 0;         // of those, matched
  std::size_t estimated = 0;          // graph objects labelled with the class
  std::size_t estimated_matched = 0;  // of those, matched
  ErrorStats error;                   // over matches whose ground truth has the class
};

struct ObjectMetrics {
  double gate_m = 0.0;
  std::size_t gt_objects = 0;        // evaluated ground truth in view (recall's denominator)
  std::size_t gt_out_of_view = 0;    // evaluated kinds, but never in view (not in recall)
  std::size_t estimated = 0;         // evaluated graph objects (precision's denominator)
  std::size_t matched = 0;           // matches (any ground truth of the evaluated kinds)
  std::size_t matched_in_view = 0;   // matches whose ground truth is in view
  double precision = 0.0;            // matched / estimated
  double recall = 0.0;               // matched_in_view / gt_objects
  double class_accuracy = 0.0;       // matches with the exact class / matches
  ErrorStats centroid_error;         // over all matches
  std::vector<ObjectMatch> matches;  // sorted by gt_instance
  std::map<std::string, ClassObjectStats> per_class;  // by class name

  std::optional<ObjectId> estimateOf(std::uint64_t gt_instance) const;
  std::optional<std::uint64_t> gtOf(ObjectId estimate) const;
};

struct ObjectMatchConfig {
  ObjectSelection selection = ObjectSelection::kLarge;
  double gate_m = 1.0;
  bool similar_classes = true;
  void validate() const;  // throws std::invalid_argument naming the field
};

// `in_view`: the instances recall counts (objectsInView); nullopt = every evaluated object.
ObjectMetrics evaluateObjects(const io::GroundTruth& gt, const SceneGraph& graph,
                              const ObjectMatchConfig& config,
                              const std::optional<std::set<std::uint64_t>>& in_view,
                              const LabelSpace& labels = LabelSpace::psg());

}  // namespace g2n::eval
