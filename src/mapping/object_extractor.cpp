#include "g2n/mapping/object_extractor.hpp"

#include <algorithm>
#include <cmath>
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

// A voxel taking part in clustering.
struct CVoxel {
  std::uint64_t key;
  ClassId class_id;
  std::uint32_t keyframes;
  std::uint64_t weight;  // fixed-point total observation weight
  double probability;
  bool has_cut;
};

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

// LSD radix sort by key (11-bit digits), skipping digits every key shares.
void sortByKey(std::vector<CVoxel>& v) {
  if (v.size() < 2048) {
    std::sort(v.begin(), v.end(), [](const CVoxel& a, const CVoxel& b) { return a.key < b.key; });
    return;
  }
  std::vector<CVoxel> tmp(v.size());
  constexpr int kBits = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kBits;
  std::vector<std::size_t> count(kBuckets);
  for (int shift = 0; shift < 63; shift += kBits) {
    std::fill(count.begin(), count.end(), 0);
    for (const CVoxel& c : v) ++count[(c.key >> shift) & (kBuckets - 1)];
    if (count[(v.front().key >> shift) & (kBuckets - 1)] == v.size()) continue;
    std::size_t sum = 0;
    for (auto& c : count) {
      const std::size_t n = c;
      c = sum;
      sum += n;
    }
    for (const CVoxel& c : v) tmp[count[(c.key >> shift) & (kBuckets - 1)]++] = c;
    v.swap(tmp);
  }
}

// Connected components over voxels sorted by key. Returns the component index per voxel;
// components are numbered in order of their first (smallest) voxel.
std::vector<std::uint32_t> clusterSorted(const std::vector<CVoxel>& vox, int tol, bool split,
                                         std::size_t& num_components) {
  const std::size_t n = vox.size();
  std::vector<std::uint32_t> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<std::uint32_t>(i);

  // Boundary voxels (an end of a cut edge) never link to each other, and link to others only as
  // direct 26-neighbours: the layer of boundary voxels on both sides of an instance contact then
  // separates the instances even where single edges lack evidence.
  auto linked = [&](std::size_t i, std::size_t j, int cheb) {
    const CVoxel& a = vox[i];
    const CVoxel& b = vox[j];
    if (a.class_id != b.class_id) return false;
    if (!split || (!a.has_cut && !b.has_cut)) return true;
    if (cheb > 1) return false;
    return !(a.has_cut && b.has_cut);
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
  std::vector<std::uint32_t> comp(n);
  std::vector<std::uint32_t> comp_of_root(n, kNone);
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t root = findRoot(parent, static_cast<std::uint32_t>(i));
    if (comp_of_root[root] == kNone) comp_of_root[root] = next++;
    comp[i] = comp_of_root[root];
  }
  num_components = next;
  return comp;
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
  if (!std::isfinite(min_probability) || min_probability < 0.0 || min_probability > 1.0) {
    throw std::invalid_argument("object extractor: field 'min_probability' must be in [0, 1]");
  }
  if (min_split_keyframes < 1) {
    throw std::invalid_argument("object extractor: field 'min_split_keyframes' must be >= 1");
  }
  if (!std::isfinite(split_fraction) || split_fraction < 0.0 || split_fraction > 1.0) {
    throw std::invalid_argument("object extractor: field 'split_fraction' must be in [0, 1]");
  }
}

ObjectExtractor::ObjectExtractor(const ObjectExtractorConfig& config, const LabelSpace& labels)
    : config_((config.validate(), config)),
      labels_(&labels),
      object_class_(labels.numClasses(), false) {
  if (config_.things_are_objects) {
    for (std::size_t c = 0; c < labels.numThingClasses(); ++c) object_class_[c] = true;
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
    object_class_[static_cast<std::size_t>(*c)] = true;
  }
  for (const std::string& name : config_.excluded_classes) {
    const auto c = labels.classId(name);
    if (!c) {
      throw std::invalid_argument("object extractor: field 'excluded_classes': unknown class '" +
                                  name + "'");
    }
    object_class_[static_cast<std::size_t>(*c)] = false;
  }
}

