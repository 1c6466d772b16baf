// The extractor's segment split (object_split.hpp) on the box-field map of bench_mapping.cpp:
// the same full and dirty passes with objects.split_segments off (/0, the extractor before the
// split) and on (/1, the default), in one binary and one run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>

#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/object_extractor.hpp"
#include "g2n/mapping/object_split.hpp"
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

// A table-top-sized component: a 140 x 70 x 3 slab, 70 % filled (~20,700 voxels, packed keys
// ascending), the size of the large objects a long tour re-clusters every keyframe.
const std::vector<std::uint64_t>& slabKeys() {
  static const std::vector<std::uint64_t> keys = [] {
    std::mt19937 rng(1);
    std::vector<std::uint64_t> k;
    for (int x = 0; x < 140; ++x) {
      for (int y = 0; y < 70; ++y) {
        for (int z = 0; z < 3; ++z) {
          if (rng() % 10 < 7) k.push_back(PackedVoxelKey::pack(x + 1000, y - 500, z + 20));
        }
      }
    }
    std::sort(k.begin(), k.end());
    return k;
  }();
  return keys;
}

// The adjacency as the split built it before session 11: a hash index and 26 probes per voxel.
void hashAdjacency(const std::vector<std::uint64_t>& keys, int tol,
                   std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& adj) {
  FlatKeyMap<std::uint32_t> index;
  index.reserve(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    *index.findOrInsert(keys[i]).first = static_cast<std::uint32_t>(i);
  }
  start.assign(keys.size() + 1, 0);
  adj.clear();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const VoxelKey c = PackedVoxelKey::unpack(keys[i]);
    for (int dx = -tol; dx <= tol; ++dx) {
      for (int dy = -tol; dy <= tol; ++dy) {
        for (int dz = -tol; dz <= tol; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const VoxelKey n{c.x + dx, c.y + dy, c.z + dz};
          if (const std::uint32_t* j = index.find(PackedVoxelKey::pack(n))) adj.push_back(*j);
        }
      }
    }
    start[i + 1] = static_cast<std::uint32_t>(adj.size());
  }
}

// /0: the hash-probe adjacency (before), /1: splitAdjacency's row runs (now).
void BM_SplitAdjacency(benchmark::State& state) {
  const auto& keys = slabKeys();
  std::vector<std::uint32_t> start, adj;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      hashAdjacency(keys, 1, start, adj);
    } else {
      splitAdjacency(keys, 1, start, adj);
    }
    benchmark::DoNotOptimize(adj.data());
  }
  state.counters["voxels"] = static_cast<double>(keys.size());
  state.counters["links"] = static_cast<double>(adj.size());
}
BENCHMARK(BM_SplitAdjacency)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// splitComponent on the slab with eight witness keyframes, each pairing two sample runs half the
// slab apart (the cuts they agree on leave 3 parts): the adjacency, the growths and the
// agreement tests on a component the size of a tour's large objects.
void BM_SplitComponentSlab(benchmark::State& state) {
  const auto& keys = slabKeys();
  const std::uint32_t n = static_cast<std::uint32_t>(keys.size());
  std::vector<SplitWitness> witnesses;
  for (std::uint32_t w = 0; w < 8; ++w) {
    SplitWitness sw;
    sw.keyframe = w;
    const std::uint32_t a = (w * n) / 8, b = ((w * n) / 8 + n / 2) % n;
    for (std::uint32_t i = 0; i < 32; ++i) {
      sw.a.push_back(std::min(n - 1, a + i * 7));
      sw.b.push_back(std::min(n - 1, b + i * 7));
    }
    std::sort(sw.a.begin(), sw.a.end());
    sw.a.erase(std::unique(sw.a.begin(), sw.a.end()), sw.a.end());
    std::sort(sw.b.begin(), sw.b.end());
    sw.b.erase(std::unique(sw.b.begin(), sw.b.end()), sw.b.end());
    witnesses.push_back(std::move(sw));
  }
  std::vector<std::uint32_t> part;
  std::size_t parts = 0;
  for (auto _ : state) {
    parts = splitComponent(keys, witnesses, SegmentSplitRule{}, part);
    benchmark::DoNotOptimize(part.data());
  }
  state.counters["parts"] = static_cast<double>(parts);
}
BENCHMARK(BM_SplitComponentSlab)->Unit(benchmark::kMillisecond);

}  // namespace
