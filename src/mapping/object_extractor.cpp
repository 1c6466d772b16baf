#include "g2n/mapping/object_extractor.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace g2n {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
// Components smaller than min_voxels are tracked too (so later growth is found incrementally),
// under ids with this bit set; they are never reported as objects.
constexpr ObjectId kFragmentBit = ObjectId{1} << 63;
// Posterior probabilities enter the confidence sums rounded to this scale (exact integer sums).
constexpr double kProbabilityScale = 4294967295.0;

// Empties a scratch table for about n keys: keeps its storage unless it is far larger than
// needed (one huge loop-closure update must not make every later clear slow).
template <typename T>
void resetScratch(FlatKeyMap<T>& m, std::size_t n) {
  if (m.capacity() > 8 * (2 * n + 1024)) {
    m.clear();
  } else {
    m.clearKeepCapacity();
  }
  m.reserve(n);
}

std::uint32_t findRoot(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}
void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  a = findRoot(parent, a);
  b = findRoot(parent, b);
  if (a == b) return;
  if (a < b) {
    parent[b] = a;
  } else {
    parent[a] = b;
  }
}

// LSD radix sort by key. The digits run over a compacted key - each axis offset by its minimum
// and given only the bits its range needs - which keeps the (x, y, z) order and takes 2-3 passes
// for a building-sized map instead of 5-6 over the packed 63 bits.
// `drop`: low bits of each axis that are zero in every key (2 for block keys).
template <typename R>
void sortByKey(std::vector<R>& v, std::vector<R>& tmp, int drop = 0) {
  if (v.size() < 2048) {
    std::sort(v.begin(), v.end(), [](const R& a, const R& b) { return a.key < b.key; });
    return;
  }
  constexpr std::uint64_t kAxis = (1ULL << 21) - 1;
  std::uint64_t lo[3] = {kAxis, kAxis, kAxis}, hi[3] = {0, 0, 0};
  for (const R& r : v) {
    const std::uint64_t c[3] = {r.key >> (42 + drop), ((r.key >> 21) & kAxis) >> drop,
                                (r.key & kAxis) >> drop};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], c[a]);
      hi[a] = std::max(hi[a], c[a]);
    }
  }
  int bits[3];
  for (int a = 0; a < 3; ++a) {
    bits[a] = 0;
    while ((hi[a] - lo[a]) >> bits[a]) ++bits[a];
  }
  const int total = bits[0] + bits[1] + bits[2];
  auto compact = [&](std::uint64_t key) {
    return (((key >> (42 + drop)) - lo[0]) << (bits[1] + bits[2])) |
           (((((key >> 21) & kAxis) >> drop) - lo[1]) << bits[2]) |
           (((key & kAxis) >> drop) - lo[2]);
  };
  const int passes = std::max(1, (total + 10) / 11);
  const int digit = (total + passes - 1) / passes;
  const std::size_t buckets = std::size_t{1} << digit;
  tmp.resize(v.size());
  std::vector<std::size_t> count(buckets);
  for (int shift = 0; shift < total; shift += digit) {
    std::fill(count.begin(), count.end(), 0);
    for (const R& r : v) ++count[(compact(r.key) >> shift) & (buckets - 1)];
    std::size_t sum = 0;
    for (auto& c : count) {
      const std::size_t n = c;
      c = sum;
      sum += n;
    }
    for (const R& r : v) tmp[count[(compact(r.key) >> shift) & (buckets - 1)]++] = r;
    v.swap(tmp);
  }
}

// Bit count without a library call (the baseline x86-64 target has no popcnt instruction).
inline unsigned bitCount(std::uint64_t x) {
  x -= (x >> 1) & 0x5555555555555555ULL;
  x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0FULL;
  return static_cast<unsigned>((x * 0x0101010101010101ULL) >> 56);
}
inline unsigned rankBelow(std::uint64_t mask, unsigned local) {
  return bitCount(mask & ((1ULL << local) - 1));
}

// Lookups of many voxels in key order through a small direct-mapped cache of blocks: voxels in
// key order meet each 4x4x4 block once per (x, y) column of it (up to 16 times), so one table
// probe per block replaces one per voxel. Valid only while the table's layout does not change
// (no insertion or erasure between lookups); values may be written through the pointers.
template <typename V>
class BlockCache {
 public:
  explicit BlockCache(VoxelBlockTable<V>& table)
      : table_(&table), slots_(std::size_t{1} << kBits) {}
  V* find(std::uint64_t packed) {
    const std::uint64_t block = VoxelBlockTable<V>::blockOf(packed);
    Slot& s = slots_[PackedVoxelKey::hash(block) >> (64 - kBits)];
    if (s.key != block) {
      s.key = block;
      // (findBlock is const; the table itself is not.)
      s.run = const_cast<V*>(table_->findBlock(block, s.mask));
    }
    const unsigned local = VoxelBlockTable<V>::localOf(packed);
    if (((s.mask >> local) & 1) == 0) return nullptr;
    return s.run + rankBelow(s.mask, local);
  }

 private:
  static constexpr int kBits = 8;
  struct Slot {
    std::uint64_t key = ~0ULL;  // never a block key (those have the local bits clear)
    std::uint64_t mask = 0;
    V* run = nullptr;
  };
  VoxelBlockTable<V>* table_;
  std::vector<Slot> slots_;
};

// Connected components over voxels sorted by key: the component index per voxel in `comp`;
// components are numbered in order of their first (smallest) voxel. Returns their number.
template <typename R>
std::size_t clusterSorted(const std::vector<R>& vox, int tol, bool split,
                          std::vector<std::uint32_t>& parent, std::vector<std::uint32_t>& comp,
                          std::vector<std::uint32_t>& comp_of_root) {
  const std::size_t n = vox.size();
  parent.resize(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<std::uint32_t>(i);

  // Boundary voxels (an end of a cut edge) never link to each other, and link to others only as
  // direct 26-neighbours: the layer of boundary voxels on both sides of an instance contact then
  // separates the instances even where single edges lack evidence.
  auto linked = [&](std::size_t i, std::size_t j, int cheb) {
    const R& a = vox[i];
    const R& b = vox[j];
    if (a.class_id != b.class_id) return false;
    if (!split || (!a.cut && !b.cut)) return true;
    if (cheb > 1) return false;
    return !(a.cut && b.cut);
  };

  // Rows: maximal runs of equal (x, y).
  struct Row {
    std::uint64_t xy;  // key >> 21
    std::uint32_t begin, end;
  };
  std::vector<Row> rows;
  for (std::size_t i = 0; i < n;) {
    const std::uint64_t xy = vox[i].key >> 21;
    std::size_t j = i + 1;
    while (j < n && (vox[j].key >> 21) == xy) ++j;
    rows.push_back(Row{xy, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
    i = j;
  }
  // Backward row offsets (dx, dy): dx < 0, or dx == 0 and dy < 0.
  std::vector<std::pair<int, int>> offsets;
  for (int dx = -tol; dx <= 0; ++dx) {
    for (int dy = -tol; dy <= tol; ++dy) {
      if (dx < 0 || dy < 0) offsets.emplace_back(dx, dy);
    }
  }
  std::vector<std::size_t> cursor(offsets.size(), 0);
  constexpr std::uint64_t kZMask = (1ULL << 21) - 1;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const Row& row = rows[r];
    const std::int64_t x = static_cast<std::int64_t>(row.xy >> 21);
    const std::int64_t y = static_cast<std::int64_t>(row.xy & kZMask);
    // Same row: z' in [z - tol, z - 1].
    for (std::uint32_t i = row.begin; i < row.end; ++i) {
      const std::int64_t z = static_cast<std::int64_t>(vox[i].key & kZMask);
      for (std::uint32_t j = i; j > row.begin;) {
        --j;
        const std::int64_t dz = z - static_cast<std::int64_t>(vox[j].key & kZMask);
        if (dz > tol) break;
        if (linked(i, j, static_cast<int>(dz))) unite(parent, i, j);
      }
    }
    for (std::size_t o = 0; o < offsets.size(); ++o) {
      const std::int64_t nx = x + offsets[o].first;
      const std::int64_t ny = y + offsets[o].second;
      if (nx < 0 || ny < 0 || ny > static_cast<std::int64_t>(kZMask)) continue;
      const std::uint64_t want =
          (static_cast<std::uint64_t>(nx) << 21) | static_cast<std::uint64_t>(ny);
      std::size_t& c = cursor[o];
      while (c < r && rows[c].xy < want) ++c;
      if (c >= r || rows[c].xy != want) continue;
      const Row& nrow = rows[c];
      const int cheb_xy = std::max(std::abs(offsets[o].first), std::abs(offsets[o].second));
      std::uint32_t lo = nrow.begin;
      for (std::uint32_t i = row.begin; i < row.end; ++i) {
        const std::int64_t z = static_cast<std::int64_t>(vox[i].key & kZMask);
        while (lo < nrow.end && static_cast<std::int64_t>(vox[lo].key & kZMask) < z - tol) ++lo;
        for (std::uint32_t j = lo; j < nrow.end; ++j) {
          const std::int64_t dz = static_cast<std::int64_t>(vox[j].key & kZMask) - z;
          if (dz > tol) break;
          const int cheb = std::max(cheb_xy, static_cast<int>(std::abs(dz)));
          if (linked(i, j, cheb)) unite(parent, i, j);
        }
      }
    }
  }
  comp.resize(n);
  comp_of_root.assign(n, kNone);
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t root = findRoot(parent, static_cast<std::uint32_t>(i));
    if (comp_of_root[root] == kNone) comp_of_root[root] = next++;
    comp[i] = comp_of_root[root];
  }
  return next;
}

// Sorted union of two sorted id lists.
void mergeInto(std::vector<KeyframeId>& into, const std::vector<KeyframeId>& more) {
  if (more.empty()) return;
  // Appending newer keyframes (the usual case) needs no copy of a list that grows with the run.
  if (into.empty() || more.front() > into.back()) {
    into.insert(into.end(), more.begin(), more.end());
    return;
  }
  if (more.size() == 1) {
    const auto at = std::lower_bound(into.begin(), into.end(), more.front());
    if (at == into.end() || *at != more.front()) into.insert(at, more.front());
    return;
  }
  std::vector<KeyframeId> out;
  out.reserve(into.size() + more.size());
  std::set_union(into.begin(), into.end(), more.begin(), more.end(), std::back_inserter(out));
  into.swap(out);
}

// The cells (cubes of `cell` voxels) holding the voxels, packed, ascending.
std::vector<std::uint64_t> coarseCells(const std::vector<std::uint64_t>& voxels, int cell) {
  auto div = [cell](std::int32_t v) {
    return static_cast<std::int32_t>(v >= 0 ? v / cell : -((-v + cell - 1) / cell));
  };
  std::vector<std::uint64_t> out;
  out.reserve(voxels.size() / 4 + 1);
  for (const std::uint64_t k : voxels) {
    const VoxelKey v = PackedVoxelKey::unpack(k);
    out.push_back(PackedVoxelKey::pack(div(v.x), div(v.y), div(v.z)));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}
// No cell of a is a 26-neighbour of (or equal to) a cell of b: then every voxel of a is more
// than cell - 1 voxels from every voxel of b.
bool cellsApart(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b) {
  for (const std::uint64_t ka : a) {
    const VoxelKey c = PackedVoxelKey::unpack(ka);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          if (std::binary_search(b.begin(), b.end(),
                                 PackedVoxelKey::pack(c.x + dx, c.y + dy, c.z + dz)))
            return false;
        }
      }
    }
  }
  return true;
}
// At most n of the keys, evenly spaced (all when there are fewer).
std::vector<std::uint64_t> evenSample(const std::vector<std::uint64_t>& keys, std::size_t n) {
  if (keys.size() <= n) return keys;
  std::vector<std::uint64_t> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(keys[i * keys.size() / n]);
  return out;
}

