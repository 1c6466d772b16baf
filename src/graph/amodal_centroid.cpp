#include "g2n/graph/amodal_centroid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace g2n {

void AmodalCentroidConfig::validate() const {
  auto fail = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("AmodalCentroidConfig." + field + " " + what);
  };
  if (!(min_view_concentration >= 0.0 && min_view_concentration <= 1.0)) {
    fail("min_view_concentration", "must be in [0, 1]");
  }
  if (!(min_axis_alignment >= 0.0 && min_axis_alignment <= 1.0)) {
    fail("min_axis_alignment", "must be in [0, 1]");
  }
  if (!(max_oversize_ratio >= 1.0 && std::isfinite(max_oversize_ratio))) {
    fail("max_oversize_ratio", "must be a finite number >= 1");
  }
  if (min_points == 0) fail("min_points", "must be > 0");
  if (!(yaw_step_deg > 0.0 && yaw_step_deg <= 45.0)) fail("yaw_step_deg", "must be in (0, 45]");
  if (!(extent_trim_fraction >= 0.0 && extent_trim_fraction <= 0.25)) {
    fail("extent_trim_fraction", "must be in [0, 0.25]");
  }
}

const char* toString(AmodalOutcome outcome) {
  switch (outcome) {
    case AmodalOutcome::kCompleted:
      return "completed";
    case AmodalOutcome::kNoPrior:
      return "no prior";
    case AmodalOutcome::kTooFewPoints:
      return "too few points";
    case AmodalOutcome::kNoViews:
      return "no views";
    case AmodalOutcome::kSeenFromSeveralSides:
      return "seen from several sides";
    case AmodalOutcome::kOversize:
      return "oversize";
  }
  return "unknown";
}

namespace {

struct Range {
  double lo = 0.0, hi = 0.0;
  double extent() const { return hi - lo; }
  double mid() const { return 0.5 * (lo + hi); }
};

// [lo, hi] leaving out `trim` values at each end (values are reordered).
Range trimmedRange(std::vector<double>& v, std::size_t trim) {
  const std::size_t n = v.size();
  if (2 * trim >= n) trim = 0;
  const auto lo_it = v.begin() + static_cast<std::ptrdiff_t>(trim);
  std::nth_element(v.begin(), lo_it, v.end());
  const double lo = *lo_it;
  const auto hi_it = v.begin() + static_cast<std::ptrdiff_t>(n - 1 - trim);
  std::nth_element(v.begin(), hi_it, v.end());
  return {lo, *hi_it};
}

}  // namespace

