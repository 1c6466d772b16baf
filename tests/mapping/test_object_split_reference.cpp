// splitComponent (object_split.hpp) against a straightforward reference (the growth over
// splitAdjacency's lists, one 32-bit label per voxel, the part tested on every link) on random
// components and witnesses: the grid growth and the sparse-box fallback must give exactly the
// reference's parts.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>
#include <random>
#include <utility>

#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/object_split.hpp"

namespace g2n {
namespace {

constexpr std::uint32_t kUnset = std::numeric_limits<std::uint32_t>::max();

std::size_t referenceSplit(const std::vector<std::uint64_t>& keys,
                           const std::vector<SplitWitness>& witnesses, const SegmentSplitRule& rule,
                           std::vector<std::uint32_t>& part) {
  const std::size_t n = keys.size();
  part.assign(n, 0);
  if (witnesses.empty() || n < 2) return 1;
  std::vector<std::uint32_t> start, adj;
  splitAdjacency(keys, rule.tolerance_voxels, start, adj);
  std::uint32_t num_parts = 1;
  std::vector<std::uint32_t> work = {0};
  auto inside = [&](const std::vector<std::uint32_t>& samples, std::uint32_t p) {
    std::vector<std::uint32_t> out;
    for (const std::uint32_t s : samples) {
      if (part[s] == p) out.push_back(s);
    }
    return out;
  };
  auto distinct = [](std::vector<KeyframeId> frames) {
    std::sort(frames.begin(), frames.end());
    return static_cast<std::size_t>(std::unique(frames.begin(), frames.end()) - frames.begin());
  };
  while (!work.empty() && num_parts < rule.max_parts) {
    const std::uint32_t p = work.back();
    work.pop_back();
    struct Candidate {
      std::size_t witness, smaller;
    };
    std::vector<Candidate> candidates;
    std::vector<KeyframeId> frames;
    for (std::size_t w = 0; w < witnesses.size(); ++w) {
      const std::size_t na = inside(witnesses[w].a, p).size();
      const std::size_t nb = inside(witnesses[w].b, p).size();
      if (na < rule.min_samples || nb < rule.min_samples) continue;
      candidates.push_back(Candidate{w, std::min(na, nb)});
      frames.push_back(witnesses[w].keyframe);
    }
    if (distinct(frames) < rule.min_support) continue;
    std::sort(candidates.begin(), candidates.end(), [&](const Candidate& x, const Candidate& y) {
      if (x.smaller != y.smaller) return x.smaller > y.smaller;
      const KeyframeId kx = witnesses[x.witness].keyframe, ky = witnesses[y.witness].keyframe;
      if (kx != ky) return kx < ky;
      return x.witness < y.witness;
    });
    for (std::size_t t = 0; t < std::min(candidates.size(), rule.max_attempts); ++t) {
      const SplitWitness& seed = witnesses[candidates[t].witness];
      std::vector<std::uint32_t> label(n, kUnset), frontier;
      const auto in_a = inside(seed.a, p), in_b = inside(seed.b, p);
      for (const std::uint32_t s : in_a) label[s] = 0;
      for (const std::uint32_t s : in_b) {
        const bool both = std::find(in_a.begin(), in_a.end(), s) != in_a.end();
        label[s] = both ? kUnset : 1;
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (label[i] != kUnset) frontier.push_back(static_cast<std::uint32_t>(i));
      }
      std::vector<std::uint32_t> best(n, kUnset);
      while (!frontier.empty()) {
        // Each unlabelled voxel of the part next to the frontier takes the least label there.
        std::vector<std::uint32_t> next;
        for (const std::uint32_t v : frontier) {
          for (std::uint32_t e = start[v]; e < start[v + 1]; ++e) {
            const std::uint32_t u = adj[e];
            if (part[u] != p || label[u] != kUnset) continue;
            if (best[u] == kUnset) next.push_back(u);
            best[u] = std::min(best[u], label[v]);
          }
        }
        for (const std::uint32_t u : next) label[u] = std::exchange(best[u], kUnset);
        frontier = next;
      }
      auto side = [&](const std::vector<std::uint32_t>& samples, std::uint32_t l) {
        std::size_t in = 0, on = 0;
        for (const std::uint32_t s : samples) {
          if (part[s] != p) continue;
          ++in;
          if (label[s] == l) ++on;
        }
        return in > 0 && static_cast<double>(on) >= rule.majority * static_cast<double>(in);
      };
      frames.clear();
      for (const Candidate& c : candidates) {
        const SplitWitness& w = witnesses[c.witness];
        if ((side(w.a, 0) && side(w.b, 1)) || (side(w.a, 1) && side(w.b, 0))) {
          frames.push_back(w.keyframe);
        }
      }
      if (distinct(frames) < rule.min_support) continue;
      const std::uint32_t q = num_parts++;
      for (std::size_t i = 0; i < n; ++i) {
        if (part[i] == p && label[i] == 1) part[i] = q;
      }
      work.push_back(p);
      work.push_back(q);
      break;
    }
  }
  std::vector<std::uint32_t> renumber(num_parts, kUnset);
  std::uint32_t next_id = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (renumber[part[i]] == kUnset) renumber[part[i]] = next_id++;
    part[i] = renumber[part[i]];
  }
  return next_id;
}

struct Scene {
  std::vector<std::uint64_t> keys;
  std::vector<std::vector<std::uint32_t>> blobs;  // voxel indices of each blob
  std::vector<SplitWitness> witnesses;
};

// Boxes of voxels (blobs) at random places, optionally joined by one-voxel lines (bridges); a
// `spread` far beyond the blobs' size makes the bounding box sparse. Witnesses mostly pair
// samples of two blobs (so cuts happen), some pair random voxels (so some attempts fail), some
// share samples between their segments.
Scene randomScene(std::mt19937& rng, int spread, bool bridged) {
  std::uniform_int_distribution<int> num_blobs(2, 5), size(2, 9), at(0, spread), coin(0, 3);
  const int origin = 1000;
  std::vector<std::array<int, 6>> boxes;  // x0, y0, z0, sx, sy, sz
  std::vector<std::array<int, 3>> points;
  const int nb = num_blobs(rng);
  for (int b = 0; b < nb; ++b) {
    const std::array<int, 6> box = {origin + at(rng), origin + at(rng), origin + at(rng) % 40,
                                    size(rng),        size(rng),        size(rng)};
    boxes.push_back(box);
    for (int x = 0; x < box[3]; ++x) {
      for (int y = 0; y < box[4]; ++y) {
        for (int z = 0; z < box[5]; ++z) {
          if (coin(rng) == 0) continue;  // holes: several ways around
          points.push_back({box[0] + x, box[1] + y, box[2] + z});
        }
      }
    }
    if (bridged && b > 0) {
      std::array<int, 3> p = {boxes[b - 1][0], boxes[b - 1][1], boxes[b - 1][2]};
      const std::array<int, 3> q = {box[0], box[1], box[2]};
      while (p != q) {
        for (int a = 0; a < 3; ++a) p[a] += (q[a] > p[a]) - (q[a] < p[a]);
        points.push_back(p);
      }
    }
  }
  Scene s;
  for (const auto& p : points) s.keys.push_back(PackedVoxelKey::pack(p[0], p[1], p[2]));
  std::sort(s.keys.begin(), s.keys.end());
  s.keys.erase(std::unique(s.keys.begin(), s.keys.end()), s.keys.end());
  s.blobs.resize(boxes.size());
  for (std::uint32_t i = 0; i < s.keys.size(); ++i) {
    const VoxelKey k = PackedVoxelKey::unpack(s.keys[i]);
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      const auto& box = boxes[b];
      if (k.x >= box[0] && k.x < box[0] + box[3] && k.y >= box[1] && k.y < box[1] + box[4] &&
          k.z >= box[2] && k.z < box[2] + box[5]) {
        s.blobs[b].push_back(i);
        break;
      }
    }
  }
  std::uniform_int_distribution<int> num_witnesses(0, 14), keyframe(0, 5), count(2, 14);
  auto sampleOf = [&](const std::vector<std::uint32_t>& from) {
    std::vector<std::uint32_t> out;
    if (from.empty()) return out;
    std::uniform_int_distribution<std::size_t> pick(0, from.size() - 1);
    for (int c = count(rng); c > 0; --c) out.push_back(from[pick(rng)]);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  std::vector<std::uint32_t> all(s.keys.size());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  std::uniform_int_distribution<std::size_t> blob(0, s.blobs.size() - 1);
  for (int w = num_witnesses(rng); w > 0; --w) {
    SplitWitness sw;
    sw.keyframe = static_cast<KeyframeId>(keyframe(rng));
    const int kind = coin(rng);
    if (kind == 0) {
      sw.a = sampleOf(all);
      sw.b = sampleOf(all);  // may share samples with a
    } else {
      const std::size_t i = blob(rng), j = blob(rng);
      sw.a = sampleOf(s.blobs[i]);
      sw.b = sampleOf(s.blobs[j]);
    }
    s.witnesses.push_back(std::move(sw));
  }
  return s;
}

void expectSameAsReference(int spread, bool want_grid, int seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::size_t cut = 0, uncut = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Scene s = randomScene(rng, spread, trial % 3 != 0);
    SegmentSplitRule rule;
    rule.tolerance_voxels = 1 + trial % 2;
    rule.min_samples = static_cast<std::size_t>(1 + trial % 4);
    rule.min_support = static_cast<std::uint32_t>(1 + trial % 3);
    rule.majority = trial % 5 == 0 ? 0.5 : 0.75;
    rule.max_attempts = static_cast<std::size_t>(1 + trial % 4);
    rule.max_parts = trial % 7 == 0 ? 2 : 64;
    ASSERT_EQ(splitUsesGrid(s.keys, rule.tolerance_voxels), want_grid) << "trial " << trial;
    std::vector<std::uint32_t> part, ref_part;
    const std::size_t parts = splitComponent(s.keys, s.witnesses, rule, part);
    const std::size_t ref_parts = referenceSplit(s.keys, s.witnesses, rule, ref_part);
    ASSERT_EQ(parts, ref_parts) << "trial " << trial;
    ASSERT_EQ(part, ref_part) << "trial " << trial;
    (parts > 1 ? cut : uncut) += 1;
  }
  // Both outcomes occur, so the comparison covers accepted and rejected cuts.
  EXPECT_GT(cut, 30u);
  EXPECT_GT(uncut, 30u);
}

