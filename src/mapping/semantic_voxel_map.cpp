#include "g2n/mapping/semantic_voxel_map.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "g2n/mapping/point_log.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

namespace g2n {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Sensor-frame quantisation in single precision: q = round half away from zero of x / quantum.
// False (q unset) for a non-finite point or one beyond the int16 range (|q| <= 32767 after
// rounding <=> |x / quantum| < 32767.5). The SSE2 pass in quantiseAndAggregateFast computes the
// same operations lane by lane, so both give identical quanta.
inline bool quantiseAxis(float x, float inv_q, std::int32_t& q) {
  const float s = x * inv_q;
  if (!(std::abs(s) < 32767.5f)) return false;
  q = static_cast<std::int32_t>(s + std::copysign(0.5f, s));
  return true;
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

// A voxel's overflow classes (it has the kOverflow flag), as std::map::at would find them.
template <typename Map>
auto& overflowOf(Map& overflow, std::uint64_t packed) {
  auto* list = overflow.find(packed);
  if (list == nullptr) throw std::logic_error("voxel map: overflow flag without overflow classes");
  return *list;
}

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
      return map_->isDirty(*d);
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
  static std::atomic<std::uint64_t> next_instance{1};
  instance_id_ = next_instance.fetch_add(1, std::memory_order_relaxed);
  if (labels.numClasses() >= kNoSlotClass) {
    throw std::invalid_argument("voxel map: label space has " +
                                std::to_string(labels.numClasses()) +
                                " classes; at most 65534 are supported");
  }
  dirty_.map_ = this;
  // A keyframe that fills a pool chunk should not pay for mapping in the next 8 MiB at once.
  voxels_.setLazyChunks(true);
}

namespace {
// Reserves `n` elements and maps their pages now (new capacity is untouched memory).
template <typename Vec>
void reserveMapped(Vec& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  prefaultForWrite(v.data(), v.capacity() * sizeof(typename Vec::value_type));
}
}  // namespace

void SemanticVoxelMap::reserveFrame(std::size_t points) {
  // A frame's distinct voxels: at most one per point, in practice under a quarter (5 cm voxels
  // at indoor range hold tens of pixels); beyond that integrate() grows them as before.
  const std::size_t voxels = points / 4 + 1;
  reserveMapped(point_keys_, points);
  reserveMapped(point_segments_, points);
  reserveMapped(frame_points_, points);
  reserveMapped(frame_coords_, points * point_log::kMaxBytesPerPoint);
  // A frame's voxels lie on surfaces: a block holds ~8-16 of them.
  local_block_index_.reserve(voxels / 4 + 1);
  reserveMapped(local_blocks_, voxels / 4 + 1);
  reserveMapped(local_voxels_, voxels);
  reserveMapped(local_contribs_, voxels + voxels / 2);
  reserveMapped(local_dominant_, voxels);
  reserveMapped(dirty_.keys_, voxels);
}

// ---------------------------------------------------------------------------------------------
// Keyframe logs

SemanticVoxelMap::QuantaToVoxels SemanticVoxelMap::quantaToVoxels(
    const Isometry3& T_world_sensor) const {
  const Mat3 R = T_world_sensor.linear() * (quantum_ * inv_voxel_size_);
  const Vec3 t = T_world_sensor.translation() * inv_voxel_size_ -
                 Vec3::Constant(static_cast<double>(PackedVoxelKey::kMin));
  QuantaToVoxels qv{};
  qv.inside = true;
  constexpr double kSpan = static_cast<double>(1ULL << 21);
  for (int a = 0; a < 3; ++a) {
    // Stored coordinates are within +-32767 quanta: the rotated part stays within +-extent.
    const double extent = 32767.0 * (std::abs(R(a, 0)) + std::abs(R(a, 1)) + std::abs(R(a, 2)));
    const double bias = std::ceil(extent) + 1.0;
    const double t_int = std::floor(t(a));
    for (int j = 0; j < 3; ++j) qv.r[3 * a + j] = static_cast<float>(R(a, j));
    qv.c[a] = static_cast<float>(t(a) - t_int + bias);
    qv.base[a] = static_cast<std::int64_t>(t_int - bias);
    // The whole keyframe fits the key range when its bounding box does (margin of one voxel for
    // rounding); the per-point range test is needed only near the edge of the range.
    qv.inside = qv.inside && t(a) - extent >= 1.0 && t(a) + extent < kSpan - 1.0;
  }
  return qv;
}

void SemanticVoxelMap::resetAggregate() const {
  local_voxels_.clear();
  local_contribs_.clear();
  local_block_index_.clearKeepCapacity();
  local_blocks_.clear();
  last_block_key_ = PackedVoxelKey::kEmpty;
  for (RunCacheEntry& e : run_cache_) e.key = PackedVoxelKey::kEmpty;
}

std::uint32_t& SemanticVoxelMap::localSlot(std::uint64_t packed) const {
  using Table = VoxelBlockTable<VoxelData>;
  const std::uint64_t block_key = Table::blockOf(packed);
  if (block_key != last_block_key_) {
    auto [b, inserted] = local_block_index_.findOrInsert(block_key);
    if (inserted) {
      *b = static_cast<std::uint32_t>(local_blocks_.size());
      local_blocks_.emplace_back();
      std::fill_n(local_blocks_.back().voxel, Table::kVoxelsPerBlock, kNone);
      local_blocks_.back().key = block_key;
      local_blocks_.back().mask = 0;
    }
    last_block_key_ = block_key;
    last_block_ = *b;
  }
  return local_blocks_[last_block_].voxel[Table::localOf(packed)];
}

// Starts a new run of points (voxel, segment) in the frame's aggregate, flushing the previous
// run's weight. Consecutive points (raster or scan order) mostly repeat the previous voxel and
// segment; the callers add those to cur.pending without coming here.
void SemanticVoxelMap::addToAggregate(AggregateCursor& cur, std::uint64_t key, std::uint16_t seg,
                                      std::uint32_t w) const {
  if (cur.contrib != kNone) local_contribs_[cur.contrib].weight += cur.pending;
  // A run of the rows above in the same voxel and segment: its contribution from the cache.
  RunCacheEntry& hit = run_cache_[runCacheIndex(key, seg)];
  if (hit.key == key && hit.segment == seg) {
    cur = AggregateCursor{key, hit.voxel, seg, hit.contrib, w};
    return;
  }
  std::uint32_t voxel;
  if (key == cur.key) {
    voxel = cur.voxel;
  } else {
    std::uint32_t& slot = localSlot(key);
    if (slot == kNone) {
      // localSlot() left last_block_ at the key's block.
      local_blocks_[last_block_].mask |= std::uint64_t{1}
                                         << VoxelBlockTable<VoxelData>::localOf(key);
      slot = static_cast<std::uint32_t>(local_voxels_.size());
      local_voxels_.push_back(
          LocalVoxel{key, static_cast<std::uint32_t>(local_contribs_.size()), 1});
      local_contribs_.push_back(LocalContribution{seg, 0, kNone});
      cur = AggregateCursor{key, slot, seg, static_cast<std::uint32_t>(local_contribs_.size() - 1),
                            w};
      hit = RunCacheEntry{key, slot, cur.contrib, seg};
      return;
    }
    voxel = slot;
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
  cur = AggregateCursor{key, voxel, seg, c, w};
  hit = RunCacheEntry{key, voxel, c, seg};
}

void SemanticVoxelMap::finishAggregate(const AggregateCursor& cur) const {
  if (cur.contrib != kNone) local_contribs_[cur.contrib].weight += cur.pending;
}

namespace {

// The packed key of a stored point (quanta) under qv (see QuantaToVoxels); false when it falls
// outside the key range (tested only when kCheckRange). Integration and de-integration compute
// every key through this formula (or its lane-by-lane SSE2 copy), so they agree exactly.
template <bool kCheckRange>
inline bool storedPointKey(const float* r, const float* c, const std::int64_t* base,
                           std::int32_t qx, std::int32_t qy, std::int32_t qz, std::uint64_t& key) {
  const float fx = static_cast<float>(qx), fy = static_cast<float>(qy), fz = static_cast<float>(qz);
  std::int64_t k[3];
  for (std::size_t a = 0; a < 3; ++a) {
    float v = r[3 * a] * fx;
    v = v + r[3 * a + 1] * fy;
    v = v + r[3 * a + 2] * fz;
    v = v + c[a];
    k[a] = static_cast<std::int64_t>(static_cast<std::int32_t>(v)) + base[a];
  }
  if constexpr (kCheckRange) {
    constexpr std::int64_t kSpan = std::int64_t{1} << 21;
    if (k[0] < 0 || k[0] >= kSpan || k[1] < 0 || k[1] >= kSpan || k[2] < 0 || k[2] >= kSpan) {
      return false;
    }
  }
  key = (static_cast<std::uint64_t>(k[0]) << 42) | (static_cast<std::uint64_t>(k[1]) << 21) |
        static_cast<std::uint64_t>(k[2]);
  return true;
}

// What identifies a stored segment: the point's segment id, class and score (bit pattern).
struct SegmentTag {
  SegmentId segment;
  ClassId class_id;
  std::uint32_t score_bits;
  friend bool operator==(const SegmentTag&, const SegmentTag&) = default;
  // clang-tidy 14 takes the 0 it synthesises for a defaulted <=> for a null pointer.
  // NOLINTNEXTLINE(modernize-use-nullptr)
  friend auto operator<=>(const SegmentTag&, const SegmentTag&) = default;
};

}  // namespace

template <bool kCheckRange>
void SemanticVoxelMap::quantiseAndAggregate(const LabeledCloud& cloud, const QuantaToVoxels& qv,
                                            KeyframeLog& log, IntegrationStats& stats,
                                            std::size_t* dropped) const {
  const std::size_t n = cloud.points.size();
  StoredPoint* out = frame_points_.data();
  std::size_t kept = 0;
  // Segment lookup: the previous point's segment, then a small direct-mapped cache by segment
  // id, then an ordered map (exact: keyed by id, class and score).
  std::map<SegmentTag, std::uint16_t> seg_index;
  struct SegCacheEntry {
    SegmentTag tag;
    std::uint16_t index;
    bool used;
  };
  std::array<SegCacheEntry, 64> seg_cache{};
  SegmentTag last_tag{kVoidSegment, kNoClass, 0};
  bool have_last = false;
  std::uint16_t last_seg = 0;
  std::uint32_t last_weight = 0;
  AggregateCursor cur;
  const float inv_q = static_cast<float>(1.0 / quantum_);
  const auto num_classes = static_cast<std::uint32_t>(labels_->numClasses());
  for (std::size_t i = 0; i < n; ++i) {
    const LabeledPoint& lp = cloud.points[i];
    const float x = lp.p_S.x(), y = lp.p_S.y(), z = lp.p_S.z();
    // x - x == 0 is false exactly for NaN and +-inf; NaN scores fail both comparisons.
    const bool valid = static_cast<std::uint32_t>(lp.class_id) < num_classes && (x - x) == 0.0f &&
                       (y - y) == 0.0f && (z - z) == 0.0f && lp.score >= 0.0f && lp.score <= 1.0f;
    if (!valid) [[unlikely]] {
      throwInvalidPoint(*labels_, lp, i);
    }
    std::int32_t qx = 0, qy = 0, qz = 0;
    if (!(quantiseAxis(x, inv_q, qx) && quantiseAxis(y, inv_q, qy) && quantiseAxis(z, inv_q, qz)))
        [[unlikely]] {
      ++stats.points_out_of_range;
      continue;
    }
    std::uint32_t score_bits;
    std::memcpy(&score_bits, &lp.score, sizeof score_bits);
    if (!have_last || lp.segment != last_tag.segment || lp.class_id != last_tag.class_id ||
        score_bits != last_tag.score_bits) [[unlikely]] {
      const SegmentTag tag{lp.segment, lp.class_id, score_bits};
      SegCacheEntry& ce = seg_cache[lp.segment & 63];
      if (ce.used && ce.tag == tag) {
        last_seg = ce.index;
      } else {
        auto [it, inserted] =
            seg_index.emplace(tag, static_cast<std::uint16_t>(log.segments.size()));
        if (inserted) {
          if (log.segments.size() >= 0xFFFF) {
            throw std::invalid_argument(
                "voxel map: more than 65535 distinct segments in one keyframe");
          }
          log.segments.push_back(StoredSegment{lp.segment, lp.class_id,
                                               fusion_.observationWeight(lp.score),
                                               labels_->isThing(lp.class_id)});
        }
        last_seg = it->second;
        ce = SegCacheEntry{tag, last_seg, true};
      }
      last_weight = log.segments[last_seg].weight;
      last_tag = tag;
      have_last = true;
    }
    out[kept++] = StoredPoint{static_cast<std::int16_t>(qx), static_cast<std::int16_t>(qy),
                              static_cast<std::int16_t>(qz), last_seg};
    std::uint64_t key;
    if (!storedPointKey<kCheckRange>(qv.r, qv.c, qv.base, qx, qy, qz, key)) {
      ++*dropped;
      continue;
    }
    if (key == cur.key && last_seg == cur.segment) {
      cur.pending += last_weight;
    } else {
      addToAggregate(cur, key, last_seg, last_weight);
    }
  }
  finishAggregate(cur);
  stats.points_stored = kept;
}

// The common case in two passes: (1) validate, quantise and key every point with no data-dependent
// branch but the rare segment change, so the CPU overlaps many points; (2) aggregate the keys.
// Returns false, having done nothing to the aggregate, when a point is invalid or out of the
// quantisation range, or the pose is near the edge of the key range: the careful single pass
// (quantiseAndAggregate) then handles (or reports) it.
bool SemanticVoxelMap::quantiseAndAggregateFast(const LabeledCloud& cloud, const QuantaToVoxels& qv,
                                                KeyframeLog& log, IntegrationStats& stats,
                                                std::size_t* encoded_bytes) const {
  if (!qv.inside) return false;
  const std::size_t n = cloud.points.size();
  const auto num_classes = static_cast<std::uint32_t>(labels_->numClasses());
  // Pass 1: segment of every point (a tag compare per point; the lookup only on a change).
  point_segments_.resize(n);
  std::uint16_t* segs = point_segments_.data();
  {
    std::map<SegmentTag, std::uint16_t> seg_index;
    SegmentTag last_tag{kVoidSegment, kNoClass, 0};
    bool have_last = false;
    std::uint16_t last_seg = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const LabeledPoint& lp = cloud.points[i];
      std::uint32_t score_bits;
      std::memcpy(&score_bits, &lp.score, sizeof score_bits);
      if (!have_last || lp.segment != last_tag.segment || lp.class_id != last_tag.class_id ||
          score_bits != last_tag.score_bits) [[unlikely]] {
        if (static_cast<std::uint32_t>(lp.class_id) >= num_classes ||
            !(lp.score >= 0.0f && lp.score <= 1.0f)) {
          log.segments.clear();
          return false;
        }
        const SegmentTag tag{lp.segment, lp.class_id, score_bits};
        auto [it, inserted] =
            seg_index.emplace(tag, static_cast<std::uint16_t>(log.segments.size()));
        if (inserted) {
          if (log.segments.size() >= 0xFFFF) {
            log.segments.clear();
            return false;
          }
          log.segments.push_back(StoredSegment{lp.segment, lp.class_id,
                                               fusion_.observationWeight(lp.score),
                                               labels_->isThing(lp.class_id)});
        }
        last_seg = it->second;
        last_tag = tag;
        have_last = true;
      }
      segs[i] = last_seg;
    }
  }
  // Pass 2: quantise and key, no data-dependent branch (four points a lane with SSE2).
  static_assert(sizeof(StoredPoint) == 8 && offsetof(StoredPoint, segment) == 6);
  point_keys_.resize(n);
  std::uint64_t* keys = point_keys_.data();
  StoredPoint* out = frame_points_.data();
  const float inv_q = static_cast<float>(1.0 / quantum_);
  bool ok = true;
  std::size_t i = 0;
#if defined(__SSE2__)
  {
    const __m128 v_inv_q = _mm_set1_ps(inv_q);
    const __m128 v_sign = _mm_set1_ps(-0.0f);
    const __m128 v_half = _mm_set1_ps(0.5f);
    const __m128 v_lim = _mm_set1_ps(32767.5f);
    __m128 r[9], c[3];
    for (int k = 0; k < 9; ++k) r[k] = _mm_set1_ps(qv.r[k]);
    for (int k = 0; k < 3; ++k) c[k] = _mm_set1_ps(qv.c[k]);
    __m128 all_ok = _mm_castsi128_ps(_mm_set1_epi32(-1));
    const __m128i v_low16 = _mm_set1_epi32(0xFFFF);
    alignas(16) std::int32_t kf[3][4];
    for (; i + 4 <= n; i += 4) {
      // x y z (segment) of four points, transposed to one register per axis.
      __m128 p0 = _mm_loadu_ps(cloud.points[i].p_S.data());
      __m128 p1 = _mm_loadu_ps(cloud.points[i + 1].p_S.data());
      __m128 p2 = _mm_loadu_ps(cloud.points[i + 2].p_S.data());
      __m128 p3 = _mm_loadu_ps(cloud.points[i + 3].p_S.data());
      _MM_TRANSPOSE4_PS(p0, p1, p2, p3);
      const __m128 axis[3] = {p0, p1, p2};
      __m128 qf[3];
      __m128i qi[3];
      for (int a = 0; a < 3; ++a) {
        const __m128 sc = _mm_mul_ps(axis[a], v_inv_q);
        all_ok = _mm_and_ps(all_ok, _mm_cmplt_ps(_mm_andnot_ps(v_sign, sc), v_lim));
        const __m128 rounded = _mm_add_ps(sc, _mm_or_ps(_mm_and_ps(sc, v_sign), v_half));
        qi[a] = _mm_cvttps_epi32(rounded);
        qf[a] = _mm_cvtepi32_ps(qi[a]);
      }
      for (std::size_t a = 0; a < 3; ++a) {
        __m128 v = _mm_mul_ps(r[3 * a], qf[0]);
        v = _mm_add_ps(v, _mm_mul_ps(r[3 * a + 1], qf[1]));
        v = _mm_add_ps(v, _mm_mul_ps(r[3 * a + 2], qf[2]));
        v = _mm_add_ps(v, c[a]);
        _mm_store_si128(reinterpret_cast<__m128i*>(kf[a]), _mm_cvttps_epi32(v));
      }
      // Four stored points {x, y, z, segment} (int16 each: the low halves of the quanta) in two
      // 16-byte stores, into the frame's scratch (encoded into the log afterwards).
      const __m128i seg4 = _mm_unpacklo_epi16(
          _mm_loadl_epi64(reinterpret_cast<const __m128i*>(segs + i)), _mm_setzero_si128());
      const __m128i xy = _mm_or_si128(_mm_and_si128(qi[0], v_low16), _mm_slli_epi32(qi[1], 16));
      const __m128i zs = _mm_or_si128(_mm_and_si128(qi[2], v_low16), _mm_slli_epi32(seg4, 16));
      auto* dst = reinterpret_cast<__m128i*>(out + i);
      _mm_storeu_si128(dst, _mm_unpacklo_epi32(xy, zs));
      _mm_storeu_si128(dst + 1, _mm_unpackhi_epi32(xy, zs));
      for (int j = 0; j < 4; ++j) {
        keys[i + j] = (static_cast<std::uint64_t>(kf[0][j] + qv.base[0]) << 42) |
                      (static_cast<std::uint64_t>(kf[1][j] + qv.base[1]) << 21) |
                      static_cast<std::uint64_t>(kf[2][j] + qv.base[2]);
      }
    }
    ok = _mm_movemask_ps(all_ok) == 0xF;
  }
#endif
  for (; i < n; ++i) {
    const LabeledPoint& lp = cloud.points[i];
    std::int32_t qx = 0, qy = 0, qz = 0;
    if (!(quantiseAxis(lp.p_S.x(), inv_q, qx) && quantiseAxis(lp.p_S.y(), inv_q, qy) &&
          quantiseAxis(lp.p_S.z(), inv_q, qz))) {
      ok = false;
      break;
    }
    out[i] = StoredPoint{static_cast<std::int16_t>(qx), static_cast<std::int16_t>(qy),
                         static_cast<std::int16_t>(qz), segs[i]};
    storedPointKey<false>(qv.r, qv.c, qv.base, qx, qy, qz, keys[i]);
  }
  if (!ok) {
    log.segments.clear();
    return false;
  }
  // Pass 3: aggregate, and encode the log in the same loop - the coding is independent work that
  // the CPU overlaps with the aggregation's dependent loads (a pass of its own cost ~0.5 ms).
  std::vector<std::uint32_t>& weights = segment_weights_;
  weights.resize(log.segments.size());
  for (std::size_t s = 0; s < log.segments.size(); ++s) weights[s] = log.segments[s].weight;
  point_log::Encoder<std::vector<SegmentRun>> encoder(frameCoordsFor(log, n), log.runs);
  AggregateCursor cur;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t key = keys[k];
    const std::uint16_t seg = segs[k];
    encoder.put(out[k]);
    if (key == cur.key && seg == cur.segment) {
      cur.pending += weights[seg];
    } else {
      addToAggregate(cur, key, seg, weights[seg]);
    }
  }
  finishAggregate(cur);
  stats.points_stored = n;
  *encoded_bytes = encoder.finish();
  return true;
}

