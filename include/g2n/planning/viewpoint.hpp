#pragma once
// Where to stand to look at a group of objects. A stop of the search planner inspects its anchor
// and (with relations) the objects related to it; a look from one standing point only inspects
// what that point can see. Candidates are spread on rings around the anchor's footprint and around
// the group's centre; each is scored by how many of the group's objects it sees — a clear sight
// line on the 2D sight grid (walls, tall furniture) to the object's footprint, within the range
// at which a small object beside it is still detected — then by the travel from the robot.

#include <optional>
#include <vector>

#include "g2n/graph/scene_graph.hpp"
#include "g2n/planning/nav_grid.hpp"

namespace g2n::planning {

// A graph object's footprint as the viewpoint search sees it.
struct ViewTarget {
  ObjectId id = 0;
  Vec2 min = Vec2::Zero();  // footprint (world xy)
  Vec2 max = Vec2::Zero();
  Vec2 center() const { return 0.5 * (min + max); }
  double radius() const { return 0.5 * (max - min).norm(); }
  static ViewTarget of(const ObjectNode& o);
};

struct ViewpointConfig {
  double standoff_m = 0.8;  // first ring: this far beyond the anchor's footprint
  std::vector<double> ring_extra_m = {0.0, 0.4, 0.9, 1.5};  // further rings
  int headings = 24;                                        // candidates per ring
  double max_view_m = 2.5;  // an object farther than this (from its footprint) is not inspected
  // The same for the other objects of a group (0: max_view_m). A group's stop only counts for
  // the objects it sees this close: a small target beside a far member is rarely detected.
  double member_view_m = 0.0;
  double travel_weight = 1.0;  // score per metre of straight-line travel from the robot
  // Score per metre of extra distance: above travel_weight, so the robot does not stop short of
  // an object to save driving (closer looks detect small objects better).
  double ring_weight = 1.2;
  double memberViewRange() const { return member_view_m > 0 ? member_view_m : max_view_m; }
  void validate() const;  // throws std::invalid_argument naming the field
};

// True when a sight line from `eye` reaches the footprint of `target` within max_range_m without
// crossing a blocked cell of `sight` outside that footprint (the footprint's own cells and those
// within one cell of it never block). Tries the centre and four inner corners of the footprint.
bool seesFootprint(const NavGrid& sight, const Vec2& eye, const ViewTarget& target,
                   double max_range_m);

struct Viewpoint {
  Vec2 xy = Vec2::Zero();
  std::vector<ObjectId> sees;  // which of the targets (in their order)
  bool sees_anchor = false;
  double score = 0.0;  // lower is better, after the number seen
};

// Candidate standing points for looking at `targets` (the first is the stop's anchor), free on
// `free_space`, best first: those that see the anchor and the most targets first, then by score.
// Empty when no candidate is free.
std::vector<Viewpoint> rankViewpoints(const NavGrid& free_space, const NavGrid& sight,
                                      const std::vector<ViewTarget>& targets, const Vec2& robot_xy,
                                      const ViewpointConfig& config);

}  // namespace g2n::planning
