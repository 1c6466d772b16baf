#include "g2n/mapping/semantic_voxel_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace g2n {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Sensor-frame quantisation: round half away from zero (|s| < 32767.5 checked by the caller).
inline std::int16_t quantise(double s) {
  return static_cast<std::int16_t>(static_cast<std::int32_t>(s + std::copysign(0.5, s)));
}

std::string kfName(KeyframeId id) { return "keyframe " + std::to_string(id); }

// Out of the hot loop: says which check the point failed (class, then coordinates, then score).
[[noreturn, gnu::cold, gnu::noinline]] void throwInvalidPoint(const LabelSpace& labels,
                                                              const LabeledPoint& lp,
                                                              std::size_t i) {
  if (!labels.validClass(lp.class_id)) {
    throw std::invalid_argument("voxel map: labeled point " + std::to_string(i) + " (segment " +
                                std::to_string(lp.segment) + "): unknown class id " +
                                std::to_string(lp.class_id) + " (label space has " +
                                std::to_string(labels.numClasses()) + " classes)");
  }
  if (!lp.p_S.allFinite()) {
    throw std::invalid_argument("voxel map: labeled point " + std::to_string(i) +
                                ": non-finite coordinate");
  }
  throw std::invalid_argument("voxel map: labeled point " + std::to_string(i) +
                              ": score must be in [0, 1]");
}

// The 13 "forward" 26-neighbour offsets (lexicographically > 0): each unordered pair once.
constexpr std::array<std::array<int, 3>, 13> kForwardOffsets = {{{0, 0, 1},
                                                                 {0, 1, -1},
                                                                 {0, 1, 0},
                                                                 {0, 1, 1},
                                                                 {1, -1, -1},
                                                                 {1, -1, 0},
                                                                 {1, -1, 1},
                                                                 {1, 0, -1},
                                                                 {1, 0, 0},
                                                                 {1, 0, 1},
                                                                 {1, 1, -1},
                                                                 {1, 1, 0},
                                                                 {1, 1, 1}}};

}  // namespace

void SemanticVoxelMapConfig::validate() const {
  if (!std::isfinite(voxel_size_m) || voxel_size_m <= 0.0) {
    throw std::invalid_argument("voxel map: field 'voxel_size_m' must be finite and > 0, got " +
                                std::to_string(voxel_size_m));
  }
  if (!std::isfinite(p_correct) || p_correct <= 0.0 || p_correct >= 1.0) {
    throw std::invalid_argument("voxel map: field 'p_correct' must be in (0, 1), got " +
                                std::to_string(p_correct));
  }
  if (!std::isfinite(point_quantum_m) || point_quantum_m < 0.0 || point_quantum_m > voxel_size_m) {
    throw std::invalid_argument(
        "voxel map: field 'point_quantum_m' must be in [0, voxel_size_m] (0 = voxel_size_m / 16), "
        "got " +
        std::to_string(point_quantum_m));
  }
}

bool DirtyVoxelSet::contains(const VoxelKey& key) const {
  if (!PackedVoxelKey::representable(key)) return false;
  const std::uint64_t packed = PackedVoxelKey::pack(key);
  if (map_ != nullptr) {
    if (const auto* d = map_->voxels_.find(packed)) {
      return (d->flags & SemanticVoxelMap::VoxelData::kDirty) != 0;
    }
  }
  return removed_.count(packed) != 0;
}

SemanticVoxelMap::SemanticVoxelMap(const SemanticVoxelMapConfig& config, const LabelSpace& labels)
    : config_((config.validate(), config)),
      labels_(&labels),
      fusion_(config.p_correct, labels.numClasses(), config.scale_by_score),
      inv_voxel_size_(1.0 / config.voxel_size_m),
      quantum_(config.pointQuantum()) {
  if (labels.numClasses() >= kNoSlotClass) {
    throw std::invalid_argument("voxel map: label space has " +
                                std::to_string(labels.numClasses()) +
                                " classes; at most 65534 are supported");
  }
  dirty_.map_ = this;
}

// ---------------------------------------------------------------------------------------------
// Keyframe logs

