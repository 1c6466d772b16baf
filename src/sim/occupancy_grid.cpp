#include "g2n/sim/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <queue>
#include <stdexcept>

namespace g2n::sim {

void OccupancyOptions::validate() const {
  if (!(resolution_m >= 0.01 && resolution_m <= 2.0)) {
    throw std::invalid_argument("OccupancyOptions.resolution_m: must be within [0.01, 2] m");
  }
  if (!(robot_radius_m >= 0.0 && robot_radius_m <= 5.0)) {
    throw std::invalid_argument("OccupancyOptions.robot_radius_m: must be within [0, 5] m");
  }
  if (!(z_max_m > z_min_m))
    throw std::invalid_argument("OccupancyOptions.z_max_m: must exceed z_min_m");
}

OccupancyGrid::OccupancyGrid(Vec2 origin, double resolution, int width, int height)
    : origin_(std::move(origin)), resolution_(resolution), width_(width), height_(height) {
  if (width < 0 || height < 0 || !(resolution > 0.0)) {
    throw std::invalid_argument("OccupancyGrid: bad size or resolution");
  }
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  obstacle_.assign(n, 0);
  blocked_.assign(n, 0);
}

bool OccupancyGrid::blocked(const GridCell& c) const {
  return !inside(c) || blocked_[index(c)] != 0;
}
bool OccupancyGrid::obstacle(const GridCell& c) const {
  return !inside(c) || obstacle_[index(c)] != 0;
}

void OccupancyGrid::setObstacle(const GridCell& c, bool v) {
  if (!inside(c)) return;
  obstacle_[index(c)] = v ? 1 : 0;
  blocked_[index(c)] = v ? 1 : blocked_[index(c)];
}

void OccupancyGrid::inflate(double radius_m) {
  blocked_ = obstacle_;
  const int r = static_cast<int>(std::ceil(radius_m / resolution_ - 1e-9));
  if (r <= 0) return;
  std::vector<std::pair<int, int>> offsets;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if ((dx * dx + dy * dy) * resolution_ * resolution_ <= radius_m * radius_m + 1e-12) {
        offsets.emplace_back(dx, dy);
      }
    }
  }
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      if (!obstacle_[index({x, y})]) continue;
      // Only boundary obstacle cells spread (interior ones are surrounded by obstacles).
      bool boundary = false;
      for (int k = 0; k < 4 && !boundary; ++k) {
        const GridCell n{x + (k == 0) - (k == 1), y + (k == 2) - (k == 3)};
        boundary = inside(n) && !obstacle_[index(n)];
      }
      if (!boundary) continue;
      for (const auto& [dx, dy] : offsets) {
        const GridCell n{x + dx, y + dy};
        if (inside(n)) blocked_[index(n)] = 1;
      }
    }
  }
}

GridCell OccupancyGrid::cellOf(const Vec2& p) const {
  return {static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_)),
          static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_))};
}

Vec2 OccupancyGrid::centerOf(const GridCell& c) const {
  return origin_ + Vec2((c.x + 0.5) * resolution_, (c.y + 0.5) * resolution_);
}

std::optional<Vec2> OccupancyGrid::nearestFree(const Vec2& p, double max_dist_m) const {
  const GridCell start = cellOf(p);
  const int r = static_cast<int>(std::ceil(max_dist_m / resolution_));
  std::optional<GridCell> best;
  double best_d = std::numeric_limits<double>::max();
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const GridCell c{start.x + dx, start.y + dy};
      if (blocked(c)) continue;
      const double d = dx * dx + dy * dy;
      if (d < best_d) {
        best_d = d;
        best = c;
      }
    }
  }
  if (!best || std::sqrt(best_d) * resolution_ > max_dist_m) return std::nullopt;
  return centerOf(*best);
}

bool OccupancyGrid::lineFree(const Vec2& a, const Vec2& b) const {
  const double len = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.5 * resolution_))));
  for (int i = 0; i <= steps; ++i) {
    if (blocked(cellOf(a + (b - a) * (static_cast<double>(i) / steps)))) return false;
  }
  return true;
}