bool sameObject(const Object3D& a, const Object3D& b) {
  return a.class_id == b.class_id && a.confidence == b.confidence && a.voxels == b.voxels &&
         a.centroid == b.centroid && a.aabb.min == b.aabb.min && a.aabb.max == b.aabb.max &&
         a.observation_count == b.observation_count && a.keyframes == b.keyframes &&
         a.first_seen == b.first_seen && a.last_seen == b.last_seen;
}

}  // namespace

const std::vector<std::string>& ObjectExtractorConfig::defaultStuffObjectClasses() {
  static const std::vector<std::string> names = {
      "banner",       "blanket",      "cardboard",
      "counter",      "curtain",      "door-stuff",
      "flower",       "fruit",        "house",
      "light",        "mirror-stuff", "pillow",
      "shelf",        "stairs",       "tent",
      "towel",        "window-blind", "window-other",
      "tree-merged",  "fence-merged", "cabinet-merged",
      "table-merged", "paper-merged", "food-other-merged",
      "rock-merged",  "rug-merged",   "building-other-merged"};
  return names;
}

void ObjectExtractorConfig::validate() const {
  if (tolerance_voxels < 1 || tolerance_voxels > 16) {
    throw std::invalid_argument(
        "object extractor: field 'tolerance_voxels' must be in [1, 16], got " +
        std::to_string(tolerance_voxels));
  }
  if (min_voxels < 1)
    throw std::invalid_argument("object extractor: field 'min_voxels' must be >= 1");
  for (const auto& [name, n] : min_voxels_by_class) {
    if (n < 1) {
      throw std::invalid_argument("object extractor: field 'min_voxels_by_class': '" + name +
                                  "' must be >= 1");
    }
  }
  if (!std::isfinite(min_probability) || min_probability < 0.0 || min_probability > 1.0) {
    throw std::invalid_argument("object extractor: field 'min_probability' must be in [0, 1]");
  }
  if (min_split_keyframes < 1) {
    throw std::invalid_argument("object extractor: field 'min_split_keyframes' must be >= 1");
  }
  if (!std::isfinite(split_fraction) || split_fraction < 0.0 || split_fraction > 1.0) {
    throw std::invalid_argument("object extractor: field 'split_fraction' must be in [0, 1]");
  }
  if (segment_samples < 1) {
    throw std::invalid_argument("object extractor: field 'segment_samples' must be >= 1");
  }
  if (segment_min_samples < 1) {
    throw std::invalid_argument("object extractor: field 'segment_min_samples' must be >= 1");
  }
  if (segment_gap_voxels < 0 || segment_gap_voxels > 64) {
    throw std::invalid_argument(
        "object extractor: field 'segment_gap_voxels' must be in [0, 64], got " +
        std::to_string(segment_gap_voxels));
  }
  if (segment_min_support < 1) {
    throw std::invalid_argument("object extractor: field 'segment_min_support' must be >= 1");
  }
  if (!std::isfinite(segment_majority) || segment_majority <= 0.5 || segment_majority > 1.0) {
    throw std::invalid_argument("object extractor: field 'segment_majority' must be in (0.5, 1]");
  }
}

ObjectExtractor::ObjectExtractor(const ObjectExtractorConfig& config, const LabelSpace& labels)
    : config_((config.validate(), config)),
      labels_(&labels),
      object_class_(labels.numClasses(), 0),
      memo_(std::size_t{1} << kProbabilityMemoBits, ProbabilityMemo{}) {
  if (config_.things_are_objects) {
    for (std::size_t c = 0; c < labels.numThingClasses(); ++c) object_class_[c] = 1;
  }
  const bool defaults =
      config_.stuff_object_classes == ObjectExtractorConfig::defaultStuffObjectClasses();
  for (const std::string& name : config_.stuff_object_classes) {
    const auto c = labels.classId(name);
    if (!c) {
      if (defaults) continue;
      throw std::invalid_argument(
          "object extractor: field 'stuff_object_classes': unknown class '" + name + "'");
    }
    object_class_[static_cast<std::size_t>(*c)] = 1;
  }
  for (const std::string& name : config_.excluded_classes) {
    const auto c = labels.classId(name);
    if (!c) {
      throw std::invalid_argument("object extractor: field 'excluded_classes': unknown class '" +
                                  name + "'");
    }
    object_class_[static_cast<std::size_t>(*c)] = 0;
  }
  if (!config_.min_voxels_by_class.empty()) {
    min_voxels_of_class_.assign(labels.numClasses(),
                                static_cast<std::uint32_t>(config_.min_voxels));
    for (const auto& [name, n] : config_.min_voxels_by_class) {
      const auto c = labels.classId(name);
      if (!c) {
        throw std::invalid_argument(
            "object extractor: field 'min_voxels_by_class': unknown class '" + name + "'");
      }
      min_voxels_of_class_[static_cast<std::size_t>(*c)] = static_cast<std::uint32_t>(n);
    }
  }
}

std::optional<ObjectId> ObjectExtractor::objectAt(const VoxelKey& key) const {
  if (!PackedVoxelKey::representable(key)) return std::nullopt;
  return objectAtPacked(PackedVoxelKey::pack(key));
}

std::optional<ObjectId> ObjectExtractor::objectAtPacked(std::uint64_t packed_key) const {
  const VoxelState* st = voxel_state_.find(packed_key);
  if (st == nullptr || (st->id & kFragmentBit)) return std::nullopt;
  return st->id;
}

void ObjectExtractor::beginStep() {
  ++step_serial_;
  changed_voxels_.clear();
  changed_all_ = false;
}

const Object3D* ObjectExtractor::object(ObjectId id) const {
  auto it = objects_.find(id);
  return it == objects_.end() ? nullptr : &it->second;
}

double ObjectExtractor::memoProbability(const LabelFusion& fusion, const ClassWeight* weights,
                                        int count, int best) {
  if (fusion.logRatio() != memo_log_ratio_ || fusion.numClasses() != memo_classes_) {
    std::fill(memo_.begin(), memo_.end(), ProbabilityMemo{});
    memo_log_ratio_ = fusion.logRatio();
    memo_classes_ = fusion.numClasses();
  }
  std::uint32_t w[SemanticVoxelMap::kInlineLabels] = {0, 0, 0};
  for (int k = 0; k < count; ++k) w[k] = weights[k].weight;
  const std::uint64_t h = (w[0] * 0x9E3779B97F4A7C15ULL) ^ (w[1] * 0xC2B2AE3D27D4EB4FULL) ^
                          (w[2] * 0x165667B19E3779F9ULL) ^
                          (static_cast<std::uint64_t>(count * 4 + best) * 0x27D4EB2F165667C5ULL);
  ProbabilityMemo& m = memo_[static_cast<std::size_t>(h >> (64 - kProbabilityMemoBits))];
  if (m.count == count && m.best == best && m.w[0] == w[0] && m.w[1] == w[1] && m.w[2] == w[2]) {
    return m.p;
  }
  // probabilityOf depends on the weights in slot order and on which one is the argmax only.
  const double p =
      fusion.probabilityOf(weights[best].class_id, std::span<const ClassWeight>(weights, count));
  m = ProbabilityMemo{
      {w[0], w[1], w[2]}, static_cast<std::uint8_t>(count), static_cast<std::uint8_t>(best), p};
  return p;
}

// The record of one object voxel, from its argmax class and posterior.
[[gnu::always_inline]] inline void ObjectExtractor::fillRecord(std::uint64_t key,
                                                               std::uint64_t weight,
                                                               std::uint32_t keyframes,
                                                               double probability, ClassId class_id,
                                                               CVoxel& out) {
  out.key = key;
  out.weight = weight;
  out.keyframes = keyframes;
  out.probability_q = static_cast<std::uint32_t>(
      std::lround(std::clamp(probability, 0.0, 1.0) * kProbabilityScale));
  out.class_id = static_cast<std::uint16_t>(class_id);
  out.cut = 0;
  out.grew = 0;
}

