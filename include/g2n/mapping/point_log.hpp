#pragma once
// The encoding of SemanticVoxelMap's keyframe point logs (used by src/mapping only).
//
// A stored point is three int16 quanta (x, y, z, sensor frame) and a segment index. Points are
// kept in the order they came (image / scan order), where consecutive points are neighbours: each
// is coded relative to the previous one (the first relative to (0, 0, 0)) in one of three forms,
// told apart by the low bits of its first byte:
//   ...0  2 bytes: a 16-bit little-endian word w, fields of w >> 1: dx 5 bits, dy 4, dz 6
//         (biased: dx in [-16, 15], dy in [-8, 7], dz in [-32, 31]; depth steps are the widest)
//   ..01  3 bytes: a 24-bit word w, fields of w >> 2: dx 7 bits, dy 7, dz 8 ([-64, 63] twice,
//         [-128, 127])
//   ..11  7 bytes: the byte 0x03, then x, y, z as int16 (absolute)
// Segment indices are kept apart as runs of equal index. Lossless: decode gives back exactly the
// points encode was given, in order. A 640x480 frame takes ~2.1 bytes a point (the demo's frames:
// ~75 % in the 2-byte form, nearly all the rest in 3) instead of 8 - fewer new pages per keyframe.

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace g2n::point_log {

inline constexpr std::uint8_t kEscape = 0x03;
inline constexpr std::size_t kMaxBytesPerPoint = 7;
// decode() may read this many bytes past the end of what encode() wrote (a 2-byte form is read
// with a 3-byte load): buffers handed to decode() hold them too (any value).
inline constexpr std::size_t kDecodePadding = 1;

// Encodes pts[0, n) (fields x, y, z: int16; segment: uint16) into `out`, which has room for
// kMaxBytesPerPoint * n bytes, and appends the segment runs to `runs` (a vector of {count,
// segment}; a run continues the last one already in `runs` only if the caller left one there -
// pass it empty). Returns the number of bytes used; the byte after them may be written too (as
// part of a 3-byte store), never one beyond kMaxBytesPerPoint * n.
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
    if (static_cast<std::uint32_t>(dx + 64) < 128u && static_cast<std::uint32_t>(dy + 64) < 128u &&
        static_cast<std::uint32_t>(dz + 128) < 256u) [[likely]] {
      // Both short forms computed, one chosen without a branch (the choice is data-dependent).
      const bool two = static_cast<std::uint32_t>(dx + 16) < 32u &&
                       static_cast<std::uint32_t>(dy + 8) < 16u &&
                       static_cast<std::uint32_t>(dz + 32) < 64u;
      const std::uint32_t w2 =
          static_cast<std::uint32_t>((dx + 16) | ((dy + 8) << 5) | ((dz + 32) << 9)) << 1;
      const std::uint32_t w3 =
          (static_cast<std::uint32_t>((dx + 64) | ((dy + 64) << 7) | ((dz + 128) << 14)) << 2) | 1u;
      const std::uint32_t w = two ? w2 : w3;
      o[0] = static_cast<std::uint8_t>(w);
      o[1] = static_cast<std::uint8_t>(w >> 8);
      o[2] = static_cast<std::uint8_t>(w >> 16);
      o += two ? 2 : 3;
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
// encode() wrote into `in` with runs [runs, runs + num_runs), in order. `in` holds
// kDecodePadding bytes after the encoded ones.
template <typename Run, typename F>
void decode(const std::uint8_t* in, const Run* runs, std::size_t num_runs, F&& f) {
  std::int32_t x = 0, y = 0, z = 0;
  for (std::size_t r = 0; r < num_runs; ++r) {
    const std::uint16_t segment = runs[r].segment;
    for (std::uint32_t i = runs[r].count; i != 0; --i) {
      const std::uint32_t w = static_cast<std::uint32_t>(in[0]) |
                              (static_cast<std::uint32_t>(in[1]) << 8) |
                              (static_cast<std::uint32_t>(in[2]) << 16);
      if ((w & 3u) != 3u) [[likely]] {
        // The two short forms without a branch between them.
        const bool two = (w & 1u) == 0;
        const std::uint32_t v2 = (w & 0xFFFFu) >> 1, v3 = w >> 2;
        x += two ? static_cast<std::int32_t>(v2 & 31u) - 16
                 : static_cast<std::int32_t>(v3 & 127u) - 64;
        y += two ? static_cast<std::int32_t>((v2 >> 5) & 15u) - 8
                 : static_cast<std::int32_t>((v3 >> 7) & 127u) - 64;
        z += two ? static_cast<std::int32_t>(v2 >> 9) - 32
                 : static_cast<std::int32_t>(v3 >> 14) - 128;
        in += two ? 2 : 3;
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
