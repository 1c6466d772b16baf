// SemanticVoxelMap::sameClassSegmentSamples: the instance samples the object extractor's segment
// split reads (object_split.hpp). Kept in its own file: it only reads a keyframe log.
#include <algorithm>
#include <unordered_map>

#include "g2n/mapping/point_log.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"

namespace g2n {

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
  std::vector<std::size_t> count(out.size(), 0);
  for (const SegmentRun& r : log.runs) {
    const int k = r.segment < slot.size() ? slot[r.segment] : -1;
    if (k >= 0) count[static_cast<std::size_t>(k)] += r.count;
  }
  std::vector<std::size_t> step(out.size()), seen(out.size(), 0);
  for (std::size_t k = 0; k < out.size(); ++k) {
    step[k] = std::max<std::size_t>(1, (count[k] + max_per_segment - 1) / max_per_segment);
    out[k].voxels.reserve(std::min(count[k], max_per_segment));
  }
  const double q = config_.pointQuantum();
  const Isometry3& T = log.T_world_sensor;
  point_log::decode(log.coords.data(), log.runs.data(), log.runs.size(),
                    [&](std::int16_t x, std::int16_t y, std::int16_t z, std::uint16_t segment) {
                      const int k = segment < slot.size() ? slot[segment] : -1;
                      if (k < 0) return;
                      const std::size_t s = static_cast<std::size_t>(k);
                      if (seen[s]++ % step[s] != 0) return;
                      const Vec3 p_W = T * Vec3(x * q, y * q, z * q);
                      const VoxelKey key = keyOf(p_W);
                      if (PackedVoxelKey::representable(key))
                        out[s].voxels.push_back(PackedVoxelKey::pack(key));
                    });
  for (SegmentSample& s : out) {
    // Points come in image order: neighbours share voxels, so drop repeats before the sort.
    s.voxels.erase(std::unique(s.voxels.begin(), s.voxels.end()), s.voxels.end());
    std::sort(s.voxels.begin(), s.voxels.end());
    s.voxels.erase(std::unique(s.voxels.begin(), s.voxels.end()), s.voxels.end());
  }
  return out;
}

}  // namespace g2n
