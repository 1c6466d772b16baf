#pragma once

#include <cmath>
#include <cstdint>
#include <functional>

#include "g2n/core/transform.hpp"

namespace g2n {

// Integer voxel coordinates: voxel (x,y,z) covers [x*s, (x+1)*s) on each axis, s = voxel size.
struct VoxelKey {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t z = 0;
  friend bool operator==(const VoxelKey&, const VoxelKey&) = default;
  // clang-tidy 14 takes the 0 it synthesises for a defaulted <=> for a null pointer.
  // NOLINTNEXTLINE(modernize-use-nullptr)
  friend auto operator<=>(const VoxelKey&, const VoxelKey&) = default;
};

struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const noexcept {
    // Large primes (Teschner et al. 2003), mixed so neighbouring keys spread.
    std::uint64_t h = static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.x)) * 73856093ULL;
    h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.y)) * 19349669ULL;
    h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.z)) * 83492791ULL;
    h ^= h >> 29;
    h *= 0xbf58476d1ce4e5b9ULL;
    h ^= h >> 32;
    return static_cast<std::size_t>(h);
  }
};

inline VoxelKey voxelKeyOf(const Vec3& p_W, double inv_voxel_size) {
  return VoxelKey{static_cast<std::int32_t>(std::floor(p_W.x() * inv_voxel_size)),
                  static_cast<std::int32_t>(std::floor(p_W.y() * inv_voxel_size)),
                  static_cast<std::int32_t>(std::floor(p_W.z() * inv_voxel_size))};
}

inline Vec3 voxelCenter(const VoxelKey& k, double voxel_size) {
  return Vec3((k.x + 0.5) * voxel_size, (k.y + 0.5) * voxel_size, (k.z + 0.5) * voxel_size);
}

}  // namespace g2n