[[gnu::always_inline]] inline bool ObjectExtractor::makeRecord(const SemanticVoxelMap& map,
                                                               std::uint64_t key,
                                                               const SemanticVoxelMap::VoxelData& d,
                                                               CVoxel& out) {
  if (d.flags & SemanticVoxelMap::VoxelData::kOverflow) return makeRecordOverflow(map, key, d, out);
  // Argmax from the integer weights first (ties: lower class id; the slots ascend by class id);
  // the posterior only for object classes.
  ClassWeight weights[SemanticVoxelMap::kInlineLabels];
  int count = 0, best_slot = -1;
  std::uint32_t best_w = 0;
  std::uint64_t total = 0;
  for (; count < SemanticVoxelMap::kInlineLabels && d.cls[count] != SemanticVoxelMap::kNoSlotClass;
       ++count) {
    const ClassWeight cw{static_cast<ClassId>(d.cls[count]), d.w[count]};
    weights[count] = cw;
    total += cw.weight;
    if (cw.weight > best_w ||
        (cw.weight == best_w && best_slot >= 0 && cw.class_id < weights[best_slot].class_id)) {
      best_w = cw.weight;
      best_slot = count;
    }
  }
  if (best_slot < 0 || !isObjectClass(weights[best_slot].class_id)) return false;
  const double p = memoProbability(map.fusion(), weights, count, best_slot);
  if (p < config_.min_probability) return false;
  fillRecord(key, total, d.keyframes, p, weights[best_slot].class_id, out);
  return true;
}

// A voxel with more classes than the inline slots: the exact weights from the map.
bool ObjectExtractor::makeRecordOverflow(const SemanticVoxelMap& map, std::uint64_t key,
                                         const SemanticVoxelMap::VoxelData& d, CVoxel& out) {
  // The argmax sits in the inline slots (they hold the heaviest classes): most voxels with an
  // overflow are walls and floors seen by many keyframes, rejected here without its lookup.
  if (!isObjectClass(map.classOf(key, d))) return false;
  std::vector<ClassWeight>& weights = weights_;
  map.classWeightsOf(key, d, weights);
  std::uint32_t best_w = 0;
  ClassId best = kNoClass;
  std::uint64_t total = 0;
  for (const ClassWeight& cw : weights) {
    total += cw.weight;
    if (cw.weight > best_w || (cw.weight == best_w && cw.class_id < best)) {
      best_w = cw.weight;
      best = cw.class_id;
    }
  }
  if (!isObjectClass(best)) return false;
  const double p = map.fusion().probabilityOf(best, weights);
  if (p < config_.min_probability) return false;
  fillRecord(key, total, d.keyframes, p, best, out);
  return true;
}

ObjectExtractor::KeyframeDelta ObjectExtractor::syncKeyframes(const SemanticVoxelMap& map) {
  KeyframeDelta delta;
  const std::vector<KeyframeId>& journal = map.keyframesAdded();
  if (synced_map_ == &map && synced_instance_ == map.instanceId() &&
      synced_edits_ == map.keyframeEdits() && synced_added_ <= journal.size() &&
      known_keyframes_.size() + (journal.size() - synced_added_) == map.numKeyframes()) {
    // Nothing removed or moved since the last sync: the keyframes are the known ones plus the
    // journal's new entries. (The walk below looked up every keyframe's pose on each step.)
    delta.added.assign(journal.begin() + static_cast<std::ptrdiff_t>(synced_added_), journal.end());
    std::sort(delta.added.begin(), delta.added.end());
    const std::size_t old_size = known_keyframes_.size();
    for (const KeyframeId id : delta.added)
      known_keyframes_.push_back(KnownKeyframe{id, *map.pose(id)});
    const auto byId = [](const KnownKeyframe& a, const KnownKeyframe& b) { return a.id < b.id; };
    if (old_size > 0 && !delta.added.empty() &&
        delta.added.front() < known_keyframes_[old_size - 1].id) {
      std::inplace_merge(known_keyframes_.begin(),
                         known_keyframes_.begin() + static_cast<std::ptrdiff_t>(old_size),
                         known_keyframes_.end(), byId);
    }
    synced_added_ = journal.size();
    return delta;
  }
  synced_map_ = &map;
  synced_instance_ = map.instanceId();
  synced_edits_ = map.keyframeEdits();
  synced_added_ = journal.size();
  const std::vector<KeyframeId> ids = map.keyframes();  // ascending
  std::vector<KnownKeyframe> now;
  now.reserve(ids.size());
  std::size_t j = 0;
  for (const KeyframeId id : ids) {
    const Isometry3 T = *map.pose(id);
    while (j < known_keyframes_.size() && known_keyframes_[j].id < id) {
      delta.removed_or_moved = true;
      ++j;
    }
    if (j < known_keyframes_.size() && known_keyframes_[j].id == id) {
      if (!(known_keyframes_[j].T_world_sensor.matrix() == T.matrix())) {
        delta.removed_or_moved = true;
      }
      ++j;
    } else {
      delta.added.push_back(id);
    }
    now.push_back(KnownKeyframe{id, T});
  }
  if (j < known_keyframes_.size()) delta.removed_or_moved = true;
  known_keyframes_.swap(now);
  return delta;
}

void ObjectExtractor::finishObject(Object3D& obj, const ObjectSums& sums, double s) const {
  const double n = static_cast<double>(obj.voxels.size());
  obj.confidence = static_cast<double>(sums.probability_q) / kProbabilityScale / n;
  if (sums.w > 0) {
    const double w = static_cast<double>(sums.w);
    obj.centroid = Vec3((static_cast<double>(sums.wx) / w + 0.5) * s,
                        (static_cast<double>(sums.wy) / w + 0.5) * s,
                        (static_cast<double>(sums.wz) / w + 0.5) * s);
  } else {
    // No observation weight at all (score-0 segments): the plain mean of the voxel centres.
    Vec3 c = Vec3::Zero();
    for (const VoxelKey& k : obj.voxels) c += voxelCenter(k, s);
    obj.centroid = c / n;
  }
  obj.observation_count = static_cast<std::uint32_t>(obj.keyframes.size());
  obj.first_seen = obj.keyframes.empty() ? 0 : obj.keyframes.front();
  obj.last_seen = obj.keyframes.empty() ? 0 : obj.keyframes.back();
}

ObjectUpdate ObjectExtractor::rebuild(const SemanticVoxelMap& map) { return rebuildImpl(map); }

namespace {
constexpr std::size_t kRunsAhead = 4;
void prefetchBytes(const void* p, std::size_t bytes) {
  const char* c = static_cast<const char*>(p);
  for (std::size_t off = 0; off < bytes; off += 64) __builtin_prefetch(c + off);
}
}  // namespace

void ObjectExtractor::scanFull(const SemanticVoxelMap& map) {
  using Table = VoxelBlockTable<SemanticVoxelMap::VoxelData>;
  const Table& table = map.voxelTable();
  scan_.clear();
  table.forEachBlock(
      [&](std::uint64_t key, std::uint64_t mask, const SemanticVoxelMap::VoxelData* run) {
        scan_.push_back(ScanBlock{key, mask, run});
      });
  sortByKey(scan_, scan_tmp_, /*drop=*/2);
  const std::size_t nb = scan_.size();
  // The old states, one lookup per block (random probes: prefetched ahead).
  scan_out_.resize(nb);
  constexpr std::size_t kAhead = 8;
  for (std::size_t b = 0; b < nb; ++b) {
    if (b + kAhead < nb) voxel_state_.prefetch(scan_[b + kAhead].key);
    ScanOut& o = scan_out_[b];
    o.object_mask = 0;
    o.state_run = voxel_state_.findBlock(scan_[b].key, o.state_mask);
  }
  // Key order is (x, y, z) = (X, x & 3, Y, y & 3, Z, z & 3) for block coordinates X, Y, Z: within
  // the blocks of one X (sorted by Y, Z), take each x & 3 in turn, and within it the blocks of one
  // Y for each y & 3; each such column of a block holds 4 voxels along z.
  std::vector<CVoxel>& vox = vox_;
  vox.clear();
  vox.reserve(table.size());
  std::vector<std::uint32_t>& groups = scan_groups_;
  for (std::size_t g0 = 0; g0 < nb;) {
    const std::uint64_t x_block = scan_[g0].key >> 44;
    std::size_t g1 = g0 + 1;
    while (g1 < nb && (scan_[g1].key >> 44) == x_block) ++g1;
    groups.clear();  // starts of the runs of equal (X, Y), then g1
    for (std::size_t b = g0; b < g1; ++b) {
      if (b == g0 || (scan_[b].key >> 23) != (scan_[b - 1].key >> 23)) {
        groups.push_back(static_cast<std::uint32_t>(b));
      }
    }
    groups.push_back(static_cast<std::uint32_t>(g1));
    // 1. The records of the group's blocks in block order: each run read front to back, the
    // runs and old states of the blocks ahead prefetched (they lie anywhere in the pools), into a
    // buffer that stays in cache. (sort_tmp_ and members_ are free during a full pass.)
    std::vector<CVoxel>& buffer = sort_tmp_;
    std::vector<std::uint32_t>& buffer_start = members_;
    buffer.clear();
    buffer_start.resize(g1 - g0);
    for (std::size_t b = g0; b < g1; ++b) {
      if (b + kRunsAhead < nb) {
        const ScanBlock& ahead = scan_[b + kRunsAhead];
        prefetchBytes(ahead.run, bitCount(ahead.mask) * sizeof(SemanticVoxelMap::VoxelData));
        const ScanOut& ahead_out = scan_out_[b + kRunsAhead];
        prefetchBytes(ahead_out.state_run, bitCount(ahead_out.state_mask) * sizeof(VoxelState));
      }
      const ScanBlock& blk = scan_[b];
      ScanOut& o = scan_out_[b];
      buffer_start[b - g0] = static_cast<std::uint32_t>(buffer.size());
      const SemanticVoxelMap::VoxelData* d = blk.run;
      for (std::uint64_t m = blk.mask; m != 0; m &= m - 1, ++d) {
        const unsigned local = static_cast<unsigned>(std::countr_zero(m));
        CVoxel c;
        if (!makeRecord(map, Table::voxelOf(blk.key, local), *d, c)) continue;
        c.old_id = ((o.state_mask >> local) & 1) ? o.state_run[rankBelow(o.state_mask, local)].id
                                                 : ObjectId{0};
        o.object_mask |= 1ULL << local;
        buffer.push_back(c);
      }
    }
    // 2. Out in key order, column by column (a column's records are adjacent in the buffer).
    for (unsigned xl = 0; xl < 4; ++xl) {
      for (std::size_t g = 0; g + 1 < groups.size(); ++g) {
        for (unsigned yl = 0; yl < 4; ++yl) {
          const unsigned column = xl * 4 + yl;
          const unsigned shift = column * 4;
          for (std::uint32_t b = groups[g]; b < groups[g + 1]; ++b) {
            ScanOut& o = scan_out_[b];
            o.column_start[column] = static_cast<std::uint32_t>(vox.size());
            const std::uint64_t nibble = (o.object_mask >> shift) & 15;
            if (nibble == 0) continue;
            const CVoxel* src =
                buffer.data() + buffer_start[b - g0] + rankBelow(o.object_mask, shift);
            vox.insert(vox.end(), src, src + bitCount(nibble));
          }
        }
      }
    }
    g0 = g1;
  }
}

