#pragma once
// Regions from the voxel map (DESIGN §4): a 2D free-space grid (cells holding floor / ground
// voxels or the footprint of furniture standing on them, minus walls and doors), cut at doors by
// erosion (free space narrower than door_max_width disappears, so rooms fall apart at doorways and
// door voxels), components of one ground class become seeds, seeds grow back over the free space.
// Roads are their own regions and cut the outdoor areas; areas on both sides of a road are
// connected "across" it. Each object belongs to the region of the cell under its centroid.
//
// Names come from the contents (bed → bedroom, toilet → bathroom, refrigerator/oven/microwave →
// kitchen, couch + tv → living room, laptop/keyboard/mouse/tv with a table → office, dining table
// → dining room; outdoors road → road, cars → parking lot), else "area N"; repeated names get a
// number ("office 2").
//
// Two stages: rasterize() folds the voxels into one RegionCell per (x, y) cell, segment(grid) does
// the 2D part. The pipeline keeps the cells up to date from the voxels that changed (RegionGrid,
// region_grid.hpp) instead of rasterizing the whole map for every region update.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "g2n/graph/scene_graph.hpp"

namespace g2n {

struct RegionConfig {
  double cell_size_m = 0.1;            // a map with coarser voxels uses its voxel size
  double door_max_width_m = 1.1;       // openings narrower than this separate regions
  double min_region_area_m2 = 1.5;     // smaller seeds are dropped (their cells join neighbours)
  double max_object_distance_m = 1.0;  // objects off the grid join the nearest region within this
  double polygon_simplify_m = 0.0;     // reserved: hulls are exact on the cell grid
  // Class names (unknown names are ignored, so other label spaces work).
  std::vector<std::string> indoor_floor_classes{"floor-wood", "floor-other-merged", "rug-merged",
                                                "carpet", "stairs"};
  std::vector<std::string> outdoor_ground_classes{
      "pavement-merged", "grass-merged", "dirt-merged", "sand",    "gravel",
      "playingfield",    "snow",         "platform",    "railroad"};
  std::vector<std::string> road_classes{"road"};
  std::vector<std::string> separator_classes{"wall-brick",
                                             "wall-stone",
                                             "wall-tile",
                                             "wall-wood",
                                             "wall-other-merged",
                                             "fence-merged",
                                             "building-other-merged",
                                             "house"};
  std::vector<std::string> door_classes{"door-stuff", "door"};
  void validate() const;  // throws std::invalid_argument naming the field
};

struct RegionVoxel {
  VoxelKey key;
  ClassId class_id = kNoClass;
};

// What a class is to the region grid. kOverhead: ceiling and sky, which stand over a cell without
// blocking it; kUnknown: anything else (furniture, objects), which stands on the floor.
enum class RegionClassKind : std::uint8_t {
  kUnknown,
  kIndoor,
  kOutdoor,
  kRoad,
  kSeparator,
  kDoor,
  kOverhead
};

// One (x, y) cell: what segmentation needs of the voxels whose centres fall in it.
struct RegionCell {
  bool separator = false;
  bool door = false;
  bool other = false;              // furniture or other non-ground voxels stand here
  ClassId ground = kNoClass;       // most frequent ground class (ties: the lower id)
  std::uint16_t ground_count = 0;  // ground voxels (modulo 2^16)
  float ground_z_sum = 0.0f;       // their centre heights, summed in key order
  friend bool operator==(const RegionCell&, const RegionCell&) = default;
};

// The cells of the bounding box of all voxels' cells, row-major: cell (i, j) covers
// [i, i + 1) x [j, j + 1) times cell_size_m in world x, y and is cells[(j - min_j) * width +
// (i - min_i)]. Empty when there are no voxels.
struct RegionCellGrid {
  double cell_size_m = 0.0;
  std::int64_t min_i = 0, min_j = 0;
  std::int64_t width = 0, height = 0;
  std::vector<RegionCell> cells;
  bool empty() const { return cells.empty(); }
  friend bool operator==(const RegionCellGrid&, const RegionCellGrid&) = default;
};

struct RegionSegmentation {
  std::vector<RegionNode> regions;  // ids 1..N
  std::vector<RegionConnection> connections;
  std::map<ObjectId, RegionId> object_region;
  std::size_t free_cells = 0;
};

class RegionSegmenter {
 public:
  RegionSegmenter(const RegionConfig& config, const LabelSpace& labels);
  // `voxels`: the fused map (key, class) in key order; `objects`: graph objects (for membership,
  // names and door ids). Deterministic: the same input gives the same regions and ids.
  RegionSegmentation segment(const std::vector<RegionVoxel>& voxels, double voxel_size,
                             const std::map<ObjectId, ObjectNode>& objects) const {
    return segment(rasterize(voxels, voxel_size), objects);
  }
  // The 2D part, on cells of this segmenter's cellSize() (throws std::invalid_argument otherwise).
  RegionSegmentation segment(const RegionCellGrid& grid,
                             const std::map<ObjectId, ObjectNode>& objects) const;
  // The cells of `voxels` (heights summed in the order given). Throws std::invalid_argument on an
  // unknown class or a grid over 50M cells.
  RegionCellGrid rasterize(const std::vector<RegionVoxel>& voxels, double voxel_size) const;

  const RegionConfig& config() const { return config_; }
  const LabelSpace& labels() const { return labels_; }
  // A voxel marks the one cell holding its centre, so cells finer than the voxels would leave
  // unobserved gaps between every column: cells are never finer than the voxels.
  double cellSize(double voxel_size) const;
  RegionClassKind kindOf(ClassId c) const;  // kUnknown for an invalid id too
  const std::vector<RegionClassKind>& classKinds() const { return class_kind_; }  // per class id
  // Throws std::invalid_argument unless a grid of W x H cells may be built.
  static void checkGridSize(std::int64_t width, std::int64_t height, double cell_size_m);

 private:
  RegionConfig config_;
  const LabelSpace& labels_;
  std::vector<RegionClassKind> class_kind_;  // per class id
};

// Convex hull (counter-clockwise, no repeated first point) of a point set.
std::vector<Vec2> convexHull(std::vector<Vec2> points);
bool pointInPolygon(const Vec2& p, const std::vector<Vec2>& polygon);

}  // namespace g2n
