#pragma once
// Segment split (object_extractor.hpp): one connected component of same-class voxels cut into
// the instances that 2D panoptic segments show in it.
//
// The physical rule. A keyframe sees all of a component's instances at one pose, so two segments
// of the component's class in one keyframe whose voxels lie apart in 3D (more than
// gap_voxels between their samples) are two objects, whatever pose error or stray points joined
// them in the fused map. Such a pair is a *witness*. A component with witnesses is cut between
// one witness pair's samples: both sample sets grow over the component's voxels (breadth-first,
// in hops along the component's own links), each voxel going to the nearer one (ties: the first
// segment). The cut is kept only when at least min_support keyframes agree with it - a witness
// pair of theirs has one segment mostly (majority) on one side and the other mostly on the other
// - so a single odd view (a mask cut in two, a false detection) splits nothing. Each side is
// split again the same way with the witnesses that lie inside it. Candidate pairs are tried in a
// fixed order (the pair whose smaller segment has the most samples inside first, then keyframe
// id, then input order), so the result depends only on the voxels and the witnesses.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/voxel_block_table.hpp"

namespace g2n {

struct SegmentSplitRule {
  int tolerance_voxels = 1;       // adjacency of the growth (the extractor's link distance)
  std::size_t min_samples = 6;    // samples of each segment inside the part to count
  std::uint32_t min_support = 2;  // keyframes that must agree with a cut
  double majority = 0.75;         // share of a segment's samples on its side to agree
  std::size_t max_attempts = 4;   // candidate pairs tried per part
  std::size_t max_parts = 64;
};

// Two separated same-class segments of one keyframe inside the component: their samples as
// indices into the component's voxel list (each ascending, unique).
struct SplitWitness {
  KeyframeId keyframe = 0;
  std::vector<std::uint32_t> a, b;
};

// keys: the component's voxels (packed keys, ascending). part: out, the part of each voxel,
// parts numbered in order of their first voxel. Returns the number of parts (1: no split).
std::size_t splitComponent(const std::vector<std::uint64_t>& keys,
                           const std::vector<SplitWitness>& witnesses, const SegmentSplitRule& rule,
                           std::vector<std::uint32_t>& part);

// The growth's links (CSR): for each voxel of `keys` (packed, ascending, unique), the indices of
// the other voxels within Chebyshev distance tol, ascending, in adj[start[i], start[i + 1]).
void splitAdjacency(const std::vector<std::uint64_t>& keys, int tol,
                    std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& adj);

// Whether splitComponent grows over a dense grid of the keys' bounding box (padded by tol) rather
// than over splitAdjacency's lists: the box is at most 64 cells per voxel (+ 64k). Both give the
// same parts; exposed so that tests cover both.
bool splitUsesGrid(const std::vector<std::uint64_t>& keys, int tol);

// Stable LSD radix sort of `keys` by their bits [lo_bit, hi_bit) (the bits outside are ignored;
// keys equal there keep their order). scratch: as many elements as keys. The extractor sorts
// its sample hits with it, packed into one key each.
void radixSortBits(std::vector<std::uint64_t>& keys, std::vector<std::uint64_t>& scratch,
                   int lo_bit, int hi_bit);

// Whether two sample sets (packed keys, any order) are more than gap_voxels apart (Chebyshev).
bool samplesApart(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b,
                  int gap_voxels);

// Where the witnesses' segment samples lie: for each voxel (packed key), the (keyframe, segment)
// of every sample on it. The extractor reads the samples of every voxel it re-clusters, in key
// order; with a hash probe per voxel and a linked node per sample that was a cache miss each on
// a long tour (the index grows with every keyframe). Here the voxels are blocked as in the map (a
// Reader probes once per 4x4x4 block when reading in key order), and the samples are compacted
// from time to time so that a voxel's samples, and those of a block's voxels, lie side by side;
// samples added since the last compaction hang on a short list per voxel. Compaction runs when
// those lists hold a quarter as many samples as the compacted part (and at least kMinRecent),
// which keeps its cost linear in the samples added. The order in which a voxel's samples are
// visited is unspecified.
class SegmentSampleIndex {
 public:
  struct Sample {
    KeyframeId keyframe = 0;
    std::uint32_t segment = 0;
  };
  static constexpr std::size_t kMinRecent = 16384;

 private:
  static constexpr std::uint32_t kNoNode = std::numeric_limits<std::uint32_t>::max();
  // A voxel's samples: packed_[begin, begin + count), then the list from `listed`.
  struct Slot {
    std::uint32_t begin = 0, count = 0;
    std::uint32_t listed = kNoNode;
  };
  struct Node {
    Sample sample;
    std::uint32_t next;
  };
  using Table = VoxelBlockTable<Slot>;

 public:
  void add(std::uint64_t key, KeyframeId keyframe, std::uint32_t segment);
  void clear();
  // Moves every listed sample into the compacted part (add() calls it when due).
  void compact();
  bool empty() const { return packed_.empty() && recent_.empty(); }
  std::size_t size() const { return packed_.size() + recent_.size(); }
  std::size_t numKeys() const { return slots_.size(); }
  std::size_t numListed() const { return recent_.size(); }  // not compacted yet
  // f(packed key) for every voxel with a sample, in unspecified order.
  template <typename F>
  void forEachKey(F&& f) const {
    slots_.forEach([&](std::uint64_t key, const Slot&) { f(key); });
  }
  // Prefetches what a Reader's first look at the voxel's block reads.
  void prefetch(std::uint64_t key) const { slots_.prefetch(key); }

  // Lookups through a small direct-mapped cache of blocks (keys in key order meet each block once
  // per column of it). Valid while the index does not change.
  class Reader {
   public:
    explicit Reader(const SegmentSampleIndex& index) : index_(&index) {}
    // f(const Sample&) for every sample on the voxel.
    template <typename F>
    void forEach(std::uint64_t key, F&& f) {
      const std::uint64_t block = Table::blockOf(key);
      CachedBlock& c = cache_[PackedVoxelKey::hash(block) >> (64 - kCacheBits)];
      if (c.key != block) {
        c.key = block;
        c.run = index_->slots_.findBlock(block, c.mask);
      }
      const unsigned local = Table::localOf(key);
      if (((c.mask >> local) & 1) == 0) return;
      const Slot& s = c.run[bitsBelow(c.mask, local)];
      const Sample* packed = index_->packed_.data();
      for (std::uint32_t i = s.begin, end = s.begin + s.count; i < end; ++i) f(packed[i]);
      for (std::uint32_t e = s.listed; e != kNoNode; e = index_->recent_[e].next) {
        f(index_->recent_[e].sample);
      }
    }

   private:
    static constexpr int kCacheBits = 8;
    struct CachedBlock {
      std::uint64_t key = ~0ULL;  // never a block key (those have the local bits clear)
      std::uint64_t mask = 0;
      const Slot* run = nullptr;
    };
    const SegmentSampleIndex* index_;
    std::array<CachedBlock, std::size_t{1} << kCacheBits> cache_{};
  };

 private:
  // Set bits of mask below `local` (no popcount instruction on the baseline target).
  static unsigned bitsBelow(std::uint64_t mask, unsigned local) {
    std::uint64_t x = mask & ((std::uint64_t{1} << local) - 1);
    x -= (x >> 1) & 0x5555555555555555ULL;
    x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
    x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0FULL;
    return static_cast<unsigned>((x * 0x0101010101010101ULL) >> 56);
  }

  Table slots_;
  std::vector<Sample> packed_;  // grouped by voxel, the voxels in table order
  std::vector<Node> recent_;    // added since the last compaction, newest of a voxel first
};

}  // namespace g2n
