#include "g2n/graph/regions.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <set>
#include <stdexcept>
#include <unordered_map>

namespace g2n {

void RegionConfig::validate() const {
  auto positive = [](double v, const char* f) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("RegionConfig.") + f + " must be positive");
    }
  };
  positive(cell_size_m, "cell_size_m");
  positive(door_max_width_m, "door_max_width_m");
  positive(min_region_area_m2, "min_region_area_m2");
  if (!(max_object_distance_m >= 0.0)) {
    throw std::invalid_argument("RegionConfig.max_object_distance_m must be >= 0");
  }
  if (!(polygon_simplify_m >= 0.0)) {
    throw std::invalid_argument("RegionConfig.polygon_simplify_m must be >= 0");
  }
}

RegionSegmenter::RegionSegmenter(const RegionConfig& config, const LabelSpace& labels)
    : config_(config),
      labels_(labels),
      class_kind_(labels.numClasses(), RegionClassKind::kUnknown) {
  config_.validate();
  auto mark = [&](const std::vector<std::string>& names, RegionClassKind kind) {
    for (const auto& n : names) {
      if (const auto c = labels_.classId(n)) class_kind_[static_cast<std::size_t>(*c)] = kind;
    }
  };
  // Per class once, not a short-name string per voxel of every region update.
  for (std::size_t c = 0; c < class_kind_.size(); ++c) {
    const auto id = static_cast<ClassId>(c);
    if (!labels_.validClass(id)) continue;
    const std::string name = labels_.shortName(id);
    if (name == "ceiling" || name == "sky") class_kind_[c] = RegionClassKind::kOverhead;
  }
  mark(config_.indoor_floor_classes, RegionClassKind::kIndoor);
  mark(config_.outdoor_ground_classes, RegionClassKind::kOutdoor);
  mark(config_.road_classes, RegionClassKind::kRoad);
  mark(config_.separator_classes, RegionClassKind::kSeparator);
  mark(config_.door_classes, RegionClassKind::kDoor);
}

RegionClassKind RegionSegmenter::kindOf(ClassId c) const {
  if (!labels_.validClass(c)) return RegionClassKind::kUnknown;
  return class_kind_[static_cast<std::size_t>(c)];
}

double RegionSegmenter::cellSize(double voxel_size) const {
  return std::max(config_.cell_size_m, voxel_size);
}

void RegionSegmenter::checkGridSize(std::int64_t width, std::int64_t height, double cell_size_m) {
  if (width * height > 50'000'000) {
    throw std::invalid_argument(fmt::format(
        "RegionSegmenter: map spans {}x{} cells of {} m; raise RegionConfig.cell_size_m", width,
        height, cell_size_m));
  }
}

