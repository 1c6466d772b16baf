#pragma once
// TUM RGB-D benchmark layout (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats):
//   rgb.txt, depth.txt   "timestamp filename" per line, '#' comments
//   groundtruth.txt      "timestamp tx ty tz qx qy qz qw" (camera pose in the world)
//   rgb/*.png, depth/*.png (uint16, 5000 units per metre)
// Colour and depth are associated by nearest timestamp (one-to-one); each pair gets the ground-
// truth pose interpolated at the colour stamp. Frames without a partner or a pose are skipped and
// reported in DatasetSource::notes().

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "g2n/io/datasets.hpp"
#include "g2n/io/sequence.hpp"

namespace g2n::io::tum {

struct StampedFile {
  double stamp = 0.0;
  std::string file;      // relative to the dataset folder
  std::size_t line = 0;  // 1-based line in the list file
};

std::vector<StampedFile> readFileList(const std::filesystem::path& list_txt);
// groundtruth.txt (or any TUM trajectory); sorted by stamp. StampedPose::frame is the 0-based
// line order.
std::vector<StampedPose> readTrajectory(const std::filesystem::path& file);

struct Association {
  std::size_t rgb = 0;    // index into the rgb list
  std::size_t depth = 0;  // index into the depth list
};
// One-to-one nearest-stamp pairs with |dt| <= max_dt_s, sorted by rgb index.
std::vector<Association> associate(const std::vector<StampedFile>& rgb,
                                   const std::vector<StampedFile>& depth, double max_dt_s);

// Pose at `stamp`: interpolated (linear + slerp) between the bracketing poses when they are at
// most `max_gap_s` apart, else the nearest within max_gap_s / 2; nullopt otherwise.
std::optional<Isometry3> poseAt(const std::vector<StampedPose>& trajectory, double stamp,
                                double max_gap_s);

// Published intrinsics of the Freiburg 1/2/3 sensors, picked from the folder name
// ("rgbd_dataset_freiburg2_..."); the ROS default (525, 525, 319.5, 239.5) otherwise. Depth scale
// 5000. Returns a description for the notes in `what`.
PinholeIntrinsics defaultIntrinsics(const std::filesystem::path& dir, std::string& what);

bool looksLikeTum(const std::filesystem::path& dir);
std::unique_ptr<DatasetSource> open(const std::filesystem::path& dir, const DatasetOptions& options,
                                    const LabelSpace& labels = LabelSpace::psg());

}  // namespace g2n::io::tum
