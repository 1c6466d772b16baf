// FlatKeyMap (the voxel map's block table, the extractor's indices) in isolation against
// std::unordered_map, on the mapper's access pattern: keys are packed voxel keys scattered over a
// large region, and a step mixes lookups of resident keys, lookups of absent keys, and
// insert/erase churn at a steady size. Two table sizes fit the caches, the largest does not.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <unordered_map>
#include <vector>

#include "g2n/mapping/flat_key_map.hpp"

namespace g2n {
namespace {

struct KeyHash {
  std::size_t operator()(std::uint64_t k) const noexcept {
    return static_cast<std::size_t>(PackedVoxelKey::hash(k));
  }
};

// n distinct packed keys in a 1000^3-voxel region, plus n more (disjoint) for misses and churn.
std::vector<std::uint64_t> randomKeys(std::size_t n) {
  std::mt19937_64 rng(3);
  std::vector<std::uint64_t> keys;
  keys.reserve(n);
  std::unordered_map<std::uint64_t, int, KeyHash> seen;
  while (keys.size() < n) {
    const std::uint64_t k = PackedVoxelKey::pack(VoxelKey{static_cast<int>(rng() % 1000),
                                                          static_cast<int>(rng() % 1000),
                                                          static_cast<int>(rng() % 1000)});
    if (seen.emplace(k, 0).second) keys.push_back(k);
  }
  return keys;
}

using Flat = FlatKeyMap<std::uint32_t>;
using Std = std::unordered_map<std::uint64_t, std::uint32_t, KeyHash>;

// The two tables behind one set of calls.
std::uint32_t& valueOf(Flat& t, std::uint64_t k) { return *t.findOrInsert(k).first; }
std::uint32_t& valueOf(Std& t, std::uint64_t k) { return t[k]; }
bool isPresent(const Flat& t, std::uint64_t k) { return t.find(k) != nullptr; }
bool isPresent(const Std& t, std::uint64_t k) { return t.find(k) != t.end(); }
bool eraseKey(Flat& t, std::uint64_t k) { return t.erase(k); }
bool eraseKey(Std& t, std::uint64_t k) { return t.erase(k) != 0; }

constexpr std::size_t kOps = 4000;

// 2 range(0) keys, of which the first half are in `table`.
template <typename Table>
std::vector<std::uint64_t> fill(Table& table, const benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  auto keys = randomKeys(2 * n);
  for (std::size_t i = 0; i < n; ++i) valueOf(table, keys[i]) = 1;
  return keys;
}

// Per iteration, kFind: 4,000 hits and 4,000 misses (a miss probes to an empty slot, as
// findOrInsert does before an insertion). kChurn: 4,000 steps of insert-or-increment one key of
// the 2n and erase another, so the table hovers around n entries with constant backward-shift
// deletions (a keyframe taken out and put back, the extractor's per-frame indices).
enum class Mix { kFind, kChurn };

template <typename Table, Mix kMix>
void BM_FlatKeyMap(benchmark::State& state) {
  Table table;
  const auto keys = fill(table, state);
  const std::size_t n = keys.size() / 2;
  std::mt19937_64 rng(9);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kOps; ++i) {
      if constexpr (kMix == Mix::kFind) {
        benchmark::DoNotOptimize(isPresent(table, keys[rng() % n]));
        benchmark::DoNotOptimize(isPresent(table, keys[n + rng() % n]));
      } else {
        ++valueOf(table, keys[rng() % (2 * n)]);
        benchmark::DoNotOptimize(eraseKey(table, keys[rng() % (2 * n)]));
      }
    }
  }
  state.counters["size"] = static_cast<double>(table.size());
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(2 * kOps));
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Arg(20000)->Arg(200000)->Arg(2000000)->Unit(benchmark::kMicrosecond);
}
BENCHMARK_TEMPLATE(BM_FlatKeyMap, Flat, Mix::kFind)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_FlatKeyMap, Std, Mix::kFind)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_FlatKeyMap, Flat, Mix::kChurn)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_FlatKeyMap, Std, Mix::kChurn)->Apply(sizes);

}  // namespace
}  // namespace g2n