SemanticVoxelMap::KeyframeLog SemanticVoxelMap::makeLog(const Isometry3& T_world_sensor,
                                                        const LabeledCloud& cloud,
                                                        IntegrationStats& stats) const {
  KeyframeLog log;
  log.T_world_sensor = T_world_sensor;
  const std::size_t n = cloud.points.size();
  log.points.resize(n);
  StoredPoint* out = log.points.data();
  std::size_t kept = 0;
  std::unordered_map<std::uint64_t, std::uint16_t> seg_index;
  std::uint64_t last_seg_key = ~0ULL;
  std::uint16_t last_seg = 0;
  const double inv_q = 1.0 / quantum_;
  const auto num_classes = static_cast<std::uint32_t>(labels_->numClasses());
  // |q| <= 32767 after rounding half away from zero <=> |p / quantum| < 32767.5.
  constexpr double kLim = 32767.5;
  for (std::size_t i = 0; i < n; ++i) {
    const LabeledPoint& lp = cloud.points[i];
    const float x = lp.p_S.x(), y = lp.p_S.y(), z = lp.p_S.z();
    // x - x == 0 is false exactly for NaN and +-inf; NaN scores fail both comparisons.
    const bool valid = static_cast<std::uint32_t>(lp.class_id) < num_classes && (x - x) == 0.0f &&
                       (y - y) == 0.0f && (z - z) == 0.0f && lp.score >= 0.0f && lp.score <= 1.0f;
    if (!valid) [[unlikely]] {
      throwInvalidPoint(*labels_, lp, i);
    }
    const double sx = static_cast<double>(x) * inv_q;
    const double sy = static_cast<double>(y) * inv_q;
    const double sz = static_cast<double>(z) * inv_q;
    if (!(std::abs(sx) < kLim && std::abs(sy) < kLim && std::abs(sz) < kLim)) [[unlikely]] {
      ++stats.points_out_of_range;
      continue;
    }
    std::uint32_t score_bits;
    std::memcpy(&score_bits, &lp.score, sizeof score_bits);
    const std::uint64_t seg_key = (static_cast<std::uint64_t>(lp.segment) << 32) ^
                                  (static_cast<std::uint64_t>(lp.class_id) << 20) ^
                                  (score_bits * 0x9e3779b1ULL);
    if (seg_key != last_seg_key) [[unlikely]] {
      auto [it, inserted] =
          seg_index.emplace(seg_key, static_cast<std::uint16_t>(log.segments.size()));
      if (inserted) {
        if (log.segments.size() >= 0xFFFF) {
          throw std::invalid_argument(
              "voxel map: more than 65535 distinct segments in one keyframe");
        }
        log.segments.push_back(StoredSegment{lp.segment, lp.class_id,
                                             fusion_.observationWeight(lp.score),
                                             labels_->isThing(lp.class_id)});
      }
      last_seg_key = seg_key;
      last_seg = it->second;
    }
    out[kept++] = StoredPoint{quantise(sx), quantise(sy), quantise(sz), last_seg};
  }
  if (kept != n) {
    log.points.resize(kept);
    log.points.shrink_to_fit();
  }
  stats.points_stored = kept;
  return log;
}

// The voxel-key pass over a log's points. Sensor quanta map to world voxel units by one affine
// map whose translation carries the packing offset -kMin, so floor() is a truncation of a
// non-negative number and the truncated coordinates are the packed fields directly. This is the
// only place keys of stored points are computed, so integration and de-integration agree exactly.
template <bool kCheckRange>
void SemanticVoxelMap::aggregatePoints(const KeyframeLog& log, const double* m,
                                       std::size_t* dropped) const {
  const double r00 = m[0], r01 = m[1], r02 = m[2], tx = m[3];
  const double r10 = m[4], r11 = m[5], r12 = m[6], ty = m[7];
  const double r20 = m[8], r21 = m[9], r22 = m[10], tz = m[11];
  constexpr double kSpan = static_cast<double>(1ULL << 21);
  const StoredSegment* segments = log.segments.data();
  LocalCacheEntry* cache = local_cache_.data();

  std::uint64_t prev_key = PackedVoxelKey::kEmpty;
  std::uint32_t prev_voxel = kNone;
  std::uint16_t prev_seg = 0;
  std::uint32_t prev_contrib = kNone;
  for (const StoredPoint& sp : log.points) {
    const double x = sp.x, y = sp.y, z = sp.z;
    const double vx = r00 * x + r01 * y + r02 * z + tx;
    const double vy = r10 * x + r11 * y + r12 * z + ty;
    const double vz = r20 * x + r21 * y + r22 * z + tz;
    if constexpr (kCheckRange) {
      if (!(vx >= 0.0 && vx < kSpan && vy >= 0.0 && vy < kSpan && vz >= 0.0 && vz < kSpan)) {
        ++*dropped;
        continue;
      }
    }
    const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::int64_t>(vx)) << 42) |
                              (static_cast<std::uint64_t>(static_cast<std::int64_t>(vy)) << 21) |
                              static_cast<std::uint64_t>(static_cast<std::int64_t>(vz));
    const std::uint16_t seg = sp.segment;
    const std::uint32_t w = segments[seg].weight;
    std::uint32_t voxel;
    if (key == prev_key) {
      if (seg == prev_seg) {
        local_contribs_[prev_contrib].weight += w;
        continue;
      }
      voxel = prev_voxel;
    } else {
      LocalCacheEntry& ce = cache[localCacheSlot(key)];
      if (ce.key == key) {
        voxel = ce.index;
      } else {
        auto [slot, inserted] = local_index_.findOrInsert(key);
        if (inserted) {
          *slot = static_cast<std::uint32_t>(local_voxels_.size());
          local_voxels_.push_back(
              LocalVoxel{key, static_cast<std::uint32_t>(local_contribs_.size()), 1});
          local_contribs_.push_back(LocalContribution{seg, w, kNone});
          ce = LocalCacheEntry{key, *slot};
          prev_key = key;
          prev_voxel = *slot;
          prev_seg = seg;
          prev_contrib = static_cast<std::uint32_t>(local_contribs_.size() - 1);
          continue;
        }
        voxel = *slot;
        ce = LocalCacheEntry{key, voxel};
      }
    }
    // The voxel's contributions, one per segment (usually one or two).
    LocalVoxel& lv = local_voxels_[voxel];
    std::uint32_t c = lv.first;
    std::uint32_t last = kNone;
    while (c != kNone && local_contribs_[c].segment != seg) {
      last = c;
      c = local_contribs_[c].next;
    }
    if (c == kNone) {
      c = static_cast<std::uint32_t>(local_contribs_.size());
      local_contribs_.push_back(LocalContribution{seg, 0, kNone});
      local_contribs_[last].next = c;
      ++lv.count;
    }
    local_contribs_[c].weight += w;
    prev_key = key;
    prev_voxel = voxel;
    prev_seg = seg;
    prev_contrib = c;
  }
}

