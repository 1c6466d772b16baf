#pragma once
// The box the graph reasons with. An object's voxel hull (Object3D::aabb) is stretched by a few
// outlier voxels: 2D mask bleed paints the chair beside a table with the table's class, and those
// voxels join the table's cluster. One such row moves the hull's face by the whole gap, which turns
// "chair in front of table" into "chair in table" and shifts the box centre. Trimming a small share
// of the voxels at each end of each axis keeps the box on the object's bulk.

#include "g2n/mapping/object3d.hpp"

namespace g2n {

// Per axis, the voxel-cube range that leaves out floor(trim_fraction * n) of the object's n voxels
// at each end (quantiles of the voxel coordinates). trim_fraction = 0, or fewer than
// `min_voxels_to_trim` voxels, gives the hull. The voxel size is taken from the hull itself
// (hull = voxel cubes), so no map is needed. Throws std::invalid_argument when trim_fraction is
// outside [0, 0.25].
Aabb trimmedBox(const Object3D& object, double trim_fraction, std::size_t min_voxels_to_trim = 20);

}  // namespace g2n