std::uint32_t ObjectExtractor::scannedIndex(std::uint64_t key) const {
  using Table = VoxelBlockTable<SemanticVoxelMap::VoxelData>;
  const std::uint64_t block = Table::blockOf(key);
  const auto it = std::lower_bound(scan_.begin(), scan_.end(), block,
                                   [](const ScanBlock& b, std::uint64_t k) { return b.key < k; });
  if (it == scan_.end() || it->key != block) return kNone;
  const ScanOut& o = scan_out_[static_cast<std::size_t>(it - scan_.begin())];
  const unsigned local = Table::localOf(key);
  if (((o.object_mask >> local) & 1) == 0) return kNone;
  const unsigned column = local >> 2;
  const std::uint64_t below = (o.object_mask >> (column * 4)) & ((1ULL << (local & 3)) - 1);
  return o.column_start[column] + bitCount(below);
}

ObjectUpdate ObjectExtractor::rebuildImpl(const SemanticVoxelMap& map) {
  beginStep();
  const KeyframeDelta delta = syncKeyframes(map);
  syncWitnesses(map, delta, nullptr);
  scanFull(map);
  std::vector<CVoxel>& vox = vox_;
  // Cut edges from instance evidence.
  if (config_.split_instances && map.numSplitEdges() > 0) {
    map.forEachSplitEdge([&](const VoxelKey& a, const VoxelKey& b, std::uint32_t count) {
      if (count < config_.min_split_keyframes) return;
      const std::uint32_t ia = scannedIndex(PackedVoxelKey::pack(a));
      if (ia == kNone) return;
      const std::uint32_t ib = scannedIndex(PackedVoxelKey::pack(b));
      if (ib == kNone) return;
      CVoxel& va = vox[ia];
      CVoxel& vb = vox[ib];
      if (va.class_id != vb.class_id) return;
      if (static_cast<double>(count) <
          config_.split_fraction * std::min(va.keyframes, vb.keyframes))
        return;
      va.cut = vb.cut = 1;
    });
  }
  ObjectUpdate result;
  recluster(map, vox, {}, {}, /*full=*/true, /*exact_keyframes=*/true, delta, result);
  std::sort(result.added.begin(), result.added.end());
  std::sort(result.updated.begin(), result.updated.end());
  std::sort(result.removed.begin(), result.removed.end());
  return result;
}

