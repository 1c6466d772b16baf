#include "g2n/graph/object_box.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace g2n {

namespace {

// Per axis, the cell offsets (from the lowest occupied cell) of the voxels of rank `trim` and
// n - 1 - trim in coordinate order, and the number of cells the axis spans.
struct AxisQuantiles {
  std::size_t lo[3], hi[3], cells[3];
};

// Histogram per axis: two passes over the keys. Used when the spans are a few times n at most -
// a connected object spans at most n cells per axis (times the link tolerance).
void quantilesByHistogram(const std::vector<VoxelKey>& voxels, std::size_t trim, const VoxelKey& lo,
                          AxisQuantiles& q) {
  const std::int32_t lo_of[3] = {lo.x, lo.y, lo.z};
  std::size_t offset[4] = {0, 0, 0, 0};
  for (int a = 0; a < 3; ++a) offset[a + 1] = offset[a] + q.cells[a];
  std::vector<std::uint32_t> hist(offset[3], 0);
  for (const VoxelKey& k : voxels) {
    ++hist[offset[0] + static_cast<std::size_t>(k.x - lo_of[0])];
    ++hist[offset[1] + static_cast<std::size_t>(k.y - lo_of[1])];
    ++hist[offset[2] + static_cast<std::size_t>(k.z - lo_of[2])];
  }
  const std::size_t n = voxels.size();
  for (int a = 0; a < 3; ++a) {
    std::size_t upto = 0;  // voxels in cells [0, c]
    bool have_lo = false;
    for (std::size_t c = 0; c < q.cells[a]; ++c) {
      upto += hist[offset[a] + c];
      if (!have_lo && upto > trim) q.lo[a] = c, have_lo = true;
      if (upto > n - 1 - trim) {
        q.hi[a] = c;
        break;
      }
    }
  }
}

// Selection on copied coordinates, for sparse objects whose spans would make a histogram large.
void quantilesBySelection(const std::vector<VoxelKey>& voxels, std::size_t trim, const VoxelKey& lo,
                          AxisQuantiles& q) {
  const std::size_t n = voxels.size();
  const std::int32_t lo_of[3] = {lo.x, lo.y, lo.z};
  std::vector<std::int32_t> coord(n);
  for (int a = 0; a < 3; ++a) {
    for (std::size_t i = 0; i < n; ++i) {
      const VoxelKey& k = voxels[i];
      coord[i] = a == 0 ? k.x : a == 1 ? k.y : k.z;
    }
    const auto rank = [&](std::size_t r) {
      std::nth_element(coord.begin(), coord.begin() + static_cast<std::ptrdiff_t>(r), coord.end());
      return static_cast<std::size_t>(coord[r] - lo_of[a]);
    };
    q.lo[a] = rank(trim);
    q.hi[a] = rank(n - 1 - trim);
  }
}

}  // namespace

Aabb trimmedBox(const Object3D& object, double trim_fraction, std::size_t min_voxels_to_trim) {
  if (!(trim_fraction >= 0.0 && trim_fraction <= 0.25)) {
    throw std::invalid_argument("trimmedBox: trim_fraction must be in [0, 0.25], got " +
                                std::to_string(trim_fraction));
  }
  const std::size_t n = object.voxels.size();
  const auto trim = static_cast<std::size_t>(trim_fraction * static_cast<double>(n));
  if (trim == 0 || n < min_voxels_to_trim) return object.aabb;

  VoxelKey lo = object.voxels.front(), hi = lo;
  for (const VoxelKey& k : object.voxels) {
    lo = {std::min(lo.x, k.x), std::min(lo.y, k.y), std::min(lo.z, k.z)};
    hi = {std::max(hi.x, k.x), std::max(hi.y, k.y), std::max(hi.z, k.z)};
  }
  AxisQuantiles q{};
  q.cells[0] = static_cast<std::size_t>(std::int64_t{hi.x} - lo.x) + 1;
  q.cells[1] = static_cast<std::size_t>(std::int64_t{hi.y} - lo.y) + 1;
  q.cells[2] = static_cast<std::size_t>(std::int64_t{hi.z} - lo.z) + 1;
  if (q.cells[0] + q.cells[1] + q.cells[2] <= 4 * n + 64) {
    quantilesByHistogram(object.voxels, trim, lo, q);
  } else {
    quantilesBySelection(object.voxels, trim, lo, q);
  }
  Aabb box;
  for (int a = 0; a < 3; ++a) {
    const double voxel =
        (object.aabb.max[a] - object.aabb.min[a]) / static_cast<double>(q.cells[a]);
    box.min[a] = object.aabb.min[a] + voxel * static_cast<double>(q.lo[a]);
    box.max[a] = object.aabb.min[a] + voxel * static_cast<double>(q.hi[a] + 1);
  }
  return box;
}

}  // namespace g2n
