// Per-keyframe latency of the Graph2Nav pipeline on a simulated tour: what `graph2nav run` (and
// `graph2nav demo`) does, keyframe for keyframe, unlike BM_PipelineRgbd640's synthetic scene that
// re-observes one small space. The camera keeps entering new space, so fusion inserts new
// voxels and blocks and the extractor clusters new objects all the way.
//
// The tour: `graph2nav sim --world W --seed 1 [--length-m L] [--max-keyframes N]` (640x480 RGB-D),
// simulated in-process on first use into $TMPDIR/g2n_bench_tours/ (untimed, kept for later
// runs; delete the folder after a simulator change). Keyframes are then read from disk one at a
// time (untimed) and fed to Graph2Nav with the default config (5 cm voxels); loop-closure pose
// updates are applied where they arrive, as `graph2nav run` does, and timed separately.
// Counters: per-keyframe total (projection + fusion + extraction + graph) p50 / p95 / max on
// this thread's CPU clock (cpu_*) and on the wall clock (the latency_ms of run.json), the CPU p95
// of each stage, and, for tours of 250+ keyframes, the growth ratio: median of the last 100
// keyframes / median of keyframes [50, 150) (target <= 1.3).
//
// That ratio mixes two things: what the late keyframes see (a tour's late views can hold more
// distinct voxels and larger objects than its early ones) and what the map's size adds. The
// long tours therefore also replay their last 200 keyframes into a fresh pipeline (untimed
// as a whole, timed per keyframe like the full run; pose updates inside the slice applied, those
// of earlier frames dropped, as `graph2nav run --frames` does), so the last 100 keyframes are
// timed twice - as keyframes 100-199 of a fresh map and as the end of the full run:
// cpu_map_growth = full / fresh (the map's own effect, the same keyframes at both ends) and
// cpu_content_growth = fresh / keyframes [50, 150) of the full run (what the keyframes see).
// Their product is cpu_growth up to the medians' rounding.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "g2n/io/keyframe_source.hpp"
#include "g2n/pipeline/graph2nav.hpp"
#include "g2n/sim/simulate.hpp"