ObjectUpdate ObjectExtractor::update(SemanticVoxelMap& map) {
  beginStep();
  ObjectUpdate result;
  const KeyframeDelta delta = syncKeyframes(map);
  std::vector<ObjectId> forced;  // clusters whose segment-split evidence changed
  syncWitnesses(map, delta, &forced);
  const DirtyVoxelSet& dirty = map.dirtyVoxels();
  if (dirty.empty() && forced.empty()) {
    watch(map);
    return result;
  }
  const auto mark = static_cast<std::uint32_t>(step_serial_);  // see VoxelState::mark
  const auto& table = map.voxelTable();
  const int tol = config_.tolerance_voxels;
  const bool exact_keyframes = delta.removed_or_moved;

  // 1. The dirty voxels as the map has them now. One that takes no part now and belonged to no
  // cluster before cannot change any link (most dirty floor and wall voxels): dropped.
  // Only the dirty voxels of object classes now or at the last update can take part or have a
  // state: when the map keeps that list for our classes (watchClasses(), set below), it replaces
  // the whole dirty set - mostly floor and wall voxels, each a cache miss to reject. It may
  // repeat a voxel (skipped through dirty_index_).
  const bool from_watched = dirty.watchedComplete() && dirty.watchedClasses() == object_class_;
  const std::vector<VoxelKey>& dirty_keys = dirty.keys();
  const std::vector<std::uint64_t>& watched_keys = dirty.watchedKeys();
  const std::size_t num_keys = from_watched ? watched_keys.size() : dirty_keys.size();
  auto keyAt = [&](std::size_t i) {
    return from_watched ? watched_keys[i] : PackedVoxelKey::pack(dirty_keys[i]);
  };
  resetScratch(dirty_index_, num_keys);
  dirty_.clear();
  // Each dirty record's state (nullptr: none), for step 3: the state table does not change
  // structurally before step 4, so the pointers stay valid and step 3 needs no second probe.
  std::vector<VoxelState*> dirty_state;
  dirty_state.reserve(num_keys);
  // Two-stage prefetch, as the map's applyAggregate: a key's block headers 16 ahead, then (the
  // headers cached by now) its records 8 ahead. Prefetching the headers alone left a cache miss
  // on every dirty voxel's record, a third of this function's time on a 900-keyframe tour.
  constexpr std::size_t kPrefetchHeader = 16;
  constexpr std::size_t kPrefetchRun = 8;
  for (std::size_t i = 0; i < num_keys; ++i) {
    if (i + kPrefetchHeader < num_keys) {
      const std::uint64_t ahead = keyAt(i + kPrefetchHeader);
      table.prefetch(ahead);
      voxel_state_.prefetch(ahead);
    }
    if (i + kPrefetchRun < num_keys) {
      const std::uint64_t ahead = keyAt(i + kPrefetchRun);
      table.prefetchRun(ahead);
      voxel_state_.prefetchRun(ahead);
    }
    const std::uint64_t k = keyAt(i);
    if (from_watched && dirty_index_.find(k) != nullptr) continue;  // listed again
    DirtyRecord r{};
    if (const auto* d = table.find(k)) r.takes_part = makeRecord(map, k, *d, r.rec);
    VoxelState* st = voxel_state_.find(k);
    if (!r.takes_part && st == nullptr) continue;
    if (st != nullptr) st->mark = mark;
    r.rec.key = k;
    r.rec.old_id = st ? st->id : 0;
    r.rec.grew = (r.takes_part && st && r.rec.keyframes > st->keyframes) ? 1 : 0;
    *dirty_index_.findOrInsert(k).first = static_cast<std::uint32_t>(dirty_.size());
    dirty_.push_back(r);
    dirty_state.push_back(st);
  }

  // 2. Cut flags. An edge's state depends on its split count and on both ends (class, keyframe
  // count), all of which change only at dirty voxels; so only ends of edges with a dirty end can
  // change their flag. Their new flag is the OR over all their edges.
  // The edges are found from their ends (the map indexes the voxels that end an edge), not by a
  // walk over every edge of the map: that walk grew with the map.
  // cut_candidates_ values: bit 0 the new flag, kDirtyEnd a candidate that is dirty itself.
  constexpr std::uint8_t kDirtyEnd = 2;
  resetScratch(cut_candidates_, 64);
  // With min_split_keyframes >= kStrongSplitKeyframes only strong edges are ever cut, and only
  // they need a look (a sixth of a long tour's edges). A weak edge of a clean voxel was weak at the
  // last update too: its count changes only with a keyframe that saw both ends, which makes both
  // dirty. So it neither cut before nor cuts now, and a clean voxel's flag changes only through a
  // strong edge to a dirty voxel; dirty voxels have their flags recomputed from scratch anyway.
  const bool strong_only = config_.min_split_keyframes >= SemanticVoxelMap::kStrongSplitKeyframes;
  auto forEachEdgeOf = [&](std::uint64_t k, auto&& f) {
    if (strong_only) {
      map.forEachStrongSplitEdgeOf(PackedVoxelKey::unpack(k), f);
    } else {
      map.forEachSplitEdgeOf(PackedVoxelKey::unpack(k), f);
    }
  };
  if (config_.split_instances && map.numSplitEdges() > 0) {
    // The edges met here are kept: they are all the edges of the dirty candidates, which the
    // second walk below then need not look up in the map again (a hash probe per edge).
    struct Edge {
      VoxelKey a, b;
      std::uint32_t count;
    };
    std::vector<Edge> dirty_edges;
    for (const DirtyRecord& r : dirty_) {
      const std::size_t before = dirty_edges.size();
      forEachEdgeOf(r.rec.key, [&](const VoxelKey& a, const VoxelKey& b, std::uint32_t count) {
        cut_candidates_.findOrInsert(PackedVoxelKey::pack(a));
        cut_candidates_.findOrInsert(PackedVoxelKey::pack(b));
        dirty_edges.push_back(Edge{a, b, count});
      });
      if (dirty_edges.size() != before) *cut_candidates_.find(r.rec.key) |= kDirtyEnd;
    }
    if (!cut_candidates_.empty()) {
      // Class and keyframe count of a voxel now; false when it takes no part.
      auto current = [&](std::uint64_t k, std::uint16_t& cls, std::uint32_t& kf) {
        if (const std::uint32_t* i = dirty_index_.find(k)) {
          const DirtyRecord& r = dirty_[*i];
          cls = r.rec.class_id;
          kf = r.rec.keyframes;
          return r.takes_part;
        }
        // Clean: as clustered last time (a clean voxel outside every cluster takes no part).
        const VoxelState* st = voxel_state_.find(k);
        if (st == nullptr) return false;
        cls = st->class_id;
        kf = st->keyframes;
        return true;
      };
      // Every edge with a candidate end (visited once from each such end: the flags are ORs).
      auto edge = [&](const VoxelKey& a, const VoxelKey& b, std::uint32_t count) {
        if (count < config_.min_split_keyframes) return;
        const std::uint64_t pa = PackedVoxelKey::pack(a), pb = PackedVoxelKey::pack(b);
        std::uint8_t* ca = cut_candidates_.find(pa);
        std::uint8_t* cb = cut_candidates_.find(pb);
        if (ca == nullptr && cb == nullptr) return;
        std::uint16_t cls_a = 0, cls_b = 0;
        std::uint32_t kf_a = 0, kf_b = 0;
        if (!current(pa, cls_a, kf_a) || !current(pb, cls_b, kf_b) || cls_a != cls_b) return;
        if (static_cast<double>(count) < config_.split_fraction * std::min(kf_a, kf_b)) return;
        if (ca) *ca |= 1;
        if (cb) *cb |= 1;
      };
      // (The flags are ORs over edges, so the order of the edges and repeats do not matter.)
      std::vector<std::uint64_t> candidates;
      candidates.reserve(cut_candidates_.size());
      cut_candidates_.forEach([&](std::uint64_t k, std::uint8_t c) {
        if (!(c & kDirtyEnd)) candidates.push_back(k);
      });
      for (const Edge& e : dirty_edges) edge(e.a, e.b, e.count);
      for (const std::uint64_t k : candidates) forEachEdgeOf(k, edge);
    }
  }
  auto newCut = [&](std::uint64_t k, bool is_dirty, std::uint8_t cached) -> std::uint8_t {
    if (const std::uint8_t* c = cut_candidates_.find(k)) return *c & 1;
    return is_dirty ? 0 : cached;
  };

  // 3. Topology seeds: voxels that joined, left, changed class or changed cut flag.
  std::vector<CVoxel> seeds;
  std::vector<std::uint8_t> is_seed(dirty_.size(), 0);
  for (std::size_t i = 0; i < dirty_.size(); ++i) {
    DirtyRecord& r = dirty_[i];
    const VoxelState* st = dirty_state[i];
    if (r.takes_part) r.rec.cut = newCut(r.rec.key, true, 0);
    if (!r.takes_part || st == nullptr || st->class_id != r.rec.class_id || st->cut != r.rec.cut) {
      is_seed[i] = 1;
      seeds.push_back(r.rec);  // (a voxel that left is a seed that takes no part)
      // One that left an object: its objectAt() answer changes (recluster() logs the rest).
      if (!r.takes_part && r.rec.old_id != 0 && !(r.rec.old_id & kFragmentBit)) {
        changed_voxels_.push_back(r.rec.key);
      }
    }
  }
  std::vector<std::uint8_t> seed_takes_part;
  for (std::size_t i = 0; i < dirty_.size(); ++i) {
    if (is_seed[i]) seed_takes_part.push_back(dirty_[i].takes_part ? 1 : 0);
  }
  // (A candidate is dirty exactly when it has kDirtyEnd: a dirty voxel is a candidate only as
  // an end of one of its own edges.)
  cut_candidates_.forEach([&](std::uint64_t k, std::uint8_t value) {
    if (value & kDirtyEnd) return;
    const std::uint8_t cut = value & 1;
    VoxelState* st = voxel_state_.find(k);
    if (st == nullptr || st->cut == cut) return;
    st->mark = mark;  // a seed
    CVoxel c{k, st->id, st->weight, st->keyframes, st->probability_q, st->class_id, cut, 0};
    seeds.push_back(c);
    seed_takes_part.push_back(1);
  });

  // 4. Re-cluster the old clusters the seeds touch: their own, and for seeds that take part,
  // every cluster within the tolerance (a link between two unchanged voxels existed before, so
  // they already shared a cluster: the region is closed under links).
  std::vector<ObjectId> old_ids = forced;
  if (!seeds.empty() || !forced.empty()) {
    // A seed's neighbours lie in at most 8 state blocks: probed through a block cache (the
    // table does not change here). A neighbour's id equal to the last one pushed is not pushed
    // again (old_ids is sorted and made unique below).
    BlockCache<VoxelState> neighbour_states(voxel_state_);
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      if (seeds[i].old_id) old_ids.push_back(seeds[i].old_id);
      if (!seed_takes_part[i]) continue;
      const VoxelKey c = PackedVoxelKey::unpack(seeds[i].key);
      for (int dx = -tol; dx <= tol; ++dx) {
        for (int dy = -tol; dy <= tol; ++dy) {
          for (int dz = -tol; dz <= tol; ++dz) {
            const VoxelKey nk{c.x + dx, c.y + dy, c.z + dz};
            if (!PackedVoxelKey::representable(nk)) continue;
            if (const VoxelState* st = neighbour_states.find(PackedVoxelKey::pack(nk))) {
              if (old_ids.empty() || old_ids.back() != st->id) old_ids.push_back(st->id);
            }
          }
        }
      }
    }
    // The parts of a cut component are linked to each other: all of them or none.
    if (!group_of_.empty()) {
      const std::size_t direct = old_ids.size();
      for (std::size_t i = 0; i < direct; ++i) {
        const auto g = group_of_.find(old_ids[i]);
        if (g == group_of_.end()) continue;
        const std::vector<ObjectId>& members = group_members_.at(g->second);
        old_ids.insert(old_ids.end(), members.begin(), members.end());
      }
    }
    std::sort(old_ids.begin(), old_ids.end());
    old_ids.erase(std::unique(old_ids.begin(), old_ids.end()), old_ids.end());
    std::vector<CVoxel>& vox = vox_;
    vox.clear();
    resetScratch(region_, seeds.size());
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      region_.findOrInsert(seeds[i].key);
      if (seed_takes_part[i]) vox.push_back(seeds[i]);
    }
    // The states of the old clusters' voxels through a block cache (the table does not change
    // during this gather), which also lets the state of a voxel some iterations ahead be
    // prefetched (re-clustered large objects: a cache miss each).
    BlockCache<VoxelState> states(voxel_state_);
    auto stateOf = [&](std::uint64_t k) -> const VoxelState* { return states.find(k); };
    constexpr std::size_t kStateAhead = 8;
    for (const ObjectId id : old_ids) {
      const std::vector<VoxelKey>& keys =
          (id & kFragmentBit) ? fragments_.at(id).voxels : objects_.at(id).voxels;
      for (std::size_t j = 0; j < keys.size(); ++j) {
        if (j + kStateAhead < keys.size()) {
          if (const VoxelState* ahead = stateOf(PackedVoxelKey::pack(keys[j + kStateAhead])))
            __builtin_prefetch(ahead);
        }
        const std::uint64_t k = PackedVoxelKey::pack(keys[j]);
        // Every voxel of a cluster has a state; seeds and dirty voxels carry this step's mark
        // (step 1, step 3), so an unmarked one is neither and needs no probe of region_ and
        // dirty_index_ (hash tables the size of the dirty set: a cache miss each).
        const VoxelState* st = stateOf(k);
        if (st == nullptr || st->mark == mark) {
          if (region_.find(k) != nullptr) continue;  // a seed, in already (or gone)
          if (const std::uint32_t* di = dirty_index_.find(k)) {
            vox.push_back(dirty_[*di].rec);  // dirty, same class and cut: takes part
            continue;
          }
        }
        if (st == nullptr) throw std::logic_error("object extractor: cluster voxel without state");
        vox.push_back(CVoxel{k, st->id, st->weight, st->keyframes, st->probability_q, st->class_id,
                             newCut(k, false, st->cut), 0});
      }
    }
    // The voxels of the old clusters that are not in vox: the seeds that left.
    std::vector<std::uint64_t> left;
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      if (!seed_takes_part[i] && seeds[i].old_id != 0) left.push_back(seeds[i].key);
    }
    recluster(map, vox, old_ids, left, /*full=*/false, exact_keyframes, delta, result);
  }

  // 5. Re-observed voxels of objects not re-clustered: patch the object's sums in place.
  std::map<ObjectId, std::vector<VoxelKey>> touched;  // object -> its voxels that gained views
  for (std::size_t i = 0; i < dirty_.size(); ++i) {
    if (is_seed[i]) continue;
    const CVoxel& r = dirty_[i].rec;
    if (std::binary_search(old_ids.begin(), old_ids.end(), r.old_id)) continue;
    VoxelState* stp = voxel_state_.find(r.key);
    if (stp == nullptr) throw std::logic_error("object extractor: clustered voxel without state");
    VoxelState& st = *stp;
    if (!(st.id & kFragmentBit)) {
      ObjectSums& sums = sums_.at(st.id);
      const VoxelKey k = PackedVoxelKey::unpack(r.key);
      sums.w -= st.weight;
      sums.w += r.weight;
      const Int128 dw = static_cast<Int128>(r.weight) - static_cast<Int128>(st.weight);
      sums.wx += dw * k.x;
      sums.wy += dw * k.y;
      sums.wz += dw * k.z;
      sums.probability_q -= st.probability_q;
      sums.probability_q += r.probability_q;
      auto& grew = touched[st.id];
      if (r.grew) grew.push_back(k);
    }
    st.weight = r.weight;
    st.probability_q = r.probability_q;
    st.keyframes = r.keyframes;
  }
  const double s = map.voxelSize();
  for (auto& [id, grew] : touched) {
    Object3D& obj = objects_.at(id);
    // What decides "updated" (the voxels do not change here: no copy of them).
    const double confidence_before = obj.confidence;
    const Vec3 centroid_before = obj.centroid;
    std::vector<KeyframeId> keyframes_before;
    const std::size_t num_keyframes_before = obj.keyframes.size();
    if (exact_keyframes) {
      keyframes_before.swap(obj.keyframes);
      obj.keyframes = map.keyframesObserving(obj.voxels);
    } else if (!grew.empty()) {
      // Only keyframes added since the last update can have raised a count.
      if (delta.added.size() == 1) {
        mergeInto(obj.keyframes, delta.added);
      } else {
        std::sort(grew.begin(), grew.end());
        mergeInto(obj.keyframes, map.keyframesObserving(grew));
      }
    }
    finishObject(obj, sums_.at(id), s);
    // Without exact_keyframes the list only gains keyframes: changed iff it grew.
    const bool keyframes_changed = exact_keyframes ? obj.keyframes != keyframes_before
                                                   : obj.keyframes.size() != num_keyframes_before;
    if (obj.confidence != confidence_before || obj.centroid != centroid_before ||
        keyframes_changed) {
      result.updated.push_back(id);
    }
  }
  std::sort(result.added.begin(), result.added.end());
  std::sort(result.updated.begin(), result.updated.end());
  result.updated.erase(std::unique(result.updated.begin(), result.updated.end()),
                       result.updated.end());
  std::sort(result.removed.begin(), result.removed.end());
  map.clearDirty();
  watch(map);
  return result;
}

