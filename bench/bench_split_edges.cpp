// The voxel map's split-evidence edge table in isolation: FlatPairMap (what the map uses) against
// the std::unordered_map it replaced, on the map's access pattern - a table of E edges between
// 26-neighbours, each step adding one keyframe's evidence (find-or-insert + increment) and taking
// an older one's out (find + decrement, erase at zero), plus forEachSplitEdgeOf-style lookups.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <unordered_map>
#include <utility>
#include <vector>

#include "g2n/mapping/flat_key_map.hpp"

namespace g2n {
namespace {

struct Edge {
  std::uint64_t a, b;
  friend bool operator==(const Edge&, const Edge&) = default;
};
struct EdgeHash {
  std::size_t operator()(const Edge& e) const noexcept {
    return static_cast<std::size_t>(PackedVoxelKey::hash(e.a) ^ (PackedVoxelKey::hash(e.b) * 31));
  }
};

// E distinct edges spread over a 400^3-voxel region (a tour's boundary voxels are scattered).
std::vector<Edge> randomEdges(std::size_t n) {
  std::mt19937_64 rng(7);
  std::vector<Edge> edges;
  edges.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const VoxelKey a{static_cast<int>(rng() % 400), static_cast<int>(rng() % 400),
                     static_cast<int>(rng() % 400)};
    const VoxelKey b{a.x + 1, a.y, a.z};
    edges.push_back(Edge{PackedVoxelKey::pack(a), PackedVoxelKey::pack(b)});
  }
  return edges;
}

// Per iteration: 2,000 increments, 2,000 decrements and 4,000 lookups of resident edges (about a
// late keyframe's split-evidence work) in a table holding range(0) edges.
constexpr std::size_t kOps = 2000;

void BM_SplitEdgesFlatPairMap(benchmark::State& state) {
  const auto edges = randomEdges(static_cast<std::size_t>(state.range(0)));
  FlatPairMap<std::uint32_t> table;
  for (const Edge& e : edges) *table.findOrInsert(e.a, e.b).first = 2;
  std::mt19937_64 rng(9);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kOps; ++i) {
      const Edge& e = edges[rng() % edges.size()];
      ++*table.findOrInsert(e.a, e.b).first;
      const Edge& f = edges[rng() % edges.size()];
      std::uint32_t* c = table.find(f.a, f.b);
      if (c != nullptr && --*c == 0) table.erase(f.a, f.b);
      for (int j = 0; j < 2; ++j) {
        const Edge& g = edges[rng() % edges.size()];
        benchmark::DoNotOptimize(table.find(g.a, g.b));
      }
    }
  }
  state.counters["edges"] = static_cast<double>(table.size());
}
BENCHMARK(BM_SplitEdgesFlatPairMap)
    ->Arg(20000)
    ->Arg(100000)
    ->Arg(400000)
    ->Unit(benchmark::kMicrosecond);

void BM_SplitEdgesUnorderedMap(benchmark::State& state) {
  const auto edges = randomEdges(static_cast<std::size_t>(state.range(0)));
  std::unordered_map<Edge, std::uint32_t, EdgeHash> table;
  for (const Edge& e : edges) table[e] = 2;
  std::mt19937_64 rng(9);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kOps; ++i) {
      const Edge& e = edges[rng() % edges.size()];
      ++table[e];
      const Edge& f = edges[rng() % edges.size()];
      auto it = table.find(f);
      if (it != table.end() && --it->second == 0) table.erase(it);
      for (int j = 0; j < 2; ++j) {
        const Edge& g = edges[rng() % edges.size()];
        benchmark::DoNotOptimize(table.find(g));
      }
    }
  }
  state.counters["edges"] = static_cast<double>(table.size());
}
BENCHMARK(BM_SplitEdgesUnorderedMap)
    ->Arg(20000)
    ->Arg(100000)
    ->Arg(400000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace g2n
