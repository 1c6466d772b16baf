// Core micro-benchmarks: projection through the pinhole model.
#include <benchmark/benchmark.h>

#include "g2n/core/pinhole_camera.hpp"

namespace {

void BM_PinholeProjectFrame(benchmark::State& state) {
  const g2n::PinholeCamera cam(g2n::PinholeIntrinsics{});
  std::vector<g2n::Vec3> points;
  for (int v = 0; v < cam.height(); v += 2) {
    for (int u = 0; u < cam.width(); u += 2) points.push_back(cam.unproject(u, v, 2.0));
  }
  for (auto _ : state) {
    int hits = 0;
    for (const auto& p : points) hits += cam.projectToPixel(p).has_value() ? 1 : 0;
    benchmark::DoNotOptimize(hits);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(points.size()));
}
BENCHMARK(BM_PinholeProjectFrame);

}  // namespace