SemanticVoxelMap::KeyframeLog SemanticVoxelMap::makeLog(const Isometry3& T_world_sensor,
                                                        const LabeledCloud& cloud,
                                                        IntegrationStats& stats) const {
  KeyframeLog log;
  log.T_world_sensor = T_world_sensor;
  frame_points_.resize(cloud.points.size());
  const QuantaToVoxels qv = quantaToVoxels(T_world_sensor);
  resetAggregate();
  std::size_t bytes = 0;
  if (!quantiseAndAggregateFast(cloud, qv, log, stats, &bytes)) {
    std::size_t dropped = 0;
    if (qv.inside) {
      quantiseAndAggregate<false>(cloud, qv, log, stats, &dropped);
    } else {
      quantiseAndAggregate<true>(cloud, qv, log, stats, &dropped);
    }
    stats.points_out_of_range += dropped;
    bytes = encodeFramePoints(log, stats.points_stored);
  }
  storeFrameCoords(log, stats.points_stored, bytes);
  return log;
}

std::uint8_t* SemanticVoxelMap::frameCoordsFor(KeyframeLog& log, std::size_t n) const {
  if (frame_coords_.size() < n * point_log::kMaxBytesPerPoint) {
    frame_coords_.resize(n * point_log::kMaxBytesPerPoint);
  }
  log.runs.clear();
  return frame_coords_.data();
}

