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

bool isGround(RegionClassKind k) {
  return k == RegionClassKind::kIndoor || k == RegionClassKind::kOutdoor ||
         k == RegionClassKind::kRoad;
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// FusedClassMirror

void FusedClassMirror::sync(const SemanticVoxelMap& map, std::vector<VoxelClassChange>& changes,
                            bool everything) {
  changes.clear();
  if (!everything && !map.changedBlocksReset()) {
    for (const std::uint64_t block_key : map.changedBlocks()) syncBlock(map, block_key, changes);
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
  for (const std::uint64_t block_key : keys) syncBlock(map, block_key, changes);
}

void FusedClassMirror::syncBlock(const SemanticVoxelMap& map, std::uint64_t block_key,
                                 std::vector<VoxelClassChange>& changes) {
  std::uint64_t present = 0;
  const SemanticVoxelMap::VoxelData* run = map.voxelTable().findBlock(block_key, present);
  BlockClasses* mine = blocks_.find(block_key);
  if (mine == nullptr && present == 0) return;
  BlockClasses now{};
  for (std::uint64_t m = present; m != 0; m &= m - 1, ++run) {
    const auto bit = static_cast<unsigned>(std::countr_zero(m));
    const ClassId c = map.classOf(Table::voxelOf(block_key, bit), *run);
    if (c == kNoClass) continue;
    now.mask |= std::uint64_t{1} << bit;
    now.cls[bit] = static_cast<std::uint16_t>(c);
  }
  const std::uint64_t before_mask = mine != nullptr ? mine->mask : 0;
  for (std::uint64_t m = before_mask | now.mask; m != 0; m &= m - 1) {
    const auto bit = static_cast<unsigned>(std::countr_zero(m));
    const ClassId before = ((before_mask >> bit) & 1) != 0 ? ClassId{mine->cls[bit]} : kNoClass;
    const ClassId after = ((now.mask >> bit) & 1) != 0 ? ClassId{now.cls[bit]} : kNoClass;
    if (before == after) continue;
    changes.push_back(
        VoxelClassChange{PackedVoxelKey::unpack(Table::voxelOf(block_key, bit)), before, after});
  }
  if (now.mask == 0) {
    if (mine != nullptr) blocks_.erase(block_key);
    return;
  }
  if (mine == nullptr) mine = blocks_.findOrInsert(block_key).first;
  *mine = now;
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

void RegionGrid::remove(CellState& s, std::uint64_t packed, RegionClassKind kind) {
  auto take = [](std::uint32_t& n) {
    if (n == 0) throw std::logic_error("RegionGrid: removing a voxel its cell does not count");
    --n;
  };
  switch (kind) {
    case RegionClassKind::kSeparator:
      take(s.separators);
      break;
    case RegionClassKind::kDoor:
      take(s.doors);
      break;
    case RegionClassKind::kUnknown:
      take(s.others);
      break;
    case RegionClassKind::kOverhead:
      break;
    case RegionClassKind::kIndoor:
    case RegionClassKind::kOutdoor:
    case RegionClassKind::kRoad: {
      const auto it =
          std::lower_bound(s.ground.begin(), s.ground.end(), packed,
                           [](const GroundVoxel& g, std::uint64_t k) { return g.key < k; });
      if (it == s.ground.end() || it->key != packed) {
        throw std::logic_error("RegionGrid: removing a ground voxel its cell does not count");
      }
      s.ground.erase(it);
      break;
    }
  }
  take(s.voxels);
}

void RegionGrid::add(CellState& s, std::uint64_t packed, ClassId c, RegionClassKind kind) {
  ++s.voxels;
  switch (kind) {
    case RegionClassKind::kSeparator:
      ++s.separators;
      break;
    case RegionClassKind::kDoor:
      ++s.doors;
      break;
    case RegionClassKind::kUnknown:
      ++s.others;
      break;
    case RegionClassKind::kOverhead:
      break;
    case RegionClassKind::kIndoor:
    case RegionClassKind::kOutdoor:
    case RegionClassKind::kRoad: {
      const auto it =
          std::lower_bound(s.ground.begin(), s.ground.end(), packed,
                           [](const GroundVoxel& g, std::uint64_t k) { return g.key < k; });
      if (it != s.ground.end() && it->key == packed) {
        throw std::logic_error("RegionGrid: adding a ground voxel its cell counts already");
      }
      s.ground.insert(it, GroundVoxel{packed, c});
      break;
    }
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
