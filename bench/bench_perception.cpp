// Perception (issue 6): per-frame overhead of the TorchScript backend on a tiny scripted model
// (tensor conversion in and out, the contract checks, thresholds) - the cost graph2nav adds on top
// of whatever the real network costs - plus the dataset readers on the real samples.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "g2n/io/kitti.hpp"
#include "g2n/perception/torchscript_psg_model.hpp"

#ifdef G2N_HAVE_TORCH
#include <torch/script.h>
#pragma GCC diagnostic ignored "-Wnull-dereference"  // LibTorch's inlined IValue code, GCC 12
#endif

namespace {

using namespace g2n;
namespace fs = std::filesystem;

#ifdef G2N_HAVE_TORCH

// Two segments split on the red channel, one relation: the network itself costs next to nothing.
fs::path tinyModel() {
  static const fs::path path = [] {
    const fs::path p = fs::temp_directory_path() / "g2n_bench_tiny_psg.pt";
    torch::jit::Module m("TinyPsg");
    m.define(R"JIT(
def forward(self, x):
    pan = (x[0, 0] > 0.0).long() + 1
    classes = torch.tensor([0, 56])
    scores = torch.tensor([0.9, 0.8])
    rels = torch.tensor([[0, 1, 2]])
    rel_scores = torch.tensor([0.7])
    return pan, classes, scores, rels, rel_scores
)JIT");
    m.save(p.string());
    return p;
  }();
  return path;
}

void BM_TorchScriptInfer(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  perception::TorchScriptPsgConfig cfg;
  cfg.model_path = tinyModel();
  cfg.num_threads = 1;
  auto model = perception::makeTorchScriptPsgModel(cfg);
  Keyframe kf;
  kf.rgb = RgbImage(w, h, Rgb8{10, 20, 30});
  for (int v = 0; v < h; ++v) {
    for (int u = w / 2; u < w; ++u) kf.rgb(u, v) = Rgb8{250, 0, 0};
  }
  for (auto _ : state) {
    PanopticGraph2D g = model->infer(kf);
    benchmark::DoNotOptimize(g.segment_ids.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["pixels"] = static_cast<double>(w) * h;
}
BENCHMARK(BM_TorchScriptInfer)->Args({640, 480})->Args({1242, 375})->Unit(benchmark::kMillisecond);

#endif

// The contract checks and thresholds alone (no LibTorch): 640x480, 50 segments, 100 relations.
void BM_DecodePsgOutputs(benchmark::State& state) {
  perception::PsgNetworkOutputs out;
  out.width = 640;
  out.height = 480;
  out.panoptic.resize(640 * 480);
  for (std::size_t i = 0; i < out.panoptic.size(); ++i)
    out.panoptic[i] = static_cast<std::int64_t>((i / 6144) % 51);
  for (int s = 0; s < 50; ++s) {
    out.segment_classes.push_back(s);
    out.segment_scores.push_back(s % 5 == 0 ? 0.2f : 0.9f);
  }
  for (int r = 0; r < 100; ++r) {
    out.relations.push_back({r % 50, (r + 7) % 50, r % 56});
    out.relation_scores.push_back(static_cast<float>(r % 10) / 10.0f);
  }
  const perception::TorchScriptPsgConfig cfg;
  for (auto _ : state) {
    PanopticGraph2D g = perception::decodePsgOutputs(out, cfg, LabelSpace::psg(), "bench");
    benchmark::DoNotOptimize(g.relations.data());
  }
}
BENCHMARK(BM_DecodePsgOutputs)->Unit(benchmark::kMillisecond);

// One real KITTI Velodyne scan (~120k points) read and checked.
void BM_ReadKittiVelodyne(benchmark::State& state) {
  const fs::path file = fs::path(G2N_SHARED_DATA_DIR) /
                        "kitti_object_3frames/data/object/training/velodyne/000000.bin";
  if (!fs::exists(file)) {
    state.SkipWithError("shared KITTI sample absent");
    return;
  }
  std::size_t n = 0;
  for (auto _ : state) {
    auto pts = io::kitti::readVelodyneBin(file);
    n = pts.size();
    benchmark::DoNotOptimize(pts.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_ReadKittiVelodyne)->Unit(benchmark::kMillisecond);

}  // namespace
