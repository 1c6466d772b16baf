#pragma once
// Replica in the NICE-SLAM layout (as shipped by NICE-SLAM and nvblox's tests):
//   <scene>/results/frameNNNNNN.jpg, <scene>/results/depthNNNNNN.png (uint16)
//   <scene>/traj.txt          one row-major 4x4 camera-to-world matrix (OpenCV camera axes) per
//                             line; line i belongs to frame i, extra lines are ignored
//   cam_params.json           {"camera": {w, h, fx, fy, cx, cy, scale}} in <scene>/ or its
//                             parent; `scale` is the depth scale (6553.5 for Replica)

#include <filesystem>
#include <memory>
#include <vector>

#include "g2n/io/datasets.hpp"

namespace g2n::io::replica {

// Intrinsics from cam_params.json; throws naming the file and the missing / bad key.
PinholeIntrinsics readCamParams(const std::filesystem::path& file);
// Camera-to-world poses, one per line of traj.txt (at most `max_lines`, 0 = all).
std::vector<Isometry3> readTrajectory(const std::filesystem::path& file, std::size_t max_lines = 0);
// cam_params.json in `scene_dir` or its parent; nullopt when neither has one.
std::optional<std::filesystem::path> findCamParams(const std::filesystem::path& scene_dir);

bool looksLikeReplica(const std::filesystem::path& dir);
std::unique_ptr<DatasetSource> open(const std::filesystem::path& dir, const DatasetOptions& options,
                                    const LabelSpace& labels = LabelSpace::psg());

}  // namespace g2n::io::replica
