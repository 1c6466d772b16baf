#include "g2n/graph/footprint_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace g2n {

FootprintGrid::FootprintGrid(double cell_m, double reach_m) : cell_m_(cell_m), reach_m_(reach_m) {
  if (!(std::isfinite(cell_m) && cell_m > 0.0)) {
    throw std::invalid_argument("FootprintGrid: cell size must be > 0, got " +
                                std::to_string(cell_m));
  }
  if (!(std::isfinite(reach_m) && reach_m >= 0.0)) {
    throw std::invalid_argument("FootprintGrid: reach must be >= 0, got " +
                                std::to_string(reach_m));
  }
}

FootprintGrid::CellRange FootprintGrid::rangeOf(double min_x, double max_x, double min_y,
                                                double max_y) const {
  auto cell = [this](double v) { return static_cast<std::int64_t>(std::floor(v / cell_m_)); };
  return CellRange{cell(min_x), cell(max_x), cell(min_y), cell(max_y)};
}

std::uint64_t FootprintGrid::cellKey(std::int64_t x, std::int64_t y) {
  return (static_cast<std::uint64_t>(x) << 32) ^ (static_cast<std::uint64_t>(y) & 0xffffffffULL);
}

void FootprintGrid::unlink(ObjectId id, const CellRange& r) {
  for (std::int64_t x = r.x0; x <= r.x1; ++x) {
    for (std::int64_t y = r.y0; y <= r.y1; ++y) {
      const auto it = cells_.find(cellKey(x, y));
      if (it == cells_.end()) continue;
      auto& ids = it->second;
      ids.erase(std::find(ids.begin(), ids.end(), id));
      if (ids.empty()) cells_.erase(it);
    }
  }
}

void FootprintGrid::set(ObjectId id, const Aabb& box) {
  if (!box.min.allFinite() || !box.max.allFinite()) {
    throw std::invalid_argument("FootprintGrid: object " + std::to_string(id) +
                                " has a box that is not finite");
  }
  // A margin over reach, so a gap that rounds to exactly reach still shares a cell.
  const double pad = reach_m_ + 1e-6;
  const CellRange r =
      rangeOf(box.min.x() - pad, box.max.x() + pad, box.min.y() - pad, box.max.y() + pad);
  auto [it, inserted] = entries_.try_emplace(id, Entry{box, r});
  if (!inserted) {
    const CellRange& old = it->second.cells;
    it->second.box = box;
    if (old.x0 == r.x0 && old.x1 == r.x1 && old.y0 == r.y0 && old.y1 == r.y1) return;
    unlink(id, old);
    it->second.cells = r;
  }
  for (std::int64_t x = r.x0; x <= r.x1; ++x) {
    for (std::int64_t y = r.y0; y <= r.y1; ++y) cells_[cellKey(x, y)].push_back(id);
  }
}

void FootprintGrid::erase(ObjectId id) {
  const auto it = entries_.find(id);
  if (it == entries_.end()) return;
  unlink(id, it->second.cells);
  entries_.erase(it);
}

void FootprintGrid::clear() {
  entries_.clear();
  cells_.clear();
}

const Aabb* FootprintGrid::box(ObjectId id) const {
  const auto it = entries_.find(id);
  return it == entries_.end() ? nullptr : &it->second.box;
}

void FootprintGrid::candidates(const Aabb& query, std::vector<ObjectId>& out) const {
  const CellRange r = rangeOf(query.min.x(), query.max.x(), query.min.y(), query.max.y());
  seen_.clear();
  for (std::int64_t x = r.x0; x <= r.x1; ++x) {
    for (std::int64_t y = r.y0; y <= r.y1; ++y) {
      const auto it = cells_.find(cellKey(x, y));
      if (it != cells_.end()) seen_.insert(seen_.end(), it->second.begin(), it->second.end());
    }
  }
  std::sort(seen_.begin(), seen_.end());
  seen_.erase(std::unique(seen_.begin(), seen_.end()), seen_.end());
  out.insert(out.end(), seen_.begin(), seen_.end());
}

}  // namespace g2n
