#include "g2n/core/pinhole_camera.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace g2n {

namespace {
void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw std::invalid_argument(std::string("camera intrinsics: field '") + field + "' " + why);
}
bool finitePositive(double x) { return std::isfinite(x) && x > 0.0; }
}  // namespace

void PinholeIntrinsics::validate() const {
  require(width > 0, "width", "must be > 0, got " + std::to_string(width));
  require(height > 0, "height", "must be > 0, got " + std::to_string(height));
  require(finitePositive(fx), "fx", "must be finite and > 0");
  require(finitePositive(fy), "fy", "must be finite and > 0");
  require(std::isfinite(cx), "cx", "must be finite");
  require(std::isfinite(cy), "cy", "must be finite");
  require(finitePositive(depth_scale), "depth_scale", "must be finite and > 0");
  require(std::isfinite(min_depth_m) && min_depth_m >= 0.0, "min_depth_m", "must be finite and >= 0");
  require(std::isfinite(max_depth_m) && max_depth_m > min_depth_m, "max_depth_m",
          "must be finite and > min_depth_m");
}

PinholeCamera::PinholeCamera(const PinholeIntrinsics& intrinsics)
    : k_(intrinsics), inv_fx_(1.0), inv_fy_(1.0) {
  k_.validate();
  inv_fx_ = 1.0 / k_.fx;
  inv_fy_ = 1.0 / k_.fy;
}

std::optional<Vec2> PinholeCamera::project(const Vec3& p_C) const {
  if (!(p_C.z() > 0.0) || !p_C.allFinite()) return std::nullopt;
  const double inv_z = 1.0 / p_C.z();
  return Vec2(k_.fx * p_C.x() * inv_z + k_.cx, k_.fy * p_C.y() * inv_z + k_.cy);
}

std::optional<PixelCoord> PinholeCamera::projectToPixel(const Vec3& p_C) const {
  const auto uv = project(p_C);
  if (!uv) return std::nullopt;
  const double u = std::floor(uv->x() + 0.5);
  const double v = std::floor(uv->y() + 0.5);
  if (u < 0.0 || v < 0.0 || u >= k_.width || v >= k_.height) return std::nullopt;
  return PixelCoord{static_cast<int>(u), static_cast<int>(v)};
}

Vec3 PinholeCamera::unproject(double u, double v, double depth_m) const {
  return Vec3((u - k_.cx) * inv_fx_ * depth_m, (v - k_.cy) * inv_fy_ * depth_m, depth_m);
}

bool PinholeCamera::depthInRange(double depth_m) const {
  return std::isfinite(depth_m) && depth_m >= k_.min_depth_m && depth_m <= k_.max_depth_m;
}

}  // namespace g2n