void SemanticVoxelMap::aggregate(const KeyframeLog& log, std::size_t* out_of_range) const {
  local_voxels_.clear();
  local_contribs_.clear();
  local_index_.clearKeepCapacity();
  local_cache_.assign(kLocalCacheSize, LocalCacheEntry{PackedVoxelKey::kEmpty, kNone});

  const Mat3 R = log.T_world_sensor.linear() * (quantum_ * inv_voxel_size_);
  const Vec3 t = log.T_world_sensor.translation() * inv_voxel_size_ -
                 Vec3::Constant(static_cast<double>(PackedVoxelKey::kMin));
  const double m[12] = {R(0, 0), R(0, 1), R(0, 2), t.x(),   R(1, 0), R(1, 1),
                        R(1, 2), t.y(),   R(2, 0), R(2, 1), R(2, 2), t.z()};
  // Stored coordinates are within +-32767 quanta, so the whole keyframe fits the key range when
  // its bounding box does; the per-point range test is needed only near the edge of the range.
  constexpr double kSpan = static_cast<double>(1ULL << 21);
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    const double extent = 32767.0 * (std::abs(R(a, 0)) + std::abs(R(a, 1)) + std::abs(R(a, 2)));
    inside = inside && t(a) - extent >= 1.0 && t(a) + extent < kSpan - 1.0;
  }
  std::size_t dropped = 0;
  if (inside) {
    aggregatePoints<false>(log, m, &dropped);
  } else {
    aggregatePoints<true>(log, m, &dropped);
  }
  if (out_of_range != nullptr) *out_of_range = dropped;
}

// ---------------------------------------------------------------------------------------------
// Per-voxel label slots: inline = the (up to) kInlineLabels lowest class ids, ascending; the rest
// in overflow_, ascending. The layout is a function of the weights alone.

bool SemanticVoxelMap::wouldOverflow(std::uint64_t packed, const VoxelData& d, ClassId c,
                                     std::uint32_t w) const {
  const auto cls = static_cast<std::uint16_t>(c);
  for (int k = 0; k < kInlineLabels; ++k) {
    if (d.cls[k] == cls) return d.w[k] > std::numeric_limits<std::uint32_t>::max() - w;
  }
  if (d.flags & VoxelData::kOverflow) {
    for (const ClassWeight& cw : overflow_.at(packed)) {
      if (cw.class_id == c) return cw.weight > std::numeric_limits<std::uint32_t>::max() - w;
    }
  }
  return false;
}

