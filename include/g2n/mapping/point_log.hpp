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

// Encodes points one at a time (what encode() does in one call), so a caller can interleave the
// coding with other per-point work. `out` has room for kMaxBytesPerPoint bytes per point put;
// segment runs are appended to `runs` (a vector of {count, segment}), the last one by finish().
template <typename Runs>
class Encoder {
 public:
  Encoder(std::uint8_t* out, Runs& runs) : out_(out), o_(out), runs_(&runs) {}

  template <typename Point>
  void put(const Point& p) {
    const std::int32_t x = p.x, y = p.y, z = p.z;
    const std::int32_t dx = x - px_, dy = y - py_, dz = z - pz_;
    if (static_cast<std::uint32_t>(dx + 127) <= 254u &&
        static_cast<std::uint32_t>(dy + 127) <= 254u &&
        static_cast<std::uint32_t>(dz + 127) <= 254u) {
      o_[0] = static_cast<std::uint8_t>(static_cast<std::int8_t>(dx));
      o_[1] = static_cast<std::uint8_t>(static_cast<std::int8_t>(dy));
      o_[2] = static_cast<std::uint8_t>(static_cast<std::int8_t>(dz));
      o_ += 3;
    } else {
      const std::int16_t xyz[3] = {p.x, p.y, p.z};
      o_[0] = kEscape;
      std::memcpy(o_ + 1, xyz, sizeof xyz);
      o_ += 7;
    }
    px_ = x, py_ = y, pz_ = z;
    if (run_ != 0 && p.segment == run_segment_) {
      ++run_;
    } else {
      if (run_ != 0) runs_->push_back({run_, run_segment_});
      run_ = 1;
      run_segment_ = p.segment;
    }
  }
  // Closes the last run; returns the number of bytes written.
  std::size_t finish() {
    if (run_ != 0) runs_->push_back({run_, run_segment_});
    run_ = 0;
    return static_cast<std::size_t>(o_ - out_);
  }

 private:
  std::uint8_t* out_;
  std::uint8_t* o_;
  Runs* runs_;
  std::int32_t px_ = 0, py_ = 0, pz_ = 0;
  std::uint32_t run_ = 0;
  std::uint16_t run_segment_ = 0;
};

// Encodes pts[0, n) (fields x, y, z: int16; segment: uint16) into `out`, which has room for
// kMaxBytesPerPoint * n bytes, and appends the segment runs to `runs` (a vector of {count,
// segment}; a run continues the last one already in `runs` only if the caller left one there -
// pass it empty). Returns the number of bytes written.
template <typename Point, typename Runs>
std::size_t encode(const Point* pts, std::size_t n, std::uint8_t* out, Runs& runs) {
  Encoder<Runs> enc(out, runs);
  for (std::size_t i = 0; i < n; ++i) enc.put(pts[i]);
  return enc.finish();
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
