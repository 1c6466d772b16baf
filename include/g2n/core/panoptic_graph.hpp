#pragma once
// A 2D panoptic scene graph for one image (PSG conventions, see DESIGN.md §3).

#include <cstdint>
#include <optional>
#include <vector>

#include "g2n/core/image.hpp"
#include "g2n/core/label_space.hpp"

namespace g2n {

using SegmentId = std::uint32_t;  // id in the panoptic image; 0 = void
inline constexpr SegmentId kVoidSegment = 0;

struct Segment {
  SegmentId id = kVoidSegment;
  ClassId class_id = kNoClass;
  float score = 1.0f;
  bool is_thing = true;
};

struct Relation2D {
  std::size_t subject = 0;  // index into PanopticGraph2D::segments
  std::size_t object = 0;
  PredicateId predicate = 0;
  float score = 1.0f;
};

struct PanopticGraph2D {
  SegmentIdImage segment_ids;
  std::vector<Segment> segments;
  std::vector<Relation2D> relations;

  // Index into `segments` of the segment with this id.
  std::optional<std::size_t> segmentIndex(SegmentId id) const;

  // Throws std::invalid_argument naming the offending field: duplicate or void segment ids,
  // unknown classes, scores outside [0,1] or NaN, relation indices out of range, unknown
  // predicates, subject == object. When `check_pixels` is set, also every non-zero pixel id
  // must name a listed segment.
  void validate(const LabelSpace& labels, bool check_pixels = true) const;
};

}  // namespace g2n