std::vector<Vec2> convexHull(std::vector<Vec2> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Vec2> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

bool pointInPolygon(const Vec2& p, const std::vector<Vec2>& poly) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

namespace {

constexpr std::int32_t kNone = -1;

std::string nameFromContents(const std::map<std::string, int>& counts, bool indoor) {
  auto has = [&](const char* n) {
    const auto it = counts.find(n);
    return it != counts.end() && it->second > 0;
  };
  if (indoor) {
    if (has("bed")) return "bedroom";
    if (has("toilet")) return "bathroom";
    if (has("refrigerator") || has("oven") || has("microwave")) return "kitchen";
    if (has("couch") && has("tv")) return "living room";
    if (has("laptop") || has("keyboard") || has("mouse")) return "office";
    if (has("dining_table") || has("table")) return "dining room";
    if (has("couch")) return "living room";
    return {};
  }
  if (has("car") || has("truck") || has("bus") || has("motorcycle")) return "parking lot";
  return {};
}

}  // namespace

RegionCellGrid RegionSegmenter::rasterize(const std::vector<RegionVoxel>& voxels,
                                          double voxel_size) const {
  RegionCellGrid grid;
  if (voxels.empty() || !(voxel_size > 0.0)) return grid;
  const double cs = cellSize(voxel_size);
  grid.cell_size_m = cs;

  std::int64_t min_i = std::numeric_limits<std::int64_t>::max(), min_j = min_i;
  std::int64_t max_i = std::numeric_limits<std::int64_t>::min(), max_j = max_i;
  auto cellOf = [&](double x, double y) {
    return std::pair<std::int64_t, std::int64_t>{static_cast<std::int64_t>(std::floor(x / cs)),
                                                 static_cast<std::int64_t>(std::floor(y / cs))};
  };
  for (const auto& v : voxels) {
    const Vec3 c = voxelCenter(v.key, voxel_size);
    const auto [i, j] = cellOf(c.x(), c.y());
    min_i = std::min(min_i, i), max_i = std::max(max_i, i);
    min_j = std::min(min_j, j), max_j = std::max(max_j, j);
  }
  const std::int64_t W = max_i - min_i + 1, H = max_j - min_j + 1;
  checkGridSize(W, H, cs);
  grid.min_i = min_i, grid.min_j = min_j, grid.width = W, grid.height = H;
  const auto N = static_cast<std::size_t>(W * H);
  grid.cells.resize(N);
  std::vector<RegionCell>& cells = grid.cells;
  // Ground votes while a cell has seen one ground class only (nearly every cell); the vote map
  // below is filled only once a second class shows up. Of several, the most frequent wins (ties:
  // the lower id).
  struct Votes {
    bool mixed = false;
    ClassId vote_class = kNoClass;
    int vote_count = 0;
  };
  std::vector<Votes> votes(N);
  std::unordered_map<std::size_t, std::map<ClassId, int>> ground_votes;
  auto idx = [&](std::int64_t i, std::int64_t j) {
    return static_cast<std::size_t>((j - min_j) * W + (i - min_i));
  };
  for (const auto& v : voxels) {
    const Vec3 c = voxelCenter(v.key, voxel_size);
    const auto [i, j] = cellOf(c.x(), c.y());
    const std::size_t k = idx(i, j);
    RegionCell& cell = cells[k];
    switch (kindOf(v.class_id)) {
      case RegionClassKind::kSeparator:
        cell.separator = true;
        break;
      case RegionClassKind::kDoor:
        cell.door = true;
        break;
      case RegionClassKind::kIndoor:
      case RegionClassKind::kOutdoor:
      case RegionClassKind::kRoad: {
        Votes& vo = votes[k];
        if (vo.mixed) {
          ++ground_votes[k][v.class_id];
        } else if (vo.vote_count == 0 || vo.vote_class == v.class_id) {
          vo.vote_class = v.class_id;
          ++vo.vote_count;
        } else {
          vo.mixed = true;
          auto& m = ground_votes[k];
          m[vo.vote_class] = vo.vote_count;
          ++m[v.class_id];
        }
        cell.ground_z_sum += static_cast<float>(c.z());
        ++cell.ground_count;
        break;
      }
      case RegionClassKind::kOverhead:
        break;
      case RegionClassKind::kUnknown:
        if (!labels_.validClass(v.class_id)) (void)labels_.className(v.class_id);  // throws
        cell.other = true;
        break;
    }
  }
  for (std::size_t k = 0; k < N; ++k) {
    if (!votes[k].mixed && votes[k].vote_count > 0) cells[k].ground = votes[k].vote_class;
  }
  for (auto& [k, m] : ground_votes) {
    int best = 0;
    for (const auto& [c, n] : m) {
      if (n > best) best = n, cells[k].ground = c;
    }
  }
  return grid;
}

RegionSegmentation RegionSegmenter::segment(const RegionCellGrid& grid,
                                            const std::map<ObjectId, ObjectNode>& objects) const {
  RegionSegmentation out;
  if (grid.empty()) return out;
  const double cs = grid.cell_size_m;
  if (!(cs >= config_.cell_size_m) || !std::isfinite(cs) ||
      grid.cells.size() != static_cast<std::size_t>(grid.width * grid.height)) {
    throw std::invalid_argument(fmt::format(
        "RegionSegmenter: a grid of {} m cells ({}x{}, {} cells) for RegionConfig.cell_size_m {}",
        cs, grid.width, grid.height, grid.cells.size(), config_.cell_size_m));
  }
  const std::int64_t min_i = grid.min_i, min_j = grid.min_j;
  const std::int64_t W = grid.width, H = grid.height;
  const std::int64_t max_i = min_i + W - 1, max_j = min_j + H - 1;
  const auto N = static_cast<std::size_t>(W * H);
  const std::vector<RegionCell>& cells = grid.cells;
  auto cellOf = [&](double x, double y) {
    return std::pair<std::int64_t, std::int64_t>{static_cast<std::int64_t>(std::floor(x / cs)),
                                                 static_cast<std::int64_t>(std::floor(y / cs))};
  };
  auto idx = [&](std::int64_t i, std::int64_t j) {
    return static_cast<std::size_t>((j - min_j) * W + (i - min_i));
  };

  std::vector<std::uint8_t> free(N, 0);
  for (std::size_t k = 0; k < N; ++k) {
    const RegionCell& c = cells[k];
    free[k] = !c.separator && !c.door && (c.ground != kNoClass || c.other);
  }
  // Unobserved cells enclosed by free space (under the robot's path, behind furniture) are free
  // too; unobserved cells that reach the map's edge are outside.
  {
    std::vector<std::uint8_t> outside(N, 0);
    std::deque<std::size_t> q;
    auto open = [&](std::size_t k) {
      return !free[k] && !cells[k].separator && !cells[k].door && !outside[k];
    };
    for (std::int64_t j = 0; j < H; ++j) {
      for (std::int64_t i = 0; i < W; ++i) {
        if (i != 0 && j != 0 && i != W - 1 && j != H - 1) continue;
        const auto k = static_cast<std::size_t>(j * W + i);
        if (open(k)) outside[k] = 1, q.push_back(k);
      }
    }
    while (!q.empty()) {
      const std::size_t k = q.front();
      q.pop_front();
      const std::int64_t i = static_cast<std::int64_t>(k) % W, j = static_cast<std::int64_t>(k) / W;
      const std::array<std::pair<int, int>, 4> nb{{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
      for (const auto& [di, dj] : nb) {
        const std::int64_t ni = i + di, nj = j + dj;
        if (ni < 0 || nj < 0 || ni >= W || nj >= H) continue;
        const auto nk = static_cast<std::size_t>(nj * W + ni);
        if (open(nk)) outside[nk] = 1, q.push_back(nk);
      }
    }
    for (std::size_t k = 0; k < N; ++k) {
      if (!free[k] && !cells[k].separator && !cells[k].door && !outside[k]) free[k] = 1;
    }
  }
  // Ground class of furniture footprints: nearest ground cell (BFS over free cells).
  std::vector<ClassId> ground(N, kNoClass);
  {
    std::deque<std::size_t> q;
    for (std::size_t k = 0; k < N; ++k) {
      if (free[k] && cells[k].ground != kNoClass) ground[k] = cells[k].ground, q.push_back(k);
    }
    while (!q.empty()) {
      const std::size_t k = q.front();
      q.pop_front();
      const std::int64_t i = static_cast<std::int64_t>(k) % W, j = static_cast<std::int64_t>(k) / W;
      const std::array<std::pair<int, int>, 4> nb{{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
      for (const auto& [di, dj] : nb) {
        const std::int64_t ni = i + di, nj = j + dj;
        if (ni < 0 || nj < 0 || ni >= W || nj >= H) continue;
        const auto nk = static_cast<std::size_t>(nj * W + ni);
        if (free[nk] && ground[nk] == kNoClass) ground[nk] = ground[k], q.push_back(nk);
      }
    }
    for (std::size_t k = 0; k < N; ++k) {
      if (ground[k] == kNoClass) free[k] = 0;  // furniture with no ground anywhere near
    }
  }

  // ---- distance to the nearest non-free cell (chamfer 3-4, in cells ×3) ----
  std::vector<std::int32_t> dist(N);
  const std::int32_t inf = std::numeric_limits<std::int32_t>::max() / 4;
  for (std::size_t k = 0; k < N; ++k) dist[k] = free[k] ? inf : 0;
  auto at = [&](std::int64_t i, std::int64_t j) -> std::int32_t {
    if (i < 0 || j < 0 || i >= W || j >= H) return 0;  // outside the map is not free
    return dist[static_cast<std::size_t>(j * W + i)];
  };
  for (std::int64_t j = 0; j < H; ++j) {
    for (std::int64_t i = 0; i < W; ++i) {
      auto& d = dist[static_cast<std::size_t>(j * W + i)];
      if (!d) continue;
      d = std::min(
          {d, at(i - 1, j) + 3, at(i, j - 1) + 3, at(i - 1, j - 1) + 4, at(i + 1, j - 1) + 4});
    }
  }
  for (std::int64_t j = H - 1; j >= 0; --j) {
    for (std::int64_t i = W - 1; i >= 0; --i) {
      auto& d = dist[static_cast<std::size_t>(j * W + i)];
      if (!d) continue;
      d = std::min(
          {d, at(i + 1, j) + 3, at(i, j + 1) + 3, at(i + 1, j + 1) + 4, at(i - 1, j + 1) + 4});
    }
  }
  const double erode_cells = 0.5 * config_.door_max_width_m / cs;
  auto isSeed = [&](std::size_t k) { return free[k] && dist[k] / 3.0 > erode_cells; };

  // ---- seeds: 4-connected components of one ground class ----
  std::vector<std::int32_t> label(N, kNone);
  std::vector<ClassId> seed_class;
  std::vector<std::size_t> seed_size;
  for (std::size_t k0 = 0; k0 < N; ++k0) {
    if (!isSeed(k0) || label[k0] != kNone) continue;
    const auto l = static_cast<std::int32_t>(seed_class.size());
    seed_class.push_back(ground[k0]);
    seed_size.push_back(0);
    std::deque<std::size_t> q{k0};
    label[k0] = l;
    while (!q.empty()) {
      const std::size_t k = q.front();
      q.pop_front();
      ++seed_size[static_cast<std::size_t>(l)];
      const std::int64_t i = static_cast<std::int64_t>(k) % W, j = static_cast<std::int64_t>(k) / W;
      const std::array<std::pair<int, int>, 4> nb{{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
      for (const auto& [di, dj] : nb) {
        const std::int64_t ni = i + di, nj = j + dj;
        if (ni < 0 || nj < 0 || ni >= W || nj >= H) continue;
        const auto nk = static_cast<std::size_t>(nj * W + ni);
        if (label[nk] == kNone && isSeed(nk) && ground[nk] == ground[k0]) {
          label[nk] = l;
          q.push_back(nk);
        }
      }
    }
  }
  // Drop small seeds; renumber the rest in scan order.
  const double cell_area = cs * cs;
  std::vector<std::int32_t> remap(seed_class.size(), kNone);
  std::vector<ClassId> region_class;
  for (std::size_t l = 0; l < seed_class.size(); ++l) {
    if (static_cast<double>(seed_size[l]) * cell_area >= config_.min_region_area_m2 * 0.25) {
      remap[l] = static_cast<std::int32_t>(region_class.size());
      region_class.push_back(seed_class[l]);
    }
  }
  for (auto& l : label) {
    if (l != kNone) l = remap[static_cast<std::size_t>(l)];
  }

  // ---- grow seeds over free cells: same ground class first, then any ----
  for (int pass = 0; pass < 2; ++pass) {
    std::deque<std::size_t> q;
    for (std::size_t k = 0; k < N; ++k) {
      if (label[k] != kNone) q.push_back(k);
    }
    while (!q.empty()) {
      const std::size_t k = q.front();
      q.pop_front();
      const std::int64_t i = static_cast<std::int64_t>(k) % W, j = static_cast<std::int64_t>(k) / W;
      const std::array<std::pair<int, int>, 4> nb{{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
      for (const auto& [di, dj] : nb) {
        const std::int64_t ni = i + di, nj = j + dj;
        if (ni < 0 || nj < 0 || ni >= W || nj >= H) continue;
        const auto nk = static_cast<std::size_t>(nj * W + ni);
        if (label[nk] != kNone || !free[nk]) continue;
        if (pass == 0 && ground[nk] != region_class[static_cast<std::size_t>(label[k])]) continue;
        label[nk] = label[k];
        q.push_back(nk);
      }
    }
  }

  // ---- per region: cells, area, hull ----
  const std::size_t R = region_class.size();
  std::vector<std::size_t> cell_count(R, 0);
  std::vector<Vec2> sum_xy(R, Vec2::Zero());
  std::vector<double> z_sum(R, 0.0);
  std::vector<std::size_t> z_n(R, 0);
  std::vector<std::vector<Vec2>> corners(R);
  auto cellCenter = [&](std::size_t k) {
    const std::int64_t i = static_cast<std::int64_t>(k) % W + min_i;
    const std::int64_t j = static_cast<std::int64_t>(k) / W + min_j;
    return Vec2((static_cast<double>(i) + 0.5) * cs, (static_cast<double>(j) + 0.5) * cs);
  };
  for (std::size_t k = 0; k < N; ++k) {
    if (label[k] == kNone) continue;
    const auto r = static_cast<std::size_t>(label[k]);
    ++cell_count[r];
    const Vec2 c = cellCenter(k);
    sum_xy[r] += c;
    if (cells[k].ground_count) {
      z_sum[r] += cells[k].ground_z_sum / cells[k].ground_count;
      ++z_n[r];
    }
    const std::int64_t i = static_cast<std::int64_t>(k) % W, j = static_cast<std::int64_t>(k) / W;
    const bool boundary = i == 0 || j == 0 || i == W - 1 || j == H - 1 ||
                          label[k - 1] != label[k] || label[k + 1] != label[k] ||
                          label[k - static_cast<std::size_t>(W)] != label[k] ||
                          label[k + static_cast<std::size_t>(W)] != label[k];
    if (boundary) {
      const double h = 0.5 * cs;
      for (const double dx : {-h, h}) {
        for (const double dy : {-h, h}) corners[r].emplace_back(c.x() + dx, c.y() + dy);
      }
    }
  }
  out.free_cells = static_cast<std::size_t>(std::count(free.begin(), free.end(), 1));

  // Drop regions that stayed small after growth; final ids 1..N in scan order.
  std::vector<RegionId> region_id(R, 0);
  RegionId next_id = 1;
  for (std::size_t r = 0; r < R; ++r) {
    if (static_cast<double>(cell_count[r]) * cell_area >= config_.min_region_area_m2) {
      region_id[r] = next_id++;
    }
  }
  auto regionOfCell = [&](std::size_t k) -> RegionId {
    return label[k] == kNone ? 0 : region_id[static_cast<std::size_t>(label[k])];
  };

  // ---- membership ----
  std::vector<std::vector<ObjectId>> members(R);
  const auto max_ring = static_cast<std::int64_t>(std::ceil(config_.max_object_distance_m / cs));
  for (const auto& [oid, o] : objects) {
    const auto [ci, cj] = cellOf(o.centroid.x(), o.centroid.y());
    std::optional<std::size_t> best;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::int64_t ring = 0; ring <= max_ring && !best; ++ring) {
      for (std::int64_t dj = -ring; dj <= ring; ++dj) {
        for (std::int64_t di = -ring; di <= ring; ++di) {
          if (std::max(std::abs(di), std::abs(dj)) != ring) continue;
          const std::int64_t i = ci + di, j = cj + dj;
          if (i < min_i || j < min_j || i > max_i || j > max_j) continue;
          const std::size_t k = idx(i, j);
          if (!regionOfCell(k)) continue;
          const double d = std::hypot(static_cast<double>(di), static_cast<double>(dj));
          if (d < best_d) best_d = d, best = k;
        }
      }
    }
    if (best) {
      const auto r = static_cast<std::size_t>(label[*best]);
      members[r].push_back(oid);
      out.object_region[oid] = region_id[r];
    }
  }

  // ---- nodes ----
  std::map<std::string, int> name_uses;
  int unnamed = 0;
  std::vector<std::size_t> region_index(next_id, 0);  // id → r
  for (std::size_t r = 0; r < R; ++r) {
    if (!region_id[r]) continue;
    region_index[region_id[r]] = r;
    RegionNode node;
    node.id = region_id[r];
    const RegionClassKind kind = kindOf(region_class[r]);
    node.kind = kind == RegionClassKind::kIndoor ? RegionKind::kRoom : RegionKind::kArea;
    node.objects = members[r];
    std::map<std::string, int> counts;
    for (const auto oid : members[r]) ++counts[labels_.shortName(objects.at(oid).class_id)];
    std::string name = kind == RegionClassKind::kRoad
                           ? std::string("road")
                           : nameFromContents(counts, kind == RegionClassKind::kIndoor);
    if (name.empty()) {
      name = fmt::format("area {}", ++unnamed);
    } else if (const int uses = ++name_uses[name]; uses > 1) {
      name = fmt::format("{} {}", name, uses);
    }
    node.name = name;
    node.polygon = convexHull(std::move(corners[r]));
    node.area_m2 = static_cast<double>(cell_count[r]) * cell_area;
    const Vec2 c = sum_xy[r] / static_cast<double>(cell_count[r]);
    node.centroid = Vec3(c.x(), c.y(), z_n[r] ? z_sum[r] / static_cast<double>(z_n[r]) : 0.0);
    out.regions.push_back(std::move(node));
  }

  // ---- connections ----
  struct Boundary {
    Vec2 sum = Vec2::Zero();
    std::size_t n = 0;
  };
  std::map<std::pair<RegionId, RegionId>, Boundary> adjacent;  // direct label boundaries
  for (std::int64_t j = 0; j < H; ++j) {
    for (std::int64_t i = 0; i < W; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * W + i);
      const RegionId a = regionOfCell(k);
      if (!a) continue;
      for (const auto& [di, dj] : std::array<std::pair<int, int>, 2>{{{1, 0}, {0, 1}}}) {
        if (i + di >= W || j + dj >= H) continue;
        const std::size_t nk = static_cast<std::size_t>((j + dj) * W + (i + di));
        const RegionId b = regionOfCell(nk);
        if (!b || a == b) continue;
        auto& bd = adjacent[{std::min(a, b), std::max(a, b)}];
        bd.sum += 0.5 * (cellCenter(k) + cellCenter(nk));
        ++bd.n;
      }
    }
  }
  // Door voxels separate the rooms they stand between: regions within 3 cells of a door component.
  std::vector<std::uint8_t> seen(N, 0);
  for (std::size_t k0 = 0; k0 < N; ++k0) {
    if (!cells[k0].door || seen[k0]) continue;
    std::deque<std::size_t> q{k0};
    seen[k0] = 1;
    Vec2 sum = Vec2::Zero();
    std::size_t n = 0;
    std::map<RegionId, std::size_t> near;
    while (!q.empty()) {
      const std::size_t k = q.front();
      q.pop_front();
      sum += cellCenter(k);
      ++n;
      const std::int64_t i = static_cast<std::int64_t>(k) % W, j = static_cast<std::int64_t>(k) / W;
      for (std::int64_t dj = -3; dj <= 3; ++dj) {
        for (std::int64_t di = -3; di <= 3; ++di) {
          const std::int64_t ni = i + di, nj = j + dj;
          if (ni < 0 || nj < 0 || ni >= W || nj >= H) continue;
          const auto nk = static_cast<std::size_t>(nj * W + ni);
          if (const RegionId r = regionOfCell(nk)) ++near[r];
          if (std::max(std::abs(di), std::abs(dj)) <= 1 && cells[nk].door && !seen[nk]) {
            seen[nk] = 1;
            q.push_back(nk);
          }
        }
      }
    }
    if (near.size() < 2) continue;
    // The two regions with most cells near the door.
    std::pair<std::size_t, RegionId> first{0, 0}, second{0, 0};
    for (const auto& [r, c] : near) {
      const std::pair<std::size_t, RegionId> e{c, r};
      if (e > first) {
        second = first, first = e;
      } else if (e > second) {
        second = e;
      }
    }
    const RegionId a = std::min(first.second, second.second);
    const RegionId b = std::max(first.second, second.second);
    auto& bd = adjacent[{a, b}];
    // A door's own position wins over the boundary cells next to it.
    bd.sum = sum * 1000.0;
    bd.n = n * 1000;
  }
  auto nearestDoor = [&](const Vec2& p) -> std::optional<ObjectId> {
    std::optional<ObjectId> best;
    double best_d = 1.0;
    for (const auto& [oid, o] : objects) {
      if (kindOf(o.class_id) != RegionClassKind::kDoor) continue;
      const double d = (o.centroid.head<2>() - p).norm();
      if (d < best_d) best_d = d, best = oid;
    }
    return best;
  };
  auto regionNode = [&](RegionId id) -> const RegionNode& {
    return out.regions[static_cast<std::size_t>(id - 1)];
  };
  for (const auto& [ab, bd] : adjacent) {
    if (bd.n < 2) continue;
    const Vec2 p = bd.sum / static_cast<double>(bd.n);
    RegionConnection c;
    c.a = ab.first;
    c.b = ab.second;
    const bool indoor =
        regionNode(c.a).kind == RegionKind::kRoom || regionNode(c.b).kind == RegionKind::kRoom;
    c.via = indoor ? "door" : "opening";
    if (indoor) c.through = nearestDoor(p);
    const double z = 0.5 * (regionNode(c.a).centroid.z() + regionNode(c.b).centroid.z());
    c.position = Vec3(p.x(), p.y(), z);
    out.connections.push_back(c);
  }
  // Across roads: areas that both touch one road region.
  for (const auto& road : out.regions) {
    if (kindOf(region_class[region_index[road.id]]) != RegionClassKind::kRoad) continue;
    std::vector<std::pair<RegionId, Vec2>> sides;
    for (const auto& [ab, bd] : adjacent) {
      if (bd.n < 2 || (ab.first != road.id && ab.second != road.id)) continue;
      const RegionId other = ab.first == road.id ? ab.second : ab.first;
      if (kindOf(region_class[region_index[other]]) == RegionClassKind::kRoad) continue;
      sides.emplace_back(other, bd.sum / static_cast<double>(bd.n));
    }
    for (std::size_t x = 0; x < sides.size(); ++x) {
      for (std::size_t y = x + 1; y < sides.size(); ++y) {
        RegionConnection c;
        c.a = std::min(sides[x].first, sides[y].first);
        c.b = std::max(sides[x].first, sides[y].first);
        c.via = "road";
        const Vec2 p = 0.5 * (sides[x].second + sides[y].second);
        c.position = Vec3(p.x(), p.y(), road.centroid.z());
        out.connections.push_back(c);
      }
    }
  }
  std::sort(out.connections.begin(), out.connections.end(),
            [](const RegionConnection& x, const RegionConnection& y) {
              return std::tie(x.a, x.b, x.via) < std::tie(y.a, y.b, y.via);
            });
  return out;
}

}  // namespace g2n
