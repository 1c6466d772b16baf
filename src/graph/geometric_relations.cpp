#include "g2n/graph/geometric_relations.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace g2n {

namespace {
void requirePositive(double v, const char* field) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("GeometricRelationConfig.") + field +
                                " must be positive and finite");
  }
}
void requireFraction(double v, const char* field) {
  if (!(v > 0.0 && v <= 1.0)) {
    throw std::invalid_argument(std::string("GeometricRelationConfig.") + field +
                                " must be in (0, 1]");
  }
}
double footprintArea(const Aabb& a) {
  const Vec3 s = a.size();
  return std::max(0.0, s.x()) * std::max(0.0, s.y());
}
double volume(const Aabb& a) {
  const Vec3 s = a.size().cwiseMax(0.0);
  return s.x() * s.y() * s.z();
}
double intersectionVolume(const Aabb& a, const Aabb& b) {
  const Vec3 lo = a.min.cwiseMax(b.min);
  const Vec3 hi = a.max.cwiseMin(b.max);
  const Vec3 d = (hi - lo).cwiseMax(0.0);
  return d.x() * d.y() * d.z();
}
bool heightsOverlap(const Aabb& a, const Aabb& b) {
  return std::min(a.max.z(), b.max.z()) > std::max(a.min.z(), b.min.z());
}
double horizontalExtent(const Aabb& a) { return std::max(a.size().x(), a.size().y()); }
// Half extent of a box along a horizontal unit direction.
double halfExtentAlong(const Aabb& a, const Vec2& dir) {
  const Vec3 s = a.size();
  return 0.5 * (std::abs(dir.x()) * s.x() + std::abs(dir.y()) * s.y());
}
}  // namespace

void GeometricRelationConfig::validate() const {
  requirePositive(contact_tolerance_m, "contact_tolerance_m");
  requireFraction(min_support_overlap, "min_support_overlap");
  requireFraction(in_min_containment, "in_min_containment");
  if (!(in_min_container_ratio >= 1.0) || !std::isfinite(in_min_container_ratio)) {
    throw std::invalid_argument(
        "GeometricRelationConfig.in_min_container_ratio must be finite and >= 1");
  }
  requirePositive(over_max_gap_m, "over_max_gap_m");
  requirePositive(beside_max_gap_m, "beside_max_gap_m");
  if (!(beside_max_extent_ratio >= 1.0)) {
    throw std::invalid_argument("GeometricRelationConfig.beside_max_extent_ratio must be >= 1");
  }
  requirePositive(front_max_gap_m, "front_max_gap_m");
  if (!(front_lateral_margin_m >= 0.0)) {
    throw std::invalid_argument("GeometricRelationConfig.front_lateral_margin_m must be >= 0");
  }
}

bool GeometricVerdict::holdsPredicate(PredicateId p) const {
  return std::any_of(holds.begin(), holds.end(), [p](const auto& h) { return h.first == p; });
}
bool GeometricVerdict::rulesOut(PredicateId p) const {
  return std::find(impossible.begin(), impossible.end(), p) != impossible.end();
}

double horizontalGap(const Aabb& a, const Aabb& b) {
  const double dx = std::max({0.0, a.min.x() - b.max.x(), b.min.x() - a.max.x()});
  const double dy = std::max({0.0, a.min.y() - b.max.y(), b.min.y() - a.max.y()});
  return std::hypot(dx, dy);
}

double footprintOverlapArea(const Aabb& a, const Aabb& b) {
  const double ox = std::min(a.max.x(), b.max.x()) - std::max(a.min.x(), b.min.x());
  const double oy = std::min(a.max.y(), b.max.y()) - std::max(a.min.y(), b.min.y());
  return ox > 0.0 && oy > 0.0 ? ox * oy : 0.0;
}

GeometricRelations::GeometricRelations(const GeometricRelationConfig& config,
                                       const LabelSpace& labels)
    : config_(config),
      on_(labels.predicateId("on")),
      in_(labels.predicateId("in")),
      over_(labels.predicateId("over")),
      beside_(labels.predicateId("beside")),
      front_(labels.predicateId("in front of")) {
  config_.validate();
  can_hold_.assign(labels.numClasses(), false);
  for (std::size_t c = 0; c < labels.numClasses(); ++c) {
    can_hold_[c] = labels.isThing(static_cast<ClassId>(c));
  }
  for (const auto& name : config_.in_stuff_containers) {
    const auto c = labels.classId(name);
    if (!c) {
      throw std::invalid_argument("GeometricRelationConfig.in_stuff_containers: '" + name +
                                  "' is not a class of the label space");
    }
    can_hold_[static_cast<std::size_t>(*c)] = true;
  }
}

bool GeometricRelations::isSpatial(PredicateId p) const {
  return p == on_ || p == in_ || p == over_ || p == beside_ || p == front_;
}

double GeometricRelations::nearReach() const {
  return std::max(
      {config_.beside_max_gap_m, config_.front_max_gap_m, 2.0 * config_.contact_tolerance_m});
}

bool GeometricRelations::nearEnough(const Aabb& a, const Aabb& b) const {
  return horizontalGap(a, b) <= nearReach();
}

