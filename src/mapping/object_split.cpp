#include "g2n/mapping/object_split.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <utility>

#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/voxel_key.hpp"

namespace g2n {

namespace {

constexpr std::uint32_t kUnset = std::numeric_limits<std::uint32_t>::max();

// The component's links as adjacency lists (CSR): voxels within tolerance (all of one class).
void buildAdjacency(const std::vector<std::uint64_t>& keys, int tol,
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
          if (!PackedVoxelKey::representable(n)) continue;
          if (const std::uint32_t* j = index.find(PackedVoxelKey::pack(n))) adj.push_back(*j);
        }
      }
    }
    start[i + 1] = static_cast<std::uint32_t>(adj.size());
  }
}

struct Candidate {
  std::size_t witness;
  std::size_t smaller;  // samples of the pair's smaller segment inside the part
};

}  // namespace

bool samplesApart(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b,
                  int gap_voxels) {
  for (const std::uint64_t ka : a) {
    const VoxelKey u = PackedVoxelKey::unpack(ka);
    for (const std::uint64_t kb : b) {
      const VoxelKey v = PackedVoxelKey::unpack(kb);
      const int d = std::max({std::abs(u.x - v.x), std::abs(u.y - v.y), std::abs(u.z - v.z)});
      if (d <= gap_voxels) return false;
    }
  }
  return true;
}

std::size_t splitComponent(const std::vector<std::uint64_t>& keys,
                           const std::vector<SplitWitness>& witnesses, const SegmentSplitRule& rule,
                           std::vector<std::uint32_t>& part) {
  const std::size_t n = keys.size();
  part.assign(n, 0);
  if (witnesses.empty() || n < 2) return 1;
  std::vector<std::uint32_t> start, adj;
  bool adjacency_built = false;

  // part[] holds provisional part ids; a work list of parts still to examine.
  std::uint32_t num_parts = 1;
  std::vector<std::uint32_t> work = {0};
  std::vector<std::uint32_t> label(n), frontier, next;
  std::vector<std::uint32_t> in_a, in_b;
  std::vector<Candidate> candidates;
  auto inside = [&](const std::vector<std::uint32_t>& samples, std::uint32_t p,
                    std::vector<std::uint32_t>& out) {
    out.clear();
    for (const std::uint32_t s : samples) {
      if (part[s] == p) out.push_back(s);
    }
  };
  while (!work.empty() && num_parts < rule.max_parts) {
    const std::uint32_t p = work.back();
    work.pop_back();
    // Witnesses with both segments inside the part.
    candidates.clear();
    std::vector<KeyframeId> frames;
    for (std::size_t w = 0; w < witnesses.size(); ++w) {
      inside(witnesses[w].a, p, in_a);
      if (in_a.size() < rule.min_samples) continue;
      inside(witnesses[w].b, p, in_b);
      if (in_b.size() < rule.min_samples) continue;
      candidates.push_back(Candidate{w, std::min(in_a.size(), in_b.size())});
      frames.push_back(witnesses[w].keyframe);
    }
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    if (frames.size() < rule.min_support) continue;
    std::sort(candidates.begin(), candidates.end(), [&](const Candidate& x, const Candidate& y) {
      if (x.smaller != y.smaller) return x.smaller > y.smaller;
      const KeyframeId kx = witnesses[x.witness].keyframe, ky = witnesses[y.witness].keyframe;
      if (kx != ky) return kx < ky;
      return x.witness < y.witness;
    });
    if (!adjacency_built) {
      buildAdjacency(keys, rule.tolerance_voxels, start, adj);
      adjacency_built = true;
    }
    const std::size_t attempts = std::min(candidates.size(), rule.max_attempts);
    for (std::size_t t = 0; t < attempts; ++t) {
      const SplitWitness& seed = witnesses[candidates[t].witness];
      // Level-synchronous growth inside the part: label 0 from a, 1 from b; a voxel reached
      // from both sides in the same step takes the lower label. Samples of both: no seed.
      for (std::size_t i = 0; i < n; ++i) label[i] = kUnset;
      frontier.clear();
      inside(seed.a, p, in_a);
      inside(seed.b, p, in_b);
      for (const std::uint32_t s : in_a) label[s] = 0;
      for (const std::uint32_t s : in_b) label[s] = label[s] == 0 ? kUnset - 1 : 1;
      for (const std::uint32_t s : in_a) {
        if (label[s] == 0) frontier.push_back(s);
      }
      for (const std::uint32_t s : in_b) {
        if (label[s] == kUnset - 1) {
          label[s] = kUnset;
        } else {
          frontier.push_back(s);
        }
      }
      while (!frontier.empty()) {
        next.clear();
        for (const std::uint32_t v : frontier) {
          for (std::uint32_t e = start[v]; e < start[v + 1]; ++e) {
            const std::uint32_t u = adj[e];
            if (part[u] != p) continue;
            if (label[u] == kUnset) {
              label[u] = label[v] + 2;  // provisional (this step), lower label wins below
              next.push_back(u);
            } else if (label[u] >= 2 && label[v] + 2 < label[u]) {
              label[u] = label[v] + 2;
            }
          }
        }
        for (const std::uint32_t u : next) label[u] -= 2;
        frontier.swap(next);
      }
      // Agreement: keyframes with a witness pair split across the two sides.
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
      std::sort(frames.begin(), frames.end());
      frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
      if (frames.size() < rule.min_support) continue;
      // Cut: side 1 becomes a new part (voxels the growth did not reach stay with side 0).
      const std::uint32_t q = num_parts++;
      for (std::size_t i = 0; i < n; ++i) {
        if (part[i] == p && label[i] == 1) part[i] = q;
      }
      work.push_back(p);
      work.push_back(q);
      break;
    }
  }
  // Number the parts in order of their first voxel.
  std::vector<std::uint32_t> renumber(num_parts, kUnset);
  std::uint32_t next_id = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (renumber[part[i]] == kUnset) renumber[part[i]] = next_id++;
    part[i] = renumber[part[i]];
  }
  return next_id;
}

}  // namespace g2n
