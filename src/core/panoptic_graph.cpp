#include "g2n/core/panoptic_graph.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_set>

namespace g2n {

std::optional<std::size_t> PanopticGraph2D::segmentIndex(SegmentId id) const {
  for (std::size_t i = 0; i < segments.size(); ++i) {
    if (segments[i].id == id) return i;
  }
  return std::nullopt;
}

namespace {
bool validScore(float s) { return std::isfinite(s) && s >= 0.0f && s <= 1.0f; }
}  // namespace

void PanopticGraph2D::validate(const LabelSpace& labels, bool check_pixels) const {
  std::unordered_set<SegmentId> ids;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    const std::string where = "segments_info[" + std::to_string(i) + "]";
    if (s.id == kVoidSegment) throw std::invalid_argument(where + ".id: 0 is the void id");
    if (!ids.insert(s.id).second) {
      throw std::invalid_argument(where + ".id: duplicate segment id " + std::to_string(s.id));
    }
    if (!labels.validClass(s.class_id)) {
      throw std::invalid_argument(where + ".category_id: unknown class " +
                                  std::to_string(s.class_id));
    }
    if (!validScore(s.score)) throw std::invalid_argument(where + ".score: must be in [0, 1]");
  }
  for (std::size_t i = 0; i < relations.size(); ++i) {
    const Relation2D& r = relations[i];
    const std::string where = "relations[" + std::to_string(i) + "]";
    if (r.subject >= segments.size() || r.object >= segments.size()) {
      throw std::invalid_argument(where + ": segment index out of range (have " +
                                  std::to_string(segments.size()) + " segments)");
    }
    if (r.subject == r.object) throw std::invalid_argument(where + ": subject equals object");
    if (!labels.validPredicate(r.predicate)) {
      throw std::invalid_argument(where + ": unknown predicate " + std::to_string(r.predicate));
    }
    if (!validScore(r.score)) throw std::invalid_argument(where + ".score: must be in [0, 1]");
  }
  if (check_pixels) {
    for (const SegmentId id : segment_ids.pixels()) {
      if (id != kVoidSegment && !ids.count(id)) {
        throw std::invalid_argument("panoptic image: pixel id " + std::to_string(id) +
                                    " is not listed in segments_info");
      }
    }
  }
}

}  // namespace g2n
