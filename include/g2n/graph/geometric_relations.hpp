#pragma once
// Spatial predicates from fused 3D objects (axis-aligned boxes in the world frame, z up), and
// the vetoes that the fusion with 2D votes uses ("no `on` without contact").
//
// Definitions (A = subject, B = object; footprint = the box's x/y rectangle):
//   on         A's bottom within contact_tolerance of B's top, and at least min_support_overlap
//              of A's footprint over B's footprint.
//   in         at least in_min_containment of A's volume inside B's box, A smaller than B, B
//              at least in_min_container_ratio times A's extent along both horizontal axes, and
//              A and B not of one class. Physical reason: a container holds its content within
//              walls on every side, so its outer footprint exceeds the content's along x and
//              along y; and a rigid object never contains another of its own class (a car is not
//              in a car, a bench not in a bench: instances of a class share a size). What breaks
//              this in practice is one reconstructed estimate spanning two neighbours of a
//              class (two parked cars side by side): it is long along the row but no wider than
//              one of them across it, and the other car's box lies inside it. When the classes
//              are equal, or B is not larger than A along an axis at all, `in` is impossible
//              (also vetoes a 2D `in`); between that and the ratio it is neither asserted nor
//              vetoed. (Nested bowls or cups of one class would be lost; the PSG emulator's
//              worlds have none, and a wrong `in` beating a 2D `beside` costs more.)
//              The container must also be a thing, or one of the stuff classes that are
//              furniture holding things (in_stuff_containers: shelf, cabinet). Other stuff
//              (fence, wall, floor, road, grass, tree) is a sheet or an amorphous region: its box
//              is mostly empty (a fence around a parking lot has a box over the whole lot), so a
//              box inside it is not inside the stuff. There `in` is neither asserted nor vetoed.
//   over       A's bottom above B's top by more than contact_tolerance and at most over_max_gap,
//              with footprint overlap.
//   beside     footprints at most beside_max_gap apart and not stacked (little footprint
//              overlap), height ranges overlapping, and comparable extent (largest horizontal
//              size ratio at most beside_max_extent_ratio).
//   in front of  relative to B's front, taken as the horizontal direction from B towards the
//              mean camera position of the keyframes that saw B (objects against walls are seen
//              from their open side): A adjacent to B (gap at most front_max_gap, heights
//              overlapping), A's centre displaced from B's centre along that direction by more
//              than half of B's extent along it, and laterally within B's half-width plus
//              front_lateral_margin. Without a known front, never true.
// Vetoes (`impossible`) need certainty, because reconstructed boxes of neighbours overlap (a chair
// pushed under a table, a few bled voxels): beside and in front of are ruled out only when A rests
// on or in B or hangs over it (footprints overlapping at different heights), or when the gap
// exceeds both twice the predicate's gap and the larger object's horizontal extent. Footprint
// overlap at the same height withholds them but does not veto; being behind B's estimated front
// does not veto "in front of" either, since a 2D graph says it from its own camera's side. "under"
// is not a PSG predicate; it is the inverse of over and is not emitted.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/mapping/object3d.hpp"

namespace g2n {

struct GeometricRelationConfig {
  double contact_tolerance_m = 0.12;
  double min_support_overlap = 0.3;
  double in_min_containment = 0.8;
  double in_min_container_ratio = 1.2;  // B's extent over A's, per horizontal axis, for `in`
  // Stuff classes that can hold things (`in`); a name not in the label space is an error.
  std::vector<std::string> in_stuff_containers{"shelf", "cabinet-merged"};
  double over_max_gap_m = 2.0;
  double beside_max_gap_m = 0.6;
  double beside_max_extent_ratio = 6.0;
  double front_max_gap_m = 1.0;
  double front_lateral_margin_m = 0.3;
  void validate() const;  // throws std::invalid_argument naming the field
};

struct GeometricBox {
  Aabb aabb;
  Vec3 centroid = Vec3::Zero();
  std::optional<Vec2> front;        // unit horizontal direction the object faces, when known
  std::optional<ClassId> class_id;  // the object's class, when known (no `in` within one class)
};

struct GeometricVerdict {
  std::vector<std::pair<PredicateId, double>> holds;  // predicate, score in (0,1]
  std::vector<PredicateId> impossible;                // spatial predicates geometry rules out
  bool holdsPredicate(PredicateId p) const;
  bool rulesOut(PredicateId p) const;
};

class GeometricRelations {
 public:
  // Looks the predicates up by name in `labels`; a label space without one of them simply never
  // produces it.
  GeometricRelations(const GeometricRelationConfig& config, const LabelSpace& labels);

  GeometricVerdict evaluate(const GeometricBox& a, const GeometricBox& b) const;
  // True for the predicates this class reasons about (the ones it can confirm or veto).
  bool isSpatial(PredicateId p) const;
  // Cheap pre-filter: could any predicate hold or be confirmed for this pair?
  bool nearEnough(const Aabb& a, const Aabb& b) const;
  // The horizontal gap up to which nearEnough() holds.
  double nearReach() const;

  const GeometricRelationConfig& config() const { return config_; }

 private:
  GeometricRelationConfig config_;
  std::optional<PredicateId> on_, in_, over_, beside_, front_;
  std::vector<bool> can_hold_;  // per class: may be the container of `in`
};

// Horizontal (x/y) gap between two boxes, 0 when the footprints overlap.
double horizontalGap(const Aabb& a, const Aabb& b);
// Area of the footprints' intersection.
double footprintOverlapArea(const Aabb& a, const Aabb& b);

}  // namespace g2n