std::size_t SemanticVoxelMap::encodeFramePoints(KeyframeLog& log, std::size_t n) const {
  return point_log::encode(frame_points_.data(), n, frameCoordsFor(log, n), log.runs);
}

void SemanticVoxelMap::storeFrameCoords(KeyframeLog& log, std::size_t n, std::size_t bytes) const {
  log.runs.shrink_to_fit();
  // Exactly the bytes used, as new memory in the log arena.
  log.coords = decltype(log.coords)(ArenaAllocator<std::uint8_t>(log_arena_));
  log.coords.resize(bytes);
  if (bytes != 0) std::memcpy(log.coords.data(), frame_coords_.data(), bytes);
  log.num_points = n;
}

template <bool kCheckRange>
void SemanticVoxelMap::aggregatePoints(const KeyframeLog& log, const QuantaToVoxels& qv,
                                       std::size_t* dropped) const {
  const StoredSegment* segments = log.segments.data();
  AggregateCursor cur;
  point_log::decode(log.coords.data(), log.runs.data(), log.runs.size(),
                    [&](std::int16_t x, std::int16_t y, std::int16_t z, std::uint16_t segment) {
                      std::uint64_t key;
                      if (!storedPointKey<kCheckRange>(qv.r, qv.c, qv.base, x, y, z, key)) {
                        ++*dropped;
                        return;
                      }
                      const std::uint32_t w = segments[segment].weight;
                      if (key == cur.key && segment == cur.segment) {
                        cur.pending += w;
                      } else {
                        addToAggregate(cur, key, segment, w);
                      }
                    });
  finishAggregate(cur);
}

