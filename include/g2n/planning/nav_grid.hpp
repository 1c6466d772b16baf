#pragma once
// The robot's low-level motion: A* on a 2D occupancy grid, and the time a move takes at a given
// speed and turn rate. The grid holds only where the robot centre may be (obstacles already
// inflated by the robot radius by whoever filled it).

#include <cstdint>
#include <optional>
#include <vector>

#include "g2n/core/transform.hpp"

namespace g2n::planning {

class NavGrid {
 public:
  NavGrid() = default;
  // origin: world xy of cell (0,0)'s corner. Throws std::invalid_argument on a non-positive
  // resolution or size.
  NavGrid(Vec2 origin, double resolution_m, int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Vec2& origin() const { return origin_; }

  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  bool blocked(int x, int y) const { return !inside(x, y) || blocked_[index(x, y)] != 0; }
  void setBlocked(int x, int y, bool v);
  bool freeAt(const Vec2& p) const;
  // Cell of a world point (may lie outside the grid).
  std::pair<int, int> cellOf(const Vec2& p) const;
  Vec2 centerOf(int x, int y) const;

  // Nearest free cell centre within max_dist_m of p (breadth-first over cells), or nullopt.
  std::optional<Vec2> nearestFree(const Vec2& p, double max_dist_m = 2.0) const;
  // True when the segment a→b crosses only free cells (sampled at a quarter cell).
  bool lineFree(const Vec2& a, const Vec2& b) const;

 private:
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(x);
  }
  Vec2 origin_ = Vec2::Zero();
  double resolution_ = 0.1;
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> blocked_;
};

struct GridPath {
  std::vector<Vec2> waypoints;  // start … goal, shortcut where the straight line is free
  double length_m = 0.0;
};

// 8-connected A* (octile heuristic, no diagonal corner cutting) from the free cell nearest `start`
// to the free cell nearest `goal` (each within snap_m); then line-of-sight smoothing. nullopt when
// either end has no free cell nearby or the goal is unreachable.
std::optional<GridPath> planGridPath(const NavGrid& grid, const Vec2& start, const Vec2& goal,
                                     double snap_m = 1.0);

// Speeds of the robot (Rover-Zero-like UGV at SayNav's pace).
struct MotionModel {
  double speed_mps = 0.5;
  double turn_rate_dps = 45.0;  // in-place turn rate
  double look_dwell_s = 1.0;    // pause after facing an object to look at it
  void validate() const;        // throws std::invalid_argument naming the field

  double lookAroundTime() const { return 360.0 / turn_rate_dps; }  // a timed 360° turn
  double turnTime(double angle_rad) const;                         // |angle| at turn_rate
  // Time to follow the waypoints starting with heading `yaw` (rad): turns at every vertex plus
  // straight segments at speed. `end_yaw` receives the final heading.
  double pathTime(const std::vector<Vec2>& waypoints, double yaw, double* end_yaw = nullptr) const;
};

// Wraps an angle to (-pi, pi].
double wrapAngle(double a);

}  // namespace g2n::planning
