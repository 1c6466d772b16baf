#pragma once
// Robot trajectories through a world's free space: a tour of waypoints (region centres, plus
// extra points in large areas) planned with grid A*, repeated in alternating order until the
// requested length, so places are revisited (loop closures). Sampled into keyframes every
// `keyframe_distance_m` or `keyframe_angle_deg`, whichever comes first, stamped at the robot's
// speed and turn rate.

#include <cstdint>
#include <optional>
#include <vector>

#include "g2n/core/transform.hpp"
#include "g2n/sim/occupancy_grid.hpp"
#include "g2n/sim/world.hpp"

namespace g2n::sim {

struct TrajectoryOptions {
  std::optional<double> length_m;  // default: one tour of all regions and back
  double speed_mps = 0.5;          // linear speed
  double turn_rate_dps = 45.0;     // turn in place at corners
  double keyframe_distance_m = 0.5;
  double keyframe_angle_deg = 15.0;
  double area_waypoint_spacing_m = 12.0;  // extra waypoints in large regions
  bool look_around = true;                // turn a full circle at each waypoint on the first visit
  void validate() const;
};

struct RobotPose {
  double stamp = 0.0;
  Isometry3 T_world_base = Isometry3::Identity();  // base frame: x forward, z up, on the floor
};

// Keyframe poses of the robot base. Throws std::runtime_error when no waypoint is reachable.
std::vector<RobotPose> planTrajectory(const World& world, const OccupancyGrid& grid,
                                      const TrajectoryOptions& options, std::uint64_t seed);

double pathLength(const std::vector<RobotPose>& poses);

}  // namespace g2n::sim
