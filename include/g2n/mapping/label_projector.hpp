#pragma once
// Label projection: a depth image or a LiDAR cloud plus the keyframe's 2D panoptic image become
// labeled 3D points in the sensor frame (DESIGN.md §1). Each kept point carries the panoptic
// segment it fell on, that segment's class and score.

#include <cstddef>
#include <vector>

#include "g2n/core/image.hpp"
#include "g2n/core/lidar_camera.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/core/pinhole_camera.hpp"
#include "g2n/core/transform.hpp"

namespace g2n {

// One labeled point, in the sensor frame S (the camera for RGB-D, the LiDAR for LiDAR rigs).
struct LabeledPoint {
  Vec3f p_S = Vec3f::Zero();
  SegmentId segment = kVoidSegment;
  ClassId class_id = kNoClass;
  float score = 1.0f;  // the segment's score in [0, 1]
};

// Why points were dropped. input = kept + every other counter.
struct ProjectionStats {
  std::size_t input = 0;  // pixels visited (after stride) / LiDAR points visited
  std::size_t kept = 0;
  std::size_t non_finite = 0;     // NaN / inf depth or coordinates
  std::size_t out_of_range = 0;   // depth outside the camera's / range outside the LiDAR's limits
  std::size_t outside_image = 0;  // LiDAR point behind the camera or not inside the image
  std::size_t void_label = 0;     // panoptic id 0 (no segment)
  std::size_t low_score = 0;      // segment score below LabelProjectorConfig::min_score
};

struct LabeledCloud {
  std::vector<LabeledPoint> points;
  ProjectionStats stats;
};

struct LabelProjectorConfig {
  // Take every n-th pixel in u and v (depth) - the subsampling the map stores per keyframe.
  int pixel_stride = 1;
  // Take every n-th LiDAR point.
  int lidar_point_stride = 1;
  // Points on segments whose score is below this are dropped (counted as low_score).
  float min_score = 0.0f;

  // Throws std::invalid_argument naming the field.
  void validate() const;
};

class LabelProjector {
 public:
  explicit LabelProjector(LabelProjectorConfig config = {});

  const LabelProjectorConfig& config() const { return config_; }

  // Depth (metres, 0 / non-finite = no measurement) and panoptic image of the camera's size ->
  // points in the camera frame, in raster order. Throws std::invalid_argument (naming sizes / the
  // segment and class) when depth, panoptic image and camera sizes differ, when a segment has a
  // class the label space does not know, or when a pixel holds an id that no segment lists.
  LabeledCloud fromDepth(const PinholeCamera& camera, const DepthImage& depth_m,
                         const PanopticGraph2D& psg,
                         const LabelSpace& labels = LabelSpace::psg()) const;

  // LiDAR cloud (LiDAR frame) + panoptic image of the rig's camera -> labeled points in the LiDAR
  // frame, in input order. Same errors as fromDepth.
  LabeledCloud fromLidar(const LidarCamera& rig, const std::vector<Vec3f>& points_L,
                         const PanopticGraph2D& psg,
                         const LabelSpace& labels = LabelSpace::psg()) const;

  // The same, into `out` (replaced; its capacity is kept). A caller that projects every keyframe
  // keeps one cloud, so a frame's 300k points cost no allocation and no page faults. On a throw
  // `out` holds an unspecified partial cloud.
  void fromDepth(const PinholeCamera& camera, const DepthImage& depth_m, const PanopticGraph2D& psg,
                 const LabelSpace& labels, LabeledCloud& out) const;
  void fromLidar(const LidarCamera& rig, const std::vector<Vec3f>& points_L,
                 const PanopticGraph2D& psg, const LabelSpace& labels, LabeledCloud& out) const;

 private:
  LabelProjectorConfig config_;
};

}  // namespace g2n
