#include "g2n/core/keyframe.hpp"

namespace g2n {

std::string_view toString(SensorKind kind) {
  switch (kind) {
    case SensorKind::kRgbd:
      return "rgbd";
    case SensorKind::kLidarCamera:
      return "lidar_camera";
  }
  return "unknown";
}

std::optional<SensorKind> sensorKindFromString(std::string_view s) {
  if (s == "rgbd") return SensorKind::kRgbd;
  if (s == "lidar_camera") return SensorKind::kLidarCamera;
  return std::nullopt;
}

}  // namespace g2n
