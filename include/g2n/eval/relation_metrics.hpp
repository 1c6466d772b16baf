#pragma once
// Relation-level evaluation (the paper's Table II and beyond).
//
//  - Evaluated ground truth: relations of gt/relations.json whose subject and object are both
//    evaluated, in-view objects (see object_metrics.hpp).
//  - Accuracy (the paper's "successful rate in labeling correct relations"): a true relation
//    (s, p, o) is labelled correctly when s and o are matched to graph objects a and b and the
//    graph's label for the pair — its highest-confidence relation between a and b, in either
//    direction — is p with the right direction. Where the ground truth holds k relations for one
//    pair, the graph's k most confident relations of the pair are its labels. An unmatched end
//    counts as wrong. "beside" is symmetric: either direction is right; every other predicate
//    is directed, so a swapped subject/object is wrong.
//  - Recall: the true relation appears among the graph's relations of the pair (any confidence).
//  - Precision: over reported relations whose two ends are evaluated graph objects; one is right
//    when both ends are matched and the ground truth holds it (direction as above); an end that
//    matches nothing (a false object) makes it wrong. Relations touching objects outside the
//    evaluated kinds (floor, wall, ...) are not judged and are counted as `reported_unjudged`.

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "g2n/eval/object_metrics.hpp"

namespace g2n::eval {

// Predicates whose subject and object may be swapped ("beside").
bool isSymmetricPredicate(const std::string& predicate_name);

struct RelationOutcome {
  io::GtRelation gt;
  std::optional<ObjectId> subject;  // matched graph objects
  std::optional<ObjectId> object;
  std::optional<std::string> label;  // graph's top label for the pair, "on" or "on (reversed)"
  bool correct = false;              // counts for accuracy
  bool found = false;                // counts for recall
};

struct PredicateRelationStats {
  std::size_t gt = 0;                // evaluated true relations with this predicate
  std::size_t correct = 0;           // labelled correctly
  std::size_t reported = 0;          // judged reported relations with this predicate
  std::size_t reported_correct = 0;  // of those, right
};

struct RelationMetrics {
  std::size_t gt_relations = 0;      // evaluated true relations
  std::size_t gt_pairs_matched = 0;  // both ends matched
  std::size_t correct = 0;
  std::size_t found = 0;
  double accuracy = 0.0;     // correct / gt_relations
  double recall = 0.0;       // found / gt_relations
  std::size_t reported = 0;  // all relations of the graph
  std::size_t reported_judged = 0;
  std::size_t reported_correct = 0;
  std::size_t reported_unjudged = 0;
  double precision = 0.0;  // reported_correct / reported_judged
  std::map<std::string, PredicateRelationStats> per_predicate;
  std::vector<RelationOutcome> outcomes;  // one per evaluated true relation, in gt order
};

// `evaluated_gt`: instances of evaluated, in-view ground-truth objects (relations need both ends
// in it); `objects`: the object matching of the same graph.
RelationMetrics evaluateRelations(const io::GroundTruth& gt, const SceneGraph& graph,
                                  const ObjectMetrics& objects,
                                  const std::set<std::uint64_t>& evaluated_gt,
                                  const std::set<ObjectId>& evaluated_estimates);

}  // namespace g2n::eval
