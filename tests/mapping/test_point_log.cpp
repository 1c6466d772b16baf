// point_log: the keyframe logs' delta coding gives back exactly the points it was given, in
// order, with their segments - smooth raster-like sequences, jumps that need the escape form, the
// extremes of int16, long and one-point runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "g2n/mapping/point_log.hpp"

namespace g2n {
namespace {

struct Pt {
  std::int16_t x, y, z;
  std::uint16_t segment;
  friend bool operator==(const Pt&, const Pt&) = default;
};
struct Run {
  std::uint32_t count;
  std::uint16_t segment;
};

std::vector<Pt> roundTrip(const std::vector<Pt>& pts, std::size_t* bytes_out = nullptr) {
  std::vector<std::uint8_t> bytes(pts.size() * point_log::kMaxBytesPerPoint + 1, 0xEE);
  std::vector<Run> runs;
  const std::size_t n = point_log::encode(pts.data(), pts.size(), bytes.data(), runs);
  EXPECT_LE(n, pts.size() * point_log::kMaxBytesPerPoint);
  EXPECT_EQ(bytes[n], 0xEE);  // nothing written past the count returned
  std::size_t total = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    EXPECT_GT(runs[r].count, 0u);
    if (r > 0) {
      EXPECT_NE(runs[r].segment, runs[r - 1].segment);  // runs are maximal
    }
    total += runs[r].count;
  }
  EXPECT_EQ(total, pts.size());
  std::vector<Pt> out;
  point_log::decode(bytes.data(), runs.data(), runs.size(),
                    [&](std::int16_t x, std::int16_t y, std::int16_t z, std::uint16_t s) {
                      out.push_back(Pt{x, y, z, s});
                    });
  if (bytes_out != nullptr) *bytes_out = n;
  return out;
}

TEST(PointLog, EmptyAndSinglePoint) {
  EXPECT_TRUE(roundTrip({}).empty());
  const std::vector<Pt> one{{-5, 7, 300, 3}};
  EXPECT_EQ(roundTrip(one), one);
}

TEST(PointLog, ExtremesAndDeltaBoundaries) {
  std::vector<Pt> pts;
  const std::int16_t lim[] = {-32768, -32767, -128, -127, -1, 0, 1, 126, 127, 128, 32766, 32767};
  std::uint16_t seg = 0;
  for (const std::int16_t a : lim) {
    for (const std::int16_t b : lim) {
      pts.push_back(Pt{a, b, static_cast<std::int16_t>(a ^ b), seg});
      pts.push_back(Pt{static_cast<std::int16_t>(a / 2), b, a, seg});
      if ((a & 3) == 0) ++seg;
    }
  }
  // Deltas of exactly +-127 (3-byte form) and +-128 (escape form) on each axis.
  std::vector<Pt> steps{{0, 0, 0, 65535}};
  for (const int d : {127, -127, 128, -128, 127, 0, -127, 255, -255}) {
    for (int axis = 0; axis < 3; ++axis) {
      Pt p = steps.back();
      std::int16_t* f = axis == 0 ? &p.x : axis == 1 ? &p.y : &p.z;
      *f = static_cast<std::int16_t>(*f + d);
      steps.push_back(p);
    }
  }
  pts.insert(pts.end(), steps.begin(), steps.end());
  EXPECT_EQ(roundTrip(pts), pts);
}

TEST(PointLog, RasterLikeSequenceIsExactAndSmall) {
  // Rows of a depth image: small steps along a row, a jump at each row start and at "edges".
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> step(-3, 3), jump(-20000, 20000), coin(0, 99);
  std::vector<Pt> pts;
  std::uint16_t seg = 0;
  for (int row = 0; row < 120; ++row) {
    Pt p{static_cast<std::int16_t>(jump(rng)), static_cast<std::int16_t>(row * 2),
         static_cast<std::int16_t>(500 + row), seg};
    for (int col = 0; col < 160; ++col) {
      if (coin(rng) == 0) p.z = static_cast<std::int16_t>(jump(rng));  // a depth edge
      if (coin(rng) < 3) seg = static_cast<std::uint16_t>(coin(rng) % 5);
      p.x = static_cast<std::int16_t>(p.x + 1 + step(rng) / 3);
      p.z = static_cast<std::int16_t>(p.z + step(rng));
      p.segment = seg;
      pts.push_back(p);
    }
  }
  std::size_t bytes = 0;
  EXPECT_EQ(roundTrip(pts, &bytes), pts);
  EXPECT_LT(bytes, 4 * pts.size());  // mostly the 3-byte form
}

TEST(PointLog, RandomPointsAreExact) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> any(-32768, 32767), small(-140, 140), seg(0, 3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Pt> pts;
    Pt p{0, 0, 0, 0};
    for (int i = 0; i < 2000; ++i) {
      if (trial % 2 == 0) {
        p = Pt{static_cast<std::int16_t>(any(rng)), static_cast<std::int16_t>(any(rng)),
               static_cast<std::int16_t>(any(rng)), static_cast<std::uint16_t>(seg(rng))};
      } else {
        auto clamp16 = [](int v) {
          return static_cast<std::int16_t>(std::max(-32768, std::min(32767, v)));
        };
        p = Pt{clamp16(p.x + small(rng)), clamp16(p.y + small(rng)), clamp16(p.z + small(rng)),
               static_cast<std::uint16_t>(i / 50)};
      }
      pts.push_back(p);
    }
    EXPECT_EQ(roundTrip(pts), pts);
  }
}

}  // namespace
}  // namespace g2n
