#pragma once
// A 2D occupancy grid of a World for path planning (robot footprint): a cell is an obstacle when
// any non-ground, non-overhead primitive overlaps it between z_min and z_max, or when it lies
// outside every region. `inflated` marks cells within the robot radius of an obstacle.

#include <cstdint>
#include <optional>
#include <vector>

#include "g2n/core/transform.hpp"
#include "g2n/sim/world.hpp"

namespace g2n::sim {

struct OccupancyOptions {
  double resolution_m = 0.1;
  double robot_radius_m = 0.3;
  double z_min_m = 0.05;  // obstacles below this height are driven over
  double z_max_m = 1.5;   // robot height
  void validate() const;  // throws std::invalid_argument naming the field
};

struct GridCell {
  int x = 0;
  int y = 0;
  friend bool operator==(const GridCell&, const GridCell&) = default;
};

class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  OccupancyGrid(Vec2 origin, double resolution, int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Vec2& origin() const { return origin_; }  // world xy of cell (0,0)'s corner

  bool inside(const GridCell& c) const {
    return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_;
  }
  // Obstacle or inflated (within robot radius) — i.e. the robot centre may not be here.
  bool blocked(const GridCell& c) const;
  bool obstacle(const GridCell& c) const;  // the raw obstacle map
  bool free(const Vec2& p_xy) const { return !blocked(cellOf(p_xy)); }
  void setObstacle(const GridCell& c, bool v);
  // Recomputes the inflated map with this radius.
  void inflate(double radius_m);

  GridCell cellOf(const Vec2& p_xy) const;
  Vec2 centerOf(const GridCell& c) const;

  // 8-connected A* between free cells; world-xy cell centres from start to goal, or nullopt.
  std::optional<std::vector<Vec2>> planPath(const Vec2& start_xy, const Vec2& goal_xy) const;
  // Nearest free cell centre to p within max_dist_m (breadth-first), or nullopt.
  std::optional<Vec2> nearestFree(const Vec2& p_xy, double max_dist_m = 3.0) const;
  // True when the straight segment stays in free cells.
  bool lineFree(const Vec2& a, const Vec2& b) const;

 private:
  std::size_t index(const GridCell& c) const {
    return static_cast<std::size_t>(c.y) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(c.x);
  }
  Vec2 origin_ = Vec2::Zero();
  double resolution_ = 0.1;
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> obstacle_;
  std::vector<std::uint8_t> blocked_;
};

OccupancyGrid buildOccupancyGrid(const World& world, const OccupancyOptions& options = {});

}  // namespace g2n::sim
