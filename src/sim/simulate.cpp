#include "g2n/sim/simulate.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/sequence.hpp"
#include "g2n/sim/occupancy_grid.hpp"
#include "g2n/sim/world_builder.hpp"
#include "random.hpp"

namespace g2n::sim {

namespace fs = std::filesystem;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Only files this simulator writes are cleared from a previous sequence in the same folder.
void prepareOutput(const fs::path& out) {
  if (fs::exists(out) && !fs::is_directory(out)) {
    throw std::invalid_argument("out: '" + out.string() + "' exists and is not a directory");
  }
  if (fs::exists(out) && !fs::is_empty(out) && !fs::exists(out / "sequence.json")) {
    throw std::invalid_argument("out: '" + out.string() +
                                "' is not empty and holds no sequence.json; refusing to write "
                                "a sequence into it");
  }
  for (const char* sub : {"rgb", "depth", "cloud", "psg"}) {
    const fs::path d = out / sub;
    if (!fs::is_directory(d)) continue;
    for (const auto& e : fs::directory_iterator(d)) {
      const auto ext = e.path().extension();
      if (e.is_regular_file() && (ext == ".png" || ext == ".bin" || ext == ".json")) {
        fs::remove(e.path());
      }
    }
  }
  fs::remove(out / "pose_updates.jsonl");
  fs::create_directories(out);
}
}  // namespace

void SimulateOptions::validate() const {
  if (world.empty()) throw std::invalid_argument("world: must name a preset or a .yaml spec");
  if (length_m && !(*length_m > 0.0 && *length_m <= 100000.0)) {
    throw std::invalid_argument("length_m: must be within (0, 100000] m");
  }
  if (max_keyframes && *max_keyframes == 0) {
    throw std::invalid_argument("max_keyframes: must be positive");
  }
  camera.validate();
  lidar.validate();
  trajectory.validate();
  slam.validate();
  if (!(camera_height_m > 0.05 && camera_height_m < 5.0)) {
    throw std::invalid_argument("camera_height_m: must be within (0.05, 5) m");
  }
  if (!(std::abs(camera_pitch_deg) < 80.0)) {
    throw std::invalid_argument("camera_pitch_deg: must be within (-80, 80)");
  }
  if (!(lidar_height_m > 0.05 && lidar_height_m < 5.0)) {
    throw std::invalid_argument("lidar_height_m: must be within (0.05, 5) m");
  }
  if (threads < 0) throw std::invalid_argument("threads: must not be negative");
  NoiseProfile::named(noise);  // throws on an unknown profile
}

Isometry3 baseToCamera(double height_m, double pitch_deg) {
  Mat3 R0;
  // Columns: camera x (right) = -y_base, camera y (down) = -z_base, camera z (forward) = x_base.
  R0.col(0) = -Vec3::UnitY();
  R0.col(1) = -Vec3::UnitZ();
  R0.col(2) = Vec3::UnitX();
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(pitch_deg * kDeg, Vec3::UnitY()).toRotationMatrix() * R0;
  T.translation() = Vec3(0.1, 0.0, height_m);
  return T;
}

Isometry3 baseToLidar(double height_m) {
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(0.0, 0.0, height_m);
  return T;
}

TrueFrame makeTrueFrame(const RgbdFrame& frame, const PinholeIntrinsics& intrinsics,
                        const Isometry3& T_world_camera, KeyframeId id) {
  TrueFrame t;
  t.frame = id;
  t.camera = PinholeCamera(intrinsics);
  t.T_world_camera = T_world_camera;
  t.instance_ids = frame.instance_ids;
  t.depth_m = frame.depth_true_m;
  return t;
}

