#include "g2n/mapping/object_split.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <utility>

#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/voxel_key.hpp"

namespace g2n {

namespace {

constexpr std::uint32_t kUnset = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint64_t kAxis = (1ULL << 21) - 1;  // one axis of a packed key (PackedVoxelKey)

}  // namespace

void splitAdjacency(const std::vector<std::uint64_t>& keys, int tol,
                    std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& adj) {
  // The keys are sorted, so each (x, y) row is a run and the rows within tolerance of a row are
  // found by cursors that only move forward (no hash probes: 26 random probes per voxel were
  // most of the split's cost on large objects). Offsets in (dx, dy) order and z ascending within
  // a row give each list in ascending key order, i.e. ascending index.
  const std::size_t n = keys.size();
  start.assign(n + 1, 0);
  adj.clear();
  if (n == 0) return;
  struct Row {
    std::uint64_t xy;  // key >> 21
    std::uint32_t begin, end;
  };
  std::vector<Row> rows;
  for (std::size_t i = 0; i < n;) {
    const std::uint64_t xy = keys[i] >> 21;
    std::size_t j = i + 1;
    while (j < n && (keys[j] >> 21) == xy) ++j;
    rows.push_back(Row{xy, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
    i = j;
  }
  const int side = 2 * tol + 1;
  std::vector<std::size_t> cursor(static_cast<std::size_t>(side * side), 0);
  std::vector<const Row*> near(cursor.size());
  std::vector<std::uint32_t> lo(cursor.size());
  adj.reserve(n * 8);
  for (const Row& row : rows) {
    const std::int64_t x = static_cast<std::int64_t>(row.xy >> 21);
    const std::int64_t y = static_cast<std::int64_t>(row.xy & kAxis);
    std::size_t num_near = 0;
    for (int dx = -tol; dx <= tol; ++dx) {
      for (int dy = -tol; dy <= tol; ++dy) {
        const std::size_t o = static_cast<std::size_t>(dx + tol) * static_cast<std::size_t>(side) +
                              static_cast<std::size_t>(dy + tol);
        const std::int64_t nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx > static_cast<std::int64_t>(kAxis) ||
            ny > static_cast<std::int64_t>(kAxis))
          continue;
        const std::uint64_t want =
            (static_cast<std::uint64_t>(nx) << 21) | static_cast<std::uint64_t>(ny);
        std::size_t& c = cursor[o];
        while (c < rows.size() && rows[c].xy < want) ++c;
        if (c >= rows.size() || rows[c].xy != want) continue;
        near[num_near] = &rows[c];
        lo[num_near] = rows[c].begin;
        ++num_near;
      }
    }
    for (std::uint32_t i = row.begin; i < row.end; ++i) {
      const std::int64_t z = static_cast<std::int64_t>(keys[i] & kAxis);
      for (std::size_t r = 0; r < num_near; ++r) {
        const Row& nr = *near[r];
        std::uint32_t& l = lo[r];
        while (l < nr.end && static_cast<std::int64_t>(keys[l] & kAxis) < z - tol) ++l;
        for (std::uint32_t j = l; j < nr.end; ++j) {
          if (static_cast<std::int64_t>(keys[j] & kAxis) > z + tol) break;
          if (j != i) adj.push_back(j);
        }
      }
      start[i + 1] = static_cast<std::uint32_t>(adj.size());
    }
  }
}

void radixSortBits(std::vector<std::uint64_t>& keys, std::vector<std::uint64_t>& scratch,
                   int lo_bit, int hi_bit) {
  const int bits = hi_bit - lo_bit;
  if (bits <= 0 || keys.size() < 2) return;
  constexpr int kMaxDigitBits = 11;
  const int passes = (bits + kMaxDigitBits - 1) / kMaxDigitBits;
  const int digit_bits = (bits + passes - 1) / passes;
  std::vector<std::uint32_t> count(std::size_t{1} << digit_bits);
  for (int shift = lo_bit; shift < hi_bit; shift += digit_bits) {
    // The last digit may be narrower: bits from hi_bit up must not take part.
    const std::uint64_t mask = (std::uint64_t{1} << std::min(digit_bits, hi_bit - shift)) - 1;
    std::fill(count.begin(), count.end(), 0);
    for (const std::uint64_t k : keys) ++count[(k >> shift) & mask];
    std::uint32_t sum = 0;
    for (std::uint32_t& c : count) sum += std::exchange(c, sum);
    for (const std::uint64_t k : keys) scratch[count[(k >> shift) & mask]++] = k;
    keys.swap(scratch);
  }
}

void SegmentSampleIndex::add(std::uint64_t key, KeyframeId keyframe, std::uint32_t segment) {
  if (size() >= kNoNode - 1) throw std::length_error("segment sample index: too many samples");
  Slot& s = *slots_.findOrInsert(key).first;
  recent_.push_back(Node{Sample{keyframe, segment}, s.listed});
  s.listed = static_cast<std::uint32_t>(recent_.size() - 1);
  if (recent_.size() >= kMinRecent && recent_.size() * 4 >= packed_.size()) compact();
}

void SegmentSampleIndex::clear() {
  slots_.clear();
  packed_.clear();
  recent_.clear();
}

void SegmentSampleIndex::compact() {
  if (recent_.empty()) return;
  std::vector<Sample> out;
  out.reserve(size());
  slots_.forEach([&](std::uint64_t, Slot& s) {
    const auto begin = static_cast<std::uint32_t>(out.size());
    out.insert(out.end(), packed_.begin() + s.begin, packed_.begin() + s.begin + s.count);
    for (std::uint32_t e = s.listed; e != kNoNode; e = recent_[e].next) {
      out.push_back(recent_[e].sample);
    }
    s = Slot{begin, static_cast<std::uint32_t>(out.size()) - begin, kNoNode};
  });
  packed_.swap(out);
  recent_.clear();
}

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

namespace {

// Labels of the growth, one byte per node: 0 / 1 (final: the side of a or of b), 2 / 3 (reached
// in this step from side 0 / 1, provisional), or one of these.
constexpr std::uint8_t kOpen = 0xFF;  // in the part, not reached (yet)
constexpr std::uint8_t kOff = 0xFE;   // not in the part (or no voxel there)
constexpr std::uint8_t kBoth = 0xFD;  // seeding only: a sample of both segments

// Growth nodes on a dense byte grid over the component's bounding box, padded by the tolerance
// so that every neighbour offset of a voxel's cell stays inside: a voxel's links are then fixed
// offsets and no adjacency lists are built (building them cost more than the growth itself).
class GridNodes {
 public:
  // Whether the box is small enough (not much larger than the voxels) for the grid.
  bool plan(const std::vector<std::uint64_t>& keys, int tol) {
    for (int a = 0; a < 3; ++a) {
      lo_[a] = kAxis;
      dim_[a] = 0;
    }
    for (const std::uint64_t k : keys) {
      const std::uint64_t c[3] = {k >> 42, (k >> 21) & kAxis, k & kAxis};
      for (int a = 0; a < 3; ++a) {
        lo_[a] = std::min(lo_[a], c[a]);
        dim_[a] = std::max(dim_[a], c[a]);  // the high corner, for now
      }
    }
    tol_ = tol;
    const std::uint64_t pad = static_cast<std::uint64_t>(tol);
    for (int a = 0; a < 3; ++a) dim_[a] = dim_[a] - lo_[a] + 1 + 2 * pad;
    const std::uint64_t limit = kCellsPerVoxel * keys.size() + kSlackCells;
    // Staged: each dim is below 2^22, so neither product overflows.
    return dim_[0] * dim_[1] <= limit && dim_[0] * dim_[1] * dim_[2] <= limit;
  }
  void build(const std::vector<std::uint64_t>& keys) {
    const std::uint64_t pad = static_cast<std::uint64_t>(tol_);
    const std::uint64_t sy = dim_[2], sx = dim_[1] * dim_[2];
    cell_.resize(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const std::uint64_t k = keys[i];
      cell_[i] = static_cast<std::uint32_t>(((k >> 42) - lo_[0] + pad) * sx +
                                            (((k >> 21) & kAxis) - lo_[1] + pad) * sy +
                                            ((k & kAxis) - lo_[2] + pad));
    }
    grid_.assign(dim_[0] * sx, kOff);
    offsets_.clear();
    for (int dx = -tol_; dx <= tol_; ++dx) {
      for (int dy = -tol_; dy <= tol_; ++dy) {
        for (int dz = -tol_; dz <= tol_; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const std::int64_t o =
              dx * static_cast<std::int64_t>(sx) + dy * static_cast<std::int64_t>(sy) + dz;
          offsets_.push_back(static_cast<std::uint32_t>(o));  // added modulo 2^32
        }
      }
    }
  }
  std::uint32_t node(std::uint32_t voxel) const { return cell_[voxel]; }
  std::uint8_t* labels() { return grid_.data(); }
  template <class F>
  void forEachNeighbour(std::uint32_t node, F&& f) const {
    for (const std::uint32_t o : offsets_) f(node + o);
  }

 private:
  static constexpr std::uint64_t kCellsPerVoxel = 64;  // a 64-byte grid per voxel at most
  static constexpr std::uint64_t kSlackCells = 1 << 16;
  std::uint64_t lo_[3] = {}, dim_[3] = {};
  int tol_ = 1;
  std::vector<std::uint32_t> cell_;  // each voxel's cell
  std::vector<std::uint8_t> grid_;   // the labels; kOff where there is no voxel
  std::vector<std::uint32_t> offsets_;
};

// Growth nodes = voxel indices, links from splitAdjacency (components with a sparse box).
class AdjacencyNodes {
 public:
  explicit AdjacencyNodes(int tol) : tol_(tol) {}
  void build(const std::vector<std::uint64_t>& keys) {
    splitAdjacency(keys, tol_, start_, adj_);
    label_.assign(keys.size(), kOff);
  }
  std::uint32_t node(std::uint32_t voxel) const { return voxel; }
  std::uint8_t* labels() { return label_.data(); }
  template <class F>
  void forEachNeighbour(std::uint32_t node, F&& f) const {
    for (std::uint32_t e = start_[node]; e < start_[node + 1]; ++e) f(adj_[e]);
  }

 private:
  int tol_;
  std::vector<std::uint32_t> start_, adj_;
  std::vector<std::uint8_t> label_;
};

struct Candidate {
  std::size_t witness;
  std::size_t smaller;  // samples of the pair's smaller segment inside the part
};

// The cuts (part[] provisional ids); returns the number of parts.
template <class Nodes>
std::uint32_t cutParts(Nodes& nodes, const std::vector<std::uint64_t>& keys,
                       const std::vector<SplitWitness>& witnesses, const SegmentSplitRule& rule,
                       std::vector<std::uint32_t>& part) {
  const std::uint32_t n = static_cast<std::uint32_t>(keys.size());
  std::uint8_t* label = nullptr;  // by node, once the nodes are built
  auto labelOf = [&](std::uint32_t voxel) -> std::uint8_t& { return label[nodes.node(voxel)]; };
  std::uint32_t num_parts = 1;
  std::vector<std::uint32_t> work = {0};  // parts still to examine
  std::vector<std::uint32_t> frontier, next;
  std::vector<std::uint32_t> in_a, in_b;
  std::vector<Candidate> candidates;
  std::vector<KeyframeId> frames;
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
    frames.clear();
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
    if (label == nullptr) {
      nodes.build(keys);
      label = nodes.labels();
    }
    const std::size_t attempts = std::min(candidates.size(), rule.max_attempts);
    for (std::size_t t = 0; t < attempts; ++t) {
      const SplitWitness& seed = witnesses[candidates[t].witness];
      // Level-synchronous growth inside the part: label 0 from a, 1 from b; a node reached
      // from both sides in the same step takes the lower label. Samples of both: no seed. So
      // a node's label is the least final label next to it one step before, whatever order
      // the nodes and their links are visited in.
      for (std::uint32_t i = 0; i < n; ++i) labelOf(i) = part[i] == p ? kOpen : kOff;
      frontier.clear();
      inside(seed.a, p, in_a);
      inside(seed.b, p, in_b);
      for (const std::uint32_t s : in_a) labelOf(s) = 0;
      for (const std::uint32_t s : in_b) labelOf(s) = labelOf(s) == 0 ? kBoth : 1;
      for (const std::uint32_t s : in_a) {
        if (labelOf(s) == 0) frontier.push_back(nodes.node(s));
      }
      for (const std::uint32_t s : in_b) {
        if (labelOf(s) == kBoth) {
          labelOf(s) = kOpen;
        } else {
          frontier.push_back(nodes.node(s));
        }
      }
      while (!frontier.empty()) {
        next.clear();
        for (const std::uint32_t v : frontier) {
          const std::uint8_t reached = static_cast<std::uint8_t>(label[v] + 2);
          nodes.forEachNeighbour(v, [&](std::uint32_t u) {
            std::uint8_t& l = label[u];
            if (l == kOpen) {
              l = reached;  // provisional (this step), lower label wins below
              next.push_back(u);
            } else if (l == 3 && reached == 2) {
              l = 2;
            }
          });
        }
        for (const std::uint32_t u : next) label[u] -= 2;
        frontier.swap(next);
      }
      // Agreement: keyframes with a witness pair split across the two sides.
      auto side = [&](const std::vector<std::uint32_t>& samples, std::uint8_t l) {
        std::size_t in = 0, on = 0;
        for (const std::uint32_t s : samples) {
          if (part[s] != p) continue;
          ++in;
          if (labelOf(s) == l) ++on;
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
      for (std::uint32_t i = 0; i < n; ++i) {
        if (part[i] == p && labelOf(i) == 1) part[i] = q;
      }
      work.push_back(p);
      work.push_back(q);
      break;
    }
  }
  return num_parts;
}

}  // namespace

bool splitUsesGrid(const std::vector<std::uint64_t>& keys, int tol) {
  GridNodes grid;
  return !keys.empty() && grid.plan(keys, tol);
}

std::size_t splitComponent(const std::vector<std::uint64_t>& keys,
                           const std::vector<SplitWitness>& witnesses, const SegmentSplitRule& rule,
                           std::vector<std::uint32_t>& part) {
  const std::size_t n = keys.size();
  part.assign(n, 0);
  if (witnesses.empty() || n < 2) return 1;
  // The nodes are built only once a part has enough candidates (cutParts).
  std::uint32_t num_parts = 0;
  GridNodes grid;
  if (grid.plan(keys, rule.tolerance_voxels)) {
    num_parts = cutParts(grid, keys, witnesses, rule, part);
  } else {
    AdjacencyNodes adjacency(rule.tolerance_voxels);
    num_parts = cutParts(adjacency, keys, witnesses, rule, part);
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