void SemanticVoxelMap::addToVoxel(std::uint64_t packed, VoxelData& d, ClassId c, std::uint32_t w) {
  const auto cls = static_cast<std::uint16_t>(c);
  int k = 0;
  for (; k < kInlineLabels && d.cls[k] != kNoSlotClass && d.cls[k] < cls; ++k) {
  }
  if (k < kInlineLabels && d.cls[k] == cls) {
    d.w[k] += w;
    return;
  }
  if (k < kInlineLabels) {
    // New class goes inline at k; the largest inline class moves to the overflow front if full.
    if (d.cls[kInlineLabels - 1] != kNoSlotClass) {
      auto& ov = overflow_[packed];
      const ClassWeight moved{static_cast<ClassId>(d.cls[kInlineLabels - 1]),
                              d.w[kInlineLabels - 1]};
      ov.push_back(moved);  // then rotate to the front: keeps the overflow ascending
      std::rotate(ov.begin(), ov.end() - 1, ov.end());
      d.flags |= VoxelData::kOverflow;
    }
    for (int j = kInlineLabels - 1; j > k; --j) {
      d.cls[j] = d.cls[j - 1];
      d.w[j] = d.w[j - 1];
    }
    d.cls[k] = cls;
    d.w[k] = w;
    return;
  }
  auto& ov = overflow_[packed];
  d.flags |= VoxelData::kOverflow;
  auto it = std::lower_bound(ov.begin(), ov.end(), c,
                             [](const ClassWeight& a, ClassId b) { return a.class_id < b; });
  if (it != ov.end() && it->class_id == c) {
    it->weight += w;
  } else {
    ov.insert(it, ClassWeight{c, w});
  }
}

void SemanticVoxelMap::subtractFromVoxel(std::uint64_t packed, VoxelData& d, ClassId c,
                                         std::uint32_t w) {
  const auto cls = static_cast<std::uint16_t>(c);
  for (int k = 0; k < kInlineLabels; ++k) {
    if (d.cls[k] != cls) continue;
    if (d.w[k] < w) throw std::logic_error("voxel map: de-integration below zero (corrupt log)");
    d.w[k] -= w;
    if (d.w[k] != 0) return;
    for (int j = k; j + 1 < kInlineLabels; ++j) {
      d.cls[j] = d.cls[j + 1];
      d.w[j] = d.w[j + 1];
    }
    d.cls[kInlineLabels - 1] = kNoSlotClass;
    d.w[kInlineLabels - 1] = 0;
    if (d.flags & VoxelData::kOverflow) {
      auto it = overflow_.find(packed);
      auto& ov = it->second;
      d.cls[kInlineLabels - 1] = static_cast<std::uint16_t>(ov.front().class_id);
      d.w[kInlineLabels - 1] = ov.front().weight;
      ov.erase(ov.begin());
      if (ov.empty()) {
        overflow_.erase(it);
        d.flags &= static_cast<std::uint16_t>(~VoxelData::kOverflow);
      }
    }
    return;
  }
  if (d.flags & VoxelData::kOverflow) {
    auto it = overflow_.find(packed);
    auto& ov = it->second;
    auto cw = std::lower_bound(ov.begin(), ov.end(), c,
                               [](const ClassWeight& a, ClassId b) { return a.class_id < b; });
    if (cw != ov.end() && cw->class_id == c) {
      if (cw->weight < w) throw std::logic_error("voxel map: de-integration below zero");
      cw->weight -= w;
      if (cw->weight == 0) ov.erase(cw);
      if (ov.empty()) {
        overflow_.erase(it);
        d.flags &= static_cast<std::uint16_t>(~VoxelData::kOverflow);
      }
      return;
    }
  }
  throw std::logic_error("voxel map: de-integrating a class the voxel does not hold");
}

void SemanticVoxelMap::gatherWeights(std::uint64_t packed, const VoxelData& d,
                                     std::vector<ClassWeight>& out) const {
  out.clear();
  for (int k = 0; k < kInlineLabels && d.cls[k] != kNoSlotClass; ++k) {
    out.push_back(ClassWeight{static_cast<ClassId>(d.cls[k]), d.w[k]});
  }
  if (d.flags & VoxelData::kOverflow) {
    const auto& ov = overflow_.at(packed);
    out.insert(out.end(), ov.begin(), ov.end());
  }
}

void SemanticVoxelMap::markDirty(std::uint64_t packed, VoxelData& d) {
  if (d.flags & VoxelData::kDirty) return;
  d.flags |= VoxelData::kDirty;
  dirty_.keys_.push_back(PackedVoxelKey::unpack(packed));
}

void SemanticVoxelMap::markRemoved(std::uint64_t packed, const VoxelData& d) {
  if (!(d.flags & VoxelData::kDirty)) dirty_.keys_.push_back(PackedVoxelKey::unpack(packed));
  dirty_.removed_.insert(packed);
}

