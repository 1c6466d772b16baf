#pragma once
// Incremental region grid (issue #4): a region update costs what changed since the last one, not
// a pass over the whole map.
//
// FusedClassMirror holds, per 4x4x4 block of the voxel map, the fused class of each voxel as the
// grids last counted it, and brings itself up to date from the map's change feed
// (SemanticVoxelMap::changedBlocks): only the blocks touched since the last sync are read, and
// only voxels whose class differs come out as changes.
//
// RegionGrid keeps per (x, y) cell the counts RegionSegmenter::rasterize derives from the voxels
// (separator / door / other voxels, the ground voxels with their classes) and applies those
// changes; cells() gives exactly what rasterize() gives for the map's voxels in key order, with
// the heights of only the changed cells summed again (in key order, so the float sums are the
// same bits). The 2D part of the segmentation then runs on that grid.

#include <cstdint>
#include <vector>

#include "g2n/graph/regions.hpp"
#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"

namespace g2n {

struct VoxelClassChange {
  VoxelKey key;
  ClassId before = kNoClass;  // kNoClass: the voxel was not counted (absent or unlabeled)
  ClassId after = kNoClass;
};

class FusedClassMirror {
 public:
  // Appends to `changes` (cleared first) every voxel whose fused class differs from the mirror's,
  // and takes the new classes. Reads the blocks the map lists as changed, or every block of the
  // map and of the mirror when `everything` or the map was rebuilt since (changedBlocksReset()).
  // The caller clears the map's feed afterwards (SemanticVoxelMap::clearChangedBlocks()).
  void sync(const SemanticVoxelMap& map, std::vector<VoxelClassChange>& changes,
            bool everything = false);
  void clear() { blocks_.clear(); }
  std::size_t numBlocks() const { return blocks_.size(); }
  std::size_t memoryBytes() const { return blocks_.memoryBytes(); }

 private:
  struct BlockClasses {
    std::uint64_t mask = 0;  // voxels counted (with a class), bit = VoxelBlockTable::localOf
    std::uint16_t cls[64];   // their classes (by bit)
  };
  void syncBlocks(const SemanticVoxelMap& map, const std::vector<std::uint64_t>& keys,
                  std::vector<VoxelClassChange>& changes);
  // Diffs one block (by key) against the map, taking its new classes.
  void syncBlock(const SemanticVoxelMap& map, std::uint64_t block_key,
                 std::vector<VoxelClassChange>& changes);
  FlatKeyMap<BlockClasses> blocks_;
};

class RegionGrid {
 public:
  // The cells of `segmenter` for a map of `voxel_size` voxels.
  RegionGrid(const RegionSegmenter& segmenter, double voxel_size);

  // Voxel `key` went from class `before` to `after` (kNoClass: not counted). Throws
  // std::invalid_argument (grid unchanged) on an unknown class and std::logic_error when `before`
  // is not counted in its cell.
  void update(const VoxelKey& key, ClassId before, ClassId after);
  void update(const std::vector<VoxelClassChange>& changes) {
    for (const auto& c : changes) update(c.key, c.before, c.after);
  }
  // RegionSegmenter::rasterize() of the voxels counted now, in key order. Throws
  // std::invalid_argument on a grid over 50M cells.
  RegionCellGrid cells();

  // Whether a grid for `segmenter` would count the same (cell size and class kinds): variants
  // that differ only in the 2D part share one grid.
  bool sameCells(const RegionSegmenter& segmenter, double voxel_size) const;
  std::size_t numVoxels() const { return voxels_; }
  std::size_t memoryBytes() const;

 private:
  struct GroundVoxel {
    std::uint64_t key;  // packed: ascending packed keys are ascending VoxelKeys
    ClassId class_id;
  };
  struct CellState {
    std::int64_t i = 0, j = 0;
    std::uint32_t voxels = 0;  // all counted voxels, overhead ones too (they span the bbox)
    std::uint32_t separators = 0, doors = 0, others = 0;
    std::vector<GroundVoxel> ground;  // ascending key
    bool stale = false;               // `cell` is out of date
    RegionCell cell;
  };
  CellState& cellOf(const VoxelKey& key);
  static std::uint32_t* counterOf(CellState& s, RegionClassKind kind);
  static bool isGround(RegionClassKind kind);
  static std::vector<GroundVoxel>::iterator groundSlot(CellState& s, std::uint64_t packed);
  void remove(CellState& s, std::uint64_t packed, RegionClassKind kind);
  void add(CellState& s, std::uint64_t packed, ClassId c, RegionClassKind kind);
  RegionClassKind kindOf(ClassId c) const;  // throws std::invalid_argument on an unknown class
  void refresh(CellState& s) const;

  double voxel_size_;
  double cell_size_;
  std::vector<RegionClassKind> kinds_;  // per class id
  FlatKeyMap<std::uint32_t> index_;     // packed (i, j) -> index into cells_
  std::vector<CellState> cells_;
  std::vector<std::uint32_t> stale_;  // cells_ indices with stale set
  std::size_t voxels_ = 0;
};

}  // namespace g2n
