#include "g2n/graph/region_grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace g2n {

namespace {
using Table = VoxelBlockTable<SemanticVoxelMap::VoxelData>;

// SemanticVoxelMap::classOf, inline and without branches on the weights (a region update reads
// hundreds of thousands of voxels; the call and its mispredicted compares were most of the
// cost): the heaviest inline class, ties to the earlier slot (the lower id: slots ascend by id),
// weights of 0 never; kNoClass when no slot weighs anything. The property tests hold it to
// classOf through the map's own forEachVoxelClass.
ClassId fusedClass(const SemanticVoxelMap::VoxelData& d) {
  static_assert(SemanticVoxelMap::kInlineLabels == 3);
  constexpr std::uint16_t kFree = SemanticVoxelMap::kNoSlotClass;
  // Slots fill from the front: a free slot ends the list. Masks, not conditions, so that the
  // number of classes a voxel holds (random from voxel to voxel) is no branch.
  const std::uint32_t m0 = 0u - static_cast<std::uint32_t>(d.cls[0] != kFree);
  const std::uint32_t m1 = m0 & (0u - static_cast<std::uint32_t>(d.cls[1] != kFree));
  const std::uint32_t m2 = m1 & (0u - static_cast<std::uint32_t>(d.cls[2] != kFree));
  const std::uint32_t w0 = d.w[0] & m0, w1 = d.w[1] & m1, w2 = d.w[2] & m2;
  unsigned best = 0;
  std::uint32_t best_w = w0;
  best = w1 > best_w ? 1 : best;
  best_w = w1 > best_w ? w1 : best_w;
  best = w2 > best_w ? 2 : best;
  best_w = w2 > best_w ? w2 : best_w;
  return best_w == 0 ? kNoClass : ClassId{d.cls[best]};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// FusedClassMirror

void FusedClassMirror::sync(const SemanticVoxelMap& map, std::vector<VoxelClassChange>& changes,
                            bool everything) {
  changes.clear();
  if (!everything && !map.changedBlocksReset()) {
    syncBlocks(map, map.changedBlocks(), changes);
    return;
  }
  // Every block either side holds (keys first: syncBlock erases mirror blocks that emptied).
  std::vector<std::uint64_t> keys;
  keys.reserve(map.voxelTable().numBlocks() + blocks_.size());
  map.voxelTable().forEachBlock(
      [&](std::uint64_t block_key, std::uint64_t, const SemanticVoxelMap::VoxelData*) {
        keys.push_back(block_key);
      });
  blocks_.forEach([&](std::uint64_t block_key, const BlockClasses&) { keys.push_back(block_key); });
  syncBlocks(map, keys, changes);
}

void FusedClassMirror::syncBlocks(const SemanticVoxelMap& map,
                                  const std::vector<std::uint64_t>& keys,
                                  std::vector<VoxelClassChange>& changes) {
  // Memory bound: the listed blocks lie anywhere in both tables and the voxel pool. Prefetched
  // in two steps: the block headers (map and mirror) far ahead, then, once the map's header is
  // cached, every cache line of the block's voxel run.
  constexpr std::size_t kAheadHeader = 12, kAheadRun = 4;
  const auto& table = map.voxelTable();
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (k + kAheadHeader < keys.size()) {
      table.prefetch(keys[k + kAheadHeader]);
      blocks_.prefetch(keys[k + kAheadHeader]);
    }
    if (k + kAheadRun < keys.size()) {
      std::uint64_t mask = 0;
      if (const auto* run = table.findBlock(keys[k + kAheadRun], mask)) {
        const auto* bytes = reinterpret_cast<const char*>(run);
        const std::size_t n = static_cast<std::size_t>(std::popcount(mask)) * sizeof(*run);
        for (std::size_t b = 0; b < n; b += 64) __builtin_prefetch(bytes + b);
      }
    }
    syncBlock(map, keys[k], changes);
  }
}

void FusedClassMirror::syncBlock(const SemanticVoxelMap& map, std::uint64_t block_key,
                                 std::vector<VoxelClassChange>& changes) {
  std::uint64_t present = 0;
  const SemanticVoxelMap::VoxelData* run = map.voxelTable().findBlock(block_key, present);
  BlockClasses* mine = blocks_.find(block_key);
  if (mine == nullptr) {
    if (present == 0) return;
    mine = blocks_.findOrInsert(block_key).first;  // nothing counted yet
  }
  const std::uint64_t before_mask = mine->mask;
  std::uint64_t now_mask = 0;
  auto change = [&](unsigned bit, ClassId before, ClassId after) {
    changes.push_back(
        VoxelClassChange{PackedVoxelKey::unpack(Table::voxelOf(block_key, bit)), before, after});
  };
  for (std::uint64_t m = present; m != 0; m &= m - 1, ++run) {
    const auto bit = static_cast<unsigned>(std::countr_zero(m));
    const ClassId c = fusedClass(*run);
    const bool had = ((before_mask >> bit) & 1) != 0;
    const ClassId before = had ? ClassId{mine->cls[bit]} : kNoClass;
    if (c != before) change(bit, before, c);
    if (c != kNoClass) {
      now_mask |= std::uint64_t{1} << bit;
      mine->cls[bit] = static_cast<std::uint16_t>(c);
    }
  }
  for (std::uint64_t m = before_mask & ~present; m != 0; m &= m - 1) {
    const auto bit = static_cast<unsigned>(std::countr_zero(m));
    change(bit, ClassId{mine->cls[bit]}, kNoClass);  // the voxel is gone
  }
  mine->mask = now_mask;
  if (now_mask == 0) blocks_.erase(block_key);
}

// ---------------------------------------------------------------------------------------------
// RegionGrid

RegionGrid::RegionGrid(const RegionSegmenter& segmenter, double voxel_size)
    : voxel_size_(voxel_size),
      cell_size_(segmenter.cellSize(voxel_size)),
      kinds_(segmenter.classKinds()) {
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) {
    throw std::invalid_argument("RegionGrid: voxel_size must be positive");
  }
}