std::optional<ObjectId> ObjectExtractor::objectAt(const VoxelKey& key) const {
  if (!PackedVoxelKey::representable(key)) return std::nullopt;
  const ObjectId* id = voxel_object_.find(PackedVoxelKey::pack(key));
  if (id == nullptr || (*id & kFragmentBit)) return std::nullopt;
  return *id;
}

const Object3D* ObjectExtractor::object(ObjectId id) const {
  auto it = objects_.find(id);
  return it == objects_.end() ? nullptr : &it->second;
}

ObjectUpdate ObjectExtractor::update(SemanticVoxelMap& map) {
  const DirtyVoxelSet& dirty = map.dirtyVoxels();
  std::vector<std::uint64_t> seeds;
  seeds.reserve(dirty.size());
  for (const VoxelKey& k : dirty) seeds.push_back(PackedVoxelKey::pack(k));
  ObjectUpdate result = seeds.empty() ? ObjectUpdate{} : recluster(map, &seeds);
  map.clearDirty();
  return result;
}

ObjectUpdate ObjectExtractor::rebuild(const SemanticVoxelMap& map) {
  return recluster(map, nullptr);
}

ObjectUpdate ObjectExtractor::recluster(const SemanticVoxelMap& map,
                                        const std::vector<std::uint64_t>* seeds) {
  const LabelFusion& fusion = map.fusion();
  const auto& table = map.voxelTable();
  const int tol = config_.tolerance_voxels;

  // The voxel's clustering record when it takes part (object class, probability high enough).
  std::vector<ClassWeight> weights;
  auto makeRecord = [&](std::uint64_t key, const SemanticVoxelMap::VoxelData& d,
                        CVoxel& out) -> bool {
    // Argmax from the integer weights first; the posterior only for object classes.
    weights.clear();
    std::uint32_t best_w = 0;
    ClassId best = kNoClass;
    std::uint64_t total = 0;
    for (int k = 0;
         k < SemanticVoxelMap::kInlineLabels && d.cls[k] != SemanticVoxelMap::kNoSlotClass; ++k) {
      weights.push_back(ClassWeight{static_cast<ClassId>(d.cls[k]), d.w[k]});
    }
    if (d.flags & SemanticVoxelMap::VoxelData::kOverflow) {
      const auto all = map.classWeights(PackedVoxelKey::unpack(key));
      weights = all;
    }
    for (const ClassWeight& cw : weights) {
      total += cw.weight;
      if (cw.weight > best_w || (cw.weight == best_w && cw.class_id < best)) {
        best_w = cw.weight;
        best = cw.class_id;
      }
    }
    if (!isObjectClass(best)) return false;
    const double p = fusion.probabilityOf(best, weights);
    if (p < config_.min_probability) return false;
    out = CVoxel{key, best, d.keyframes, total, p, false};
    return true;
  };

  // 1. The region to re-cluster.
  std::vector<CVoxel> vox;
  std::unordered_set<ObjectId> old_ids;  // clusters (objects and fragments) being replaced
  if (seeds == nullptr) {
    vox.reserve(table.size());
    table.forEach([&](std::uint64_t key, const SemanticVoxelMap::VoxelData& d) {
      CVoxel c;
      if (makeRecord(key, d, c)) vox.push_back(c);
    });
    for (const auto& [id, obj] : objects_) old_ids.insert(id);
    for (const auto& [id, f] : fragments_) old_ids.insert(id);
  } else {
    // Dirty voxels, plus every old cluster within the tolerance of one (closed under links:
    // a link between two clean voxels existed before, so they already shared a cluster).
    FlatKeyMap<std::uint8_t>& region = region_scratch_;
    resetScratch(region, seeds->size());
    for (const std::uint64_t k : *seeds) region.findOrInsert(k);
    // A changed cut edge at a neighbour (its boundary status) changes links one voxel further.
    const int reach = tol + (config_.split_instances ? 1 : 0);
    for (const std::uint64_t k : *seeds) {
      // A dirty voxel that takes no part now and belonged to no cluster before cannot change any
      // link: skip its neighbourhood (most dirty floor / wall voxels).
      const ObjectId* old = voxel_object_.find(k);
      bool takes_part = false;
      if (const auto* d = table.find(k)) {
        CVoxel c;
        if (makeRecord(k, *d, c)) {
          vox.push_back(c);
          takes_part = true;
        }
      }
      if (old == nullptr && !takes_part) continue;
      if (old != nullptr) old_ids.insert(*old);
      const VoxelKey c = PackedVoxelKey::unpack(k);
      for (int dx = -reach; dx <= reach; ++dx) {
        for (int dy = -reach; dy <= reach; ++dy) {
          for (int dz = -reach; dz <= reach; ++dz) {
            const VoxelKey nk{c.x + dx, c.y + dy, c.z + dz};
            if (!PackedVoxelKey::representable(nk)) continue;
            const std::uint64_t np = PackedVoxelKey::pack(nk);
            if (const ObjectId* id = voxel_object_.find(np)) old_ids.insert(*id);
          }
        }
      }
    }
    auto addVoxel = [&](std::uint64_t k) {
      const auto* d = table.find(k);
      if (d == nullptr) return;
      CVoxel c;
      if (makeRecord(k, *d, c)) vox.push_back(c);
    };
    for (const ObjectId id : old_ids) {
      const std::vector<VoxelKey>& keys =
          (id & kFragmentBit) ? fragments_.at(id).voxels : objects_.at(id).voxels;
      for (const VoxelKey& vk : keys) {
        const std::uint64_t k = PackedVoxelKey::pack(vk);
        if (region.find(k) == nullptr) addVoxel(k);  // dirty ones are in already
      }
    }
  }
  sortByKey(vox);

  // 2. Cut edges from instance evidence. Decided from the map alone (not from which voxels take
  // part here), so a region sees exactly the cuts a full pass sees.
  if (config_.split_instances && map.numSplitEdges() > 0) {
    FlatKeyMap<std::uint32_t>& index = index_scratch_;
    resetScratch(index, vox.size());
    for (std::size_t i = 0; i < vox.size(); ++i) {
      *index.findOrInsert(vox[i].key).first = static_cast<std::uint32_t>(i);
    }
    map.forEachSplitEdge([&](const VoxelKey& a, const VoxelKey& b, std::uint32_t count) {
      if (count < config_.min_split_keyframes) return;
      const std::uint64_t pa = PackedVoxelKey::pack(a), pb = PackedVoxelKey::pack(b);
      const auto* da = table.find(pa);
      const auto* db = table.find(pb);
      if (da == nullptr || db == nullptr) return;
      CVoxel va, vb;
      if (!makeRecord(pa, *da, va) || !makeRecord(pb, *db, vb)) return;
      if (va.class_id != vb.class_id) return;
      const double need = config_.split_fraction * std::min(va.keyframes, vb.keyframes);
      if (static_cast<double>(count) < need) return;
      if (const std::uint32_t* ia = index.find(pa)) vox[*ia].has_cut = true;
      if (const std::uint32_t* ib = index.find(pb)) vox[*ib].has_cut = true;
    });
  }

  // 3. Components.
  std::size_t num_comp = 0;
  const std::vector<std::uint32_t> comp =
      clusterSorted(vox, tol, config_.split_instances, num_comp);
  std::vector<std::vector<std::uint32_t>> members(num_comp);
  for (std::size_t i = 0; i < vox.size(); ++i)
    members[comp[i]].push_back(static_cast<std::uint32_t>(i));

  // 4. Ids: each component takes the old object it overlaps most; each old id goes once.
  struct Candidate {
    std::uint32_t overlap;
    ObjectId old_id;
    std::uint32_t comp;
  };
  std::vector<Candidate> candidates;
  {
    std::unordered_map<ObjectId, std::uint32_t> overlap;
    for (std::uint32_t c = 0; c < num_comp; ++c) {
      if (members[c].size() < config_.min_voxels) continue;
      overlap.clear();
      for (const std::uint32_t i : members[c]) {
        const ObjectId* id = voxel_object_.find(vox[i].key);
        if (id != nullptr && !(*id & kFragmentBit) && old_ids.count(*id)) ++overlap[*id];
      }
      for (const auto& [id, n] : overlap) candidates.push_back(Candidate{n, id, c});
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

  // 5. Replace the old clusters.
  ObjectUpdate result;
  std::map<ObjectId, Object3D> previous;
  if (seeds == nullptr) {
    previous.swap(objects_);
    fragments_.clear();
    voxel_object_.clearKeepCapacity();
    voxel_object_.reserve(vox.size());
  } else {
    for (const ObjectId id : old_ids) {
      if (id & kFragmentBit) {
        for (const VoxelKey& k : fragments_.at(id).voxels) {
          voxel_object_.erase(PackedVoxelKey::pack(k));
        }
        fragments_.erase(id);
      } else {
        auto node = objects_.extract(id);
        for (const VoxelKey& k : node.mapped().voxels) voxel_object_.erase(PackedVoxelKey::pack(k));
        previous.emplace(id, std::move(node.mapped()));
      }
    }
  }
  const double s = map.voxelSize();
  for (std::uint32_t c = 0; c < num_comp; ++c) {
    const auto& m = members[c];
    if (m.size() < config_.min_voxels) {
      const ObjectId fid = kFragmentBit | next_fragment_id_++;
      Fragment& f = fragments_[fid];
      f.voxels.reserve(m.size());
      for (const std::uint32_t i : m) {
        f.voxels.push_back(PackedVoxelKey::unpack(vox[i].key));
        *voxel_object_.findOrInsert(vox[i].key).first = fid;
      }
      continue;
    }
    Object3D obj;
    obj.class_id = vox[m.front()].class_id;
    obj.voxels.reserve(m.size());
    double conf = 0.0, wsum = 0.0;
    Vec3 wc = Vec3::Zero();
    VoxelKey lo = PackedVoxelKey::unpack(vox[m.front()].key), hi = lo;
    for (const std::uint32_t i : m) {
      const VoxelKey k = PackedVoxelKey::unpack(vox[i].key);
      obj.voxels.push_back(k);
      conf += vox[i].probability;
      const double w = static_cast<double>(vox[i].weight);
      wc += w * voxelCenter(k, s);
      wsum += w;
      lo = VoxelKey{std::min(lo.x, k.x), std::min(lo.y, k.y), std::min(lo.z, k.z)};
      hi = VoxelKey{std::max(hi.x, k.x), std::max(hi.y, k.y), std::max(hi.z, k.z)};
    }
    obj.confidence = conf / static_cast<double>(m.size());
    obj.centroid = wc / wsum;
    obj.aabb.min = Vec3(lo.x * s, lo.y * s, lo.z * s);
    obj.aabb.max = Vec3((hi.x + 1) * s, (hi.y + 1) * s, (hi.z + 1) * s);
    obj.keyframes = map.keyframesObserving(obj.voxels);
    obj.observation_count = static_cast<std::uint32_t>(obj.keyframes.size());
    if (!obj.keyframes.empty()) {
      obj.first_seen = obj.keyframes.front();
      obj.last_seen = obj.keyframes.back();
    }
    ObjectId id = comp_id[c];
    if (id == 0) {
      id = next_id_++;
      result.added.push_back(id);
    } else {
      const auto prev = previous.find(id);
      if (!sameObject(prev->second, obj)) result.updated.push_back(id);
      previous.erase(prev);
    }
    obj.id = id;
    for (const VoxelKey& k : obj.voxels)
      *voxel_object_.findOrInsert(PackedVoxelKey::pack(k)).first = id;
    objects_.emplace(id, std::move(obj));
  }
  for (const auto& [id, obj] : previous) result.removed.push_back(id);
  std::sort(result.added.begin(), result.added.end());
  std::sort(result.updated.begin(), result.updated.end());
  std::sort(result.removed.begin(), result.removed.end());
  return result;
}

}  // namespace g2n
