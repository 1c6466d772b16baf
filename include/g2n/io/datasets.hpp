#pragma once
// Public dataset layouts as KeyframeSources (docs/datasets.md): TUM RGB-D, Redwood / Open3D,
// Replica (NICE-SLAM layout), KITTI. Every reader maps its files onto the same Keyframe stream as
// a g2n-seq/1 directory, so `graph2nav run` treats them alike.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/core/pinhole_camera.hpp"
#include "g2n/io/keyframe_selection.hpp"
#include "g2n/io/keyframe_source.hpp"

namespace g2n::io {

struct DatasetOptions {
  // nullopt: the format's default (TUM: on with the config defaults; other formats keep every
  // frame, they are already sparse or tiny). Set explicitly to force either way.
  std::optional<KeyframeSelectionConfig> selection;
  // Replaces the camera intrinsics the reader would use (its files or the format's defaults).
  // `intrinsics.json` in the dataset folder does the same from a file.
  std::optional<PinholeIntrinsics> intrinsics;
  // TUM: an rgb and a depth image belong together when their stamps differ by at most this.
  double tum_max_association_dt_s = 0.02;
  // TUM: a frame gets a pose when ground-truth poses bracket its stamp within this gap
  // (interpolated), or one lies within half of it (nearest).
  double tum_max_pose_gap_s = 0.1;

  void validate() const;  // throws std::invalid_argument naming the field
};

// A KeyframeSource read from a public dataset layout.
class DatasetSource : public KeyframeSource {
 public:
  // What the reader decided while opening, for the user: frames skipped and why, defaults
  // assumed (intrinsics, missing poses). Printed by `graph2nav run`.
  const std::vector<std::string>& notes() const { return notes_; }
  // Number of frames in the dataset before keyframe selection and skipping.
  virtual std::size_t rawFrameCount() const = 0;

 protected:
  std::vector<std::string> notes_;
};

// Format names understood by openKeyframeSource / openDataset.
const std::vector<std::string>& keyframeSourceFormats();  // g2n-seq tum redwood replica kitti

// The format whose files are present in `path` ("g2n-seq", "tum", ...). Throws
// std::runtime_error listing what was looked for when nothing matches.
std::string detectKeyframeSourceFormat(const std::filesystem::path& path);

// openKeyframeSource with options. The g2n-seq format ignores `options.selection` unless set.
std::unique_ptr<KeyframeSource> openKeyframeSource(const std::filesystem::path& path,
                                                   const std::string& format,
                                                   const DatasetOptions& options,
                                                   const LabelSpace& labels = LabelSpace::psg());

// Reads `intrinsics.json` ({"width","height","fx","fy","cx","cy","depth_scale"[, "min_depth_m",
// "max_depth_m"]}) when the folder has one.
std::optional<PinholeIntrinsics> readIntrinsicsOverride(const std::filesystem::path& dir);

}  // namespace g2n::io
