#pragma once
// Triangle meshes from PLY files (ascii or binary little-endian): vertex positions and faces
// only, other properties skipped. Enough for ground-truth meshes (Replica) in checks and tests.

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "g2n/core/transform.hpp"

namespace g2n::io {

struct TriangleMesh {
  std::vector<Vec3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // polygons are fanned into triangles
};

// Throws std::runtime_error naming the file and the header line / element that is wrong, and
// when a face indexes a vertex that does not exist or the data is truncated.
TriangleMesh readPlyMesh(const std::filesystem::path& file);

}  // namespace g2n::io
