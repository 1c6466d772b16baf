// End-to-end per-keyframe latency of the Graph2Nav pipeline (projection + fusion + extraction +
// graph update) on 640x480 RGB-D at 5 cm voxels, single thread, and how it grows with the map.
//
// Frames: the analytic two-room world of tests/pipeline/synthetic_scene.hpp, 38 views rendered
// once; keyframe k replays view k mod 38 with the whole pose shifted 12 m further along x every
// lap, so the map keeps growing (new rooms' worth of voxels each lap) as in a long run.
// Counters: p50/p95/max of the per-keyframe total over all keyframes, and the medians of
// keyframes [50,150) and of the last 100, with their ratio ("growth", target <= 1.3).
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>

#include "../tests/pipeline/synthetic_scene.hpp"
#include "g2n/pipeline/graph2nav.hpp"

namespace {

using namespace g2n;

// This thread's CPU time: on the shared 2-core machine wall time is inflated by other jobs.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void BM_PipelineRgbd640(benchmark::State& state) {
  const auto keyframes = static_cast<std::size_t>(state.range(0));
  const auto scene = test::makeTwoRoomScene(640, 480);
  const auto& labels = LabelSpace::psg();
  std::vector<test::RenderedFrame> frames;
  for (std::size_t k = 0; k < scene.poses.size(); ++k) {
    frames.push_back(test::renderFrame(scene, k, labels));
  }
  SensorRig rig;
  rig.camera = scene.intrinsics;
  for (auto _ : state) {
    PipelineConfig config;
    config.map.voxel_size_m = 0.05;
    Graph2Nav pipeline(config, rig, labels);
    std::vector<double> cpu;
    for (std::size_t k = 0; k < keyframes; ++k) {
      const std::size_t view = k % frames.size();
      const double lap = static_cast<double>(k / frames.size());
      Isometry3 shift = Isometry3::Identity();
      shift.translation() = Vec3(12.0 * lap, 0, 0);
      const Keyframe kf = test::makeKeyframe(scene, k, frames[view], shift * scene.poses[view]);
      const double c0 = threadCpuMs();
      pipeline.addKeyframe(kf, frames[view].psg);
      cpu.push_back(threadCpuMs() - c0);
    }
    state.counters["cpu_p50_ms"] = percentile(cpu, 0.5);
    state.counters["cpu_p95_ms"] = percentile(cpu, 0.95);
    state.counters["cpu_max_ms"] = *std::max_element(cpu.begin(), cpu.end());
    if (const auto g = latencyGrowth(cpu)) state.counters["cpu_growth"] = *g;
    const auto& total = pipeline.latency().samples("total");
    const auto s = pipeline.latency().summary("total");
    state.counters["p50_ms"] = s.p50_ms;
    state.counters["p95_ms"] = s.p95_ms;
    state.counters["max_ms"] = s.max_ms;
    for (const char* stage : {"projection", "fusion", "extraction", "graph"}) {
      state.counters[std::string(stage) + "_p95_ms"] = pipeline.latency().summary(stage).p95_ms;
    }
    if (total.size() >= 250) {
      const double early = median({total.begin() + 50, total.begin() + 150});
      const double late = median({total.end() - 100, total.end()});
      state.counters["median_kf50_150_ms"] = early;
      state.counters["median_last100_ms"] = late;
      if (const auto g = latencyGrowth(total)) state.counters["growth"] = *g;
    }
    state.counters["voxels"] = static_cast<double>(pipeline.map().numVoxels());
    state.counters["objects"] = static_cast<double>(pipeline.graph().objects().size());
  }
}
BENCHMARK(BM_PipelineRgbd640)->Arg(300)->Arg(2000)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
