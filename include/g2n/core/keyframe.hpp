#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "g2n/core/image.hpp"
#include "g2n/core/lidar_camera.hpp"
#include "g2n/core/pinhole_camera.hpp"
#include "g2n/core/transform.hpp"

namespace g2n {

using KeyframeId = std::uint64_t;

enum class SensorKind { kRgbd, kLidarCamera };
std::string_view toString(SensorKind kind);                    // "rgbd" | "lidar_camera"
std::optional<SensorKind> sensorKindFromString(std::string_view s);

// Calibration shared by all keyframes of a sequence.
struct SensorRig {
  SensorKind kind = SensorKind::kRgbd;
  PinholeIntrinsics camera;
  // Only for kLidarCamera: p_C = T_camera_lidar * p_L.
  Isometry3 T_camera_lidar = Isometry3::Identity();
  double lidar_min_range_m = 0.3;
  double lidar_max_range_m = 100.0;
};

// One keyframe of the SLAM system. The sensor frame is the camera for RGB-D and the LiDAR for
// LiDAR-camera rigs (the frame the SLAM poses and the point cloud are expressed in).
struct Keyframe {
  KeyframeId id = 0;
  double stamp = 0.0;  // seconds
  Isometry3 T_world_sensor = Isometry3::Identity();
  RgbImage rgb;                      // may be empty when a PSG graph is given precomputed
  DepthImage depth;                  // RGB-D: metres, aligned with the camera image
  std::vector<Vec3f> points_L;       // LiDAR-camera: points in the LiDAR frame
};

}  // namespace g2n
