#pragma once
// Region-level evaluation: graph regions are mapped to true regions by area overlap; an object is
// in the right region when its graph region maps to its true object's region; a true door (or
// road connection) is recalled when the graph connects the two regions it joins, at a connection
// within `door_gate_m` of it.

#include <cstdint>
#include <map>
#include <optional>

#include "g2n/eval/object_metrics.hpp"

namespace g2n::eval {

struct RegionMetrics {
  std::size_t gt_regions = 0;
  std::size_t regions = 0;             // graph regions
  std::size_t gt_regions_covered = 0;  // true regions that some graph region maps to
  std::map<RegionId, std::optional<std::uint64_t>> region_map;  // graph region -> true region
  std::size_t objects_judged = 0;  // matches whose true object has a region
  std::size_t objects_in_right_region = 0;
  double object_region_accuracy = 0.0;
  std::size_t gt_connections = 0;  // true doors / road connections
  std::size_t connections_found = 0;
  double connection_recall = 0.0;
};

// Share of the polygon's area (x/y) that lies inside `other`, estimated on a grid of about
// `samples` points over the polygon's bounding box. 0 for degenerate polygons.
double polygonOverlapFraction(const std::vector<Vec2>& polygon, const std::vector<Vec2>& other,
                              int samples = 4096);
bool pointInPolygon(const Vec2& p, const std::vector<Vec2>& polygon);

RegionMetrics evaluateRegions(const io::GroundTruth& gt, const SceneGraph& graph,
                              const ObjectMetrics& objects, double door_gate_m = 1.5);

}  // namespace g2n::eval