AmodalCentroid estimateAmodalCentroid(const Vec3& base_centroid_W, std::span<const Vec3> points_W,
                                      std::span<const Vec3> sensor_positions_W,
                                      const ClassSizePrior* prior,
                                      const AmodalCentroidConfig& config) {
  AmodalCentroid out;
  out.centroid_W = base_centroid_W;
  if (!prior) return out;  // kNoPrior
  if (points_W.size() < config.min_points) {
    out.outcome = AmodalOutcome::kTooFewPoints;
    return out;
  }
  const Vec2 base_h = base_centroid_W.head<2>();
  Vec2 sum = Vec2::Zero();
  std::size_t views = 0;
  for (const Vec3& s : sensor_positions_W) {
    const Vec2 v = base_h - s.head<2>();
    if (v.norm() < 0.1) continue;  // a sensor inside the object says nothing about its side
    sum += v.normalized();
    ++views;
  }
  if (views == 0) {
    out.outcome = AmodalOutcome::kNoViews;
    return out;
  }
  out.view_concentration = sum.norm() / static_cast<double>(views);
  if (out.view_concentration < config.min_view_concentration || sum.norm() < 1e-9) {
    out.outcome = AmodalOutcome::kSeenFromSeveralSides;
    return out;
  }
  const Vec2 d = sum / sum.norm();
  out.view_direction_W = d;

  // Footprint yaw over [0, 90) degrees (a rectangle repeats every quarter turn) by the closeness
  // criterion of L-shape fitting (Zhang et al., "Efficient L-shape fitting for vehicle detection
  // using laser scanners", IV 2017): the rectangle whose edges most points lie close to. The
  // smallest-area rectangle cuts the corner of an L with one long and one short leg.
  // Coarse 5-degree pass over the quarter turn, then yaw_step_deg steps around the best coarse yaw.
  constexpr double kMinEdgeDistance = 0.05;  // half a 10 cm voxel: points this close all count
  std::vector<double> c1(points_W.size()), c2(points_W.size());
  auto closeness = [&](double yaw) {
    const Vec2 a1(std::cos(yaw), std::sin(yaw)), a2(-std::sin(yaw), std::cos(yaw));
    double lo1 = std::numeric_limits<double>::infinity(), hi1 = -lo1, lo2 = lo1, hi2 = -lo1;
    for (std::size_t k = 0; k < points_W.size(); ++k) {
      c1[k] = a1.dot(points_W[k].head<2>()), c2[k] = a2.dot(points_W[k].head<2>());
      lo1 = std::min(lo1, c1[k]), hi1 = std::max(hi1, c1[k]);
      lo2 = std::min(lo2, c2[k]), hi2 = std::max(hi2, c2[k]);
    }
    double score = 0.0;
    for (std::size_t k = 0; k < points_W.size(); ++k) {
      const double edge = std::min({c1[k] - lo1, hi1 - c1[k], c2[k] - lo2, hi2 - c2[k]});
      score += 1.0 / std::max(edge, kMinEdgeDistance);
    }
    return score;
  };
  const double deg = std::numbers::pi / 180.0, quarter = 0.5 * std::numbers::pi;
  const double coarse = std::max(5.0, config.yaw_step_deg) * deg;
  double best_score = -1.0, best_yaw = 0.0;
  for (double yaw = 0.0; yaw < quarter - 1e-12; yaw += coarse) {
    if (const double sc = closeness(yaw); sc > best_score + 1e-9) best_score = sc, best_yaw = yaw;
  }
  const double centre_yaw = best_yaw, fine = config.yaw_step_deg * deg;
  for (double t = -coarse + fine; t < coarse - 1e-12; t += fine) {
    if (std::abs(t) < 1e-12) continue;
    const double yaw = std::fmod(centre_yaw + t + quarter, quarter);
    if (const double sc = closeness(yaw); sc > best_score + 1e-9) best_score = sc, best_yaw = yaw;
  }
  out.footprint_yaw_rad = best_yaw;
  const Vec2 a1(std::cos(best_yaw), std::sin(best_yaw)),
      a2(-std::sin(best_yaw), std::cos(best_yaw));
  const auto trim =
      static_cast<std::size_t>(config.extent_trim_fraction * static_cast<double>(points_W.size()));
  std::vector<double> s1, s2, z;
  s1.reserve(points_W.size()), s2.reserve(points_W.size()), z.reserve(points_W.size());
  for (const Vec3& p : points_W) {
    s1.push_back(a1.dot(p.head<2>()));
    s2.push_back(a2.dot(p.head<2>()));
    z.push_back(p.z());
  }
  const Range r1 = trimmedRange(s1, trim), r2 = trimmedRange(s2, trim), rz = trimmedRange(z, trim);
  const Vec2 e(r1.extent(), r2.extent());
  out.observed_extent_m = e;

  // Which axis carries the class's length.
  const double L = prior->length_m, W = prior->width_m;
  // One face seen (the other extent under half the width): a face up to 15 % wider than the mean
  // width still reads as the width (a 1.8 m wide car's rear against the KITTI mean of 1.63 m), as
  // a side seen alone is rarely that short. Two faces seen (an L): sizes are compared strictly,
  // since a partial side next to the rear is the common case there.
  const bool one_face = e.minCoeff() < 0.5 * W;
  const double tolerance = one_face ? 0.15 : 0.0;
  auto excess = [&](double p1, double p2) {
    return std::max(0.0, e[0] / p1 - 1.0 - tolerance) + std::max(0.0, e[1] / p2 - 1.0 - tolerance);
  };
  const double excess_a = excess(L, W), excess_b = excess(W, L);
  bool length_on_a1;
  if (std::abs(excess_a - excess_b) > 0.05) {
    length_on_a1 = excess_a < excess_b;
  } else {
    const int longer = e[0] >= e[1] ? 0 : 1;
    const bool longer_is_length = e[longer] > 0.5 * (L + W);
    length_on_a1 = (longer == 0) == longer_is_length;
  }
  const Vec2 p = length_on_a1 ? Vec2(L, W) : Vec2(W, L);
  out.prior_extent_m = p;
  const double oversize = std::max({e[0] / p[0], e[1] / p[1], rz.extent() / prior->height_m});
  if (oversize > config.max_oversize_ratio) {
    out.outcome = AmodalOutcome::kOversize;
    return out;
  }

  Vec2 centre = a1 * r1.mid() + a2 * r2.mid();
  const Vec2 axes[2] = {a1, a2};
  for (int i = 0; i < 2; ++i) {
    const double along = axes[i].dot(d);
    if (std::abs(along) < config.min_axis_alignment) continue;  // lateral face: nothing behind
    centre += (along > 0.0 ? 1.0 : -1.0) * 0.5 * std::max(0.0, p[i] - e[i]) * axes[i];
  }
  out.outcome = AmodalOutcome::kCompleted;
  out.centroid_W = Vec3(centre.x(), centre.y(), base_centroid_W.z());
  out.shift_W = out.centroid_W - base_centroid_W;
  return out;
}

std::vector<Vec3> voxelCentres(const Object3D& object) {
  std::vector<Vec3> out;
  if (object.voxels.empty()) return out;
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  for (const VoxelKey& k : object.voxels) {
    const Eigen::Vector3i v(k.x, k.y, k.z);
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  // The hull spans whole voxel cubes, so its size over the key range is the voxel size.
  const Vec3 cells = (hi - lo).cast<double>() + Vec3::Ones();
  const Vec3 voxel = object.aabb.size().cwiseQuotient(cells);
  out.reserve(object.voxels.size());
  for (const VoxelKey& k : object.voxels) {
    const Vec3 offset = Vec3(k.x - lo.x(), k.y - lo.y(), k.z - lo.z()) + Vec3::Constant(0.5);
    out.push_back(object.aabb.min + offset.cwiseProduct(voxel));
  }
  return out;
}

}  // namespace g2n
