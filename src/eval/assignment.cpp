#include "g2n/eval/assignment.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace g2n::eval {

std::vector<std::optional<std::size_t>> assignMinCost(const CostMatrix& cost) {
  const std::size_t rows = cost.size();
  const std::size_t cols = rows == 0 ? 0 : cost[0].size();
  double max_cost = 0.0;
  for (std::size_t r = 0; r < rows; ++r) {
    if (cost[r].size() != cols) {
      throw std::invalid_argument("assignMinCost: row " + std::to_string(r) + " has " +
                                  std::to_string(cost[r].size()) + " columns, row 0 has " +
                                  std::to_string(cols));
    }
    for (std::size_t c = 0; c < cols; ++c) {
      if (!cost[r][c]) continue;
      const double v = *cost[r][c];
      if (!std::isfinite(v) || v < 0.0) {
        throw std::invalid_argument("assignMinCost: cost[" + std::to_string(r) + "][" +
                                    std::to_string(c) + "] must be finite and >= 0");
      }
      max_cost = std::max(max_cost, v);
    }
  }
  std::vector<std::optional<std::size_t>> result(rows);
  if (rows == 0 || cols == 0) return result;

  // Square problem; forbidden and padding entries cost more than any set of allowed pairs
  // together, so the optimum first maximises the number of allowed pairs.
  const std::size_t n = std::max(rows, cols);
  const double big = (max_cost + 1.0) * static_cast<double>(n + 1);
  auto at = [&](std::size_t r, std::size_t c) {
    if (r < rows && c < cols && cost[r][c]) return *cost[r][c];
    return big;
  };

  // Shortest augmenting paths with potentials (1-based, column 0 is the virtual start).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
  std::vector<std::size_t> p(n + 1, 0), way(n + 1, 0);
  for (std::size_t i = 1; i <= n; ++i) {
    p[0] = i;
    std::size_t j0 = 0;
    std::vector<double> minv(n + 1, inf);
    std::vector<bool> used(n + 1, false);
    do {
      used[j0] = true;
      const std::size_t i0 = p[j0];
      double delta = inf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = at(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const std::size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (std::size_t j = 1; j <= n; ++j) {
    const std::size_t r = p[j] - 1;
    const std::size_t c = j - 1;
    if (r < rows && c < cols && cost[r][c]) result[r] = c;
  }
  return result;
}

}  // namespace g2n::eval
