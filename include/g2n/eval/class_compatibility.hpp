#pragma once
// Which estimated classes may be matched to a ground-truth object of a given class. An object of
// the same class always is; with the similar-class table also the pairs a panoptic network
// confuses (and the 2D emulator confuses on purpose): chair/couch, dining table/table,
// tv/laptop, tree/potted plant (PSG has no "bush"), car/truck, shelf/cabinet. Matching across a
// similar pair counts for localisation (centroid error, recall); the share of matches with the
// exact class is reported separately as class accuracy.

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "g2n/core/label_space.hpp"

namespace g2n::eval {

class ClassCompatibility {
 public:
  // Same class only.
  static ClassCompatibility strict();
  // Same class or a pair of defaultSimilarPairs() (pairs naming classes the label space lacks are
  // skipped).
  static ClassCompatibility withSimilarClasses(const LabelSpace& labels);
  static const std::vector<std::pair<std::string, std::string>>& defaultSimilarPairs();

  void addPair(ClassId a, ClassId b);  // symmetric
  bool compatible(ClassId gt_class, ClassId estimated_class) const;
  const std::set<std::pair<ClassId, ClassId>>& pairs() const { return pairs_; }

 private:
  std::set<std::pair<ClassId, ClassId>> pairs_;  // (min, max)
};

}  // namespace g2n::eval
