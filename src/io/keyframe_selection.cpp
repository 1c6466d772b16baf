#include "g2n/io/keyframe_selection.hpp"

#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>

namespace g2n::io {

void KeyframeSelectionConfig::validate() const {
  if (!(min_translation_m >= 0.0) || !std::isfinite(min_translation_m)) {
    throw std::invalid_argument("keyframe_selection.min_translation_m must be finite and >= 0");
  }
  if (!(min_rotation_deg >= 0.0) || !(min_rotation_deg <= 180.0)) {
    throw std::invalid_argument("keyframe_selection.min_rotation_deg must be in [0, 180]");
  }
}

std::vector<std::size_t> selectKeyframes(const std::vector<Isometry3>& T_world_sensor,
                                         const KeyframeSelectionConfig& config) {
  config.validate();
  if (T_world_sensor.empty()) return {};
  if (!config.enabled) {
    std::vector<std::size_t> all(T_world_sensor.size());
    std::iota(all.begin(), all.end(), std::size_t{0});
    return all;
  }
  const double min_rot_rad = config.min_rotation_deg * std::numbers::pi / 180.0;
  std::vector<std::size_t> kept(1, 0);
  kept.reserve(T_world_sensor.size());
  for (std::size_t i = 1; i < T_world_sensor.size(); ++i) {
    const Isometry3& last = T_world_sensor[kept.back()];
    const Isometry3& cur = T_world_sensor[i];
    const bool moved = translationDistance(last, cur) >= config.min_translation_m;
    const bool turned = rotationAngle(last, cur) >= min_rot_rad;
    const bool stale = config.max_gap_frames > 0 && i - kept.back() >= config.max_gap_frames;
    if (moved || turned || stale) kept.push_back(i);
  }
  return kept;
}

}  // namespace g2n::io
