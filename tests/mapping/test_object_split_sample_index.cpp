// SegmentSampleIndex (object_split.hpp) against a plain reference: a std::map from each voxel to
// the multiset of its samples. Random adds over clustered and spread-out keys (the key range's
// edges included), through several automatic compactions, explicit ones and clears; each check
// reads every voxel through a Reader in key order and in random order, and lists the keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/object_split.hpp"

namespace g2n {
namespace {

using Reference = std::map<std::uint64_t, std::multiset<std::pair<KeyframeId, std::uint32_t>>>;

std::multiset<std::pair<KeyframeId, std::uint32_t>> read(SegmentSampleIndex::Reader& reader,
                                                         std::uint64_t key) {
  std::multiset<std::pair<KeyframeId, std::uint32_t>> out;
  reader.forEach(key,
                 [&](const SegmentSampleIndex::Sample& s) { out.emplace(s.keyframe, s.segment); });
  return out;
}

void expectSame(const SegmentSampleIndex& index, const Reference& ref, std::mt19937& rng,
                int trial) {
  std::size_t total = 0;
  for (const auto& [key, samples] : ref) total += samples.size();
  ASSERT_EQ(index.size(), total) << "trial " << trial;
  ASSERT_EQ(index.numKeys(), ref.size()) << "trial " << trial;
  ASSERT_EQ(index.empty(), total == 0) << "trial " << trial;
  std::vector<std::uint64_t> keys;
  index.forEachKey([&](std::uint64_t k) { keys.push_back(k); });
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint64_t> ref_keys;
  for (const auto& [key, samples] : ref) ref_keys.push_back(key);
  ASSERT_EQ(keys, ref_keys) << "trial " << trial;

  // Key order (the extractor's use), then random order, each with neighbours that have no
  // sample mixed in (same block, next block).
  std::vector<std::uint64_t> probes = ref_keys;
  for (const std::uint64_t k : ref_keys) probes.push_back(k ^ 1);
  std::sort(probes.begin(), probes.end());
  probes.erase(std::unique(probes.begin(), probes.end()), probes.end());
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) std::shuffle(probes.begin(), probes.end(), rng);
    SegmentSampleIndex::Reader reader(index);
    for (const std::uint64_t k : probes) {
      const auto it = ref.find(k);
      const auto got = read(reader, k);
      if (it == ref.end()) {
        ASSERT_TRUE(got.empty()) << "trial " << trial << " key " << k;
      } else {
        ASSERT_EQ(got, it->second) << "trial " << trial << " key " << k << " pass " << pass;
      }
    }
  }
}

std::uint64_t randomKey(std::mt19937& rng, int kind) {
  if (kind == 0) {
    // A dense cluster (many samples per block and per voxel).
    std::uniform_int_distribution<int> c(-20, 20);
    return PackedVoxelKey::pack(c(rng), c(rng), c(rng) / 4);
  }
  if (kind == 1) {
    // Spread out (mostly one voxel per block).
    std::uniform_int_distribution<int> c(-100000, 100000);
    return PackedVoxelKey::pack(c(rng), c(rng), c(rng));
  }
  // At the edges of the key range.
  std::uniform_int_distribution<int> e(0, 3);
  auto edge = [&] {
    return e(rng) < 2 ? PackedVoxelKey::kMin + e(rng) : PackedVoxelKey::kMax - e(rng);
  };
  return PackedVoxelKey::pack(edge(), edge(), edge());
}

TEST(SegmentSampleIndex, MatchesAMapOfSampleSetsThroughCompactions) {
  std::mt19937 rng(7);
  SegmentSampleIndex index;
  Reference ref;
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_int_distribution<std::uint32_t> segment(0, 40);
  KeyframeId keyframe = 0;
  std::size_t compactions_seen = 0;
  for (int trial = 0; trial < 24; ++trial) {
    // Some trials add past the automatic compaction threshold, some stay below it.
    const std::size_t adds = (trial % 3 == 0) ? 3 * SegmentSampleIndex::kMinRecent : 1500;
    for (std::size_t a = 0; a < adds; ++a) {
      if (a % 97 == 0) ++keyframe;
      const int k = kind(rng);
      const std::uint64_t key = randomKey(rng, k < 6 ? 0 : (k < 9 ? 1 : 2));
      const std::uint32_t s = segment(rng);
      const std::size_t listed = index.numListed();
      index.add(key, keyframe, s);
      if (index.numListed() < listed + 1) ++compactions_seen;
      ref[key].emplace(keyframe, s);
    }
    if (trial % 4 == 1) {
      index.compact();
      ASSERT_EQ(index.numListed(), 0u);
    }
    expectSame(index, ref, rng, trial);
    if (trial == 11) {
      index.clear();
      ref.clear();
      expectSame(index, ref, rng, trial);
    }
  }
  EXPECT_GE(compactions_seen, 4u) << "the automatic compaction must have run";
}

TEST(SegmentSampleIndex, ManySamplesOnOneVoxelKeepTheirMultiplicity) {
  SegmentSampleIndex index;
  Reference ref;
  const std::uint64_t key = PackedVoxelKey::pack(3, -2, 5);
  for (std::size_t i = 0; i < 2 * SegmentSampleIndex::kMinRecent + 5; ++i) {
    const KeyframeId kf = i % 7;  // repeats of the same (keyframe, segment) too
    const auto s = static_cast<std::uint32_t>(i % 3);
    index.add(key, kf, s);
    ref[key].emplace(kf, s);
  }
  std::mt19937 rng(1);
  expectSame(index, ref, rng, 0);
}

}  // namespace
}  // namespace g2n
