#pragma once
// A KeyframeSource over a list of (rgb file, depth file, pose) frames: what the TUM, Redwood and
// Replica readers build once they have parsed their own index files.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "g2n/io/datasets.hpp"

namespace g2n::io::detail {

struct RgbdFrameFiles {
  KeyframeId id = 0;  // the dataset's own frame number (matches psg/NNNNNN files)
  double stamp = 0.0;
  std::filesystem::path rgb;
  std::filesystem::path depth;
  Isometry3 T_world_camera = Isometry3::Identity();
};

class RgbdFileSource : public DatasetSource {
 public:
  RgbdFileSource(std::string format, std::filesystem::path dir, SensorRig rig,
                 std::vector<RgbdFrameFiles> frames, std::size_t raw_frames,
                 std::vector<std::string> notes, const LabelSpace& labels);

  std::string formatName() const override { return format_; }
  const SensorRig& rig() const override { return rig_; }
  std::size_t size() const override { return frames_.size(); }
  Keyframe keyframe(std::size_t i) const override;
  std::optional<PanopticGraph2D> psg(std::size_t i) const override;
  std::size_t rawFrameCount() const override { return raw_frames_; }
  const std::vector<RgbdFrameFiles>& frames() const { return frames_; }

 private:
  std::string format_;
  std::filesystem::path dir_;
  SensorRig rig_;
  std::vector<RgbdFrameFiles> frames_;
  std::size_t raw_frames_;
  const LabelSpace& labels_;
};

// Applies keyframe selection to `frames` (by pose) and records a note when frames were dropped.
std::vector<RgbdFrameFiles> applySelection(std::vector<RgbdFrameFiles> frames,
                                           const KeyframeSelectionConfig& config,
                                           std::vector<std::string>& notes);

// psg/NNNNNN.{png,json} beside the dataset, keyed by keyframe id, when present.
std::optional<PanopticGraph2D> readDatasetPsg(const std::filesystem::path& dir, KeyframeId id,
                                              const LabelSpace& labels);

std::optional<PinholeIntrinsics> readIntrinsicsJson(const std::filesystem::path& file);

// Intrinsics: options override > intrinsics.json > `fallback`, validated; a note says which.
PinholeIntrinsics chooseIntrinsics(const std::filesystem::path& dir, const DatasetOptions& options,
                                   const PinholeIntrinsics& fallback,
                                   const std::string& fallback_what,
                                   std::vector<std::string>& notes);

}  // namespace g2n::io::detail