bool RegionGrid::sameCells(const RegionSegmenter& segmenter, double voxel_size) const {
  return voxel_size == voxel_size_ && segmenter.cellSize(voxel_size) == cell_size_ &&
         segmenter.classKinds() == kinds_;
}

RegionClassKind RegionGrid::kindOf(ClassId c) const {
  if (c < 0 || static_cast<std::size_t>(c) >= kinds_.size()) {
    throw std::invalid_argument(fmt::format(
        "RegionGrid: unknown class id {} (the label space has {} classes)", c, kinds_.size()));
  }
  return kinds_[static_cast<std::size_t>(c)];
}

RegionGrid::CellState& RegionGrid::cellOf(const VoxelKey& key) {
  // The cell of the voxel's centre, computed as rasterize() does (the same doubles).
  const Vec3 c = voxelCenter(key, voxel_size_);
  const auto i = static_cast<std::int64_t>(std::floor(c.x() / cell_size_));
  const auto j = static_cast<std::int64_t>(std::floor(c.y() / cell_size_));
  // Voxel keys span 21 bits and cells are never finer than voxels: i, j fit 32 bits, and the
  // offset keeps the packed key off FlatKeyMap's empty key (all ones).
  constexpr std::int64_t kOffset = std::int64_t{1} << 31;
  const std::uint64_t packed =
      (static_cast<std::uint64_t>(i + kOffset) << 32) | static_cast<std::uint64_t>(j + kOffset);
  auto [index, inserted] = index_.findOrInsert(packed);
  if (inserted) {
    *index = static_cast<std::uint32_t>(cells_.size());
    CellState& s = cells_.emplace_back();
    s.i = i;
    s.j = j;
  }
  return cells_[*index];
}

// The count a voxel of this kind adds to, or nullptr: overhead voxels count only in `voxels`,
// ground voxels are kept in `ground`.
std::uint32_t* RegionGrid::counterOf(CellState& s, RegionClassKind kind) {
  switch (kind) {
    case RegionClassKind::kSeparator:
      return &s.separators;
    case RegionClassKind::kDoor:
      return &s.doors;
    case RegionClassKind::kUnknown:
      return &s.others;
    case RegionClassKind::kOverhead:
    case RegionClassKind::kIndoor:
    case RegionClassKind::kOutdoor:
    case RegionClassKind::kRoad:
      break;
  }
  return nullptr;
}

bool RegionGrid::isGround(RegionClassKind kind) {
  return kind == RegionClassKind::kIndoor || kind == RegionClassKind::kOutdoor ||
         kind == RegionClassKind::kRoad;
}

std::vector<RegionGrid::GroundVoxel>::iterator RegionGrid::groundSlot(CellState& s,
                                                                      std::uint64_t packed) {
  return std::lower_bound(s.ground.begin(), s.ground.end(), packed,
                          [](const GroundVoxel& g, std::uint64_t k) { return g.key < k; });
}

void RegionGrid::remove(CellState& s, std::uint64_t packed, RegionClassKind kind) {
  auto take = [](std::uint32_t& n) {
    if (n == 0) throw std::logic_error("RegionGrid: removing a voxel its cell does not count");
    --n;
  };
  if (std::uint32_t* n = counterOf(s, kind)) take(*n);
  if (isGround(kind)) {
    const auto it = groundSlot(s, packed);
    if (it == s.ground.end() || it->key != packed) {
      throw std::logic_error("RegionGrid: removing a ground voxel its cell does not count");
    }
    s.ground.erase(it);
  }
  take(s.voxels);
}

