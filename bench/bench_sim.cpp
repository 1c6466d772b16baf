// Simulator speed: RGB-D frames (640x480) and LiDAR sweeps (20k points) of the lab world, and a
// whole sequence written end to end.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <filesystem>
#include <memory>

#include "g2n/sim/occupancy_grid.hpp"
#include "g2n/sim/renderer.hpp"
#include "g2n/sim/simulate.hpp"
#include "g2n/sim/trajectory.hpp"
#include "g2n/sim/world_builder.hpp"

namespace {

struct LabScene {
  g2n::sim::World world = g2n::sim::buildWorld("lab", 1);
  g2n::sim::Renderer renderer{world};
  std::vector<g2n::sim::RobotPose> poses;
  LabScene() {
    const auto grid = g2n::sim::buildOccupancyGrid(world);
    poses = g2n::sim::planTrajectory(world, grid, {}, 1);
  }
};

LabScene& lab() {
  static LabScene scene;
  return scene;
}

// Arg: worker threads (0 = all cores). With 1 thread, CPU time is the whole per-frame cost even on
// a busy machine.
std::unique_ptr<tbb::global_control> threadLimit(const benchmark::State& state) {
  if (state.range(0) <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               static_cast<std::size_t>(state.range(0)));
}

void BM_RenderRgbd640x480(benchmark::State& state) {
  auto& s = lab();
  const auto limit = threadLimit(state);
  const g2n::sim::RgbdSensorSpec spec;
  const g2n::Isometry3 T_base_camera = g2n::sim::baseToCamera(1.0, 10.0);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& pose = s.poses[i++ % s.poses.size()];
    auto f = s.renderer.renderRgbd(spec, pose.T_world_base * T_base_camera, i, 1);
    benchmark::DoNotOptimize(f.depth_m.data());
  }
  state.counters["rays/s"] =
      benchmark::Counter(640.0 * 480.0, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["triangles"] = static_cast<double>(s.renderer.triangleCount());
}
BENCHMARK(BM_RenderRgbd640x480)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same frames rendered into one reused RgbdFrame: no allocation, so no page faults on the
// 4.5 MB of fresh images (what a caller that keeps a frame per thread pays).
void BM_RenderRgbd640x480Reuse(benchmark::State& state) {
  auto& s = lab();
  const auto limit = threadLimit(state);
  const g2n::sim::RgbdSensorSpec spec;
  const g2n::Isometry3 T_base_camera = g2n::sim::baseToCamera(1.0, 10.0);
  g2n::sim::RgbdFrame f;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& pose = s.poses[i++ % s.poses.size()];
    s.renderer.renderRgbd(spec, pose.T_world_base * T_base_camera, i, 1, f);
    benchmark::DoNotOptimize(f.depth_m.data());
  }
  state.counters["rays/s"] =
      benchmark::Counter(640.0 * 480.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RenderRgbd640x480Reuse)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderLidarSweep(benchmark::State& state) {
  auto& s = lab();
  const auto limit = threadLimit(state);
  const g2n::sim::LidarSpec spec;  // 20k points
  const g2n::Isometry3 T_base_lidar = g2n::sim::baseToLidar(1.2);
  std::size_t i = 0, points = 0;
  for (auto _ : state) {
    const auto& pose = s.poses[i++ % s.poses.size()];
    auto sweep = s.renderer.renderLidar(spec, pose.T_world_base * T_base_lidar, i, 1);
    points += sweep.points_L.size();
    benchmark::DoNotOptimize(sweep.points_L.data());
  }
  state.counters["points/sweep"] =
      static_cast<double>(points) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RenderLidarSweep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// 300 keyframes of the lab world, 640x480 RGB-D, psgformer noise, written to a temp folder.
void BM_SimulateLab300Keyframes(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / "g2n_bench_sim_lab300";
  g2n::sim::SimulateOptions o;
  o.world = "lab";
  o.seed = 1;
  o.length_m = 200.0;
  o.max_keyframes = 300;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    const auto summary = g2n::sim::simulate(o, dir);
    state.counters["keyframes"] = static_cast<double>(summary.keyframes);
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_SimulateLab300Keyframes)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
