#include "g2n/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace g2n::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

bool pointInPolygon(const std::vector<Vec2>& poly, const Vec2& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}
}  // namespace

Aabb Primitive::aabb() const {
  // Bounding box of the local box [-h, h] (a cylinder / ellipsoid fits in it) under the pose.
  const Mat3 R = T_world_primitive.linear();
  const Vec3 extent = R.cwiseAbs() * half_extents;
  Aabb box;
  box.min = T_world_primitive.translation() - extent;
  box.max = T_world_primitive.translation() + extent;
  return box;
}

double Primitive::surfaceArea() const {
  const Vec3& h = half_extents;
  switch (kind) {
    case PrimitiveKind::kBox:
      return 8.0 * (h.x() * h.y() + h.y() * h.z() + h.x() * h.z());
    case PrimitiveKind::kCylinder:
      return 2.0 * kPi * h.x() * h.x() + 2.0 * kPi * h.x() * 2.0 * h.z();
    case PrimitiveKind::kEllipsoid: {
      // Knud Thomsen's approximation.
      const double p = 1.6075;
      const double a = std::pow(h.x(), p), b = std::pow(h.y(), p), c = std::pow(h.z(), p);
      return 4.0 * kPi * std::pow((a * b + a * c + b * c) / 3.0, 1.0 / p);
    }
  }
  return 0.0;
}

const WorldObject* World::find(std::uint64_t instance) const {
  if (instance == 0 || instance > objects.size()) return nullptr;
  return &objects[instance - 1];
}

WorldObject* World::find(std::uint64_t instance) {
  if (instance == 0 || instance > objects.size()) return nullptr;
  return &objects[instance - 1];
}

std::optional<std::uint64_t> World::regionAt(const Vec2& p_xy) const {
  for (const auto& r : regions) {
    if (pointInPolygon(r.polygon, p_xy)) return r.id;
  }
  return std::nullopt;
}

const io::GtRegion* World::region(std::uint64_t id) const {
  for (const auto& r : regions) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

Aabb World::bounds() const {
  Aabb b;
  b.min = Vec3::Constant(std::numeric_limits<double>::max());
  b.max = Vec3::Constant(std::numeric_limits<double>::lowest());
  for (const auto& r : regions) {
    for (const auto& p : r.polygon) {
      b.min.head<2>() = b.min.head<2>().cwiseMin(p);
      b.max.head<2>() = b.max.head<2>().cwiseMax(p);
    }
  }
  b.min.z() = 0.0;
  b.max.z() = indoor ? wall_height_m : 10.0;
  if (regions.empty()) b = Aabb{};
  return b;
}

std::uint64_t World::addObject(WorldObject object, const LabelSpace& labels) {
  if (object.primitives.empty()) {
    throw std::invalid_argument("World::addObject: object of class '" + object.gt.class_name +
                                "' has no primitives");
  }
  if (object.gt.class_id == kNoClass) {
    object.gt.class_id = labels.requireClass(object.gt.class_name);
  }
  object.gt.class_name = labels.className(object.gt.class_id);
  object.gt.instance = objects.size() + 1;
  Vec3 weighted = Vec3::Zero();
  double total_area = 0.0;
  Aabb box = object.primitives.front().aabb();
  for (const auto& p : object.primitives) {
    const double a = p.surfaceArea();
    weighted += a * p.T_world_primitive.translation();
    total_area += a;
    const Aabb pb = p.aabb();
    box.min = box.min.cwiseMin(pb.min);
    box.max = box.max.cwiseMax(pb.max);
  }
  object.gt.centroid = total_area > 0.0 ? Vec3(weighted / total_area) : box.center();
  object.gt.aabb = box;
  object.gt.region = regionAt(object.gt.centroid.head<2>());
  object.gt.is_large = labels.isLarge(object.gt.class_id);
  objects.push_back(std::move(object));
  return objects.back().gt.instance;
}

void World::addRelation(std::uint64_t subject, const std::string& predicate, std::uint64_t object,
                        const LabelSpace& labels) {
  if (!find(subject) || !find(object) || subject == object) {
    throw std::invalid_argument("World::addRelation: bad instances " + std::to_string(subject) +
                                " " + predicate + " " + std::to_string(object));
  }
  io::GtRelation r;
  r.subject = subject;
  r.object = object;
  r.predicate = labels.requirePredicate(predicate);
  r.predicate_name = labels.predicateName(r.predicate);
  relations.push_back(r);
}

io::GroundTruth World::groundTruth() const {
  io::GroundTruth gt;
  gt.objects.reserve(objects.size());
  for (const auto& o : objects) gt.objects.push_back(o.gt);
  gt.relations = relations;
  gt.regions = regions;
  gt.doors = doors;
  return gt;
}

}  // namespace g2n::sim
