#pragma once
// Embree 3 ray-casting of a World: an RGB-D camera like a RealSense D455 and a LiDAR like a
// Livox Mid-360. All outputs are deterministic in (frame, seed).

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "g2n/core/image.hpp"
#include "g2n/core/keyframe.hpp"
#include "g2n/core/pinhole_camera.hpp"
#include "g2n/core/transform.hpp"
#include "g2n/sim/world.hpp"

namespace g2n::sim {

struct RgbdSensorSpec {
  // 640x480, ~90° x 65° field of view, valid 0.3-8 m.
  PinholeIntrinsics intrinsics{640, 480, 320.0, 376.7, 319.5, 239.5, 1000.0, 0.3, 8.0};
  bool noise = true;                  // off: depth_m equals the true depth (within range)
  double noise_sigma_base_m = 0.001;  // depth noise sigma = base + quadratic * z^2
  double noise_sigma_quadratic = 0.0025;
  double edge_jump_m = 0.08;           // neighbour depth jump marking a depth edge
  double edge_hole_probability = 0.6;  // chance a depth-edge pixel is lost
  double random_hole_probability = 0.002;
  void validate() const;
};

struct LidarSpec {
  // Livox Mid-360: 360° x 59° (-7° ... +52°), 0.1-40 m, ~20k points per 0.1 s sweep, 2 cm noise.
  int points_per_sweep = 20000;
  double min_elevation_deg = -7.0;
  double max_elevation_deg = 52.0;
  double min_range_m = 0.1;
  double max_range_m = 40.0;
  double range_noise_sigma_m = 0.02;  // 0 = noise-free
  void validate() const;
};

// One rendered camera frame.
struct RgbdFrame {
  RgbImage rgb;                 // shaded by class colour, instance tint and surface normal
  DepthImage depth_true_m;      // along the optical axis, 0 where nothing is hit / out of range
  DepthImage depth_m;           // with sensor noise and holes (what depth/ stores)
  SegmentIdImage instance_ids;  // GtObject::instance of the surface hit, 0 = nothing
};

struct LidarSweep {
  std::vector<Vec3f> points_L;           // hits in the LiDAR frame (x forward, z up)
  std::vector<std::uint64_t> instances;  // instance hit by each point
};

struct RayHit {
  double distance = 0.0;
  std::uint64_t instance = 0;
  Vec3 normal_W = Vec3::UnitZ();  // geometric normal facing the ray origin
};

// Holds the committed Embree scene of a World. Add every object to the World (placeObject)
// before constructing the renderer; later changes are not seen. Thread-safe for rendering.
class Renderer {
 public:
  explicit Renderer(const World& world);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Camera frame C: x right, y down, z forward.
  RgbdFrame renderRgbd(const RgbdSensorSpec& spec, const Isometry3& T_world_camera,
                       KeyframeId frame, std::uint64_t seed) const;
  // The same frame rendered into out, whose images are reused when they already have the
  // sensor's size (no allocation, no page faults), otherwise replaced.
  void renderRgbd(const RgbdSensorSpec& spec, const Isometry3& T_world_camera, KeyframeId frame,
                  std::uint64_t seed, RgbdFrame& out) const;
  LidarSweep renderLidar(const LidarSpec& spec, const Isometry3& T_world_lidar, KeyframeId frame,
                         std::uint64_t seed) const;
  // First hit along origin + t * dir (dir need not be unit), t in (0, max_distance].
  std::optional<RayHit> castRay(const Vec3& origin_W, const Vec3& dir_W, double max_distance) const;

  std::size_t triangleCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace g2n::sim