SimulateSummary simulate(const SimulateOptions& options, const fs::path& out_dir,
                         const std::function<void(std::size_t, std::size_t)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  options.validate();
  const LabelSpace& labels = LabelSpace::psg();
  const WorldSpec spec = resolveWorldSpec(options.world);
  const World world = buildWorld(spec, options.seed, labels);

  OccupancyOptions occ;
  occ.resolution_m = spec.occupancy_resolution_m;
  const OccupancyGrid grid = buildOccupancyGrid(world, occ);
  TrajectoryOptions traj = options.trajectory;
  if (options.length_m) traj.length_m = options.length_m;
  if (!world.indoor && traj.speed_mps == TrajectoryOptions{}.speed_mps) traj.speed_mps = 1.2;
  std::vector<RobotPose> robot = planTrajectory(world, grid, traj, options.seed);
  if (options.max_keyframes && robot.size() > *options.max_keyframes) {
    robot.resize(*options.max_keyframes);
  }

  const bool lidar = options.sensor == SensorKind::kLidarCamera;
  const Isometry3 T_base_camera = baseToCamera(options.camera_height_m, options.camera_pitch_deg);
  const Isometry3 T_base_lidar = baseToLidar(options.lidar_height_m);
  const Isometry3 T_base_sensor = lidar ? T_base_lidar : T_base_camera;
  const Isometry3 T_sensor_camera = T_base_sensor.inverse() * T_base_camera;
  std::vector<io::StampedPose> truth;
  truth.reserve(robot.size());
  for (std::size_t i = 0; i < robot.size(); ++i) {
    truth.push_back(
        {static_cast<KeyframeId>(i), robot[i].stamp, robot[i].T_world_base * T_base_sensor});
  }
  const SlamResult slam = emulateSlam(truth, options.slam, options.seed);

  prepareOutput(out_dir);
  io::SequenceInfo info;
  info.rig.kind = options.sensor;
  info.rig.camera = options.camera.intrinsics;
  if (lidar) {
    info.rig.T_camera_lidar = T_base_camera.inverse() * T_base_lidar;
    info.rig.lidar_min_range_m = options.lidar.min_range_m;
    info.rig.lidar_max_range_m = options.lidar.max_range_m;
  }
  info.num_frames = truth.size();
  info.world = world.name;
  info.seed = options.seed;
  info.noise_profile = options.noise;
  io::writeSequenceInfo(out_dir, info);
  io::writePoses(out_dir / "poses.txt", slam.estimate);
  io::writePoseUpdates(out_dir / "pose_updates.jsonl", slam.loop_closures);
  io::GroundTruth gt = world.groundTruth();
  gt.poses = truth;
  io::writeGroundTruth(out_dir / "gt", gt);

  const Renderer renderer(world);
  const PsgEmulator emulator(NoiseProfile::named(options.noise), labels,
                             detail::mixSeed(options.seed, 0x505347ULL));
  const std::uint64_t render_seed = detail::mixSeed(options.seed, 0x52454E44ULL);
  std::optional<tbb::global_control> limit;
  if (options.threads > 0) {
    limit.emplace(tbb::global_control::max_allowed_parallelism,
                  static_cast<std::size_t>(options.threads));
  }
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  const std::size_t total = truth.size();
  std::vector<std::string> frame_truth(total);  // gt/frames.jsonl, one line per keyframe
  tbb::parallel_for(std::size_t{0}, total, [&](std::size_t i) {
    const KeyframeId id = truth[i].frame;
    const Isometry3 T_world_camera = truth[i].T_world_sensor * T_sensor_camera;
    RgbdSensorSpec cam = options.camera;
    const RgbdFrame f = renderer.renderRgbd(cam, T_world_camera, id, render_seed);
    io::writeRgb(out_dir, id, f.rgb);
    if (lidar) {
      const LidarSweep sweep =
          renderer.renderLidar(options.lidar, truth[i].T_world_sensor, id, render_seed);
      io::writeCloud(out_dir, id, sweep.points_L);
    } else {
      io::writeDepth(out_dir, id, f.depth_m, cam.intrinsics.depth_scale);
    }
    const EmulationResult emulated =
        emulator.emulateWithStats(makeTrueFrame(f, cam.intrinsics, T_world_camera, id), gt);
    io::writePsgFrame(out_dir, id, emulated.graph, labels);
    frame_truth[i] = frameTruthJsonLine(id, emulated);
    const std::size_t n = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(n, total);
    }
  });
  std::string frames_jsonl;
  for (const std::string& line : frame_truth) frames_jsonl += line + "\n";
  io::writeFileAtomic(out_dir / "gt" / "frames.jsonl", frames_jsonl);

  SimulateSummary s;
  s.keyframes = total;
  s.objects = world.objects.size();
  s.relations = world.relations.size();
  s.regions = world.regions.size();
  s.doors = world.doors.size();
  s.loop_closures = slam.loop_closures.size();
  s.length_m = pathLength(robot);
  s.duration_s = robot.empty() ? 0.0 : robot.back().stamp - robot.front().stamp;
  if (!truth.empty()) {
    s.final_drift_m =
        translationDistance(slam.estimate.back().T_world_sensor, truth.back().T_world_sensor);
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace g2n::sim
