#pragma once
// One-primitive objects for the renderer tests' hand-built worlds.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "g2n/core/label_space.hpp"
#include "g2n/sim/world.hpp"

namespace g2n::sim::test {

// Adds an object of class `cls` made of one primitive of full size `size`, centred at `center`
// and turned by `yaw_rad` about world z; returns its instance id.
inline std::uint64_t addShape(World& w, const std::string& cls, PrimitiveKind kind,
                              const Vec3& center, const Vec3& size, double yaw_rad = 0.0) {
  Primitive p;
  p.kind = kind;
  p.T_world_primitive.translation() = center;
  p.T_world_primitive.linear() = Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  p.half_extents = 0.5 * size;
  WorldObject o;
  o.gt.class_name = cls;
  o.primitives = {p};
  return w.addObject(o, LabelSpace::psg());
}

inline std::uint64_t addBox(World& w, const std::string& cls, const Vec3& center,
                            const Vec3& size) {
  return addShape(w, cls, PrimitiveKind::kBox, center, size);
}

}  // namespace g2n::sim::test
