#pragma once
// Amodal (whole-object) centroid from the visible surface and a class-size prior.
//
// A depth camera or LiDAR sees only the faces of an object that point at it, so the centre of the
// observed voxels lies on the sensor's side of the true centre: a car seen from behind is a 1.6 m
// wide, 0.3 m deep shell, and its voxel centre is nearly two metres short of the car's centre.
//
// The model (horizontal only; z up):
//  1. View direction d: the mean of the horizontal unit vectors from the sensor positions to the
//     object. Its length (concentration, 1 = all views from one bearing) must reach
//     min_view_concentration; an object seen from several sides has its far faces observed and
//     keeps its centroid.
//  2. Footprint: the rectangle around the observed points, seen from above, whose edges most
//     points lie close to (the closeness criterion of L-shape fitting for LiDAR vehicles, Zhang et
//     al. 2017; yaw searched in 5-degree steps, then yaw_step_deg steps around the best) gives the
//     object's axes a1, a2; the observed extents e1, e2 along them are taken between the
//     extent_trim_fraction quantiles at each end (outliers).
//  3. Prior: the class's length goes to the axis where the assignment exceeds the prior least
//     (relative excess; when only one face is seen, beyond a 15 % tolerance for members larger
//     than the class mean); when both fit, to the axis that is longer than (length + width) / 2
//     (a rear view shows the width, a side view the length).
//  4. Completion: along each axis that points away from the sensors (|a_i . d| >=
//     min_axis_alignment), the hidden far part is added: the rectangle grows to max(e_i, prior_i)
//     on the side away from the sensor, i.e. its centre moves by max(0, prior_i - e_i) / 2 in the
//     direction sign(a_i . d) a_i. The move never exceeds half the prior along an axis. Axes seen
//     edge-on (a lateral face) are not extended: what is missing there is not behind the object.
//  5. Result: horizontal position = centre of the completed rectangle; z = the base centroid's z
//     (the vertical is not completed: a LiDAR sees roofs, a camera's depth sees tops and fronts,
//     and the bottom is on the ground either way).
//
// No shift (centroid = base) when: the class has no prior; fewer than min_points points; no
// sensor position away from the object; views from several sides (low concentration); or the
// observed object exceeds the prior by more than max_oversize_ratio on an axis or in height
// (likely several objects merged into one cluster, or a wrong class).
//
// Limits: the prior is one typical size per class (KITTI means for cars), so a long car's centre is
// still short by half its extra length; a partly occluded face is read as the whole face; the
// rectangle fit assumes a box-like footprint; with one view the result depends on that view's
// points only.

#include <span>
#include <string>

#include "g2n/core/transform.hpp"
#include "g2n/graph/class_sizes.hpp"
#include "g2n/mapping/object3d.hpp"

namespace g2n {

struct AmodalCentroidConfig {
  double min_view_concentration = 0.7;  // length of the mean unit view vector, in [0, 1]
  double min_axis_alignment = 0.25;     // |cos| between a footprint axis and the view, in [0, 1]
  double max_oversize_ratio = 1.5;      // observed / prior size beyond which no shift (>= 1)
  std::size_t min_points = 5;           // a car at 60 m is 8 LiDAR voxels of 20 cm
  double yaw_step_deg = 1.0;            // footprint yaw search step, in (0, 45]
  double extent_trim_fraction = 0.02;   // share of points left out at each end, in [0, 0.25]
  void validate() const;                // throws std::invalid_argument naming the field
};

enum class AmodalOutcome {
  kCompleted,             // prior applied (the centre may still equal the observed one: covered)
  kNoPrior,               // class without a size prior
  kTooFewPoints,          // fewer than min_points
  kNoViews,               // no sensor position away from the object
  kSeenFromSeveralSides,  // view concentration below min_view_concentration
  kOversize,              // observed larger than the prior by more than max_oversize_ratio
};
const char* toString(AmodalOutcome outcome);

struct AmodalCentroid {
  Vec3 centroid_W = Vec3::Zero();
  Vec3 shift_W = Vec3::Zero();  // centroid_W - base (horizontal)
  AmodalOutcome outcome = AmodalOutcome::kNoPrior;
  Vec2 view_direction_W = Vec2::Zero();  // unit, sensors -> object (when there were views)
  double view_concentration = 0.0;
  double footprint_yaw_rad = 0.0;         // direction of axis a1 in the xy plane
  Vec2 observed_extent_m = Vec2::Zero();  // along a1, a2
  Vec2 prior_extent_m = Vec2::Zero();     // the prior's sizes assigned to a1, a2
};

// `base_centroid_W`: the centroid used when nothing is completed (the builder's box centre).
// `points_W`: the object's observed surface (voxel centres), world frame. `sensor_positions_W`:
// where it was seen from. `prior`: nullptr = no prior for its class.
AmodalCentroid estimateAmodalCentroid(const Vec3& base_centroid_W, std::span<const Vec3> points_W,
                                      std::span<const Vec3> sensor_positions_W,
                                      const ClassSizePrior* prior,
                                      const AmodalCentroidConfig& config);

// Centres of an object's voxels (the voxel size is read off its hull, Object3D::aabb).
std::vector<Vec3> voxelCentres(const Object3D& object);

}  // namespace g2n