// ---------------------------------------------------------------------------------------------
// Applying one keyframe's aggregate

void SemanticVoxelMap::orderForApply() const {
  const std::size_t n = local_voxels_.size();
  apply_order_.resize(n);
  // A table much larger than the caches is visited in bucket order: the frame's few thousand
  // voxels then sweep the table monotonically (page walks and DRAM rows shared) instead of
  // jumping around it. Results do not depend on the order, only the order of dirty keys does.
  constexpr std::size_t kSortAboveBytes = std::size_t{32} << 20;
  if (voxels_.memoryBytes() < kSortAboveBytes || n < 2) {
    for (std::size_t i = 0; i < n; ++i) apply_order_[i] = static_cast<std::uint32_t>(i);
    return;
  }
  // LSD radix sort of (bucket << 32 | index) on the bucket bits, 11 bits a pass.
  sort_scratch_.resize(2 * n);
  std::uint64_t* a = sort_scratch_.data();
  std::uint64_t* b = a + n;
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = (static_cast<std::uint64_t>(voxels_.bucketOf(local_voxels_[i].key)) << 32) | i;
  }
  int bucket_bits = 1;
  while (bucket_bits < 32 && (std::size_t{1} << bucket_bits) < voxels_.capacity()) ++bucket_bits;
  constexpr int kRadixBits = 11;
  constexpr std::size_t kRadix = std::size_t{1} << kRadixBits;
  std::array<std::uint32_t, kRadix> count{};
  for (int shift = 32; shift < 32 + bucket_bits; shift += kRadixBits) {
    count.fill(0);
    for (std::size_t i = 0; i < n; ++i) ++count[(a[i] >> shift) & (kRadix - 1)];
    std::uint32_t sum = 0;
    for (auto& c : count) {
      const std::uint32_t here = c;
      c = sum;
      sum += here;
    }
    for (std::size_t i = 0; i < n; ++i) b[count[(a[i] >> shift) & (kRadix - 1)]++] = a[i];
    std::swap(a, b);
  }
  for (std::size_t i = 0; i < n; ++i) apply_order_[i] = static_cast<std::uint32_t>(a[i]);
}

bool SemanticVoxelMap::applyAggregate(const KeyframeLog& log, int sign, std::size_t count) {
  constexpr std::size_t kPrefetch = 16;
  const std::uint32_t* order = apply_order_.data();
  for (std::size_t k = 0; k < count; ++k) {
    if (k + kPrefetch < count) voxels_.prefetch(local_voxels_[order[k + kPrefetch]].key);
    const LocalVoxel& lv = local_voxels_[order[k]];
    if (sign > 0) {
      auto [d, inserted] = voxels_.findOrInsert(lv.key);
      if (inserted) {
        if (!dirty_.removed_.empty() && dirty_.removed_.erase(lv.key) != 0) {
          d->flags |= VoxelData::kDirty;  // already listed in dirty_.keys_
        } else {
          markDirty(lv.key, *d);
        }
      } else {
        markDirty(lv.key, *d);
      }
      for (std::uint32_t c = lv.first; c != kNone; c = local_contribs_[c].next) {
        const StoredSegment& seg = log.segments[local_contribs_[c].segment];
        if (wouldOverflow(lv.key, *d, seg.class_id, local_contribs_[c].weight)) {
          // Undo this voxel's contributions so far, then every earlier voxel.
          for (std::uint32_t u = lv.first; u != c; u = local_contribs_[u].next) {
            subtractFromVoxel(lv.key, *d, log.segments[local_contribs_[u].segment].class_id,
                              local_contribs_[u].weight);
          }
          if (d->keyframes == 0) {
            markRemoved(lv.key, *d);
            voxels_.erase(lv.key);
          }
          applyAggregate(log, -1, k);
          return false;
        }
        addToVoxel(lv.key, *d, seg.class_id, local_contribs_[c].weight);
      }
      ++d->keyframes;
    } else {
      VoxelData* d = voxels_.find(lv.key);
      if (d == nullptr) throw std::logic_error("voxel map: de-integrating an absent voxel");
      markDirty(lv.key, *d);
      for (std::uint32_t c = lv.first; c != kNone; c = local_contribs_[c].next) {
        subtractFromVoxel(lv.key, *d, log.segments[local_contribs_[c].segment].class_id,
                          local_contribs_[c].weight);
      }
      if (--d->keyframes == 0) {
        if (d->cls[0] != kNoSlotClass)
          throw std::logic_error("voxel map: weights left at 0 keyframes");
        markRemoved(lv.key, *d);
        voxels_.erase(lv.key);
      }
    }
  }
  return true;
}