GeometricVerdict GeometricRelations::evaluate(const GeometricBox& A, const GeometricBox& B) const {
  GeometricVerdict v;
  const Aabb& a = A.aabb;
  const Aabb& b = B.aabb;
  const double tol = config_.contact_tolerance_m;
  const double area_a = footprintArea(a);
  const double area_b = footprintArea(b);
  const double overlap = footprintOverlapArea(a, b);
  const double overlap_a = area_a > 0.0 ? overlap / area_a : 0.0;
  const double overlap_small =
      std::min(area_a, area_b) > 0.0 ? overlap / std::min(area_a, area_b) : 0.0;
  const double gap = horizontalGap(a, b);
  const double dz_contact = a.min.z() - b.max.z();  // > 0: A's bottom above B's top
  const double vol_a = volume(a);
  const double contained = vol_a > 0.0 ? intersectionVolume(a, b) / vol_a : 0.0;
  const bool a_smaller = vol_a < volume(b);
  // A container's walls surround its content along both horizontal axes (header: `in`).
  const Vec3 size_a = a.size().cwiseMax(1e-6);
  const Vec3 size_b = b.size();
  const double container_ratio = std::min(size_b.x() / size_a.x(), size_b.y() / size_a.y());
  const bool same_class =
      A.class_id && B.class_id && *A.class_id != kNoClass && *A.class_id == *B.class_id;
  // Unknown class: judged by the box alone.
  const bool holds_things = !B.class_id || *B.class_id < 0 ||
                            static_cast<std::size_t>(*B.class_id) >= can_hold_.size() ||
                            can_hold_[static_cast<std::size_t>(*B.class_id)];
  const bool can_contain =
      !same_class && holds_things && container_ratio >= config_.in_min_container_ratio;
  const bool cannot_contain = same_class || container_ratio < 1.0;

  bool on = false, in = false;
  if (on_) {
    if (std::abs(dz_contact) <= tol && overlap_a >= config_.min_support_overlap) {
      on = true;
      v.holds.emplace_back(
          *on_, std::clamp(overlap_a, 0.0, 1.0) * (1.0 - 0.5 * std::abs(dz_contact) / tol));
    } else if (std::abs(dz_contact) > 2.0 * tol || overlap == 0.0) {
      v.impossible.push_back(*on_);
    }
  }
  if (in_) {
    if (contained >= config_.in_min_containment && a_smaller && can_contain) {
      in = true;
      v.holds.emplace_back(*in_, contained);
    } else if (contained < 0.3 || !a_smaller || cannot_contain) {
      v.impossible.push_back(*in_);
    }
  }
  if (over_) {
    if (dz_contact > tol && dz_contact <= config_.over_max_gap_m && overlap_small > 0.1) {
      v.holds.emplace_back(*over_, std::min(1.0, overlap_small));
    } else if (dz_contact < -tol || overlap == 0.0) {
      v.impossible.push_back(*over_);
    }
  }
  const bool stacked = on || in || overlap_small > 0.2;
  // Vetoes need certainty: reconstructed boxes of neighbours overlap (a chair pushed under a table,
  // a few bled voxels), so footprint overlap at the same height only withholds "beside" / "in front
  // of"; they are impossible when one object rests on, sits in or floats over the other.
  const bool stacked_vertically = on || in || (overlap_small > 0.2 && !heightsOverlap(a, b));
  // "Far" for a veto scales with the larger object: a bench 2 m from a tree's crown is still beside
  // the tree, and a reconstructed fragment of the bench sits further from it than the bench does.
  const double far_scale = std::max(horizontalExtent(a), horizontalExtent(b));
  if (beside_) {
    const double ea = horizontalExtent(a), eb = horizontalExtent(b);
    const double ratio = std::max(ea, eb) / std::max(1e-6, std::min(ea, eb));
    if (!stacked && gap <= config_.beside_max_gap_m && heightsOverlap(a, b) &&
        ratio <= config_.beside_max_extent_ratio) {
      v.holds.emplace_back(*beside_, 1.0 - 0.5 * gap / config_.beside_max_gap_m);
    } else if (stacked_vertically || gap > std::max(2.0 * config_.beside_max_gap_m, far_scale)) {
      v.impossible.push_back(*beside_);
    }
  }
  if (front_) {
    bool front_holds = false;
    if (B.front) {
      const Vec2 f = *B.front;
      const Vec2 d = A.centroid.head<2>() - B.centroid.head<2>();
      const double along = d.dot(f);
      const double lateral = std::abs(d.x() * f.y() - d.y() * f.x());
      const Vec2 side(-f.y(), f.x());
      const bool adjacent = gap <= config_.front_max_gap_m && heightsOverlap(a, b);
      if (!stacked && adjacent && along > halfExtentAlong(b, f) &&
          lateral <= halfExtentAlong(b, side) + config_.front_lateral_margin_m) {
        front_holds = true;
        v.holds.emplace_back(*front_, 1.0 - 0.5 * gap / config_.front_max_gap_m);
      }
    }
    // Ruled out only when resting on / in / over B, or far from it, whether or not B's front is
    // known. Behind the estimated front is not: a 2D graph says "in front of" from its camera's
    // side, and the front is only the side most cameras saw B from (chairs on both sides of a
    // table are all "in front of" it).
    if (!front_holds &&
        (stacked_vertically || gap > std::max(2.0 * config_.front_max_gap_m, far_scale))) {
      v.impossible.push_back(*front_);
    }
  }
  return v;
}

}  // namespace g2n
