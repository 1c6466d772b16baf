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

#include <cstddef>
#include <cstdint>
#include <vector>

#include "g2n/core/keyframe.hpp"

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

}  // namespace g2n
