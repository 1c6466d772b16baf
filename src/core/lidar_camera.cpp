#include "g2n/core/lidar_camera.hpp"

#include <cmath>
#include <stdexcept>

namespace g2n {

LidarCamera::LidarCamera(const PinholeCamera& camera, const Isometry3& T_camera_lidar,
                         double min_range_m, double max_range_m)
    : camera_(camera),
      T_camera_lidar_(T_camera_lidar),
      min_range_m_(min_range_m),
      max_range_m_(max_range_m) {
  requireValidPose(T_camera_lidar_, "LidarCamera: T_camera_lidar");
  if (!std::isfinite(min_range_m) || !std::isfinite(max_range_m) || min_range_m < 0.0 ||
      max_range_m <= min_range_m) {
    throw std::invalid_argument("LidarCamera: need 0 <= min_range_m < max_range_m");
  }
}

std::optional<PixelCoord> LidarCamera::pixelOf(const Vec3& p_L) const {
  return camera_.projectToPixel(T_camera_lidar_ * p_L);
}

bool LidarCamera::rangeValid(const Vec3& p_L) const {
  if (!p_L.allFinite()) return false;
  const double r = p_L.norm();
  return r >= min_range_m_ && r <= max_range_m_;
}

}  // namespace g2n