void SemanticVoxelMap::aggregate(const KeyframeLog& log, std::size_t* out_of_range) const {
  resetAggregate();
  const QuantaToVoxels qv = quantaToVoxels(log.T_world_sensor);
  std::size_t dropped = 0;
  if (qv.inside) {
    aggregatePoints<false>(log, qv, &dropped);
  } else {
    aggregatePoints<true>(log, qv, &dropped);
  }
  if (out_of_range != nullptr) *out_of_range = dropped;
}

void SemanticVoxelMap::OverflowClasses::insert(std::size_t pos, const ClassWeight& cw) {
  if (n_ < kSmall) {
    std::copy_backward(small_ + pos, small_ + n_, small_ + n_ + 1);
    small_[pos] = cw;
  } else {
    if (n_ == kSmall) big_.assign(small_, small_ + kSmall);
    big_.insert(big_.begin() + static_cast<std::ptrdiff_t>(pos), cw);
  }
  ++n_;
}

void SemanticVoxelMap::OverflowClasses::erase(std::size_t pos) {
  if (n_ <= kSmall) {
    std::copy(small_ + pos + 1, small_ + n_, small_ + pos);
  } else {
    big_.erase(big_.begin() + static_cast<std::ptrdiff_t>(pos));
    if (n_ - 1 == kSmall) {
      std::copy(big_.begin(), big_.end(), small_);
      std::vector<ClassWeight>().swap(big_);  // back inline: give the heap block back
    }
  }
  --n_;
}

// ---------------------------------------------------------------------------------------------
// Per-voxel label slots: inline = the (up to) kInlineLabels classes of highest rank (heavier
// first, ties to the lower class id), in ascending id order; the rest in overflow_, ascending.
// The layout is a function of the weights alone. Ranking rather than the lowest ids: a voxel seen
// by many keyframes collects stray classes, and with the lowest ids inline its own class could
// sit in the overflow, so that every keyframe paid an overflow lookup (a cache miss) to add to it.

