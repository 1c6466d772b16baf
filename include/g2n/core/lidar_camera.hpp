#pragma once

#include <optional>

#include "g2n/core/pinhole_camera.hpp"

namespace g2n {

// A LiDAR rigidly mounted with a camera. Points in the LiDAR frame L are read against the
// camera image through T_camera_lidar (p_C = T_camera_lidar * p_L).
class LidarCamera {
 public:
  LidarCamera(const PinholeCamera& camera, const Isometry3& T_camera_lidar,
              double min_range_m = 0.3, double max_range_m = 100.0);

  const PinholeCamera& camera() const { return camera_; }
  const Isometry3& T_camera_lidar() const { return T_camera_lidar_; }
  double minRange() const { return min_range_m_; }
  double maxRange() const { return max_range_m_; }

  // Pixel that sees the LiDAR point, when it is in front of the camera and inside the image.
  std::optional<PixelCoord> pixelOf(const Vec3& p_L) const;
  bool rangeValid(const Vec3& p_L) const;

 private:
  PinholeCamera camera_;
  Isometry3 T_camera_lidar_;
  double min_range_m_;
  double max_range_m_;
};

}  // namespace g2n
