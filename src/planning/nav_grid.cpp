#include "g2n/planning/nav_grid.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>

namespace g2n::planning {

NavGrid::NavGrid(Vec2 origin, double resolution_m, int width, int height)
    : origin_(origin), resolution_(resolution_m), width_(width), height_(height) {
  if (!(resolution_m > 0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("NavGrid.resolution_m: must be > 0");
  }
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("NavGrid: width and height must be > 0");
  if (!origin.allFinite()) throw std::invalid_argument("NavGrid.origin: must be finite");
  blocked_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
}

void NavGrid::setBlocked(int x, int y, bool v) {
  if (!inside(x, y)) {
    throw std::out_of_range("NavGrid::setBlocked: cell (" + std::to_string(x) + ", " +
                            std::to_string(y) + ") outside the grid");
  }
  blocked_[index(x, y)] = v ? 1 : 0;
}

std::pair<int, int> NavGrid::cellOf(const Vec2& p) const {
  return {static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_)),
          static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_))};
}

Vec2 NavGrid::centerOf(int x, int y) const {
  return origin_ + resolution_ * Vec2(x + 0.5, y + 0.5);
}

bool NavGrid::freeAt(const Vec2& p) const {
  if (!p.allFinite()) return false;
  const auto [x, y] = cellOf(p);
  return !blocked(x, y);
}

std::optional<Vec2> NavGrid::nearestFree(const Vec2& p, double max_dist_m) const {
  if (!p.allFinite() || width_ == 0) return std::nullopt;
  const auto [cx, cy] = cellOf(p);
  if (!blocked(cx, cy)) return centerOf(cx, cy);
  // Rings of growing radius; within a ring the Euclidean-nearest cell wins.
  const int max_r = static_cast<int>(std::ceil(max_dist_m / resolution_));
  for (int r = 1; r <= max_r; ++r) {
    std::optional<Vec2> best;
    double best_d = std::numeric_limits<double>::infinity();
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        if (std::max(std::abs(dx), std::abs(dy)) != r) continue;
        if (blocked(cx + dx, cy + dy)) continue;
        const Vec2 c = centerOf(cx + dx, cy + dy);
        const double d = (c - p).norm();
        if (d <= max_dist_m && d < best_d) {
          best_d = d;
          best = c;
        }
      }
    }
    if (best) return best;
  }
  return std::nullopt;
}

bool NavGrid::lineFree(const Vec2& a, const Vec2& b) const {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.25 * resolution_))));
  for (int i = 0; i <= n; ++i) {
    if (!freeAt(a + (b - a) * (static_cast<double>(i) / n))) return false;
  }
  return true;
}

std::optional<GridPath> planGridPath(const NavGrid& grid, const Vec2& start, const Vec2& goal,
                                     double snap_m) {
  const auto s = grid.nearestFree(start, snap_m);
  const auto g = grid.nearestFree(goal, snap_m);
  if (!s || !g) return std::nullopt;
  const auto [sx, sy] = grid.cellOf(*s);
  const auto [gx, gy] = grid.cellOf(*g);
  const int w = grid.width();
  auto id = [w](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
  };
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(grid.height());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> cost(n, kInf);
  std::vector<std::int64_t> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);
  auto h = [&](int x, int y) {
    const double dx = std::abs(x - gx), dy = std::abs(y - gy);
    return (dx + dy) + (std::sqrt(2.0) - 2.0) * std::min(dx, dy);
  };
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  cost[id(sx, sy)] = 0;
  open.push({h(sx, sy), id(sx, sy)});
  const std::size_t goal_id = id(gx, gy);
  bool found = false;
  while (!open.empty()) {
    const auto [f, cur] = open.top();
    open.pop();
    if (closed[cur]) continue;
    closed[cur] = 1;
    if (cur == goal_id) {
      found = true;
      break;
    }
    const int x = static_cast<int>(cur % static_cast<std::size_t>(w));
    const int y = static_cast<int>(cur / static_cast<std::size_t>(w));
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const int nx = x + dx, ny = y + dy;
        if (grid.blocked(nx, ny)) continue;
        if (dx && dy && (grid.blocked(x + dx, y) || grid.blocked(x, y + dy))) continue;
        const std::size_t ni = id(nx, ny);
        if (closed[ni]) continue;
        const double c = cost[cur] + ((dx && dy) ? std::sqrt(2.0) : 1.0);
        if (c < cost[ni]) {
          cost[ni] = c;
          parent[ni] = static_cast<std::int64_t>(cur);
          open.push({c + h(nx, ny), ni});
        }
      }
    }
  }
  if (!found) return std::nullopt;
  std::vector<Vec2> cells;
  for (std::int64_t c = static_cast<std::int64_t>(goal_id); c >= 0;
       c = parent[static_cast<std::size_t>(c)]) {
    const auto cu = static_cast<std::size_t>(c);
    cells.push_back(grid.centerOf(static_cast<int>(cu % static_cast<std::size_t>(w)),
                                  static_cast<int>(cu / static_cast<std::size_t>(w))));
  }
  std::reverse(cells.begin(), cells.end());
  // Line-of-sight shortcuts: from each kept point jump to the farthest visible one.
  GridPath out;
  out.waypoints.push_back(cells.front());
  std::size_t i = 0;
  while (i + 1 < cells.size()) {
    std::size_t j = cells.size() - 1;
    while (j > i + 1 && !grid.lineFree(cells[i], cells[j])) --j;
    out.waypoints.push_back(cells[j]);
    i = j;
  }
  for (std::size_t k = 1; k < out.waypoints.size(); ++k) {
    out.length_m += (out.waypoints[k] - out.waypoints[k - 1]).norm();
  }
  return out;
}

double wrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0) a += 2.0 * M_PI;
  return a - M_PI;
}

void MotionModel::validate() const {
  if (!(speed_mps > 0) || !std::isfinite(speed_mps))
    throw std::invalid_argument("MotionModel.speed_mps: must be > 0");
  if (!(turn_rate_dps > 0) || !std::isfinite(turn_rate_dps)) {
    throw std::invalid_argument("MotionModel.turn_rate_dps: must be > 0");
  }
  if (!(look_dwell_s >= 0) || !std::isfinite(look_dwell_s)) {
    throw std::invalid_argument("MotionModel.look_dwell_s: must be >= 0");
  }
}

double MotionModel::turnTime(double angle_rad) const {
  return std::abs(wrapAngle(angle_rad)) * 180.0 / M_PI / turn_rate_dps;
}

double MotionModel::pathTime(const std::vector<Vec2>& waypoints, double yaw,
                             double* end_yaw) const {
  double t = 0.0;
  for (std::size_t k = 1; k < waypoints.size(); ++k) {
    const Vec2 d = waypoints[k] - waypoints[k - 1];
    const double len = d.norm();
    if (len < 1e-9) continue;
    const double heading = std::atan2(d.y(), d.x());
    t += turnTime(heading - yaw) + len / speed_mps;
    yaw = heading;
  }
  if (end_yaw) *end_yaw = yaw;
  return t;
}

}  // namespace g2n::planning