void ObjectExtractor::recluster(const SemanticVoxelMap& map, std::vector<CVoxel>& vox,
                                const std::vector<ObjectId>& old_ids,
                                const std::vector<std::uint64_t>& left, bool full,
                                bool exact_keyframes, const KeyframeDelta& delta,
                                ObjectUpdate& result) {
  if (!full) sortByKey(vox, sort_tmp_);
  const std::size_t n = vox.size();
  std::size_t num_comp = clusterSorted(vox, config_.tolerance_voxels, config_.split_instances,
                                       parent_, comp_, comp_of_root_);
  split_groups_.clear();
  if (config_.split_segments && !samples_.empty()) num_comp = splitBySegments(vox, num_comp);
  // Component sizes, then one pass in key order (a component's voxels come in key order, so no
  // per-component gather through an index): each component's voxels, and for objects their exact
  // sums, box and overlaps with the old objects (fragments do not pass on ids).
  std::vector<std::uint32_t> comp_size(num_comp, 0);
  for (std::size_t i = 0; i < n; ++i) ++comp_size[comp_[i]];
  // A component's size threshold (one class per component): min_voxels or its class's exception.
  std::vector<std::uint32_t> comp_min;
  if (!min_voxels_of_class_.empty()) {
    comp_min.resize(num_comp);
    for (std::size_t i = 0; i < n; ++i) comp_min[comp_[i]] = min_voxels_of_class_[vox[i].class_id];
  }
  auto tooSmall = [&](std::size_t c) {
    return comp_size[c] < (comp_min.empty() ? config_.min_voxels : comp_min[c]);
  };
  struct Gathered {
    std::vector<VoxelKey> voxels;
    ObjectSums sums;
    VoxelKey lo, hi;
    std::uint16_t class_id = 0;
  };
  std::vector<Gathered> gathered(num_comp);
  for (std::size_t c = 0; c < num_comp; ++c) gathered[c].voxels.reserve(comp_size[c]);
  struct Overlap {
    ObjectId id;
    std::uint32_t n;
    std::uint32_t next;  // the component's next overlap, or kNone
  };
  std::vector<Overlap> overlaps;
  std::vector<std::uint32_t> overlap_head(num_comp, kNone);
  for (std::size_t i = 0; i < n; ++i) {
    const CVoxel& v = vox[i];
    const std::uint32_t c = comp_[i];
    Gathered& g = gathered[c];
    const VoxelKey k = PackedVoxelKey::unpack(v.key);
    g.voxels.push_back(k);
    if (tooSmall(c)) continue;
    if (g.voxels.size() == 1) {
      g.lo = g.hi = k;
      g.class_id = v.class_id;
    } else {
      g.lo = VoxelKey{std::min(g.lo.x, k.x), std::min(g.lo.y, k.y), std::min(g.lo.z, k.z)};
      g.hi = VoxelKey{std::max(g.hi.x, k.x), std::max(g.hi.y, k.y), std::max(g.hi.z, k.z)};
    }
    ObjectSums& sums = g.sums;
    sums.w += v.weight;
    sums.wx += static_cast<Int128>(v.weight) * k.x;
    sums.wy += static_cast<Int128>(v.weight) * k.y;
    sums.wz += static_cast<Int128>(v.weight) * k.z;
    sums.probability_q += v.probability_q;
    const ObjectId id = v.old_id;
    if (id == 0 || (id & kFragmentBit)) continue;
    std::uint32_t o = overlap_head[c];
    while (o != kNone && overlaps[o].id != id) o = overlaps[o].next;
    if (o == kNone) {
      overlaps.push_back(Overlap{id, 1, overlap_head[c]});
      overlap_head[c] = static_cast<std::uint32_t>(overlaps.size() - 1);
    } else {
      ++overlaps[o].n;
    }
  }
  // Members of each component in key order, for the keyframe bookkeeping of an incremental pass.
  if (!exact_keyframes) {
    member_start_.assign(num_comp + 1, 0);
    for (std::size_t c = 0; c < num_comp; ++c)
      member_start_[c + 1] = member_start_[c] + comp_size[c];
    members_.resize(n);
    std::vector<std::uint32_t> fill(member_start_.begin(), member_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members_[fill[comp_[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Ids: each component takes the old object it overlaps most; each old id goes once.
  struct Candidate {
    std::uint32_t overlap;
    ObjectId old_id;
    std::uint32_t comp;
  };
  std::vector<Candidate> candidates;
  candidates.reserve(overlaps.size());
  for (std::size_t c = 0; c < num_comp; ++c) {
    for (std::uint32_t o = overlap_head[c]; o != kNone; o = overlaps[o].next) {
      candidates.push_back(Candidate{overlaps[o].n, overlaps[o].id, static_cast<std::uint32_t>(c)});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.overlap != b.overlap) return a.overlap > b.overlap;
    if (a.old_id != b.old_id) return a.old_id < b.old_id;
    return a.comp < b.comp;
  });
  std::vector<ObjectId> comp_id(num_comp, 0);
  std::unordered_set<ObjectId> taken;
  for (const Candidate& cand : candidates) {
    if (comp_id[cand.comp] != 0 || taken.count(cand.old_id)) continue;
    comp_id[cand.comp] = cand.old_id;
    taken.insert(cand.old_id);
  }

  // Take out the old clusters.
  std::map<ObjectId, Object3D> previous;
  if (full) {
    previous.swap(objects_);
    sums_.clear();
    fragments_.clear();
    group_of_.clear();
    group_members_.clear();
  } else {
    for (const ObjectId id : old_ids) {
      if (const auto g = group_of_.find(id); g != group_of_.end()) {
        group_members_.erase(g->second);
        group_of_.erase(g);
      }
      // Their voxels' states stay: those in vox are overwritten below, the rest (`left`) erased.
      if (id & kFragmentBit) {
        if (fragments_.erase(id) == 0) throw std::logic_error("object extractor: unknown fragment");
      } else {
        auto node = objects_.extract(id);
        if (node.empty()) throw std::logic_error("object extractor: unknown object");
        sums_.erase(id);
        previous.emplace(id, std::move(node.mapped()));
      }
    }
  }

  // Ids of the new clusters (objects in component order, as before), then every voxel's state
  // in key order: the table writes are random, so they are prefetched well ahead.
  std::vector<ObjectId> cluster_id(num_comp);
  for (std::size_t c = 0; c < num_comp; ++c) {
    if (tooSmall(c)) {
      cluster_id[c] = kFragmentBit | next_fragment_id_++;
    } else {
      cluster_id[c] = comp_id[c] != 0 ? comp_id[c] : next_id_++;
    }
  }
  for (const std::vector<std::uint32_t>& parts : split_groups_) {
    const std::uint64_t g = next_group_++;
    std::vector<ObjectId>& members = group_members_[g];
    for (const std::uint32_t c : parts) {
      members.push_back(cluster_id[c]);
      group_of_[cluster_id[c]] = g;
    }
  }
  // The change log: every voxel of vox whose objectAt() answer differs from before.
  if (full) {
    changed_all_ = true;
  } else {
    auto asObject = [](ObjectId id) { return (id & kFragmentBit) ? ObjectId{0} : id; };
    for (std::size_t i = 0; i < n; ++i) {
      if (asObject(vox[i].old_id) != asObject(cluster_id[comp_[i]])) {
        changed_voxels_.push_back(vox[i].key);
      }
    }
  }
  auto stateOf = [&](std::size_t i) {
    const CVoxel& v = vox[i];
    return VoxelState{
        cluster_id[comp_[i]], v.weight, v.probability_q, v.keyframes, v.class_id, v.cut, 0};
  };
  if (full) {
    // A fresh table, a block at a time (the scan's blocks, in their mask-bit order).
    voxel_state_.clearKeepCapacity();
    for (std::size_t b = 0; b < scan_.size(); ++b) {
      const ScanOut& o = scan_out_[b];
      if (o.object_mask == 0) continue;
      VoxelState* run = voxel_state_.insertBlock(scan_[b].key, o.object_mask);
      for (unsigned column = 0; column < 16; ++column) {
        std::uint32_t i = o.column_start[column];
        for (std::uint64_t m = (o.object_mask >> (column * 4)) & 15; m != 0; m &= m - 1) {
          *run++ = stateOf(i++);
        }
      }
    }
  } else {
    // In place: most of vox had a state already (erasing the old clusters' states and inserting
    // them again moved every run twice). Then the voxels of the old clusters not in vox go.
    // Those that have one are written through a block cache first (vox is in key order; no
    // insertion moves a run meanwhile), then the rest inserted.
    constexpr std::size_t kAhead = 8;
    BlockCache<VoxelState> states(voxel_state_);
    std::vector<std::uint32_t> missing;
    for (std::size_t i = 0; i < n; ++i) {
      if (i + kAhead < n) {
        if (VoxelState* ahead = states.find(vox[i + kAhead].key)) __builtin_prefetch(ahead, 1);
      }
      if (VoxelState* st = states.find(vox[i].key)) {
        *st = stateOf(i);
      } else {
        missing.push_back(static_cast<std::uint32_t>(i));
      }
    }
    for (const std::uint32_t i : missing) *voxel_state_.findOrInsert(vox[i].key).first = stateOf(i);
    for (const std::uint64_t k : left) voxel_state_.erase(k);
  }

  const double s = map.voxelSize();
  std::vector<ObjectId> whole;  // old objects entirely inside the component
  std::vector<VoxelKey> rest, grew;
  std::vector<ObjectId> kept;  // old ids passed on
  for (std::size_t c = 0; c < num_comp; ++c) {
    Gathered& g = gathered[c];
    const std::size_t size = comp_size[c];
    if (tooSmall(c)) {
      fragments_[cluster_id[c]].voxels = std::move(g.voxels);
      continue;
    }
    const ObjectId id = cluster_id[c];
    Object3D obj;
    obj.id = id;
    obj.class_id = g.class_id;
    obj.voxels = std::move(g.voxels);
    const ObjectSums& sums = g.sums;
    obj.aabb.min = Vec3(g.lo.x * s, g.lo.y * s, g.lo.z * s);
    obj.aabb.max = Vec3((g.hi.x + 1) * s, (g.hi.y + 1) * s, (g.hi.z + 1) * s);
    if (exact_keyframes) {
      obj.keyframes = map.keyframesObserving(obj.voxels);
    } else {
      // Keyframes were only added: an old object wholly inside keeps its observers; the new
      // keyframes are found from raised keyframe counts; voxels new to the object are queried.
      whole.clear();
      for (std::uint32_t o = overlap_head[c]; o != kNone; o = overlaps[o].next) {
        if (overlaps[o].n == previous.at(overlaps[o].id).voxels.size()) {
          whole.push_back(overlaps[o].id);
        }
      }
      rest.clear();
      grew.clear();
      const std::uint32_t* mb = members_.data() + member_start_[c];
      for (std::size_t j = 0; j < size; ++j) {
        const CVoxel& v = vox[mb[j]];
        const bool in_whole = v.old_id != 0 && !(v.old_id & kFragmentBit) &&
                              std::find(whole.begin(), whole.end(), v.old_id) != whole.end();
        if (!in_whole) {
          rest.push_back(obj.voxels[j]);
        } else if (v.grew) {
          grew.push_back(obj.voxels[j]);
        }
      }
      for (const ObjectId w : whole) mergeInto(obj.keyframes, previous.at(w).keyframes);
      if (!grew.empty()) {
        if (delta.added.size() == 1) {
          mergeInto(obj.keyframes, delta.added);
        } else {
          mergeInto(obj.keyframes, map.keyframesObserving(grew));
        }
      }
      if (!rest.empty()) mergeInto(obj.keyframes, map.keyframesObserving(rest));
    }
    finishObject(obj, sums, s);
    if (comp_id[c] == 0) {
      result.added.push_back(id);
    } else {
      // (Kept in `previous` until the end: another component may still need its size.)
      if (!sameObject(previous.at(id), obj)) result.updated.push_back(id);
      kept.push_back(id);
    }
    sums_.emplace(id, sums);
    objects_.emplace(id, std::move(obj));
  }
  std::sort(kept.begin(), kept.end());
  for (const auto& [id, obj] : previous) {
    if (!std::binary_search(kept.begin(), kept.end(), id)) result.removed.push_back(id);
  }
}

SegmentSplitRule ObjectExtractor::splitRule() const {
  SegmentSplitRule rule;
  rule.tolerance_voxels = config_.tolerance_voxels;
  rule.min_samples = config_.segment_min_samples;
  rule.min_support = config_.segment_min_support;
  rule.majority = config_.segment_majority;
  return rule;
}

void ObjectExtractor::lookupClusters(const KeyframeWitnesses& w, std::vector<ObjectId>& out) const {
  for (const auto& samples : w.segments) {
    for (const std::uint64_t k : samples) {
      if (const VoxelState* st = voxel_state_.find(k)) out.push_back(st->id);
    }
  }
}

void ObjectExtractor::indexWitnesses(KeyframeId id, const KeyframeWitnesses& w) {
  for (std::size_t s = 0; s < w.segments.size(); ++s) {
    for (const std::uint64_t k : w.segments[s]) samples_.add(k, id, static_cast<std::uint32_t>(s));
  }
}

void ObjectExtractor::syncWitnesses(const SemanticVoxelMap& map, const KeyframeDelta& delta,
                                    std::vector<ObjectId>* forced) {
  if (!config_.split_segments) return;
  bool reindex = false;
  std::vector<KeyframeId> added;
  // witnesses_ holds the keyframes of the last sync at their poses then, which is what
  // known_keyframes_ held before syncKeyframes(): when none was removed or moved since, the new
  // ones are delta.added (ascending) and no walk over every keyframe is needed (it grew with the
  // run: a pose lookup in the map per keyframe).
  if (!delta.removed_or_moved) {
    added = delta.added;
  } else {
    collectWitnessChanges(map, forced, reindex, added);
  }
  addWitnesses(map, forced, reindex, added);
}

void ObjectExtractor::collectWitnessChanges(const SemanticVoxelMap& map,
                                            std::vector<ObjectId>* forced, bool& reindex,
                                            std::vector<KeyframeId>& added) {
  // Gone or moved keyframes first (their clusters as they are now).
  for (auto it = witnesses_.begin(); it != witnesses_.end();) {
    const auto T = map.pose(it->first);
    if (T && T->matrix() == it->second.T_world_sensor.matrix()) {
      ++it;
      continue;
    }
    if (forced) lookupClusters(it->second, *forced);
    reindex = true;
    if (T) added.push_back(it->first);
    it = witnesses_.erase(it);
    paired_stale_ = true;
  }
  // Keyframes new to the extractor (known_keyframes_ is already the map's list).
  for (const KnownKeyframe& k : known_keyframes_) {
    if (!witnesses_.count(k.id)) added.push_back(k.id);
  }
  std::sort(added.begin(), added.end());
  added.erase(std::unique(added.begin(), added.end()), added.end());
}

void ObjectExtractor::addWitnesses(const SemanticVoxelMap& map, std::vector<ObjectId>* forced,
                                   bool reindex, const std::vector<KeyframeId>& added) {
  for (const KeyframeId id : added) {
    // Every voxel of the segments for the gap test (a sparse sample would see gaps inside one
    // object), then segment_samples of them, evenly spaced in key order, kept as evidence.
    const auto samples = map.sameClassSegmentSamples(id, std::size_t{1} << 24);
    KeyframeWitnesses w;
    w.T_world_sensor = *map.pose(id);
    std::vector<std::vector<std::uint64_t>> cells(samples.size());
    const int cell = config_.segment_gap_voxels + 1;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (!isObjectClass(samples[i].class_id)) continue;
      cells[i] = coarseCells(samples[i].voxels, cell);
    }
    std::vector<int> slot(samples.size(), -1);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (!isObjectClass(samples[i].class_id) ||
          samples[i].voxels.size() < config_.segment_min_samples)
        continue;
      for (std::size_t j = i + 1; j < samples.size(); ++j) {
        if (samples[j].class_id != samples[i].class_id ||
            samples[j].voxels.size() < config_.segment_min_samples)
          continue;
        if (!cellsApart(cells[i], cells[j])) continue;
        for (const std::size_t k : {i, j}) {
          if (slot[k] < 0) {
            slot[k] = static_cast<int>(w.segments.size());
            w.segments.push_back(evenSample(samples[k].voxels, config_.segment_samples));
          }
        }
        w.pairs.emplace_back(static_cast<std::uint32_t>(slot[i]),
                             static_cast<std::uint32_t>(slot[j]));
      }
    }
    if (forced) lookupClusters(w, *forced);
    auto [pos, inserted] = witnesses_.emplace(id, std::move(w));
    if (inserted && !pos->second.pairs.empty()) {
      // (Keyframes mostly come in id order: appended.)
      if (paired_.empty() || paired_.back().first < id) {
        paired_.emplace_back(id, &pos->second);
      } else {
        paired_stale_ = true;
      }
    }
    if (!reindex) indexWitnesses(id, pos->second);
  }
  if (reindex) {
    samples_.clear();
    for (const auto& [id, w] : witnesses_) indexWitnesses(id, w);
  }
}

std::size_t ObjectExtractor::splitBySegments(const std::vector<CVoxel>& vox, std::size_t num_comp) {
  const std::size_t n = vox.size();
  // Samples inside the clustered voxels: (component, keyframe, segment, voxel).
  struct Hit {
    std::uint32_t comp;
    KeyframeId keyframe;
    std::uint32_t segment;
    std::uint32_t voxel;
  };
  if (paired_stale_ || paired_of_ != &witnesses_) {
    paired_.clear();
    for (const auto& [id, w] : witnesses_) {
      if (!w.pairs.empty()) paired_.emplace_back(id, &w);
    }
    paired_stale_ = false;
    paired_of_ = &witnesses_;
  }
  std::vector<Hit> hits;
  KeyframeId max_keyframe = 0;
  std::uint32_t max_segment = 0;
  // (The order of a voxel's samples does not matter: the hits are sorted by all four fields,
  // which no two hits share.)
  SegmentSampleIndex::Reader reader(samples_);
  auto addHits = [&](std::uint64_t key, std::size_t i) {
    reader.forEach(key, [&](const SegmentSampleIndex::Sample& sample) {
      hits.push_back(Hit{comp_[i], sample.keyframe, sample.segment, static_cast<std::uint32_t>(i)});
      max_keyframe = std::max(max_keyframe, sample.keyframe);
      max_segment = std::max(max_segment, sample.segment);
    });
  };
  const bool in_voxel_order = samples_.numKeys() >= n / 8;  // hits come by ascending voxel
  if (!in_voxel_order) {
    // Fewer samples than voxels (a full pass): find each sample's voxel (vox is in key order).
    samples_.forEachKey([&](std::uint64_t key) {
      const auto it = std::lower_bound(vox.begin(), vox.end(), key,
                                       [](const CVoxel& v, std::uint64_t k) { return v.key < k; });
      if (it != vox.end() && it->key == key)
        addHits(key, static_cast<std::size_t>(it - vox.begin()));
    });
  } else {
    // In key order: one probe per block of the index (prefetched ahead) and the samples of a
    // block's voxels side by side (a probe per voxel and a node per sample missed the cache on a
    // long tour).
    constexpr std::size_t kAhead = 16;
    for (std::size_t i = 0; i < n; ++i) {
      if (i + kAhead < n) samples_.prefetch(vox[i + kAhead].key);
      addHits(vox[i].key, i);
    }
  }
  if (hits.empty()) return num_comp;
  // Sorted by (component, keyframe, segment, voxel). The four fields mostly fit one 64-bit key:
  // then a radix sort (the comparator sort was a fifth of the split on a long tour).
  const int voxel_bits = std::bit_width(n - 1);
  const int segment_bits = std::bit_width(max_segment);
  const int keyframe_bits = std::bit_width(max_keyframe);
  const int comp_bits = std::bit_width(num_comp - 1);
  if (voxel_bits + segment_bits + keyframe_bits + comp_bits <= 64) {
    const int segment_shift = voxel_bits, keyframe_shift = segment_shift + segment_bits;
    const int comp_shift = keyframe_shift + keyframe_bits;
    std::vector<std::uint64_t> keys(hits.size()), scratch(hits.size());
    for (std::size_t h = 0; h < hits.size(); ++h) {
      const Hit& hit = hits[h];
      // A zero-width field is zero, and shifting it by up to 64 is avoided.
      keys[h] = (comp_bits > 0 ? std::uint64_t{hit.comp} << comp_shift : 0) |
                (keyframe_bits > 0 ? hit.keyframe << keyframe_shift : 0) |
                (segment_bits > 0 ? std::uint64_t{hit.segment} << segment_shift : 0) | hit.voxel;
    }
    // The sort is stable: hits gathered by ascending voxel need only the fields above it.
    radixSortBits(keys, scratch, in_voxel_order ? voxel_bits : 0, comp_shift + comp_bits);
    auto field = [](std::uint64_t key, int shift, int bits) {
      return bits == 0 ? std::uint64_t{0} : (key >> shift) & ((std::uint64_t{1} << bits) - 1);
    };
    for (std::size_t h = 0; h < hits.size(); ++h) {
      const std::uint64_t key = keys[h];
      hits[h] = Hit{static_cast<std::uint32_t>(field(key, comp_shift, comp_bits)),
                    field(key, keyframe_shift, keyframe_bits),
                    static_cast<std::uint32_t>(field(key, segment_shift, segment_bits)),
                    static_cast<std::uint32_t>(field(key, 0, voxel_bits))};
    }
  } else {
    std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
      if (a.comp != b.comp) return a.comp < b.comp;
      if (a.keyframe != b.keyframe) return a.keyframe < b.keyframe;
      if (a.segment != b.segment) return a.segment < b.segment;
      return a.voxel < b.voxel;
    });
  }
  // Voxels of each component in key order (vox is sorted), for local indices.
  std::vector<std::uint32_t> comp_size(num_comp, 0), local(n);
  for (std::size_t i = 0; i < n; ++i) local[i] = comp_size[comp_[i]]++;
  const SegmentSplitRule rule = splitRule();
  std::vector<std::vector<std::uint32_t>> part_of_comp(num_comp);  // empty: not cut
  std::vector<std::uint32_t> part;
  std::vector<SplitWitness> witnesses;
  // The hits of one keyframe in a component come sorted by segment: one run per segment.
  struct SegmentRun {
    std::uint32_t segment;
    std::size_t begin, end;  // into hits
  };
  std::vector<SegmentRun> runs;
  auto samplesOf = [&](const SegmentRun& r) {
    std::vector<std::uint32_t> out;
    out.reserve(r.end - r.begin);
    for (std::size_t h = r.begin; h < r.end; ++h) out.push_back(local[hits[h].voxel]);
    return out;
  };
  // Components to cut, with their witnesses (one pass over vox gathers all their keys below).
  std::vector<std::uint32_t> split_comps;
  std::vector<std::vector<SplitWitness>> split_witnesses;
  for (std::size_t h0 = 0; h0 < hits.size();) {
    const std::uint32_t c = hits[h0].comp;
    std::size_t h1 = h0;
    while (h1 < hits.size() && hits[h1].comp == c) ++h1;
    witnesses.clear();
    for (std::size_t k0 = h0; k0 < h1;) {
      const KeyframeId kf = hits[k0].keyframe;
      std::size_t k1 = k0;
      runs.clear();
      while (k1 < h1 && hits[k1].keyframe == kf) {
        if (runs.empty() || runs.back().segment != hits[k1].segment) {
          runs.push_back(SegmentRun{hits[k1].segment, k1, k1});
        }
        runs.back().end = ++k1;
      }
      auto find = [&](std::uint32_t segment) -> const SegmentRun* {
        const auto it =
            std::lower_bound(runs.begin(), runs.end(), segment,
                             [](const SegmentRun& r, std::uint32_t s) { return r.segment < s; });
        return it != runs.end() && it->segment == segment ? &*it : nullptr;
      };
      const auto entry =
          std::lower_bound(paired_.begin(), paired_.end(), kf,
                           [](const std::pair<KeyframeId, const KeyframeWitnesses*>& e,
                              KeyframeId k) { return e.first < k; });
      if (entry == paired_.end() || entry->first != kf) {
        throw std::logic_error("object extractor: a sample of a keyframe without pairs");
      }
      const KeyframeWitnesses& w = *entry->second;
      for (const auto& [a, b] : w.pairs) {
        const SegmentRun* ra = find(a);
        const SegmentRun* rb = find(b);
        if (ra == nullptr || rb == nullptr) continue;
        if (ra->end - ra->begin < rule.min_samples || rb->end - rb->begin < rule.min_samples)
          continue;
        witnesses.push_back(SplitWitness{kf, samplesOf(*ra), samplesOf(*rb)});
      }
      k0 = k1;
    }
    h0 = h1;
    if (witnesses.size() < rule.min_support) continue;
    split_comps.push_back(c);
    split_witnesses.push_back(std::move(witnesses));
    witnesses = {};
  }
  if (!split_comps.empty()) {
    // The keys of each component to cut, in key order, from one pass over vox (a pass per
    // component was O(n) each).
    std::vector<std::uint32_t> slot(num_comp, kNone);
    std::vector<std::vector<std::uint64_t>> comp_keys(split_comps.size());
    for (std::size_t t = 0; t < split_comps.size(); ++t) {
      slot[split_comps[t]] = static_cast<std::uint32_t>(t);
      comp_keys[t].reserve(comp_size[split_comps[t]]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (slot[comp_[i]] != kNone) comp_keys[slot[comp_[i]]].push_back(vox[i].key);
    }
    for (std::size_t t = 0; t < split_comps.size(); ++t) {
      if (splitComponent(comp_keys[t], split_witnesses[t], rule, part) > 1) {
        part_of_comp[split_comps[t]] = part;
      }
    }
  }
  // Renumber: components (and parts) in order of their first voxel.
  std::vector<std::uint32_t> renumber(num_comp, kNone);
  std::vector<std::vector<std::uint32_t>> part_renumber(num_comp);
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = comp_[i];
    if (part_of_comp[c].empty()) {
      if (renumber[c] == kNone) renumber[c] = next++;
      comp_[i] = renumber[c];
      continue;
    }
    const std::uint32_t p = part_of_comp[c][local[i]];
    auto& pr = part_renumber[c];
    if (pr.size() <= p) pr.resize(p + 1, kNone);
    if (pr[p] == kNone) pr[p] = next++;
    comp_[i] = pr[p];
  }
  for (std::size_t c = 0; c < num_comp; ++c) {
    if (!part_of_comp[c].empty()) split_groups_.push_back(part_renumber[c]);
  }
  return next;
}

}  // namespace g2n
