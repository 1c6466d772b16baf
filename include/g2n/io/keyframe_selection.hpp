#pragma once
// Keyframe selection for dense streams (TUM RGB-D at 30 Hz, Redwood, Replica): keep a frame when
// the sensor has moved or turned enough since the last kept one.

#include <cstddef>
#include <vector>

#include "g2n/core/transform.hpp"

namespace g2n::io {

struct KeyframeSelectionConfig {
  bool enabled = true;
  double min_translation_m = 0.10;  // keep when moved at least this far ...
  double min_rotation_deg = 10.0;   // ... or turned at least this much
  // Keep at least every n-th frame even without motion (0 = no limit), so a robot standing still
  // still refreshes its view now and then.
  std::size_t max_gap_frames = 0;

  void validate() const;  // throws std::invalid_argument naming the field
};

// Indices (into `T_world_sensor`) of the frames to keep. The first frame is always kept.
// With `enabled == false` every index is returned.
std::vector<std::size_t> selectKeyframes(const std::vector<Isometry3>& T_world_sensor,
                                         const KeyframeSelectionConfig& config);

}  // namespace g2n::io