std::uint32_t SemanticVoxelMap::findLocal(std::uint64_t packed) const {
  LocalCacheEntry& ce = local_cache_[localCacheSlot(packed)];
  if (ce.key != packed) {
    const std::uint32_t* j = local_index_.find(packed);
    ce = LocalCacheEntry{packed, j == nullptr ? kNone : *j};
  }
  return ce.index;
}

void SemanticVoxelMap::applySplitEvidence(const KeyframeLog& log, int sign) {
  if (!config_.record_instance_evidence) return;
  // Dominant segment per local voxel (kNone unless it is a thing segment).
  std::vector<std::uint32_t>& dominant = local_dominant_;
  dominant.assign(local_voxels_.size(), kNone);
  bool any_thing = false;
  for (std::size_t i = 0; i < local_voxels_.size(); ++i) {
    std::uint32_t best = kNone, best_w = 0;
    for (std::uint32_t c = local_voxels_[i].first; c != kNone; c = local_contribs_[c].next) {
      const LocalContribution& lc = local_contribs_[c];
      if (lc.weight > best_w || (lc.weight == best_w && lc.segment < best)) {
        best_w = lc.weight;
        best = lc.segment;
      }
    }
    if (best != kNone && log.segments[best].is_thing) {
      dominant[i] = best;
      any_thing = true;
    }
  }
  if (!any_thing) return;
  // The cache now serves neighbour lookups; start it empty so it holds hits and misses alike.
  local_cache_.assign(kLocalCacheSize, LocalCacheEntry{PackedVoxelKey::kEmpty, kNone});
  for (std::size_t i = 0; i < local_voxels_.size(); ++i) {
    if (dominant[i] == kNone) continue;
    const StoredSegment& si = log.segments[dominant[i]];
    const VoxelKey k = PackedVoxelKey::unpack(local_voxels_[i].key);
    for (const auto& o : kForwardOffsets) {
      const VoxelKey nk{k.x + o[0], k.y + o[1], k.z + o[2]};
      if (!PackedVoxelKey::representable(nk)) continue;
      const std::uint64_t np = PackedVoxelKey::pack(nk);
      const std::uint32_t jj = findLocal(np);
      if (jj == kNone || dominant[jj] == kNone || dominant[jj] == dominant[i]) continue;
      const StoredSegment& sj = log.segments[dominant[jj]];
      if (sj.class_id != si.class_id || sj.id == si.id) continue;
      const EdgeKey e{local_voxels_[i].key, np};  // key(i) < np: forward offsets
      if (sign > 0) {
        ++split_edges_[e];
      } else {
        auto it = split_edges_.find(e);
        if (it == split_edges_.end()) throw std::logic_error("voxel map: missing split edge");
        if (--it->second == 0) split_edges_.erase(it);
      }
    }
  }
}

void SemanticVoxelMap::integrateLog(KeyframeLog& log) {
  std::size_t dropped = 0;
  aggregate(log, &dropped);
  orderForApply();
  if (!applyAggregate(log, +1, local_voxels_.size())) {
    throw std::overflow_error("voxel map: a voxel's class weight would overflow 32 bits");
  }
  applySplitEvidence(log, +1);
  log.voxels.resize(local_voxels_.size());
  VoxelKey lo{PackedVoxelKey::kMax, PackedVoxelKey::kMax, PackedVoxelKey::kMax};
  VoxelKey hi{PackedVoxelKey::kMin, PackedVoxelKey::kMin, PackedVoxelKey::kMin};
  for (std::size_t i = 0; i < local_voxels_.size(); ++i) {
    log.voxels[i] = local_voxels_[i].key;
    const VoxelKey k = PackedVoxelKey::unpack(local_voxels_[i].key);
    lo = VoxelKey{std::min(lo.x, k.x), std::min(lo.y, k.y), std::min(lo.z, k.z)};
    hi = VoxelKey{std::max(hi.x, k.x), std::max(hi.y, k.y), std::max(hi.z, k.z)};
  }
  log.voxels.shrink_to_fit();
  log.voxels_sorted = false;
  log.voxel_min = lo;
  log.voxel_max = hi;
  last_stats_.points_out_of_range += dropped;
  last_stats_.voxels_touched = local_voxels_.size();
}

void SemanticVoxelMap::deintegrateLog(KeyframeLog& log) {
  aggregate(log, nullptr);
  orderForApply();
  applyAggregate(log, -1, local_voxels_.size());
  applySplitEvidence(log, -1);
}

// ---------------------------------------------------------------------------------------------
// Public operations