void RegionGrid::add(CellState& s, std::uint64_t packed, ClassId c, RegionClassKind kind) {
  ++s.voxels;
  if (std::uint32_t* n = counterOf(s, kind)) ++*n;
  if (isGround(kind)) {
    const auto it = groundSlot(s, packed);
    if (it != s.ground.end() && it->key == packed) {
      throw std::logic_error("RegionGrid: adding a ground voxel its cell counts already");
    }
    s.ground.insert(it, GroundVoxel{packed, c});
  }
}

void RegionGrid::update(const VoxelKey& key, ClassId before, ClassId after) {
  if (before == after) return;
  // Both kinds first: an unknown class changes nothing.
  const RegionClassKind kb = before == kNoClass ? RegionClassKind::kOverhead : kindOf(before);
  const RegionClassKind ka = after == kNoClass ? RegionClassKind::kOverhead : kindOf(after);
  if (!PackedVoxelKey::representable(key)) {
    throw std::invalid_argument("RegionGrid: voxel key out of the map's range");
  }
  const std::uint64_t packed = PackedVoxelKey::pack(key);
  CellState& s = cellOf(key);
  if (before != kNoClass) {
    remove(s, packed, kb);
    --voxels_;
  }
  if (after != kNoClass) {
    add(s, packed, after, ka);
    ++voxels_;
  }
  if (!s.stale) {
    s.stale = true;
    stale_.push_back(static_cast<std::uint32_t>(&s - cells_.data()));
  }
}

void RegionGrid::refresh(CellState& s) const {
  RegionCell& cell = s.cell;
  cell = RegionCell{};
  cell.separator = s.separators != 0;
  cell.door = s.doors != 0;
  cell.other = s.others != 0;
  cell.ground_count = static_cast<std::uint16_t>(s.ground.size());  // wraps as rasterize's does
  // In key order, the order rasterize() adds them in: the same float sum.
  for (const GroundVoxel& g : s.ground) {
    cell.ground_z_sum +=
        static_cast<float>(voxelCenter(PackedVoxelKey::unpack(g.key), voxel_size_).z());
  }
  if (s.ground.empty()) return;
  const ClassId first = s.ground.front().class_id;
  const bool mixed = std::any_of(s.ground.begin(), s.ground.end(),
                                 [&](const GroundVoxel& g) { return g.class_id != first; });
  if (!mixed) {
    cell.ground = first;
    return;
  }
  // The most frequent class, ties to the lower id.
  std::map<ClassId, int> votes;
  for (const GroundVoxel& g : s.ground) ++votes[g.class_id];
  int best = 0;
  for (const auto& [c, n] : votes) {
    if (n > best) best = n, cell.ground = c;
  }
}

RegionCellGrid RegionGrid::cells() {
  for (const std::uint32_t k : stale_) {
    refresh(cells_[k]);
    cells_[k].stale = false;
  }
  stale_.clear();
  RegionCellGrid grid;
  std::int64_t min_i = std::numeric_limits<std::int64_t>::max(), min_j = min_i;
  std::int64_t max_i = std::numeric_limits<std::int64_t>::min(), max_j = max_i;
  for (const CellState& s : cells_) {
    if (s.voxels == 0) continue;
    min_i = std::min(min_i, s.i), max_i = std::max(max_i, s.i);
    min_j = std::min(min_j, s.j), max_j = std::max(max_j, s.j);
  }
  if (min_i > max_i) return grid;  // no voxels: rasterize()'s empty grid
  const std::int64_t W = max_i - min_i + 1, H = max_j - min_j + 1;
  RegionSegmenter::checkGridSize(W, H, cell_size_);
  grid.cell_size_m = cell_size_;
  grid.min_i = min_i, grid.min_j = min_j, grid.width = W, grid.height = H;
  grid.cells.resize(static_cast<std::size_t>(W * H));
  for (const CellState& s : cells_) {
    if (s.voxels == 0) continue;
    grid.cells[static_cast<std::size_t>((s.j - min_j) * W + (s.i - min_i))] = s.cell;
  }
  return grid;
}

std::size_t RegionGrid::memoryBytes() const {
  std::size_t bytes = index_.memoryBytes() + cells_.capacity() * sizeof(CellState) +
                      stale_.capacity() * sizeof(std::uint32_t) +
                      kinds_.capacity() * sizeof(RegionClassKind);
  for (const CellState& s : cells_) bytes += s.ground.capacity() * sizeof(GroundVoxel);
  return bytes;
}

}  // namespace g2n
