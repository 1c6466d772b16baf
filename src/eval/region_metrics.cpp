#include "g2n/eval/region_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace g2n::eval {

bool pointInPolygon(const Vec2& p, const std::vector<Vec2>& polygon) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return n >= 3 && inside;
}

double polygonOverlapFraction(const std::vector<Vec2>& polygon, const std::vector<Vec2>& other,
                              int samples) {
  if (polygon.size() < 3 || other.size() < 3 || samples < 1) return 0.0;
  Vec2 lo = polygon.front(), hi = polygon.front();
  for (const auto& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec2 extent = hi - lo;
  if (!(extent.x() > 0.0 && extent.y() > 0.0)) return 0.0;
  // A grid with about `samples` cells, square cells, sampled at cell centres.
  const double cell = std::sqrt(extent.x() * extent.y() / samples);
  const int nx = std::max(1, static_cast<int>(std::ceil(extent.x() / cell)));
  const int ny = std::max(1, static_cast<int>(std::ceil(extent.y() / cell)));
  std::size_t in_polygon = 0, in_both = 0;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const Vec2 p(lo.x() + (ix + 0.5) * extent.x() / nx, lo.y() + (iy + 0.5) * extent.y() / ny);
      if (!pointInPolygon(p, polygon)) continue;
      ++in_polygon;
      if (pointInPolygon(p, other)) ++in_both;
    }
  }
  return in_polygon == 0 ? 0.0 : static_cast<double>(in_both) / static_cast<double>(in_polygon);
}

RegionMetrics evaluateRegions(const io::GroundTruth& gt, const SceneGraph& graph,
                              const ObjectMetrics& objects, double door_gate_m) {
  RegionMetrics m;
  m.gt_regions = gt.regions.size();
  m.regions = graph.regions().size();
  std::set<std::uint64_t> covered;
  for (const auto& [id, region] : graph.regions()) {
    std::optional<std::uint64_t> best;
    double best_overlap = 0.0;
    for (const auto& g : gt.regions) {
      const double f = polygonOverlapFraction(region.polygon, g.polygon);
      if (f > best_overlap) {
        best_overlap = f;
        best = g.id;
      }
    }
    m.region_map[id] = best;
    if (best) covered.insert(*best);
  }
  m.gt_regions_covered = covered.size();

  std::map<std::uint64_t, const io::GtObject*> gt_objects;
  for (const auto& o : gt.objects) gt_objects[o.instance] = &o;
  for (const auto& match : objects.matches) {
    const auto git = gt_objects.find(match.gt_instance);
    if (git == gt_objects.end() || !git->second->region) continue;
    ++m.objects_judged;
    const ObjectNode* e = graph.findObject(match.estimate);
    if (!e || !e->region) continue;
    const auto rit = m.region_map.find(*e->region);
    if (rit != m.region_map.end() && rit->second == git->second->region) {
      ++m.objects_in_right_region;
    }
  }
  m.object_region_accuracy =
      m.objects_judged == 0
          ? 0.0
          : static_cast<double>(m.objects_in_right_region) / static_cast<double>(m.objects_judged);

  m.gt_connections = gt.doors.size();
  for (const auto& door : gt.doors) {
    const std::pair<std::uint64_t, std::uint64_t> want = std::minmax(door.region_a, door.region_b);
    const bool found = std::any_of(
        graph.connections().begin(), graph.connections().end(), [&](const RegionConnection& c) {
          const auto ma = m.region_map.find(c.a);
          const auto mb = m.region_map.find(c.b);
          if (ma == m.region_map.end() || mb == m.region_map.end() || !ma->second || !mb->second) {
            return false;
          }
          const std::pair<std::uint64_t, std::uint64_t> got = std::minmax(*ma->second, *mb->second);
          const double d = (c.position.head<2>() - door.position.head<2>()).norm();
          return got == want && d <= door_gate_m;
        });
    if (found) ++m.connections_found;
  }
  m.connection_recall = m.gt_connections == 0 ? 0.0
                                              : static_cast<double>(m.connections_found) /
                                                    static_cast<double>(m.gt_connections);
  return m;
}

}  // namespace g2n::eval
