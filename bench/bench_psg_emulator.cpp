// PSG emulator: one 640x480 frame of the calibration room per iteration, per noise profile.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "g2n/sim/noise_profile.hpp"
#include "g2n/sim/psg_calibration_scene.hpp"
#include "g2n/sim/psg_emulator.hpp"

namespace {

void BM_EmulatePsgFrame(benchmark::State& state) {
  const std::vector<std::string> names = g2n::sim::NoiseProfile::names();
  const std::string name = names.at(static_cast<std::size_t>(state.range(0)));
  const g2n::LabelSpace& labels = g2n::LabelSpace::psg();
  const g2n::sim::CalibrationScene scene = g2n::sim::makeCalibrationRoom(labels, 2024, 8);
  std::vector<g2n::sim::TrueFrame> frames;
  for (std::size_t v = 0; v < scene.views.size(); ++v) {
    frames.push_back(g2n::sim::renderCalibrationView(scene, v, v));
  }
  const g2n::sim::PsgEmulator emu(g2n::sim::NoiseProfile::named(name), labels, 1);
  std::size_t i = 0, segments = 0, relations = 0;
  for (auto _ : state) {
    g2n::sim::TrueFrame& f = frames[i % frames.size()];
    f.frame = i++;
    const g2n::PanopticGraph2D g = emu.emulate(f, scene.gt);
    segments += g.segments.size();
    relations += g.relations.size();
    benchmark::DoNotOptimize(g.segment_ids.data());
  }
  state.SetLabel(name);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.counters["segments"] = benchmark::Counter(static_cast<double>(segments) /
                                                  static_cast<double>(std::max<std::size_t>(1, i)));
  state.counters["relations"] = benchmark::Counter(
      static_cast<double>(relations) / static_cast<double>(std::max<std::size_t>(1, i)));
}
BENCHMARK(BM_EmulatePsgFrame)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace
