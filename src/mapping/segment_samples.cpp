// SemanticVoxelMap::sameClassSegmentSamples: the instance samples the object extractor's segment
// split reads (object_split.hpp). Kept in its own file: it only reads a keyframe log.
#include <algorithm>
#include <unordered_map>

#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"
#include "g2n/mapping/voxel_key.hpp"

namespace g2n {

namespace {

// The segment's body: its largest 26-connected set of voxels (ties: the one holding the lowest
// key). A mask that bleeds past its object's outline labels background pixels behind it (the
// floor, the neighbour behind); those points lie apart from the body in depth, so they fall into
// other sets and drop out. voxels: sorted, unique; replaced by the body, still sorted.
void keepLargestConnectedSet(std::vector<std::uint64_t>& voxels, FlatKeyMap<std::uint32_t>& index,
                             std::vector<std::uint32_t>& comp, std::vector<std::uint32_t>& stack) {
  const std::size_t n = voxels.size();
  if (n < 2) return;
  index.clear();
  index.reserve(n);
  for (std::size_t i = 0; i < n; ++i) *index.findOrInsert(voxels[i]).first = std::uint32_t(i);
  constexpr std::uint32_t kUnset = ~std::uint32_t{0};
  comp.assign(n, kUnset);
  std::uint32_t best = 0, num = 0;
  std::size_t best_size = 0;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (comp[seed] != kUnset) continue;
    const std::uint32_t c = num++;
    std::size_t size = 0;
    comp[seed] = c;
    stack.assign(1, std::uint32_t(seed));
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      ++size;
      const VoxelKey k = PackedVoxelKey::unpack(voxels[v]);
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const VoxelKey m{k.x + dx, k.y + dy, k.z + dz};
            if (!PackedVoxelKey::representable(m)) continue;
            const std::uint32_t* j = index.find(PackedVoxelKey::pack(m));
            if (j && comp[*j] == kUnset) {
              comp[*j] = c;
              stack.push_back(*j);
            }
          }
        }
      }
    }
    if (size > best_size) {  // strict: the earlier (lower-key) set wins ties
      best_size = size;
      best = c;
    }
  }
  if (num == 1) return;
  std::size_t out = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (comp[i] == best) voxels[out++] = voxels[i];
  }
  voxels.resize(out);
}

}  // namespace

std::vector<SemanticVoxelMap::SegmentSample> SemanticVoxelMap::sameClassSegmentSamples(
    KeyframeId id, std::size_t max_per_segment) const {
  std::vector<SegmentSample> out;
  const auto it = keyframes_.find(id);
  if (it == keyframes_.end() || max_per_segment == 0) return out;
  const KeyframeLog& log = it->second;
  // Thing segments whose class occurs more than once in the keyframe.
  std::unordered_map<ClassId, int> per_class;
  for (const StoredSegment& s : log.segments) {
    if (s.is_thing) ++per_class[s.class_id];
  }
  std::vector<int> slot(log.segments.size(), -1);
  for (std::size_t i = 0; i < log.segments.size(); ++i) {
    const StoredSegment& s = log.segments[i];
    if (!s.is_thing || per_class[s.class_id] < 2) continue;
    slot[i] = static_cast<int>(out.size());
    out.push_back(SegmentSample{s.id, s.class_id, {}});
  }
  if (out.empty()) return out;
  // Every point's voxel (the body needs them all), then max_per_segment of the body's voxels.
  const double q = config_.pointQuantum();
  const Isometry3& T = log.T_world_sensor;
  for (const StoredPoint& p : log.points) {
    const int k = p.segment < slot.size() ? slot[p.segment] : -1;
    if (k < 0) continue;
    const Vec3 p_W = T * Vec3(p.x * q, p.y * q, p.z * q);
    const VoxelKey key = keyOf(p_W);
    auto& voxels = out[static_cast<std::size_t>(k)].voxels;
    // Points come in image order: neighbours share voxels, so drop repeats before the sort.
    if (PackedVoxelKey::representable(key)) {
      const std::uint64_t packed = PackedVoxelKey::pack(key);
      if (voxels.empty() || voxels.back() != packed) voxels.push_back(packed);
    }
  }
  FlatKeyMap<std::uint32_t> index;
  std::vector<std::uint32_t> comp, stack;
  for (SegmentSample& s : out) {
    std::sort(s.voxels.begin(), s.voxels.end());
    s.voxels.erase(std::unique(s.voxels.begin(), s.voxels.end()), s.voxels.end());
    keepLargestConnectedSet(s.voxels, index, comp, stack);
    if (s.voxels.size() > max_per_segment) {
      // Evenly spaced in key order.
      std::vector<std::uint64_t> kept;
      kept.reserve(max_per_segment);
      for (std::size_t i = 0; i < max_per_segment; ++i) {
        kept.push_back(s.voxels[i * s.voxels.size() / max_per_segment]);
      }
      s.voxels.swap(kept);
    }
  }
  return out;
}

}  // namespace g2n