TEST(SplitComponentReference, GridGrowthMatchesReference) { expectSameAsReference(30, true, 1); }

TEST(SplitComponentReference, SparseBoxFallbackMatchesReference) {
  expectSameAsReference(3000, false, 2);
}

// The radix sort against std::stable_sort by the same bits, on keys whose bits outside the range
// are noise (they must not order anything, and equal keys keep their input order).
TEST(RadixSortBits, MatchesStableSortOnTheBitRange) {
  std::mt19937_64 rng(7);
  for (const auto& range : {std::pair{0, 64}, std::pair{0, 1}, std::pair{5, 17}, std::pair{20, 51},
                            std::pair{63, 64}, std::pair{12, 12}, std::pair{0, 33}}) {
    const int lo = range.first, hi = range.second;  // plain locals: the lambda below captures lo
    for (const std::size_t n : {0, 1, 2, 31, 1000, 5000}) {
      const int width = hi - lo;
      std::vector<std::uint64_t> keys(n);
      for (std::uint64_t& k : keys) {
        k = rng();
        if (width > 0 && width < 64 && rng() % 2 == 0) {
          // Few distinct values in the range: many ties.
          const std::uint64_t range_mask = ((std::uint64_t{1} << width) - 1) << lo;
          k = (k & ~range_mask) | ((rng() % 4) << lo & range_mask);
        }
      }
      auto expected = keys;
      auto bitsOf = [&](std::uint64_t k) {
        return width <= 0 ? 0 : width == 64 ? k : (k >> lo) & ((std::uint64_t{1} << width) - 1);
      };
      std::stable_sort(expected.begin(), expected.end(),
                       [&](std::uint64_t a, std::uint64_t b) { return bitsOf(a) < bitsOf(b); });
      std::vector<std::uint64_t> scratch(keys.size());
      radixSortBits(keys, scratch, lo, hi);
      EXPECT_EQ(keys, expected) << "bits [" << lo << ", " << hi << ") n " << n;
    }
  }
}

}  // namespace
}  // namespace g2n
