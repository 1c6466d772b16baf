#pragma once
// Where to stand to look at a group of objects. A stop of the search planner inspects its anchor
// and (with relations) the objects related to it; a look from one standing point only inspects
// what that point can see. Candidates are spread on rings around the anchor's footprint and around
// the group's centre; each is scored by how many of the group's objects it sees — a clear sight
// line on the 2D sight grid (walls, tall furniture) to the object's footprint, within the range
// at which a small object beside it is still detected — then by the travel from the robot.
// With ViewpointConfig::weigh_coverage the candidates that see the anchor are instead ranked by
// prior mass seen per second (ViewTarget::weight summed over what the point sees, over the drive
// at speed_mps plus the looking time), the stop-ranking rule of the heuristic planner: a far
// point that also sees two chairs is worth it when the chairs are likely places for the target
// (a backpack), not when they are not (a bottle on the table); what the point misses stays a
// candidate for a later stop.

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
  double weight = 1.0;  // prior mass a look at it is worth (ViewpointConfig::weigh_coverage)
  // A fragment of the stop's anchor (the same physical object split in the map): it counts
  // with the anchor, before any prior mass (ViewpointConfig::weigh_coverage).
  bool part_of_anchor = false;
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
  // Rank the candidates that see the anchor by the number of the anchor's parts seen (the anchor
  // and its part_of_anchor fragments), then by prior mass seen / (score / speed_mps + looking
  // time), looking time = look_time_s × (1 + group_look_fraction × (objects seen − 1)); false:
  // by the number of objects seen, then score. For a stop that is one physical object (every
  // stop without relations) both give the same order.
  bool weigh_coverage = false;
  double speed_mps = 0.5;
  double look_time_s = 3.0;
  double group_look_fraction = 1.0;
  // A further object of a group (not part_of_anchor) counts as seen only when its whole footprint
  // (the farthest corner) is within memberViewRange(), not just its nearest point: what stands
  // beside its far side must still be close enough to be detected.
  bool member_whole_footprint = false;
  double memberViewRange() const { return member_view_m > 0 ? member_view_m : max_view_m; }
  void validate() const;  // throws std::invalid_argument naming the field
};

// True when a sight line from `eye` reaches the footprint of `target` within max_range_m without
// crossing a blocked cell of `sight` outside that footprint (the footprint's own cells and those
// within one cell of it never block). Tries the centre and four inner corners of the footprint.
bool seesFootprint(const NavGrid& sight, const Vec2& eye, const ViewTarget& target,
                   double max_range_m);
// Whether a look from `eye` counts for `target` as the anchor (index 0 of a stop's targets) or a
// further object of the group, under `config` (ranges, member_whole_footprint).
bool inspects(const NavGrid& sight, const Vec2& eye, const ViewTarget& target, bool is_anchor,
              const ViewpointConfig& config);

struct Viewpoint {
  Vec2 xy = Vec2::Zero();
  std::vector<ObjectId> sees;  // which of the targets (in their order)
  bool sees_anchor = false;
  double score = 0.0;            // lower is better, after the number seen
  double mass = 0.0;             // summed ViewTarget::weight of `sees`
  std::size_t anchor_parts = 0;  // the anchor and its part_of_anchor fragments among `sees`
};

// Candidate standing points for looking at `targets` (the first is the stop's anchor), free on
// `free_space`, best first: those that see the anchor and the most targets first, then by score.
// Empty when no candidate is free.
std::vector<Viewpoint> rankViewpoints(const NavGrid& free_space, const NavGrid& sight,
                                      const std::vector<ViewTarget>& targets, const Vec2& robot_xy,
                                      const ViewpointConfig& config);

}  // namespace g2n::planning
