#pragma once
// Object footprints (the x-y extent of their boxes) in a uniform grid, for the graph's "which
// objects are near enough to relate" scan: a query visits the cells under one box instead of every
// object of the map, so its cost follows the neighbourhood, not the map.
//
// Each box is entered in every cell that its footprint, grown by `reach` on all four sides,
// overlaps. Any box whose footprint lies within `reach` of a query footprint along both x and y
// then shares a cell with the query, so candidates() returns a superset of those boxes; callers
// apply their exact test to it.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "g2n/mapping/object3d.hpp"

namespace g2n {

class FootprintGrid {
 public:
  // Throws std::invalid_argument unless cell_m > 0 and reach_m >= 0 (both finite).
  FootprintGrid(double cell_m, double reach_m);

  // Enters or moves the object's box.
  void set(ObjectId id, const Aabb& box);
  void erase(ObjectId id);
  void clear();
  std::size_t size() const { return entries_.size(); }
  const Aabb* box(ObjectId id) const;

  // Appends the ids of the boxes sharing a cell with the query footprint (each id once).
  void candidates(const Aabb& query, std::vector<ObjectId>& out) const;

 private:
  struct CellRange {
    std::int64_t x0, x1, y0, y1;  // inclusive
  };
  struct Entry {
    Aabb box;
    CellRange cells;
  };
  CellRange rangeOf(double min_x, double max_x, double min_y, double max_y) const;
  static std::uint64_t cellKey(std::int64_t x, std::int64_t y);
  void unlink(ObjectId id, const CellRange& r);

  double cell_m_;
  double reach_m_;
  std::unordered_map<ObjectId, Entry> entries_;
  std::unordered_map<std::uint64_t, std::vector<ObjectId>> cells_;
  mutable std::vector<ObjectId> seen_;  // scratch of candidates()
};

}  // namespace g2n
