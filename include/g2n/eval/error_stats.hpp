#pragma once
// Summary statistics of a set of errors (metres): count, mean, median, max.

#include <cstddef>
#include <vector>

namespace g2n::eval {

struct ErrorStats {
  std::size_t count = 0;
  double mean = 0.0;    // 0 when count == 0 (check count)
  double median = 0.0;  // mean of the two middle values for an even count
  double max = 0.0;

  static ErrorStats of(std::vector<double> values);
};

}  // namespace g2n::eval