namespace {

using VoxelData = SemanticVoxelMap::VoxelData;
constexpr int kSlots = SemanticVoxelMap::kInlineLabels;

bool outranks(std::uint32_t w_a, ClassId c_a, std::uint32_t w_b, ClassId c_b) {
  return w_a > w_b || (w_a == w_b && c_a < c_b);
}

// The inline slot of the lowest rank (all slots in use).
int lowestInline(const VoxelData& d) {
  int low = 0;
  for (int k = 1; k < kSlots; ++k) {
    if (outranks(d.w[low], d.cls[low], d.w[k], d.cls[k])) low = k;
  }
  return low;
}

// Into the ascending inline slots (one is free).
void insertInline(VoxelData& d, ClassId c, std::uint32_t w) {
  const auto cls = static_cast<std::uint16_t>(c);
  int k = kSlots - 1;
  for (; k > 0 && (d.cls[k - 1] == SemanticVoxelMap::kNoSlotClass || d.cls[k - 1] > cls); --k) {
    d.cls[k] = d.cls[k - 1];
    d.w[k] = d.w[k - 1];
  }
  d.cls[k] = cls;
  d.w[k] = w;
}

void removeInline(VoxelData& d, int k) {
  for (int j = k; j + 1 < kSlots; ++j) {
    d.cls[j] = d.cls[j + 1];
    d.w[j] = d.w[j + 1];
  }
  d.cls[kSlots - 1] = SemanticVoxelMap::kNoSlotClass;
  d.w[kSlots - 1] = 0;
}

template <typename List>
std::size_t lowerBoundOf(const List& list, ClassId c) {
  const ClassWeight* it = std::lower_bound(
      list.begin(), list.end(), c, [](const ClassWeight& a, ClassId b) { return a.class_id < b; });
  return static_cast<std::size_t>(it - list.begin());
}

}  // namespace

bool SemanticVoxelMap::addToVoxel(std::uint64_t packed, VoxelData& d, ClassId c, std::uint32_t w) {
  constexpr std::uint32_t kMaxWeight = std::numeric_limits<std::uint32_t>::max();
  const auto cls = static_cast<std::uint16_t>(c);
  int n = 0;
  for (; n < kInlineLabels && d.cls[n] != kNoSlotClass; ++n) {
    if (d.cls[n] != cls) continue;
    // More weight never lowers an inline class's rank: the layout holds.
    if (d.w[n] > kMaxWeight - w) return false;
    d.w[n] += w;
    return true;
  }
  if (n < kInlineLabels) {  // a free slot, so no overflow yet
    insertInline(d, c, w);
    return true;
  }
  // Every slot in use by other classes: c is an overflow class unless it now outranks the lowest
  // inline one. A class in the list means the list existed, so a refusal below changes nothing.
  auto& ov = *overflow_.findOrInsert(packed).first;
  d.flags |= VoxelData::kOverflow;
  const std::size_t at = lowerBoundOf(ov, c);
  const bool present = at < ov.size() && ov.begin()[at].class_id == c;
  if (present && ov.begin()[at].weight > kMaxWeight - w) return false;
  const std::uint32_t now = present ? ov.begin()[at].weight + w : w;
  const int low = lowestInline(d);
  if (outranks(now, c, d.w[low], static_cast<ClassId>(d.cls[low]))) {
    const ClassWeight demoted{static_cast<ClassId>(d.cls[low]), d.w[low]};
    if (present) ov.erase(at);
    removeInline(d, low);
    insertInline(d, c, now);
    ov.insert(lowerBoundOf(ov, demoted.class_id), demoted);
  } else if (present) {
    ov.begin()[at].weight = now;
  } else {
    ov.insert(at, ClassWeight{c, w});
  }
  return true;
}

