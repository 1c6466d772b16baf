#pragma once
// Rectangular assignment (Hungarian / Kuhn-Munkres, O(n^3)) with forbidden pairs: among all
// assignments it picks one with the largest number of allowed pairs and, among those, the smallest
// total cost.

#include <cstddef>
#include <optional>
#include <vector>

namespace g2n::eval {

// cost[r][c]: the cost of pairing row r with column c, or nullopt when they may not be paired.
// All rows must have the same length; costs must be finite and >= 0 (std::invalid_argument
// otherwise). Returns, per row, its column or nullopt.
using CostMatrix = std::vector<std::vector<std::optional<double>>>;
std::vector<std::optional<std::size_t>> assignMinCost(const CostMatrix& cost);

}  // namespace g2n::eval