void SemanticVoxelMap::integrate(KeyframeId id, const Isometry3& T_world_sensor,
                                 const LabeledCloud& cloud) {
  if (contains(id))
    throw std::invalid_argument("voxel map: " + kfName(id) + " is already integrated");
  requireValidPose(T_world_sensor, "voxel map: " + kfName(id) + " T_world_sensor");
  IntegrationStats stats;
  stats.points_in = cloud.points.size();
  KeyframeLog log = makeLog(T_world_sensor, cloud, stats);
  last_stats_ = stats;
  integrateLog(log);
  keyframes_.emplace(id, std::move(log));
}

void SemanticVoxelMap::deintegrate(KeyframeId id) {
  auto it = keyframes_.find(id);
  if (it == keyframes_.end()) {
    throw std::invalid_argument("voxel map: cannot de-integrate unknown " + kfName(id));
  }
  deintegrateLog(it->second);
  keyframes_.erase(it);
}

void SemanticVoxelMap::applyPoseUpdates(const std::map<KeyframeId, Isometry3>& T_world_sensor_new) {
  for (const auto& [id, T] : T_world_sensor_new) {
    if (!contains(id)) throw std::invalid_argument("pose update: unknown " + kfName(id));
    requireValidPose(T, "pose update: " + kfName(id) + " T_world_sensor");
  }
  std::vector<std::pair<KeyframeLog*, Isometry3>> moved;  // (log, old pose)
  for (const auto& [id, T] : T_world_sensor_new) {
    KeyframeLog& log = keyframes_.at(id);
    const Isometry3 old = log.T_world_sensor;
    deintegrateLog(log);
    log.T_world_sensor = T;
    try {
      integrateLog(log);
    } catch (const std::overflow_error&) {
      // Put everything back: each restore reproduces a state the map held before.
      log.T_world_sensor = old;
      integrateLog(log);
      for (auto m = moved.rbegin(); m != moved.rend(); ++m) {
        deintegrateLog(*m->first);
        m->first->T_world_sensor = m->second;
        integrateLog(*m->first);
      }
      throw;
    }
    moved.emplace_back(&log, old);
  }
}

std::optional<Isometry3> SemanticVoxelMap::pose(KeyframeId id) const {
  auto it = keyframes_.find(id);
  if (it == keyframes_.end()) return std::nullopt;
  return it->second.T_world_sensor;
}

std::vector<KeyframeId> SemanticVoxelMap::keyframes() const {
  std::vector<KeyframeId> ids;
  ids.reserve(keyframes_.size());
  for (const auto& [id, log] : keyframes_) ids.push_back(id);
  return ids;
}

std::size_t SemanticVoxelMap::storedPoints(KeyframeId id) const {
  auto it = keyframes_.find(id);
  return it == keyframes_.end() ? 0 : it->second.points.size();
}

VoxelLabel SemanticVoxelMap::labelOf(std::uint64_t packed, const VoxelData& d) const {
  VoxelLabel out;
  out.observations = d.keyframes;
  std::array<ClassWeight, kInlineLabels> inline_w{};
  std::span<const ClassWeight> weights;
  if (d.flags & VoxelData::kOverflow) {
    gatherWeights(packed, d, scratch_weights_);
    weights = scratch_weights_;
  } else {
    int n = 0;
    for (; n < kInlineLabels && d.cls[n] != kNoSlotClass; ++n) {
      inline_w[static_cast<std::size_t>(n)] = ClassWeight{static_cast<ClassId>(d.cls[n]), d.w[n]};
    }
    weights = std::span<const ClassWeight>(inline_w.data(), static_cast<std::size_t>(n));
  }
  std::uint64_t total = 0;
  for (const ClassWeight& cw : weights) total += cw.weight;
  out.weight = static_cast<double>(total) / LabelFusion::kWeightUnit;
  const auto post = fusion_.posterior(weights);
  out.class_id = post.class_id;
  out.probability = post.probability;
  return out;
}

std::optional<VoxelLabel> SemanticVoxelMap::label(const VoxelKey& key) const {
  if (!PackedVoxelKey::representable(key)) return std::nullopt;
  const std::uint64_t packed = PackedVoxelKey::pack(key);
  const VoxelData* d = voxels_.find(packed);
  if (d == nullptr) return std::nullopt;
  return labelOf(packed, *d);
}

std::vector<ClassWeight> SemanticVoxelMap::classWeights(const VoxelKey& key) const {
  std::vector<ClassWeight> out;
  if (!PackedVoxelKey::representable(key)) return out;
  const std::uint64_t packed = PackedVoxelKey::pack(key);
  if (const VoxelData* d = voxels_.find(packed)) gatherWeights(packed, *d, out);
  return out;
}

