#include "g2n/graph/object_box.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace g2n {

Aabb trimmedBox(const Object3D& object, double trim_fraction, std::size_t min_voxels_to_trim) {
  if (!(trim_fraction >= 0.0 && trim_fraction <= 0.25)) {
    throw std::invalid_argument("trimmedBox: trim_fraction must be in [0, 0.25], got " +
                                std::to_string(trim_fraction));
  }
  const std::size_t n = object.voxels.size();
  const auto trim = static_cast<std::size_t>(trim_fraction * static_cast<double>(n));
  if (trim == 0 || n < min_voxels_to_trim) return object.aabb;

  Aabb box;
  std::vector<std::int32_t> coord(n);
  for (int axis = 0; axis < 3; ++axis) {
    for (std::size_t i = 0; i < n; ++i) {
      const VoxelKey& k = object.voxels[i];
      coord[i] = axis == 0 ? k.x : axis == 1 ? k.y : k.z;
    }
    const auto [lo_it, hi_it] = std::minmax_element(coord.begin(), coord.end());
    const std::int32_t lo_all = *lo_it, hi_all = *hi_it;
    const double cells = static_cast<double>(hi_all - lo_all + 1);
    const double voxel = (object.aabb.max[axis] - object.aabb.min[axis]) / cells;
    std::nth_element(coord.begin(), coord.begin() + static_cast<std::ptrdiff_t>(trim), coord.end());
    const std::int32_t lo = coord[trim];
    std::nth_element(coord.begin(), coord.begin() + static_cast<std::ptrdiff_t>(n - 1 - trim),
                     coord.end());
    const std::int32_t hi = coord[n - 1 - trim];
    box.min[axis] = object.aabb.min[axis] + voxel * (lo - lo_all);
    box.max[axis] = object.aabb.min[axis] + voxel * (hi - lo_all + 1);
  }
  return box;
}

}  // namespace g2n
