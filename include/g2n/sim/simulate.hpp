#pragma once
// End to end: world → trajectory → rendering → 2D PSG emulation → SLAM drift → a complete
// g2n-seq/1 directory (sequence.json, poses.txt, rgb/, depth/ or cloud/, psg/,
// pose_updates.jsonl, gt/). Same options → byte-identical files.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "g2n/core/keyframe.hpp"
#include "g2n/sim/psg_emulator.hpp"
#include "g2n/sim/renderer.hpp"
#include "g2n/sim/slam_emulator.hpp"
#include "g2n/sim/trajectory.hpp"

namespace g2n::sim {

struct SimulateOptions {
  std::string world = "lab";  // preset name or path to a spec .yaml
  std::uint64_t seed = 1;
  SensorKind sensor = SensorKind::kRgbd;
  std::string noise = "psgformer";           // NoiseProfile::named
  std::optional<double> length_m;            // trajectory length; default one tour of the world
  std::optional<std::size_t> max_keyframes;  // cut the sequence after this many keyframes
  RgbdSensorSpec camera;
  LidarSpec lidar;
  TrajectoryOptions trajectory;  // speed etc. (length_m above overrides its length)
  SlamDriftOptions slam;
  double camera_height_m = 1.0;    // above the floor
  double camera_pitch_deg = 10.0;  // downwards
  double lidar_height_m = 1.2;     // on top of the robot, above the camera
  int threads = 0;                 // 0 = all cores
  void validate() const;           // throws std::invalid_argument naming the field
};

struct SimulateSummary {
  std::size_t keyframes = 0;
  std::size_t objects = 0;
  std::size_t relations = 0;
  std::size_t regions = 0;
  std::size_t doors = 0;
  std::size_t loop_closures = 0;
  double length_m = 0.0;       // true path length
  double duration_s = 0.0;     // last stamp - first stamp
  double seconds = 0.0;        // wall-clock time to simulate
  double final_drift_m = 0.0;  // |estimate - truth| of the last keyframe before corrections
};

// Writes a complete g2n-seq/1 directory (created; existing files are overwritten).
// progress(done, total) is called per keyframe.
SimulateSummary simulate(const SimulateOptions& options, const std::filesystem::path& out_dir,
                         const std::function<void(std::size_t, std::size_t)>& progress = {});

// Fixed rig geometry of the simulated robot.
Isometry3 baseToCamera(double height_m, double pitch_deg);  // T_base_camera
Isometry3 baseToLidar(double height_m);                     // T_base_lidar

// The emulator's view of a rendered frame.
TrueFrame makeTrueFrame(const RgbdFrame& frame, const PinholeIntrinsics& intrinsics,
                        const Isometry3& T_world_camera, KeyframeId id);

}  // namespace g2n::sim