std::uint32_t SemanticVoxelMap::splitEvidence(const VoxelKey& a, const VoxelKey& b) const {
  if (!PackedVoxelKey::representable(a) || !PackedVoxelKey::representable(b)) return 0;
  std::uint64_t pa = PackedVoxelKey::pack(a), pb = PackedVoxelKey::pack(b);
  if (pb < pa) std::swap(pa, pb);
  auto it = split_edges_.find(EdgeKey{pa, pb});
  return it == split_edges_.end() ? 0 : it->second;
}

std::vector<KeyframeId> SemanticVoxelMap::keyframesObserving(
    std::span<const VoxelKey> voxels) const {
  std::vector<KeyframeId> out;
  if (voxels.empty()) return out;
  VoxelKey lo = voxels.front(), hi = voxels.front();
  for (const VoxelKey& k : voxels) {
    lo = VoxelKey{std::min(lo.x, k.x), std::min(lo.y, k.y), std::min(lo.z, k.z)};
    hi = VoxelKey{std::max(hi.x, k.x), std::max(hi.y, k.y), std::max(hi.z, k.z)};
  }
  for (const auto& [id, log] : keyframes_) {
    if (log.voxels.empty() || log.voxel_max.x < lo.x || log.voxel_min.x > hi.x ||
        log.voxel_max.y < lo.y || log.voxel_min.y > hi.y || log.voxel_max.z < lo.z ||
        log.voxel_min.z > hi.z) {
      continue;
    }
    if (!log.voxels_sorted) {
      std::sort(log.voxels.begin(), log.voxels.end());
      log.voxels_sorted = true;
    }
    // Both sorted: advance through the keyframe's footprint with a moving lower bound.
    auto pos = log.voxels.begin();
    for (const VoxelKey& k : voxels) {
      if (!PackedVoxelKey::representable(k)) continue;
      const std::uint64_t p = PackedVoxelKey::pack(k);
      pos = std::lower_bound(pos, log.voxels.end(), p);
      if (pos == log.voxels.end()) break;
      if (*pos == p) {
        out.push_back(id);
        break;
      }
    }
  }
  return out;
}

void SemanticVoxelMap::clearDirty() {
  for (const VoxelKey& k : dirty_.keys_) {
    if (VoxelData* d = voxels_.find(PackedVoxelKey::pack(k))) {
      d->flags &= static_cast<std::uint16_t>(~VoxelData::kDirty);
    }
  }
  dirty_.keys_.clear();
  dirty_.removed_.clear();
}

void SemanticVoxelMap::markAllDirty() {
  voxels_.forEach([&](std::uint64_t packed, VoxelData& d) { markDirty(packed, d); });
}

std::size_t SemanticVoxelMap::voxelMemoryBytes() const {
  std::size_t bytes = voxels_.memoryBytes();
  // unordered_map node: key + vector + next pointer + cached hash, plus one bucket pointer.
  for (const auto& [k, v] : overflow_) {
    bytes +=
        sizeof(std::uint64_t) + sizeof(v) + 2 * sizeof(void*) + v.capacity() * sizeof(ClassWeight);
  }
  bytes += overflow_.bucket_count() * sizeof(void*);
  return bytes;
}

std::size_t SemanticVoxelMap::keyframeMemoryBytes() const {
  std::size_t bytes = 0;
  for (const auto& [id, log] : keyframes_) {
    bytes += sizeof(KeyframeLog) + 4 * sizeof(void*);  // map node
    bytes += log.points.capacity() * sizeof(StoredPoint);
    bytes += log.segments.capacity() * sizeof(StoredSegment);
    bytes += log.voxels.capacity() * sizeof(std::uint64_t);
  }
  return bytes;
}

std::size_t SemanticVoxelMap::memoryBytes() const {
  std::size_t bytes = sizeof(*this) + voxelMemoryBytes() + keyframeMemoryBytes();
  bytes += split_edges_.size() * (sizeof(EdgeKey) + sizeof(std::uint32_t) + 2 * sizeof(void*));
  bytes += split_edges_.bucket_count() * sizeof(void*);
  bytes += dirty_.keys_.capacity() * sizeof(VoxelKey);
  bytes += dirty_.removed_.size() * (sizeof(std::uint64_t) + 2 * sizeof(void*));
  bytes += local_index_.memoryBytes() + local_voxels_.capacity() * sizeof(LocalVoxel) +
           local_contribs_.capacity() * sizeof(LocalContribution);
  return bytes;
}

}  // namespace g2n