void SemanticVoxelMap::subtractFromVoxel(std::uint64_t packed, VoxelData& d, ClassId c,
                                         std::uint32_t w) {
  const auto cls = static_cast<std::uint16_t>(c);
  for (int k = 0; k < kInlineLabels; ++k) {
    if (d.cls[k] != cls) continue;
    if (d.w[k] < w) throw std::logic_error("voxel map: de-integration below zero (corrupt log)");
    d.w[k] -= w;
    if (!(d.flags & VoxelData::kOverflow)) {
      if (d.w[k] == 0) removeInline(d, k);
      return;
    }
    // Less weight may let the overflow's top class outrank this one: they swap.
    auto& ov = overflowOf(overflow_, packed);
    std::size_t top = 0;
    for (std::size_t i = 1; i < ov.size(); ++i) {
      const ClassWeight& x = ov.begin()[i];
      const ClassWeight& t = ov.begin()[top];
      if (outranks(x.weight, x.class_id, t.weight, t.class_id)) top = i;
    }
    const ClassWeight promoted = ov.begin()[top];
    if (d.w[k] != 0 && !outranks(promoted.weight, promoted.class_id, d.w[k], c)) return;
    const ClassWeight demoted{c, d.w[k]};
    ov.erase(top);
    removeInline(d, k);
    insertInline(d, promoted.class_id, promoted.weight);
    if (demoted.weight != 0) ov.insert(lowerBoundOf(ov, c), demoted);
    if (ov.empty()) {
      overflow_.erase(packed);
      d.flags &= static_cast<std::uint16_t>(~VoxelData::kOverflow);
    }
    return;
  }
  if (d.flags & VoxelData::kOverflow) {
    // An overflow class losing weight stays below every inline class.
    auto& ov = overflowOf(overflow_, packed);
    const std::size_t at = lowerBoundOf(ov, c);
    if (at < ov.size() && ov.begin()[at].class_id == c) {
      ClassWeight& cw = ov.begin()[at];
      if (cw.weight < w) throw std::logic_error("voxel map: de-integration below zero");
      cw.weight -= w;
      if (cw.weight == 0) ov.erase(at);
      if (ov.empty()) {
        overflow_.erase(packed);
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
  int n = 0;
  for (; n < kInlineLabels && d.cls[n] != kNoSlotClass; ++n) {
  }
  if (!(d.flags & VoxelData::kOverflow)) {
    for (int k = 0; k < n; ++k) out.push_back(ClassWeight{static_cast<ClassId>(d.cls[k]), d.w[k]});
    return;
  }
  // Both lists ascend by class id: merged, so callers see one ascending list as before.
  const auto& ov = overflowOf(overflow_, packed);
  const ClassWeight* o = ov.begin();
  for (int k = 0; k < n; ++k) {
    const auto c = static_cast<ClassId>(d.cls[k]);
    for (; o != ov.end() && o->class_id < c; ++o) out.push_back(*o);
    out.push_back(ClassWeight{c, d.w[k]});
  }
  out.insert(out.end(), o, ov.end());
}

// (The first mark since the last clear sees the class the voxel had at that clear: listed in
// watched_keys_ if it was watched. Later changes into a watched class are listed by
// applyAggregate.)
void SemanticVoxelMap::markDirty(std::uint64_t packed, VoxelData& d) {
  markDirty(packed, d, !dirty_.watched_classes_.empty() && isWatched(d));
}

void SemanticVoxelMap::markDirty(std::uint64_t packed, VoxelData& d, bool watched) {
  if (isDirty(d)) return;
  setDirtyFlag(d);
  dirty_.keys_.push_back(PackedVoxelKey::unpack(packed));
  if (watched) dirty_.watched_keys_.push_back(packed);
}

void SemanticVoxelMap::markRemoved(std::uint64_t packed, const VoxelData& d) {
  if (!isDirty(d)) {
    dirty_.keys_.push_back(PackedVoxelKey::unpack(packed));
    if (!dirty_.watched_classes_.empty() && isWatched(d)) dirty_.watched_keys_.push_back(packed);
  }
  dirty_.removed_.insert(packed);
}

void SemanticVoxelMap::watchClasses(const std::vector<std::uint8_t>& classes) {
  if (classes == dirty_.watched_classes_) return;
  dirty_.watched_classes_ = classes;
  dirty_.watched_keys_.clear();
  // What the dirty voxels' classes were at the last clear is gone: complete from the next one.
  dirty_.watched_complete_ = dirty_.keys_.empty() && !classes.empty();
}

// ---------------------------------------------------------------------------------------------
// Applying one keyframe's aggregate

bool SemanticVoxelMap::applyAggregate(const KeyframeLog& log, int sign, std::size_t count) {
  // Two-stage prefetch: a voxel's block header 16 voxels ahead, its run 8 ahead (by then the
  // header is cached). Consecutive local voxels mostly share blocks (first-seen order follows
  // the raster), so a frame touches few distinct blocks and cache lines.
  constexpr std::size_t kPrefetchHeader = 16;
  constexpr std::size_t kPrefetchRun = 8;
  const LocalVoxel* order = local_voxels_.data();
  // Voxels whose class turns watched here are listed (watchClasses()).
  const bool watching = !dirty_.watched_classes_.empty();
  for (std::size_t k = 0; k < count; ++k) {
    if (k + kPrefetchHeader < count) voxels_.prefetch(order[k + kPrefetchHeader].key);
    if (k + kPrefetchRun < count) voxels_.prefetchRun(order[k + kPrefetchRun].key);
    const LocalVoxel& lv = order[k];
    if (sign > 0) {
      auto [d, inserted] = voxels_.findOrInsert(lv.key);
      const bool was_watched = watching && !inserted && isWatched(*d);
      if (inserted && !dirty_.removed_.empty() && dirty_.removed_.erase(lv.key) != 0) {
        setDirtyFlag(*d);  // already listed in dirty_.keys_
      } else {
        markDirty(lv.key, *d, was_watched);
      }
      for (std::uint32_t c = lv.first; c != kNone; c = local_contribs_[c].next) {
        const StoredSegment& seg = log.segments[local_contribs_[c].segment];
        if (!addToVoxel(lv.key, *d, seg.class_id, local_contribs_[c].weight)) {
          // Undo this voxel's contributions so far (the refused one was not applied), then every
          // earlier voxel.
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
      }
      ++d->keyframes;
      if (watching && !was_watched && isWatched(*d)) dirty_.watched_keys_.push_back(lv.key);
    } else {
      VoxelData* d = voxels_.find(lv.key);
      if (d == nullptr) throw std::logic_error("voxel map: de-integrating an absent voxel");
      const bool was_watched = watching && isWatched(*d);
      markDirty(lv.key, *d, was_watched);
      for (std::uint32_t c = lv.first; c != kNone; c = local_contribs_[c].next) {
        subtractFromVoxel(lv.key, *d, log.segments[local_contribs_[c].segment].class_id,
                          local_contribs_[c].weight);
      }
      if (watching && !was_watched && isWatched(*d)) dirty_.watched_keys_.push_back(lv.key);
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
  using Table = VoxelBlockTable<VoxelData>;
  const std::uint64_t block_key = Table::blockOf(packed);
  if (block_key != last_block_key_) {
    const std::uint32_t* b = local_block_index_.find(block_key);
    if (b == nullptr) return kNone;
    last_block_key_ = block_key;
    last_block_ = *b;
  }
  return local_blocks_[last_block_].voxel[Table::localOf(packed)];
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
      const std::uint64_t ea = local_voxels_[i].key, eb = np;  // ea < eb: forward offsets
      // Direction bits of the edge at each end (see split_ends_): b is a + o, a is b - o.
      const std::uint32_t bit_a = 1u << ((o[0] + 1) * 9 + (o[1] + 1) * 3 + (o[2] + 1));
      const std::uint32_t bit_b = 1u << ((1 - o[0]) * 9 + (1 - o[1]) * 3 + (1 - o[2]));
      if (sign > 0) {
        const std::uint32_t count = ++*split_edges_.findOrInsert(ea, eb).first;
        if (count == 1) addEnds(split_ends_, ea, bit_a, eb, bit_b);
        if (count == kStrongSplitKeyframes) addEnds(strong_split_ends_, ea, bit_a, eb, bit_b);
      } else {
        std::uint32_t* count = split_edges_.find(ea, eb);
        if (count == nullptr) throw std::logic_error("voxel map: missing split edge");
        if (*count == kStrongSplitKeyframes) removeEnds(strong_split_ends_, ea, bit_a, eb, bit_b);
        if (--*count == 0) {
          split_edges_.erase(ea, eb);
          removeEnds(split_ends_, ea, bit_a, eb, bit_b);
        }
      }
    }
  }
}

void SemanticVoxelMap::addEnds(FlatKeyMap<std::uint32_t>& ends, std::uint64_t ea,
                               std::uint32_t bit_a, std::uint64_t eb, std::uint32_t bit_b) {
  *ends.findOrInsert(ea).first |= bit_a;
  *ends.findOrInsert(eb).first |= bit_b;
}

void SemanticVoxelMap::removeEnds(FlatKeyMap<std::uint32_t>& ends, std::uint64_t ea,
                                  std::uint32_t bit_a, std::uint64_t eb, std::uint32_t bit_b) {
  for (const auto& [end, bit] : {std::pair{ea, bit_a}, std::pair{eb, bit_b}}) {
    std::uint32_t* directions = ends.find(end);
    if (directions == nullptr || (*directions & bit) == 0)
      throw std::logic_error("voxel map: split edge end not indexed");
    if ((*directions &= ~bit) == 0) ends.erase(end);
  }
}

void SemanticVoxelMap::integrateLog(KeyframeLog& log, bool aggregated, std::size_t dropped) {
  if (!aggregated) aggregate(log, &dropped);
  if (!applyAggregate(log, +1, local_voxels_.size())) {
    throw std::overflow_error("voxel map: a voxel's class weight would overflow 32 bits");
  }
  applySplitEvidence(log, +1);
  addObservers(log);
  last_stats_.points_out_of_range += dropped;
  last_stats_.voxels_touched = local_voxels_.size();
}

void SemanticVoxelMap::deintegrateLog(KeyframeLog& log) {
  aggregate(log, nullptr);
  // The frame's blocks: its observer entries (addObservers) came from this same aggregate.
  for (const LocalBlock& lb : local_blocks_) {
    if (lb.mask == 0) continue;
    if (const std::uint32_t* index = observer_index_.find(lb.key)) {
      noteChanged(observer_blocks_[*index], lb.key);
    } else {
      changed_blocks_.push_back(lb.key);  // not expected: listed, if twice
    }
  }
  applyAggregate(log, -1, local_voxels_.size());
  applySplitEvidence(log, -1);
  removeObservers(log);
}

// ---------------------------------------------------------------------------------------------
// Observer index

std::uint32_t SemanticVoxelMap::acquireObserverSlot(KeyframeId id) {
  if (!free_slots_.empty()) {
    const std::uint32_t slot = free_slots_.back();
    free_slots_.pop_back();
    slot_keyframe_[slot] = id;
    return slot;
  }
  slot_generation_.push_back(0);
  slot_keyframe_.push_back(id);
  return static_cast<std::uint32_t>(slot_keyframe_.size() - 1);
}

void SemanticVoxelMap::releaseObserverSlot(std::uint32_t slot) {
  ++slot_generation_[slot];  // any entry still listed under the slot is dead
  free_slots_.push_back(slot);
}

void SemanticVoxelMap::addObservers(KeyframeLog& log) {
  const std::uint32_t slot = log.observer_slot;
  const std::uint32_t generation = slot_generation_[slot];
  log.observer_blocks.clear();
  log.observer_blocks.reserve(local_blocks_.size());
  for (const LocalBlock& lb : local_blocks_) {
    if (lb.mask == 0) continue;
    auto [index, inserted] = observer_index_.findOrInsert(lb.key);
    if (inserted) {
      *index = static_cast<std::uint32_t>(observer_blocks_.size());
      observer_blocks_.emplace_back();
    }
    BlockObservers& b = observer_blocks_[*index];
    noteChanged(b, lb.key);
    b.entries.push_back(ObserverEntry{slot, generation, lb.mask});
    ++b.live;
    log.observer_blocks.push_back(*index);
  }
}

void SemanticVoxelMap::removeObservers(KeyframeLog& log) {
  ++slot_generation_[log.observer_slot];
  for (const std::uint32_t index : log.observer_blocks) {
    BlockObservers& b = observer_blocks_[index];
    --b.live;
    if (b.entries.size() <= 2 * static_cast<std::size_t>(b.live) + 4) continue;
    std::erase_if(b.entries,
                  [&](const ObserverEntry& e) { return slot_generation_[e.slot] != e.generation; });
  }
  log.observer_blocks.clear();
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
  KeyframeLog log = makeLog(T_world_sensor, cloud, stats);  // also aggregates
  last_stats_ = stats;
  log.observer_slot = acquireObserverSlot(id);
  try {
    integrateLog(log, /*aggregated=*/true, 0);
  } catch (...) {
    releaseObserverSlot(log.observer_slot);
    throw;
  }
  keyframes_.emplace(id, std::move(log));
  keyframes_added_.push_back(id);
}

void SemanticVoxelMap::deintegrate(KeyframeId id) {
  auto it = keyframes_.find(id);
  if (it == keyframes_.end()) {
    throw std::invalid_argument("voxel map: cannot de-integrate unknown " + kfName(id));
  }
  ++keyframe_edits_;
  deintegrateLog(it->second);
  releaseObserverSlot(it->second.observer_slot);
  keyframes_.erase(it);
}

void SemanticVoxelMap::applyPoseUpdates(const std::map<KeyframeId, Isometry3>& T_world_sensor_new) {
  for (const auto& [id, T] : T_world_sensor_new) {
    if (!contains(id)) throw std::invalid_argument("pose update: unknown " + kfName(id));
    requireValidPose(T, "pose update: " + kfName(id) + " T_world_sensor");
  }
  // A pose that is bitwise unchanged moves nothing: taking the keyframe out and putting it back
  // at the same pose is the identity on every sum.
  std::size_t changed = 0;
  for (const auto& [id, T] : T_world_sensor_new) {
    if (!(keyframes_.at(id).T_world_sensor.matrix() == T.matrix())) ++changed;
  }
  if (changed == 0) return;
  ++keyframe_edits_;  // before any move: even a failed update may have moved some and back
  // Moving a keyframe costs two passes over its points (out at the old pose, in at the new);
  // rebuilding costs one pass per keyframe of the map. A loop closure that corrects most of the
  // map (the SLAM emulator's correct every keyframe so far) is cheaper rebuilt: empty the map
  // and integrate every keyframe at its current pose. All state is integer sums, so the result
  // is the state the moves would give, whatever the order.
  auto rebuildFromLogs = [this] {
    // Every voxel held now is dirty and, until some keyframe puts it back, removed.
    dirty_.removed_.reserve(dirty_.removed_.size() + voxels_.size());
    voxels_.forEach([&](std::uint64_t packed, VoxelData& d) { markRemoved(packed, d); });
    voxels_.clearKeepCapacity();
    overflow_.clear();
    split_edges_.clear();
    split_ends_.clearKeepCapacity();
    strong_split_ends_.clearKeepCapacity();
    // Every observer entry dies; the integrations below list each footprint again.
    for (auto& [id, log] : keyframes_) {
      ++slot_generation_[log.observer_slot];
      log.observer_blocks.clear();
    }
    observer_index_.clearKeepCapacity();
    observer_blocks_.clear();
    // Blocks that end up empty are in no keyframe's footprint: the feed cannot list them.
    changed_blocks_.clear();
    changed_reset_ = true;
    const IntegrationStats stats = last_stats_;  // they describe the last integrate() call
    for (auto& [id, log] : keyframes_) integrateLog(log);
    last_stats_ = stats;
  };
  if (2 * changed > keyframes_.size()) {
    std::vector<std::pair<KeyframeLog*, Isometry3>> old_poses;
    old_poses.reserve(T_world_sensor_new.size());
    for (const auto& [id, T] : T_world_sensor_new) {
      KeyframeLog& log = keyframes_.at(id);
      old_poses.emplace_back(&log, log.T_world_sensor);
      log.T_world_sensor = T;
    }
    try {
      rebuildFromLogs();
    } catch (const std::overflow_error&) {
      // Back to the old poses: a state the map held before, so this rebuild cannot overflow.
      for (const auto& [log, T] : old_poses) log->T_world_sensor = T;
      rebuildFromLogs();
      throw;
    }
    return;
  }
  std::vector<std::pair<KeyframeLog*, Isometry3>> moved;  // (log, old pose)
  for (const auto& [id, T] : T_world_sensor_new) {
    KeyframeLog& log = keyframes_.at(id);
    const Isometry3 old = log.T_world_sensor;
    if (old.matrix() == T.matrix()) continue;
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
  return it == keyframes_.end() ? 0 : it->second.num_points;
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

ClassId SemanticVoxelMap::classOf(std::uint64_t /*packed*/, const VoxelData& d) const {
  // LabelFusion::argmax (heaviest, ties to the lower id) is the top-ranked class, and the inline
  // slots hold the top-ranked ones: no overflow lookup, even for voxels that have an overflow.
  ClassId best = kNoClass;
  std::uint32_t best_w = 0;
  for (int k = 0; k < kInlineLabels && d.cls[k] != kNoSlotClass; ++k) {
    const auto c = static_cast<ClassId>(d.cls[k]);
    if (d.w[k] != 0 && (d.w[k] > best_w || (d.w[k] == best_w && c < best))) {
      best_w = d.w[k];
      best = c;
    }
  }
  return best;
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
  const std::uint32_t* count = split_edges_.find(pa, pb);
  return count == nullptr ? 0 : *count;
}

std::vector<KeyframeId> SemanticVoxelMap::keyframesObserving(
    std::span<const VoxelKey> voxels) const {
  using Table = VoxelBlockTable<VoxelData>;
  std::vector<KeyframeId> out;
  // The query's blocks with the mask of its voxels in each (runs of one block are common).
  query_blocks_.clear();
  for (const VoxelKey& k : voxels) {
    if (!PackedVoxelKey::representable(k)) continue;
    const std::uint64_t p = PackedVoxelKey::pack(k);
    const std::uint64_t block = Table::blockOf(p);
    const std::uint64_t bit = std::uint64_t{1} << Table::localOf(p);
    if (!query_blocks_.empty() && query_blocks_.back().first == block) {
      query_blocks_.back().second |= bit;
    } else {
      query_blocks_.emplace_back(block, bit);
    }
  }
  if (query_blocks_.empty()) return out;
  std::sort(query_blocks_.begin(), query_blocks_.end());
  if (query_stamp_.size() < slot_keyframe_.size()) query_stamp_.resize(slot_keyframe_.size(), 0);
  if (++query_epoch_ == 0) {  // wrapped: no stamp may equal a new epoch
    std::fill(query_stamp_.begin(), query_stamp_.end(), 0);
    query_epoch_ = 1;
  }
  for (std::size_t i = 0; i < query_blocks_.size();) {
    const std::uint64_t block = query_blocks_[i].first;
    std::uint64_t mask = 0;
    for (; i < query_blocks_.size() && query_blocks_[i].first == block; ++i) {
      mask |= query_blocks_[i].second;
    }
    const std::uint32_t* index = observer_index_.find(block);
    if (index == nullptr) continue;
    for (const ObserverEntry& e : observer_blocks_[*index].entries) {
      if ((e.mask & mask) == 0 || query_stamp_[e.slot] == query_epoch_ ||
          slot_generation_[e.slot] != e.generation) {
        continue;
      }
      query_stamp_[e.slot] = query_epoch_;
      out.push_back(slot_keyframe_[e.slot]);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<KeyframeId> SemanticVoxelMap::keyframesObservingBruteForce(
    std::span<const VoxelKey> voxels) const {
  std::vector<KeyframeId> out;
  for (const auto& [id, log] : keyframes_) {
    aggregate(log, nullptr);  // the footprint at the current pose, from the stored points
    for (const VoxelKey& k : voxels) {
      if (PackedVoxelKey::representable(k) && findLocal(PackedVoxelKey::pack(k)) != kNone) {
        out.push_back(id);
        break;
      }
    }
  }
  return out;
}

void SemanticVoxelMap::clearDirty() {
  // A new epoch: every voxel marked in the old one is clean now.
  if (dirty_epoch_ == VoxelData::kMaxEpoch) {
    voxels_.forEach([](std::uint64_t, VoxelData& d) { d.flags &= VoxelData::kOverflow; });
    dirty_epoch_ = 1;
  } else {
    ++dirty_epoch_;
  }
  dirty_.keys_.clear();
  dirty_.removed_.clear();
  dirty_.watched_keys_.clear();
  dirty_.watched_complete_ = !dirty_.watched_classes_.empty();
}

void SemanticVoxelMap::clearChangedBlocks() {
  changed_blocks_.clear();
  changed_reset_ = false;
  if (++change_epoch_ == 0) {  // wrapped: no stamp may equal the new epoch
    for (BlockObservers& b : observer_blocks_) b.change_epoch = 0;
    change_epoch_ = 1;
  }
}

void SemanticVoxelMap::markAllDirty() {
  voxels_.forEach([&](std::uint64_t packed, VoxelData& d) { markDirty(packed, d); });
}

std::size_t SemanticVoxelMap::voxelMemoryBytes() const {
  std::size_t bytes = voxels_.memoryBytes();
  // The overflow table's slots (key + list header each), then every list's heap storage.
  bytes += overflow_.memoryBytes();
  overflow_.forEach([&](std::uint64_t, const OverflowClasses& v) { bytes += v.heapBytes(); });
  return bytes;
}

std::size_t SemanticVoxelMap::keyframeMemoryBytes() const {
  std::size_t bytes = 0;
  for (const auto& [id, log] : keyframes_) {
    bytes += sizeof(KeyframeLog) + 4 * sizeof(void*);  // map node
    bytes += log.coords.capacity() + log.runs.capacity() * sizeof(SegmentRun);
    bytes += log.segments.capacity() * sizeof(StoredSegment);
    bytes += log.observer_blocks.capacity() * sizeof(std::uint32_t);
  }
  // The observer index (per keyframe in proportion to its footprint's blocks).
  bytes += observer_index_.memoryBytes() + observer_blocks_.capacity() * sizeof(BlockObservers);
  for (const BlockObservers& b : observer_blocks_) {
    bytes += b.entries.capacity() * sizeof(ObserverEntry);
  }
  bytes += (slot_generation_.capacity() + free_slots_.capacity()) * sizeof(std::uint32_t) +
           slot_keyframe_.capacity() * sizeof(KeyframeId);
  return bytes;
}

std::size_t SemanticVoxelMap::memoryBytes() const {
  std::size_t bytes = sizeof(*this) + voxelMemoryBytes() + keyframeMemoryBytes();
  bytes +=
      split_edges_.memoryBytes() + split_ends_.memoryBytes() + strong_split_ends_.memoryBytes();
  bytes += dirty_.keys_.capacity() * sizeof(VoxelKey);
  bytes += changed_blocks_.capacity() * sizeof(std::uint64_t);
  bytes += dirty_.removed_.size() * (sizeof(std::uint64_t) + 2 * sizeof(void*));
  bytes += point_keys_.capacity() * sizeof(std::uint64_t) +
           point_segments_.capacity() * sizeof(std::uint16_t);
  bytes += local_block_index_.memoryBytes() + local_blocks_.capacity() * sizeof(LocalBlock) +
           local_voxels_.capacity() * sizeof(LocalVoxel) +
           local_contribs_.capacity() * sizeof(LocalContribution) +
           run_cache_.capacity() * sizeof(RunCacheEntry);
  return bytes;
}

}  // namespace g2n
