#pragma once
// SLAM emulation on top of true keyframe poses: odometry drift as a random walk in translation
// and yaw (per metre travelled), and loop closures when the path comes back near an older
// keyframe. A closure corrects all keyframes up to the current one back to the truth plus a small
// residual, and odometry continues from the corrected pose.

#include <cstdint>
#include <vector>

#include "g2n/io/sequence.hpp"

namespace g2n::sim {

struct SlamDriftOptions {
  double translation_sigma_per_m = 0.02;  // random-walk sigma of translation error per metre
  double yaw_sigma_deg_per_m = 0.3;       // random-walk sigma of yaw error per metre
  double loop_radius_m = 1.5;             // revisit when within this distance...
  double loop_max_yaw_deg = 60.0;         // ...and this heading difference
  std::size_t loop_min_separation = 30;   // ...of a keyframe at least this many frames older
  std::size_t loop_min_gap = 20;          // keyframes between two closures
  double residual_translation_m = 0.02;   // sigma of the corrected poses' residual
  double residual_yaw_deg = 0.2;
  void validate() const;
};

struct SlamResult {
  std::vector<io::StampedPose> estimate;           // online estimate per keyframe (poses.txt)
  std::vector<io::PoseUpdateBatch> loop_closures;  // pose_updates.jsonl
};

// `truth` are sensor poses (T_world_sensor). Deterministic in seed.
SlamResult emulateSlam(const std::vector<io::StampedPose>& truth, const SlamDriftOptions& options,
                       std::uint64_t seed);

}  // namespace g2n::sim
