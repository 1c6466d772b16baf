#pragma once
// The paper's baselines, from the same run (observations.jsonl):
//
//  - Single image (Table I): the centroid of an object as one keyframe sees it — the mean of the
//    labeled 3D points of one 2D segment. A segment stands for the true object that its
//    associated 3D object is matched to (the pipeline's association gives identity; the
//    geometry is the segment's own); its 2D class (class_id_2d, before the label check) must be
//    compatible with the true object's.
//    Where several segments of one keyframe point at one object (fragments), the one with the
//    most points is that keyframe's view. Per true object, the error is the mean over the
//    keyframes that observed it; the baseline is the mean (and median) over objects.
//  - 2D graph (Table II): for a true relation (s, p, o), each keyframe in which both objects
//    appear — both are visible (gt/frames.jsonl) with at least `appear_min_pixels` true pixels
//    (EvalConfig: 1024 = 32², COCO's bound between small and medium objects at PSG's ~640×480;
//    the PSG emulator's calibration statistic uses the same rule, sim::kAppearMinPixels; a
//    frames.jsonl without "pixels" falls back to "visible") — is judged on that
//    keyframe's own 2D graph (psg/NNNNNN.json, segments identified with true objects by the
//    simulator): its highest-scoring relation between a segment of s and a segment of o (either
//    direction) must carry p in the right direction (rules as in relation_metrics.hpp). No such
//    relation — either object missed, or the pair left unrelated — is wrong. Per relation,
//    accuracy is the share of those keyframes that are right — the expected accuracy of one 2D
//    graph; the baseline is the mean over relations that appear together in at least one
//    keyframe. It does not depend on the 3D pipeline (identity comes from the simulator).

#include <map>
#include <vector>

#include "g2n/eval/keyframe_relations_2d.hpp"
#include "g2n/eval/observations.hpp"
#include "g2n/eval/relation_metrics.hpp"

namespace g2n::eval {

struct SingleImageBaseline {
  std::size_t objects = 0;                           // true objects seen by at least one keyframe
  std::size_t views = 0;                             // (object, keyframe) views used
  std::size_t segments_unassociated = 0;             // segments without a 3D object
  std::size_t segments_incompatible = 0;             // associated, but of an incompatible class
  ErrorStats centroid_error;                         // over objects (per-object mean over views)
  std::map<std::uint64_t, double> per_object_error;  // true instance -> mean error over views
  std::map<std::string, ErrorStats> per_class;       // by true class name
};

// How one true relation fared over the keyframes in which both its objects appear.
struct RelationJudgements2D {
  std::size_t keyframes = 0;        // keyframes in which both objects appear
  std::size_t right = 0;            // top 2D relation on the pair is the true one
  std::size_t without_label = 0;    // an object missed, or the pair left unrelated
  std::size_t wrong_predicate = 0;  // labelled, but with another predicate
  std::size_t wrong_direction = 0;  // the true predicate, subject and object swapped
};

struct SingleFrameRelationBaseline {
  std::size_t gt_relations = 0;  // evaluated true relations
  std::size_t coobserved = 0;    // of those, with >= 1 keyframe showing both objects
  std::size_t keyframe_judgements = 0;
  std::size_t keyframes_without_label = 0;  // judgements with no 2D relation on the pair
  int appear_min_pixels = 1;                // the "appear" threshold applied
  // Keyframes judged on "visible" alone because frames.jsonl had no "pixels" for them.
  std::size_t keyframes_without_pixels = 0;
  double accuracy = 0.0;  // mean over co-observed relations of per-relation accuracy
  std::map<std::size_t, double> per_relation_accuracy;       // index into RelationMetrics::outcomes
  std::map<std::size_t, RelationJudgements2D> per_relation;  // same keys: the counts behind it
  std::map<std::string, double> per_predicate_accuracy;      // mean over co-observed relations
};

SingleImageBaseline singleImageBaseline(const std::vector<KeyframeObservations>& observations,
                                        const io::GroundTruth& gt, const ObjectMetrics& objects,
                                        const ClassCompatibility& compatibility);

// `relations`: the graph's evaluation (its outcomes are the evaluated true relations).
// `appear_min_pixels`: both objects need at least this many true pixels in a keyframe for it to
// count (where the keyframe lists pixels).
SingleFrameRelationBaseline singleFrameRelationBaseline(
    const std::vector<KeyframeRelations2D>& keyframes, const RelationMetrics& relations,
    int appear_min_pixels = 1);

}  // namespace g2n::eval
