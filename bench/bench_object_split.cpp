// The extractor's segment split (object_split.hpp) on the box-field map of bench_mapping.cpp:
// the same full and dirty passes with objects.split_segments off (/0, the extractor before the
// split) and on (/1, the default), in one binary and one run.
#include <benchmark/benchmark.h>

#include "g2n/mapping/object_extractor.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"
#include "peer/mapping_world.hpp"

namespace {

using namespace g2n;

ObjectExtractorConfig splitConfig(const benchmark::State& state) {
  ObjectExtractorConfig cfg;
  cfg.split_segments = state.range(0) != 0;
  return cfg;
}

void BM_ExtractObjectsSegmentSplitFull(benchmark::State& state) {
  benchworld::BoxFieldMap& f = benchworld::boxFieldMap();
  ObjectExtractor ex(splitConfig(state), LabelSpace::psg());
  for (auto _ : state) {
    ex.rebuild(f.map);
    benchmark::DoNotOptimize(ex.objects().size());
  }
  state.counters["objects"] = static_cast<double>(ex.objects().size());
}
BENCHMARK(BM_ExtractObjectsSegmentSplitFull)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// 5 % of the map dirty, as BM_ExtractObjectsDirty.
void BM_ExtractObjectsSegmentSplitDirty(benchmark::State& state) {
  benchworld::BoxFieldMap& f = benchworld::boxFieldMap();
  ObjectExtractor ex(splitConfig(state), LabelSpace::psg());
  ex.rebuild(f.map);
  std::size_t row = 0;
  for (auto _ : state) {
    state.PauseTiming();
    f.dirtyFivePercent(row);
    state.ResumeTiming();
    ex.update(f.map);
  }
  state.counters["objects"] = static_cast<double>(ex.objects().size());
}
BENCHMARK(BM_ExtractObjectsSegmentSplitDirty)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