std::optional<std::vector<Vec2>> OccupancyGrid::planPath(const Vec2& start_xy,
                                                         const Vec2& goal_xy) const {
  const GridCell s = cellOf(start_xy), g = cellOf(goal_xy);
  if (blocked(s) || blocked(g)) return std::nullopt;
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  std::vector<float> cost(n, std::numeric_limits<float>::infinity());
  std::vector<std::int32_t> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);
  using Entry = std::pair<float, std::int32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const auto h = [&](const GridCell& c) {
    const float dx = static_cast<float>(std::abs(c.x - g.x)),
                dy = static_cast<float>(std::abs(c.y - g.y));
    return std::max(dx, dy) + 0.41421356f * std::min(dx, dy);
  };
  const auto si = static_cast<std::int32_t>(index(s));
  cost[static_cast<std::size_t>(si)] = 0.0f;
  open.emplace(h(s), si);
  const int dxs[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dys[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const auto gi = static_cast<std::int32_t>(index(g));
  while (!open.empty()) {
    const auto [f, ci] = open.top();
    open.pop();
    const auto cu = static_cast<std::size_t>(ci);
    if (closed[cu]) continue;
    closed[cu] = 1;
    if (ci == gi) break;
    const GridCell c{ci % width_, ci / width_};
    for (int k = 0; k < 8; ++k) {
      const GridCell nb{c.x + dxs[k], c.y + dys[k]};
      if (blocked(nb)) continue;
      if (k >= 4 && (blocked({c.x + dxs[k], c.y}) || blocked({c.x, c.y + dys[k]}))) continue;
      const auto ni = index(nb);
      if (closed[ni]) continue;
      const float nc = cost[cu] + (k < 4 ? 1.0f : 1.41421356f);
      if (nc < cost[ni]) {
        cost[ni] = nc;
        parent[ni] = ci;
        open.emplace(nc + h(nb), static_cast<std::int32_t>(ni));
      }
    }
  }
  if (!closed[static_cast<std::size_t>(gi)]) return std::nullopt;
  std::vector<Vec2> path;
  for (std::int32_t i = gi; i != -1; i = parent[static_cast<std::size_t>(i)]) {
    path.push_back(centerOf({i % width_, i / width_}));
  }
  std::reverse(path.begin(), path.end());
  return path;
}

OccupancyGrid buildOccupancyGrid(const World& world, const OccupancyOptions& options) {
  options.validate();
  const Aabb b = world.bounds();
  const double res = options.resolution_m;
  const Vec2 origin = b.min.head<2>() - Vec2::Constant(res);
  const int w = static_cast<int>(std::ceil((b.max.x() - b.min.x()) / res)) + 2;
  const int h = static_cast<int>(std::ceil((b.max.y() - b.min.y()) / res)) + 2;
  OccupancyGrid grid(origin, res, w, h);
  // Outside every region is not driveable.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!world.regionAt(grid.centerOf({x, y}))) grid.setObstacle({x, y}, true);
    }
  }
  for (const auto& o : world.objects) {
    if (o.is_ground || o.is_overhead) continue;
    for (const auto& p : o.primitives) {
      const Aabb pb = p.aabb();
      if (pb.max.z() < options.z_min_m || pb.min.z() > options.z_max_m) continue;
      const GridCell c0 = grid.cellOf(pb.min.head<2>()), c1 = grid.cellOf(pb.max.head<2>());
      const Isometry3 T_prim_world = p.T_world_primitive.inverse();
      for (int y = std::max(0, c0.y); y <= std::min(h - 1, c1.y); ++y) {
        for (int x = std::max(0, c0.x); x <= std::min(w - 1, c1.x); ++x) {
          // Test the cell centre and corners against the shape's footprint in its own frame.
          const Vec2 cc = grid.centerOf({x, y});
          bool hit = false;
          for (int k = 0; k < 5 && !hit; ++k) {
            const Vec2 q =
                cc +
                0.5 * res * Vec2(k == 0 ? 0 : ((k & 1) ? -1 : 1), k == 0 ? 0 : ((k & 2) ? -1 : 1));
            const double zc =
                std::clamp(p.T_world_primitive.translation().z(), options.z_min_m, options.z_max_m);
            const Vec3 l = T_prim_world * Vec3(q.x(), q.y(), zc);
            const Vec3& e = p.half_extents;
            switch (p.kind) {
              case PrimitiveKind::kBox:
                hit = std::abs(l.x()) <= e.x() && std::abs(l.y()) <= e.y();
                break;
              case PrimitiveKind::kCylinder:
              case PrimitiveKind::kEllipsoid:
                hit = (l.x() * l.x()) / (e.x() * e.x()) + (l.y() * l.y()) / (e.y() * e.y()) <= 1.0;
                break;
            }
            hit = hit && std::abs(l.z()) <= e.z() + 0.5 * res;
          }
          if (hit) grid.setObstacle({x, y}, true);
        }
      }
    }
  }
  grid.inflate(options.robot_radius_m);
  return grid;
}

}  // namespace g2n::sim
