#include "g2n/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "random.hpp"

namespace g2n::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapAngle(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

std::vector<Vec2> simplify(const OccupancyGrid& grid, const std::vector<Vec2>& path) {
  if (path.size() <= 2) return path;
  std::vector<Vec2> out = {path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = i + 1;
    // Extend as far as the straight segment stays free (checked every few cells for speed).
    std::size_t k = j;
    while (k + 1 < path.size()) {
      const std::size_t next = std::min(path.size() - 1, k + 3);
      if (!grid.lineFree(path[i], path[next])) break;
      k = next;
    }
    j = k;
    while (j + 1 < path.size() && grid.lineFree(path[i], path[j + 1])) ++j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

}  // namespace

void TrajectoryOptions::validate() const {
  if (length_m && !(*length_m > 0.0 && *length_m <= 100000.0)) {
    throw std::invalid_argument("length_m: must be within (0, 100000] m");
  }
  if (!(speed_mps > 0.0 && speed_mps <= 20.0))
    throw std::invalid_argument("speed_mps: must be within (0, 20]");
  if (!(turn_rate_dps > 0.0 && turn_rate_dps <= 720.0)) {
    throw std::invalid_argument("turn_rate_dps: must be within (0, 720]");
  }
  if (!(keyframe_distance_m > 0.0)) throw std::invalid_argument("keyframe_distance_m: must be > 0");
  if (!(keyframe_angle_deg > 0.0)) throw std::invalid_argument("keyframe_angle_deg: must be > 0");
  if (!(area_waypoint_spacing_m >= 2.0)) {
    throw std::invalid_argument("area_waypoint_spacing_m: must be >= 2 m");
  }
}

double pathLength(const std::vector<RobotPose>& poses) {
  double len = 0.0;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    len += translationDistance(poses[i - 1].T_world_base, poses[i].T_world_base);
  }
  return len;
}

std::vector<RobotPose> planTrajectory(const World& world, const OccupancyGrid& grid,
                                      const TrajectoryOptions& options, std::uint64_t seed) {
  options.validate();
  detail::Rng rng(detail::mixSeed(seed, 0x5452414AULL));
  // Waypoints: each region's centre plus a lattice in large regions.
  std::vector<Vec2> candidates;
  for (const auto& r : world.regions) {
    Vec2 lo = Vec2::Constant(1e18), hi = Vec2::Constant(-1e18);
    for (const auto& p : r.polygon) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const double s = options.area_waypoint_spacing_m;
    const int nx = std::max(1, static_cast<int>((hi.x() - lo.x()) / s));
    const int ny = std::max(1, static_cast<int>((hi.y() - lo.y()) / s));
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        const Vec2 p(lo.x() + (hi.x() - lo.x()) * (ix + 0.5) / nx,
                     lo.y() + (hi.y() - lo.y()) * (iy + 0.5) / ny);
        const Vec2 jitter(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
        const auto f = grid.nearestFree(p + jitter, std::max(3.0, 0.4 * s));
        if (f && world.regionAt(*f) == r.id) candidates.push_back(*f);
      }
    }
  }
  if (candidates.empty()) throw std::runtime_error("planTrajectory: no free space in any region");

  // Keep the waypoints reachable from the first one; order them greedily (nearest next).
  std::map<std::pair<std::size_t, std::size_t>, std::vector<Vec2>> legs;
  const auto leg = [&](std::size_t a, std::size_t b) -> const std::vector<Vec2>* {
    const auto key = std::make_pair(a, b);
    auto it = legs.find(key);
    if (it == legs.end()) {
      const auto p = grid.planPath(candidates[a], candidates[b]);
      it = legs.emplace(key, p ? simplify(grid, *p) : std::vector<Vec2>{}).first;
    }
    return it->second.empty() ? nullptr : &it->second;
  };
  std::vector<std::size_t> order = {0};
  std::vector<bool> used(candidates.size(), false);
  used[0] = true;
  for (;;) {
    const Vec2& cur = candidates[order.back()];
    std::vector<std::size_t> by_dist;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (!used[i]) by_dist.push_back(i);
    }
    if (by_dist.empty()) break;
    std::sort(by_dist.begin(), by_dist.end(), [&](std::size_t a, std::size_t b) {
      return (candidates[a] - cur).squaredNorm() < (candidates[b] - cur).squaredNorm();
    });
    bool found = false;
    for (std::size_t i : by_dist) {
      if (leg(order.back(), i)) {
        order.push_back(i);
        used[i] = true;
        found = true;
        break;
      }
      used[i] = true;  // unreachable from here: drop it
    }
    if (!found) break;
  }
  // One tour: out through every waypoint and back to the start; further tours alternate
  // direction so every place is revisited.
  std::vector<std::size_t> tour = order;
  if (tour.size() > 1) {
    for (std::size_t i = order.size() - 1; i-- > 0;) tour.push_back(order[i]);
  }
  std::vector<Vec2> polyline = {candidates[tour.front()]};
  std::vector<bool> spin = {options.look_around};  // per polyline vertex
  const double target = options.length_m.value_or(std::numeric_limits<double>::max());
  double planned = 0.0;
  std::size_t tours = 0;
  const bool bounded = options.length_m.has_value();
  while (true) {
    for (std::size_t i = 1; i < tour.size(); ++i) {
      const auto* p = leg(tour[i - 1], tour[i]);
      if (!p) continue;
      for (std::size_t k = 1; k < p->size(); ++k) {
        planned += ((*p)[k] - polyline.back()).norm();
        polyline.push_back((*p)[k]);
        // Look around on arriving at a waypoint for the first time (first half of tour 1).
        spin.push_back(options.look_around && tours == 0 && k + 1 == p->size() && i < order.size());
      }
    }
    ++tours;
    if (!bounded || planned >= target || tour.size() < 2 || tours > 10000) break;
  }
  if (polyline.size() < 2) {
    // A single reachable waypoint: look around on the spot.
    polyline.push_back(polyline.front() + Vec2(0.01, 0.0));
    spin.push_back(options.look_around);
  }

  // Drive the polyline: turn in place towards each segment, then go straight; keyframe every
  // keyframe_distance_m or keyframe_angle_deg.
  std::vector<RobotPose> out;
  const double kf_angle = options.keyframe_angle_deg * kPi / 180.0;
  const double turn_rate = options.turn_rate_dps * kPi / 180.0;
  Vec2 pos = polyline.front();
  double yaw = std::atan2(polyline[1].y() - pos.y(), polyline[1].x() - pos.x());
  double t = 0.0, travelled = 0.0;
  Vec2 kf_pos = pos;
  double kf_yaw = yaw;
  const auto emit = [&] {
    RobotPose p;
    p.stamp = t;
    p.T_world_base = makePoseXYYaw(pos.x(), pos.y(), 0.0, yaw);
    out.push_back(p);
    kf_pos = pos;
    kf_yaw = yaw;
  };
  emit();
  const double step = 0.05, turn_step = 1.0 * kPi / 180.0;
  const auto lookAround = [&] {
    for (int k = 0; k < 360; ++k) {
      yaw = wrapAngle(yaw + turn_step);
      t += turn_step / turn_rate;
      if (std::abs(wrapAngle(yaw - kf_yaw)) >= kf_angle - 1e-9) emit();
    }
  };
  if (spin.front()) lookAround();
  for (std::size_t i = 1; i < polyline.size() && travelled < target; ++i) {
    const Vec2 d = polyline[i] - pos;
    const double len = d.norm();
    if (len < 1e-6) continue;
    const double heading = std::atan2(d.y(), d.x());
    double dyaw = wrapAngle(heading - yaw);
    while (std::abs(dyaw) > 1e-9) {
      const double s = std::clamp(dyaw, -turn_step, turn_step);
      yaw = wrapAngle(yaw + s);
      dyaw -= s;
      t += std::abs(s) / turn_rate;
      if (std::abs(wrapAngle(yaw - kf_yaw)) >= kf_angle - 1e-9) emit();
    }
    yaw = heading;
    double done = 0.0;
    while (done < len - 1e-9 && travelled < target) {
      const double s = std::min({step, len - done, target - travelled});
      done += s;
      travelled += s;
      pos += d / len * s;
      t += s / options.speed_mps;
      if ((pos - kf_pos).norm() >= options.keyframe_distance_m - 1e-9) emit();
    }
    if (spin[i] && travelled < target) lookAround();
  }
  if ((pos - kf_pos).norm() > 0.05) emit();
  return out;
}

}  // namespace g2n::sim
