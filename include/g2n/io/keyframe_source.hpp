#pragma once
// A stream of keyframes from anywhere: a g2n-seq/1 directory, a public dataset layout (TUM RGB-D,
// Redwood, Replica, KITTI), or the user's own recording in one of those layouts. `graph2nav run`
// works on this interface only.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/io/sequence.hpp"

namespace g2n::io {

class KeyframeSource {
 public:
  virtual ~KeyframeSource() = default;
  virtual std::string formatName() const = 0;  // "g2n-seq", "tum", "redwood", "replica", "kitti"
  virtual const SensorRig& rig() const = 0;
  virtual std::size_t size() const = 0;
  // Keyframe i (0-based) with its images / cloud loaded and its (estimated) pose.
  virtual Keyframe keyframe(std::size_t i) const = 0;
  // A precomputed 2D panoptic scene graph for keyframe i, when the source has one.
  virtual std::optional<PanopticGraph2D> psg(std::size_t i) const = 0;
  // Loop-closure batches, if the source has any.
  virtual std::vector<PoseUpdateBatch> poseUpdates() const { return {}; }
  // Ground truth, if the source has any.
  virtual std::optional<GroundTruth> groundTruth() const { return std::nullopt; }
};

// Opens `path` as `format` ("auto" detects it from the files present). Throws std::runtime_error
// naming the path and what is missing.
std::unique_ptr<KeyframeSource> openKeyframeSource(const std::filesystem::path& path,
                                                   const std::string& format = "auto",
                                                   const LabelSpace& labels = LabelSpace::psg());

}  // namespace g2n::io
