#pragma once
// The encoding of SemanticVoxelMap's keyframe point logs (used by src/mapping only).
//
// A stored point is three int16 quanta (x, y, z, sensor frame) and a segment index. Points are
// kept in the order they came (image / scan order), where consecutive points are neighbours: each
// is coded relative to the previous one (the first relative to (0, 0, 0)) as three bytes dx, dy,
// dz (int8, each in [-127, 127]) when all three fit, else as the byte 0x80 followed by x, y, z as
// int16 (7 bytes; 0x80 = -128 is never a delta byte, so the first byte says which form follows).
// Segment indices are kept apart as runs of equal index. Lossless: decode gives back exactly the
// points encode was given, in order. A 640x480 frame takes ~3.1 bytes a point instead of 8.

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace g2n::point_log {

inline constexpr std::uint8_t kEscape = 0x80;
inline constexpr std::size_t kMaxBytesPerPoint = 7;

// Encodes pts[0, n) (fields x, y, z: int16; segment: uint16) into `out`, which has room for
// kMaxBytesPerPoint * n bytes, and appends the segment runs to `runs` (a vector of {count,
// segment}; a run continues the last one already in `runs` only if the caller left one there -
// pass it empty). Returns the number of bytes written.
template <typename Point, typename Runs>
std::size_t encode(const Point* pts, std::size_t n, std::uint8_t* out, Runs& runs) {
  std::uint8_t* o = out;
  std::int32_t px = 0, py = 0, pz = 0;
  std::uint32_t run = 0;
  std::uint16_t run_segment = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Point& p = pts[i];
    const std::int32_t x = p.x, y = p.y, z = p.z;
    const std::int32_t dx = x - px, dy = y - py, dz = z - pz;
    if (static_cast<std::uint32_t>(dx + 127) <= 254u &&
        static_cast<std::uint32_t>(dy + 127) <= 254u &&
        static_cast<std::uint32_t>(dz + 127) <= 254u) {
      o[0] = static_cast<std::uint8_t>(static_cast<std::int8_t>(dx));
      o[1] = static_cast<std::uint8_t>(static_cast<std::int8_t>(dy));
      o[2] = static_cast<std::uint8_t>(static_cast<std::int8_t>(dz));
      o += 3;
    } else {
      const std::int16_t xyz[3] = {p.x, p.y, p.z};
      o[0] = kEscape;
      std::memcpy(o + 1, xyz, sizeof xyz);
      o += 7;
    }
    px = x, py = y, pz = z;
    if (run != 0 && p.segment == run_segment) {
      ++run;
    } else {
      if (run != 0) runs.push_back({run, run_segment});
      run = 1;
      run_segment = p.segment;
    }
  }
  if (run != 0) runs.push_back({run, run_segment});
  return static_cast<std::size_t>(o - out);
}

// Calls f(std::int16_t x, std::int16_t y, std::int16_t z, std::uint16_t segment) for every point
// encode() wrote into `in` with runs [runs, runs + num_runs), in order.
template <typename Run, typename F>
void decode(const std::uint8_t* in, const Run* runs, std::size_t num_runs, F&& f) {
  std::int32_t x = 0, y = 0, z = 0;
  for (std::size_t r = 0; r < num_runs; ++r) {
    const std::uint16_t segment = runs[r].segment;
    for (std::uint32_t i = runs[r].count; i != 0; --i) {
      if (in[0] != kEscape) [[likely]] {
        x += static_cast<std::int8_t>(in[0]);
        y += static_cast<std::int8_t>(in[1]);
        z += static_cast<std::int8_t>(in[2]);
        in += 3;
      } else {
        std::int16_t xyz[3];
        std::memcpy(xyz, in + 1, sizeof xyz);
        x = xyz[0], y = xyz[1], z = xyz[2];
        in += 7;
      }
      f(static_cast<std::int16_t>(x), static_cast<std::int16_t>(y), static_cast<std::int16_t>(z),
        segment);
    }
  }
}

}  // namespace g2n::point_log