namespace {

using namespace g2n;
namespace fs = std::filesystem;

// The tour's sequence directory, simulated once.
fs::path tourSequence(const std::string& world, double length_m, std::size_t max_keyframes) {
  const char* tmp = std::getenv("TMPDIR");
  const fs::path root = fs::path(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") / "g2n_bench_tours";
  std::string name = world + "_seed1";
  if (length_m > 0.0) {
    name += "_";
    name += std::to_string(static_cast<int>(length_m));
    name += "m";
  }
  if (max_keyframes > 0) {
    name += "_";
    name += std::to_string(max_keyframes);
    name += "kf";
  }
  fs::path dir = root / name;  // not const: returned by move
  if (fs::exists(dir / "complete")) return dir;
  std::fprintf(stderr, "simulating the %s tour into %s (once) ...\n", name.c_str(),
               dir.string().c_str());
  sim::SimulateOptions o;
  o.world = world;
  o.seed = 1;
  if (length_m > 0.0) o.length_m = length_m;
  if (max_keyframes > 0) o.max_keyframes = max_keyframes;
  sim::simulate(o, dir);
  std::FILE* f = std::fopen((dir / "complete").string().c_str(), "w");
  if (f != nullptr) std::fclose(f);
  return dir;
}

// Feeds keyframes [begin, end) of the source to `pipeline`, applying each pose-update batch once
// its frame is processed. For a slice (begin > 0), batches of frames before its first keyframe are
// dropped, and so are the poses of frames before it (the fresh map never held them).
void feed(benchmark::State& state, const io::KeyframeSource& source,
          const std::multimap<KeyframeId, io::PoseUpdateBatch>& batches, std::size_t begin,
          std::size_t end, Graph2Nav& pipeline) {
  KeyframeId first_id = 0;
  std::multimap<KeyframeId, io::PoseUpdateBatch> pending;
  for (std::size_t i = begin; i < end; ++i) {
    state.PauseTiming();  // reading and decoding the PNGs is not the pipeline's
    const Keyframe kf = source.keyframe(i);
    const PanopticGraph2D psg = *source.psg(i);
    if (i == begin) {
      first_id = begin == 0 ? 0 : kf.id;
      for (const auto& [after, batch] : batches) {
        if (after >= first_id) pending.emplace(after, batch);
      }
    }
    state.ResumeTiming();
    pipeline.addKeyframe(kf, psg);
    while (!pending.empty() && pending.begin()->first <= kf.id) {
      std::map<KeyframeId, Isometry3> poses;
      for (const auto& p : pending.begin()->second.poses) {
        if (p.frame >= first_id) poses[p.frame] = p.T_world_sensor;
      }
      if (!poses.empty()) pipeline.applyPoseUpdates(poses);
      pending.erase(pending.begin());
    }
  }
}

void runTour(benchmark::State& state, const std::string& world, double length_m,
             std::size_t max_keyframes = 0, bool apply_pose_updates = true) {
  const fs::path dir = tourSequence(world, length_m, max_keyframes);
  const auto source = io::openKeyframeSource(dir);
  std::multimap<KeyframeId, io::PoseUpdateBatch> batches;
  if (apply_pose_updates) {
    for (auto& b : source->poseUpdates()) batches.emplace(b.after_frame, std::move(b));
  }
  const std::size_t n = source->size();
  constexpr std::size_t kControl = 200;  // keyframes replayed into a fresh map (long tours)
  for (auto _ : state) {
    state.PauseTiming();
    Graph2Nav pipeline(PipelineConfig{}, source->rig());
    state.ResumeTiming();
    feed(state, *source, batches, 0, n, pipeline);
    const auto& cpu = pipeline.cpuLatency();
    const auto& wall = pipeline.latency();
    const auto c = cpu.summary("total");
    const auto w = wall.summary("total");
    state.counters["keyframes"] = static_cast<double>(c.count);
    state.counters["cpu_p50_ms"] = c.p50_ms;
    state.counters["cpu_p95_ms"] = c.p95_ms;
    state.counters["cpu_max_ms"] = c.max_ms;
    state.counters["p50_ms"] = w.p50_ms;
    state.counters["p95_ms"] = w.p95_ms;
    state.counters["max_ms"] = w.max_ms;
    for (const char* stage : {"projection", "fusion", "extraction", "graph"}) {
      state.counters[std::string("cpu_") + stage + "_p95_ms"] = cpu.summary(stage).p95_ms;
    }
    state.counters["cpu_regions_max_ms"] = cpu.summary("regions").max_ms;
    state.counters["cpu_pose_update_max_ms"] = cpu.summary("pose_update").max_ms;
    const auto cpu_growth = latencyGrowth(cpu.samples("total"));
    if (cpu_growth) state.counters["cpu_growth"] = *cpu_growth;
    if (const auto g = latencyGrowth(wall.samples("total"))) state.counters["growth"] = *g;
    state.counters["voxels"] = static_cast<double>(pipeline.map().numVoxels());
    state.counters["objects"] = static_cast<double>(pipeline.graph().objects().size());
    const auto windows = latencyGrowthWindows(cpu.samples("total"));
    if (cpu_growth && windows && n >= 2 * kControl) {
      state.PauseTiming();
      Graph2Nav fresh(PipelineConfig{}, source->rig());
      state.ResumeTiming();
      feed(state, *source, batches, n - kControl, n, fresh);
      // The fresh run's last 100 keyframes: the full run's late window, replayed.
      const auto& fresh_total = fresh.cpuLatency().samples("total");
      const double fresh_late = percentile({fresh_total.end() - 100, fresh_total.end()}, 0.5);
      state.counters["cpu_late_ms"] = windows->late_ms;
      state.counters["cpu_fresh_late_ms"] = fresh_late;
      state.counters["cpu_map_growth"] = windows->late_ms / fresh_late;
      state.counters["cpu_content_growth"] = fresh_late / windows->early_ms;
    }
  }
}

// The demo's keyframes (`graph2nav demo`: lab, seed 1, the first 120 keyframes of the tour).
void BM_PipelineTourLab(benchmark::State& state) { runTour(state, "lab", 0.0, 120); }
BENCHMARK(BM_PipelineTourLab)->Iterations(1)->Unit(benchmark::kSecond);

// A long lab tour (250 m) for the growth figure.
void BM_PipelineTourLab250m(benchmark::State& state) { runTour(state, "lab", 250.0); }
BENCHMARK(BM_PipelineTourLab250m)->Iterations(1)->Unit(benchmark::kSecond);

// The 2,100-keyframe lab tour of docs/BENCHMARKS.md (`graph2nav sim --world lab --seed 1
// --length-m 620 --max-keyframes 2100`): the "2,000th keyframe" figure. Without its
// pose updates, as the figures there: its 96 batches each re-pose up to every earlier keyframe,
// which is what BM_LoopClosure50 measures, not growth.
void BM_PipelineTourLab620m(benchmark::State& state) {
  runTour(state, "lab", 620.0, 2100, /*apply_pose_updates=*/false);
}
BENCHMARK(BM_PipelineTourLab620m)->Iterations(1)->Unit(benchmark::kSecond);

// A robot exploring an office floor room after room (the office_wing preset: a 144 m corridor
// with 32 rooms of the lab's three kinds): its map keeps growing in extent through the 2,100
// keyframes - at keyframe 2,000 the robot is 110 m down the corridor - so the 100th and the 2,000th
// keyframe see the same kind of rooms and differ in the size of the map behind them, which is
// the "flat as the map grows". The lab tour above re-visits four rooms ten times: its
// map stops growing in extent early and its late keyframes see more of each room. No pose
// updates, as above.
void BM_PipelineTourOfficeWing(benchmark::State& state) {
  runTour(state, "office_wing", 0.0, 2100, /*apply_pose_updates=*/false);
}
BENCHMARK(BM_PipelineTourOfficeWing)->Iterations(1)->Unit(benchmark::kSecond);

// The cafeteria, one round.
void BM_PipelineTourCafeteria(benchmark::State& state) { runTour(state, "cafeteria", 0.0); }
BENCHMARK(BM_PipelineTourCafeteria)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
