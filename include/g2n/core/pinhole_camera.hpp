#pragma once

#include <optional>

#include "g2n/core/transform.hpp"

namespace g2n {

// Pixel coordinates: u to the right, v down, (0,0) the centre of the top-left pixel.
// Camera frame C: x right, y down, z forward (optical axis).
struct PinholeIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 320.0;
  double fy = 320.0;
  double cx = 319.5;
  double cy = 239.5;
  double depth_scale = 1000.0;  // raw uint16 depth units per metre (mm: 1000, TUM: 5000)
  double min_depth_m = 0.1;     // valid measurement range
  double max_depth_m = 10.0;

  // Throws std::invalid_argument naming the field when a value is impossible.
  void validate() const;
  friend bool operator==(const PinholeIntrinsics&, const PinholeIntrinsics&) = default;
};

struct PixelCoord {
  int u = 0;
  int v = 0;
};

class PinholeCamera {
 public:
  PinholeCamera() : PinholeCamera(PinholeIntrinsics{}) {}
  explicit PinholeCamera(const PinholeIntrinsics& intrinsics);

  const PinholeIntrinsics& intrinsics() const { return k_; }
  int width() const { return k_.width; }
  int height() const { return k_.height; }

  // Sub-pixel projection of a point in the camera frame; nullopt when behind (z <= 0).
  std::optional<Vec2> project(const Vec3& p_C) const;
  // Nearest pixel of a point in the camera frame; nullopt when behind or outside the image.
  std::optional<PixelCoord> projectToPixel(const Vec3& p_C) const;
  // Point in the camera frame at pixel (u, v) with depth z (metres along the optical axis).
  Vec3 unproject(double u, double v, double depth_m) const;
  bool inImage(int u, int v) const { return u >= 0 && v >= 0 && u < k_.width && v < k_.height; }
  bool depthInRange(double depth_m) const;

 private:
  PinholeIntrinsics k_;
  double inv_fx_;
  double inv_fy_;
};

}  // namespace g2n
