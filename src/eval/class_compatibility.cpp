#include "g2n/eval/class_compatibility.hpp"

#include <algorithm>

namespace g2n::eval {

ClassCompatibility ClassCompatibility::strict() { return {}; }

const std::vector<std::pair<std::string, std::string>>& ClassCompatibility::defaultSimilarPairs() {
  // What a panoptic network mixes up among landmark classes (and what the 2D emulator's
  // psgformer profile confuses); PSG has no "desk" or "bush".
  static const std::vector<std::pair<std::string, std::string>> pairs = {
      {"chair", "couch"}, {"dining table", "table-merged"},
      {"tv", "laptop"},   {"tree-merged", "potted plant"},
      {"car", "truck"},   {"shelf", "cabinet-merged"}};
  return pairs;
}

ClassCompatibility ClassCompatibility::withSimilarClasses(const LabelSpace& labels) {
  ClassCompatibility c;
  for (const auto& [a, b] : defaultSimilarPairs()) {
    const auto ia = labels.classId(a);
    const auto ib = labels.classId(b);
    if (ia && ib) c.addPair(*ia, *ib);
  }
  return c;
}

void ClassCompatibility::addPair(ClassId a, ClassId b) {
  if (a == b) return;
  pairs_.insert({std::min(a, b), std::max(a, b)});
}

bool ClassCompatibility::compatible(ClassId gt_class, ClassId estimated_class) const {
  if (gt_class == estimated_class) return true;
  return pairs_.count({std::min(gt_class, estimated_class), std::max(gt_class, estimated_class)}) >
         0;
}

}  // namespace g2n::eval
