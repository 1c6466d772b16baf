#include "g2n/planning/viewpoint.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace g2n::planning {

ViewTarget ViewTarget::of(const ObjectNode& o) {
  ViewTarget t;
  t.id = o.id;
  t.min = o.aabb.min.head<2>();
  t.max = o.aabb.max.head<2>();
  if (!(t.min.array() <= t.max.array()).all()) t.min = t.max = o.centroid.head<2>();
  return t;
}

void ViewpointConfig::validate() const {
  auto bad = [](const char* f, const char* why) {
    throw std::invalid_argument(std::string("ViewpointConfig.") + f + ": " + why);
  };
  if (!(standoff_m > 0) || !std::isfinite(standoff_m)) bad("standoff_m", "must be > 0");
  if (ring_extra_m.empty()) bad("ring_extra_m", "must hold at least one ring");
  for (const double e : ring_extra_m)
    if (!(e >= 0) || !std::isfinite(e)) bad("ring_extra_m", "rings must be >= 0");
  if (headings < 4) bad("headings", "must be >= 4");
  if (!(max_view_m > 0) || !std::isfinite(max_view_m)) bad("max_view_m", "must be > 0");
  if (!(member_view_m >= 0) || !std::isfinite(member_view_m)) bad("member_view_m", "must be >= 0");
  if (!(travel_weight >= 0) || !std::isfinite(travel_weight)) bad("travel_weight", "must be >= 0");
  if (!(ring_weight >= 0) || !std::isfinite(ring_weight)) bad("ring_weight", "must be >= 0");
  if (!(speed_mps > 0) || !std::isfinite(speed_mps)) bad("speed_mps", "must be > 0");
  if (!(look_time_s >= 0) || !std::isfinite(look_time_s)) bad("look_time_s", "must be >= 0");
  if (!(group_look_fraction >= 0 && group_look_fraction <= 1))
    bad("group_look_fraction", "must be in [0, 1]");
}

namespace {

double distanceToBox(const Vec2& p, const ViewTarget& t) {
  const Vec2 q = p.cwiseMax(t.min).cwiseMin(t.max);
  return (p - q).norm();
}

bool insideGrown(const Vec2& p, const ViewTarget& t, double grow) {
  return p.x() >= t.min.x() - grow && p.x() <= t.max.x() + grow && p.y() >= t.min.y() - grow &&
         p.y() <= t.max.y() + grow;
}

bool lineReaches(const NavGrid& sight, const Vec2& eye, const Vec2& goal, const ViewTarget& t) {
  const double grow = sight.resolution();
  const double len = (goal - eye).norm();
  const double step = 0.5 * sight.resolution();
  const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
  for (int i = 1; i <= n; ++i) {
    const Vec2 p = eye + (goal - eye) * (static_cast<double>(i) / n);
    if (insideGrown(p, t, grow)) return true;
    const auto [x, y] = sight.cellOf(p);
    if (sight.inside(x, y) && sight.blocked(x, y)) return false;
  }
  return true;
}

}  // namespace

bool seesFootprint(const NavGrid& sight, const Vec2& eye, const ViewTarget& target,
                   double max_range_m) {
  if (!eye.allFinite() || distanceToBox(eye, target) > max_range_m) return false;
  const Vec2 c = target.center();
  const Vec2 h = 0.25 * (target.max - target.min);
  const Vec2 points[] = {c, c + h, c - h, c + Vec2(h.x(), -h.y()), c + Vec2(-h.x(), h.y())};
  for (const Vec2& q : points)
    if (lineReaches(sight, eye, q, target)) return true;
  return false;
}

bool inspects(const NavGrid& sight, const Vec2& eye, const ViewTarget& target, bool is_anchor,
              const ViewpointConfig& config) {
  if (is_anchor || target.part_of_anchor)
    return seesFootprint(sight, eye, target, config.max_view_m);
  const double range = config.memberViewRange();
  if (config.member_whole_footprint) {
    const Vec2 far(
        std::abs(eye.x() - target.min.x()) > std::abs(eye.x() - target.max.x()) ? target.min.x()
                                                                                : target.max.x(),
        std::abs(eye.y() - target.min.y()) > std::abs(eye.y() - target.max.y()) ? target.min.y()
                                                                                : target.max.y());
    if ((far - eye).norm() > range) return false;
  }
  return seesFootprint(sight, eye, target, range);
}

std::vector<Viewpoint> rankViewpoints(const NavGrid& free_space, const NavGrid& sight,
                                      const std::vector<ViewTarget>& targets, const Vec2& robot_xy,
                                      const ViewpointConfig& config) {
  config.validate();
  std::vector<Viewpoint> out;
  if (targets.empty()) return out;
  // Rings around the anchor, and (for a group) around the group's centre, which may be the only
  // place that sees the far members.
  struct Ring {
    Vec2 center;
    double radius;
  };
  std::vector<Ring> rings{{targets.front().center(), targets.front().radius()}};
  if (targets.size() > 1) {
    Vec2 lo = targets.front().min, hi = targets.front().max;
    for (const auto& t : targets) lo = lo.cwiseMin(t.min), hi = hi.cwiseMax(t.max);
    rings.push_back({0.5 * (lo + hi), 0.5 * (hi - lo).norm()});
  }
  for (const Ring& ring : rings) {
    for (const double extra : config.ring_extra_m) {
      for (int k = 0; k < config.headings; ++k) {
        const double a = 2.0 * M_PI * k / config.headings;
        const Vec2 p = ring.center +
                       (ring.radius + config.standoff_m + extra) * Vec2(std::cos(a), std::sin(a));
        if (!free_space.freeAt(p)) continue;
        Viewpoint v;
        v.xy = p;
        for (std::size_t i = 0; i < targets.size(); ++i) {
          if (inspects(sight, p, targets[i], i == 0, config)) {
            v.sees.push_back(targets[i].id);
            v.mass += std::max(0.0, targets[i].weight);
            v.anchor_parts += i == 0 || targets[i].part_of_anchor ? 1 : 0;
          }
        }
        v.sees_anchor = !v.sees.empty() && v.sees.front() == targets.front().id;
        v.score = config.travel_weight * (p - robot_xy).norm() + config.ring_weight * extra;
        out.push_back(std::move(v));
      }
    }
  }
  // Seconds from the robot to look from `v`: the score read as metres of driving, and the looks.
  auto seconds = [&](const Viewpoint& v) {
    const double extra = v.sees.empty() ? 0.0 : static_cast<double>(v.sees.size() - 1);
    return v.score / config.speed_mps +
           config.look_time_s * (1.0 + config.group_look_fraction * extra);
  };
  std::stable_sort(out.begin(), out.end(), [&](const Viewpoint& a, const Viewpoint& b) {
    if (a.sees_anchor != b.sees_anchor) return a.sees_anchor;
    if (config.weigh_coverage && a.sees_anchor) {
      if (a.anchor_parts != b.anchor_parts) return a.anchor_parts > b.anchor_parts;
      const double ra = a.mass / std::max(seconds(a), 1e-6);
      const double rb = b.mass / std::max(seconds(b), 1e-6);
      if (ra != rb) return ra > rb;
      return a.score < b.score;
    }
    if (a.sees.size() != b.sees.size()) return a.sees.size() > b.sees.size();
    return a.score < b.score;
  });
  return out;
}

}  // namespace g2n::planning
