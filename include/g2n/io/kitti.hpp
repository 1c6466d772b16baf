#pragma once
// KITTI LiDAR + camera layouts (https://www.cvlibs.net/datasets/kitti/):
//   object:    <dir>/velodyne/NNNNNN.bin, image_2/NNNNNN.png, calib/NNNNNN.txt (P2, R0_rect,
//              Tr_velo_to_cam), optional label_2/NNNNNN.txt
//   odometry:  <dir>/velodyne/, image_2/, calib.txt (P2, Tr), times.txt, and poses from
//              <dir>/poses.txt or <dir>/../../poses/<sequence>.txt (12 numbers per line: the
//              3x4 pose of camera 0 in the world)
// The sensor frame of a keyframe is the Velodyne. With odometry poses, T_world_sensor =
// T_world_odom * T_odom_cam0 * Tr, where T_world_odom turns KITTI's y-down camera-0 world into
// a z-up one (x forward, y left, z up), which the map and the regions expect. Points go
// to image_2 through p_C2 = T_cam2_velo * p_velo with T_cam2_velo = [I | K^-1 P2[:,3]] * R0_rect *
// Tr_velo_to_cam, the exact factorisation of KITTI's x = P2 * R0_rect * Tr * p.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "g2n/io/datasets.hpp"

namespace g2n::io::kitti {

struct Calibration {
  Eigen::Matrix<double, 3, 4> P2 = Eigen::Matrix<double, 3, 4>::Zero();
  Mat3 R0_rect = Mat3::Identity();
  Isometry3 T_cam0_velo = Isometry3::Identity();  // Tr_velo_to_cam (odometry: Tr)

  // Rectified camera-2 frame (the frame PinholeIntrinsics of P2 project from).
  Isometry3 T_cam2_velo() const;
  // Rectified camera-0 frame: where label_2 locations live.
  Isometry3 T_rect_velo() const;
  PinholeIntrinsics intrinsics(int width, int height) const;
};

// Object-layout calib/NNNNNN.txt or odometry calib.txt (then R0_rect is the identity and the
// extrinsic key is "Tr"). Throws naming the file and the missing / malformed key.
Calibration readCalibration(const std::filesystem::path& file);

// Velodyne scan: float32 x y z reflectance per point. Throws naming the file when its size is
// not a multiple of 16 bytes (truncated) or a coordinate is not finite.
std::vector<Vec3f> readVelodyneBin(const std::filesystem::path& file,
                                   std::vector<float>* reflectance = nullptr);

struct ObjectLabel {
  std::string type;  // Car, Van, Truck, Pedestrian, Person_sitting, Cyclist, Tram, Misc, DontCare
  double truncated = 0.0;
  int occluded = 0;  // 0 fully visible, 1 partly, 2 largely, 3 unknown
  double alpha = 0.0;
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;  // 2D box in image_2 pixels
  double h = 0, w = 0, l = 0;             // 3D size, metres
  Vec3 location_rect = Vec3::Zero();      // bottom centre of the 3D box, rectified camera 0
  double rotation_y = 0.0;
  // Centre of the 3D box in the rectified camera-0 frame (y points down).
  Vec3 centreRect() const { return location_rect - Vec3(0.0, h / 2.0, 0.0); }
};
std::vector<ObjectLabel> readLabels(const std::filesystem::path& file);

// Odometry poses file: T_world_cam0 per line (3x4 row-major).
std::vector<Isometry3> readPoses(const std::filesystem::path& file);

// One frame of the object layout on its own (its own calibration and image size).
struct Frame {
  Calibration calib;
  RgbImage image;
  std::vector<Vec3f> points_velo;
  std::vector<ObjectLabel> labels;  // empty when label_2/ is absent
};
Frame readFrame(const std::filesystem::path& dir, const std::string& stem);

bool looksLikeKitti(const std::filesystem::path& dir);
std::unique_ptr<DatasetSource> open(const std::filesystem::path& dir, const DatasetOptions& options,
                                    const LabelSpace& labels = LabelSpace::psg());

}  // namespace g2n::io::kitti
