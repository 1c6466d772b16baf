#pragma once
// Counter-based random numbers for the PSG emulator: every stream is a pure function of
// (seed, frame, purpose, key), so a decision never depends on which frames or objects were drawn
// before it.

#include <cmath>
#include <cstdint>

namespace g2n::sim::detail {

enum class RngPurpose : std::uint64_t {
  kDetect = 1,
  kLabel,
  kBoundary,
  kBleed,
  kFragment,
  kSegmentScore,
  kStuffDetect,
  kFalsePositive,
  kRelation,
  kPredicate,
  kRelationScore,
  kSpurious,
};

inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class PsgRng {
 public:
  PsgRng(std::uint64_t seed, std::uint64_t frame, RngPurpose purpose, std::uint64_t key)
      : state_(
            mix64(mix64(mix64(mix64(seed) ^ frame) ^ static_cast<std::uint64_t>(purpose)) ^ key)) {}

  std::uint64_t next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return mix64(state_);
  }
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  bool bernoulli(double p) { return uniform() < p; }
  // Standard normal (Box-Muller; one value per call keeps the stream position simple).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  // Poisson (Knuth's product method; means here are small).
  int poisson(double mean) {
    if (!(mean > 0.0)) return 0;
    const double limit = std::exp(-mean);
    int k = 0;
    double p = uniform();
    while (p > limit && k < 10000) {
      ++k;
      p *= uniform();
    }
    return k;
  }
  std::size_t index(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }

 private:
  std::uint64_t state_;
};

inline std::uint64_t hashKey(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0) {
  return mix64(mix64(mix64(a) ^ b) ^ c);
}

}  // namespace g2n::sim::detail
