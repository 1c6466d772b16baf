#pragma once
// Geometry templates of object classes: real-world sizes (metres) and the primitives an object is
// made of. Local object frame: origin at the footprint centre on the supporting surface, x the
// object's front (facing direction), y to its left, z up. size = (depth x, width y, height z).

#include <optional>
#include <string>
#include <vector>

#include "g2n/sim/world.hpp"

namespace g2n::sim::detail {

struct TemplateInfo {
  Vec3 min_size;
  Vec3 max_size;
  double mount_height = 0.0;  // wall-mounted classes: bottom height above the floor
};

std::optional<TemplateInfo> templateInfo(const std::string& class_name);

struct BuiltShape {
  std::vector<Primitive> primitives;     // world frame
  std::vector<SupportSurface> supports;  // world frame
};

// Any class: its template when there is one, else a plain box of `size`.
BuiltShape buildShape(const std::string& class_name, const Vec3& size,
                      const Isometry3& T_world_object);

}  // namespace g2n::sim::detail
