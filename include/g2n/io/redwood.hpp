#pragma once
// Redwood / Open3D RGB-D layout:
//   color/*.jpg|png, depth/*.png (uint16 mm)   paired by rgbd.match when present, else by
//                                              sorted order (counts must agree)
//   trajectory.log   per frame: a header line "id id frame+1", then 4 lines of the 4x4 camera-to-
//                    world matrix (http://redwood-data.org/indoor/fileformat.html)
//   camera_intrinsic.json (optional, Open3D: width, height, intrinsic_matrix column-major) or
//   intrinsics.json; else the PrimeSense default 640x480, fx = fy = 525, cx 319.5, cy 239.5.

#include <filesystem>
#include <memory>
#include <vector>

#include "g2n/io/datasets.hpp"

namespace g2n::io::redwood {

struct LogEntry {
  long long frame = 0;  // first header value
  Isometry3 T_world_camera = Isometry3::Identity();
};
std::vector<LogEntry> readTrajectoryLog(const std::filesystem::path& file);

bool looksLikeRedwood(const std::filesystem::path& dir);
std::unique_ptr<DatasetSource> open(const std::filesystem::path& dir, const DatasetOptions& options,
                                    const LabelSpace& labels = LabelSpace::psg());

}  // namespace g2n::io::redwood
