// Mapping benchmarks (issue 2): label projection + voxel integration, object extraction, loop
// closure, memory per voxel and integration cost as the map grows. Worlds:
// bench/peer/mapping_world.hpp.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "g2n/mapping/label_projector.hpp"
#include "g2n/mapping/object_extractor.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"
#include "peer/mapping_world.hpp"

namespace {

using namespace g2n;

SemanticVoxelMapConfig mapConfig(double voxel) {
  SemanticVoxelMapConfig cfg;
  cfg.voxel_size_m = voxel;
  return cfg;
}

void setMapCounters(benchmark::State& state, const SemanticVoxelMap& map) {
  state.counters["voxels"] = static_cast<double>(map.numVoxels());
  state.counters["bytes_per_voxel"] =
      static_cast<double>(map.voxelMemoryBytes()) / static_cast<double>(map.numVoxels());
}

// Projection of one 640x480 labeled depth frame into sensor-frame points.
void BM_ProjectDepthFrame(benchmark::State& state) {
  const auto frame = benchworld::renderCorridorFrame(6.0);
  const LabelProjector projector;
  std::size_t kept = 0;
  for (auto _ : state) {
    const LabeledCloud cloud = projector.fromDepth(frame.camera, frame.depth, frame.psg);
    kept = cloud.points.size();
    benchmark::DoNotOptimize(cloud.points.data());
  }
  state.counters["points"] = static_cast<double>(kept);
}
BENCHMARK(BM_ProjectDepthFrame)->Unit(benchmark::kMillisecond);

// Integrating one 640x480 labeled depth frame at 5 cm into a map already holding the 10
// neighbouring frames (the frame is taken out again outside the timed region).
void BM_IntegrateDepthFrame(benchmark::State& state) {
  SemanticVoxelMap map(mapConfig(0.05), LabelSpace::psg());
  for (int i = 0; i < 10; ++i) {
    map.integrate(static_cast<KeyframeId>(i + 1), benchworld::corridorCameraPose(0.3 * i),
                  benchworld::corridorDepthCloud(0.3 * i));
  }
  const LabeledCloud cloud = benchworld::corridorDepthCloud(3.15);
  const Isometry3 T = benchworld::corridorCameraPose(3.15);
  map.clearDirty();
  for (auto _ : state) {
    map.integrate(100, T, cloud);
    state.PauseTiming();
    map.clearDirty();
    map.deintegrate(100);
    map.clearDirty();
    state.ResumeTiming();
  }
  state.counters["points"] = static_cast<double>(cloud.points.size());
  map.integrate(100, T, cloud);
  state.counters["voxels_touched"] = static_cast<double>(map.lastIntegrationStats().voxels_touched);
  setMapCounters(state, map);
}
BENCHMARK(BM_IntegrateDepthFrame)->Unit(benchmark::kMillisecond);

// Same, with instance evidence recording off (what the split bookkeeping costs).
void BM_IntegrateDepthFrameNoInstanceEvidence(benchmark::State& state) {
  SemanticVoxelMapConfig cfg = mapConfig(0.05);
  cfg.record_instance_evidence = false;
  SemanticVoxelMap map(cfg, LabelSpace::psg());
  for (int i = 0; i < 10; ++i) {
    map.integrate(static_cast<KeyframeId>(i + 1), benchworld::corridorCameraPose(0.3 * i),
                  benchworld::corridorDepthCloud(0.3 * i));
  }
  const LabeledCloud cloud = benchworld::corridorDepthCloud(3.15);
  const Isometry3 T = benchworld::corridorCameraPose(3.15);
  for (auto _ : state) {
    map.integrate(100, T, cloud);
    state.PauseTiming();
    map.clearDirty();
    map.deintegrate(100);
    map.clearDirty();
    state.ResumeTiming();
  }
}
BENCHMARK(BM_IntegrateDepthFrameNoInstanceEvidence)->Unit(benchmark::kMillisecond);

// A 64-beam LiDAR scan (64k rays) at 10 cm.
void BM_IntegrateLidarScan(benchmark::State& state) {
  SemanticVoxelMap map(mapConfig(0.10), LabelSpace::psg());
  for (int i = 0; i < 10; ++i) {
    map.integrate(static_cast<KeyframeId>(i + 1), benchworld::lidarPose(1.0 * i),
                  benchworld::corridorLidarScan(1.0 * i));
  }
  const LabeledCloud cloud = benchworld::corridorLidarScan(5.5);
  const Isometry3 T = benchworld::lidarPose(5.5);
  for (auto _ : state) {
    map.integrate(100, T, cloud);
    state.PauseTiming();
    map.clearDirty();
    map.deintegrate(100);
    map.clearDirty();
    state.ResumeTiming();
  }
  state.counters["points"] = static_cast<double>(cloud.points.size());
  setMapCounters(state, map);
}
BENCHMARK(BM_IntegrateLidarScan)->Unit(benchmark::kMillisecond);

void BM_ExtractObjectsFull(benchmark::State& state) {
  benchworld::BoxFieldMap& f = benchworld::boxFieldMap();
  ObjectExtractor ex(ObjectExtractorConfig{}, LabelSpace::psg());
  for (auto _ : state) {
    ex.rebuild(f.map);
    benchmark::DoNotOptimize(ex.objects().size());
  }
  state.counters["objects"] = static_cast<double>(ex.objects().size());
  setMapCounters(state, f.map);
}
BENCHMARK(BM_ExtractObjectsFull)->Unit(benchmark::kMillisecond);

// Without instance splitting: the configuration compared with PCL's Euclidean clustering.
void BM_ExtractObjectsFullNoSplit(benchmark::State& state) {
  benchworld::BoxFieldMap& f = benchworld::boxFieldMap();
  ObjectExtractorConfig cfg;
  cfg.split_instances = false;
  ObjectExtractor ex(cfg, LabelSpace::psg());
  for (auto _ : state) {
    ex.rebuild(f.map);
    benchmark::DoNotOptimize(ex.objects().size());
  }
  state.counters["objects"] = static_cast<double>(ex.objects().size());
}
BENCHMARK(BM_ExtractObjectsFullNoSplit)->Unit(benchmark::kMillisecond);

// 5 % of the map dirty: 1 or 2 of the 29 keyframe rows re-integrated per iteration (untimed).
void BM_ExtractObjectsDirty(benchmark::State& state) {
  benchworld::BoxFieldMap& f = benchworld::boxFieldMap();
  ObjectExtractor ex(ObjectExtractorConfig{}, LabelSpace::psg());
  ex.rebuild(f.map);
  std::size_t row = 0, dirty = 0;
  for (auto _ : state) {
    state.PauseTiming();
    f.dirtyFivePercent(row);
    dirty = f.map.dirtyVoxels().size();
    state.ResumeTiming();
    ex.update(f.map);
  }
  state.counters["dirty_voxels"] = static_cast<double>(dirty);
  state.counters["objects"] = static_cast<double>(ex.objects().size());
}
BENCHMARK(BM_ExtractObjectsDirty)->Unit(benchmark::kMillisecond);

// Loop closure: 60 VGA keyframes in the map, 50 of them moved (alternating between two pose
// sets) per iteration, followed by the incremental object update.
void BM_LoopClosure50(benchmark::State& state) {
  SemanticVoxelMap map(mapConfig(0.05), LabelSpace::psg());
  std::map<KeyframeId, Isometry3> a, b;
  for (int i = 0; i < 60; ++i) {
    const double x = 0.25 * i;
    const Isometry3 T = benchworld::corridorCameraPose(x);
    map.integrate(static_cast<KeyframeId>(i + 1), T, benchworld::corridorDepthCloud(x));
    if (i >= 10) {
      Isometry3 D = Isometry3::Identity();
      D.translation() = Vec3(0.01 * (i - 10), -0.005 * (i - 10), 0.0);
      a[static_cast<KeyframeId>(i + 1)] = D * T;
      b[static_cast<KeyframeId>(i + 1)] = T;
    }
  }
  ObjectExtractor ex(ObjectExtractorConfig{}, LabelSpace::psg());
  ex.update(map);
  bool flip = false;
  for (auto _ : state) {
    map.applyPoseUpdates(flip ? b : a);
    ex.update(map);
    flip = !flip;
  }
  state.counters["keyframes_moved"] = 50;
  setMapCounters(state, map);
  state.counters["map_MiB"] = static_cast<double>(map.memoryBytes()) / (1 << 20);
}
BENCHMARK(BM_LoopClosure50)->Unit(benchmark::kMillisecond);

// Integration cost of a full VGA frame after N-1 keyframes along an ever-new corridor (history
// keyframes at pixel stride 4, 0.5 m apart). Compare /10 with /2000.
struct GrowingMap {
  SemanticVoxelMap map{mapConfig(0.05), LabelSpace::psg()};
  double next_x = 0.0;
};
void BM_IntegrateAtKeyframe(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  static std::map<int, std::unique_ptr<GrowingMap>> cache;
  auto& slot = cache[n];
  if (!slot) {
    slot = std::make_unique<GrowingMap>();
    // History frames share a few rendered clouds: the corridor repeats every 3 m (2 box periods)
    // so a cloud rendered at x mod 3 stands for x, shifted by the pose.
    std::vector<LabeledCloud> history;
    for (int i = 0; i < 6; ++i) history.push_back(benchworld::corridorDepthCloud(0.5 * i, 4));
    for (int i = 0; i < n - 1; ++i) {
      const double x = 0.5 * i;
      Isometry3 T = benchworld::corridorCameraPose(0.5 * (i % 6));
      T.translation().x() = x;
      slot->map.integrate(static_cast<KeyframeId>(i + 1), T,
                          history[static_cast<std::size_t>(i % 6)]);
    }
    slot->next_x = 0.5 * (n - 1);
    slot->map.clearDirty();
  }
  SemanticVoxelMap& map = slot->map;
  const double x = slot->next_x;
  LabeledCloud cloud = benchworld::corridorDepthCloud(std::fmod(x, 3.0));
  Isometry3 T = benchworld::corridorCameraPose(std::fmod(x, 3.0));
  T.translation().x() = x;
  const KeyframeId id = 1000000;
  // One untimed round first: the table grows (rehashes) at most once for the extra frame.
  map.integrate(id, T, cloud);
  map.deintegrate(id);
  map.clearDirty();
  for (auto _ : state) {
    map.integrate(id, T, cloud);
    state.PauseTiming();
    map.clearDirty();
    map.deintegrate(id);
    map.clearDirty();
    state.ResumeTiming();
  }
  state.counters["keyframes"] = static_cast<double>(map.numKeyframes() + 1);
  setMapCounters(state, map);
}
BENCHMARK(BM_IntegrateAtKeyframe)->Arg(10)->Arg(2000)->Unit(benchmark::kMillisecond);

}  // namespace
