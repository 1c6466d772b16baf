#include "g2n/io/keyframe_source.hpp"

#include <cmath>
#include <stdexcept>

#include "g2n/io/datasets.hpp"
#include "g2n/io/kitti.hpp"
#include "g2n/io/redwood.hpp"
#include "g2n/io/replica.hpp"
#include "g2n/io/tum_rgbd.hpp"

namespace g2n::io {

namespace fs = std::filesystem;

void DatasetOptions::validate() const {
  if (selection) selection->validate();
  if (intrinsics) intrinsics->validate();
  if (!(tum_max_association_dt_s > 0.0) || !std::isfinite(tum_max_association_dt_s)) {
    throw std::invalid_argument("dataset.tum_max_association_dt_s must be finite and > 0");
  }
  if (!(tum_max_pose_gap_s > 0.0) || !std::isfinite(tum_max_pose_gap_s)) {
    throw std::invalid_argument("dataset.tum_max_pose_gap_s must be finite and > 0");
  }
}

const std::vector<std::string>& keyframeSourceFormats() {
  static const std::vector<std::string> formats = {"g2n-seq", "tum", "redwood", "replica", "kitti"};
  return formats;
}

std::string detectKeyframeSourceFormat(const fs::path& path) {
  if (!fs::exists(path)) throw std::runtime_error(path.string() + ": not found");
  if (!fs::is_directory(path)) {
    throw std::runtime_error(path.string() + ": not a directory (a sequence or dataset folder)");
  }
  if (fs::exists(path / "sequence.json")) return "g2n-seq";
  if (tum::looksLikeTum(path)) return "tum";
  if (redwood::looksLikeRedwood(path)) return "redwood";
  if (replica::looksLikeReplica(path)) return "replica";
  if (kitti::looksLikeKitti(path)) return "kitti";
  throw std::runtime_error(
      path.string() +
      ": cannot tell the format; looked for sequence.json (g2n-seq), rgb.txt + depth.txt (tum), "
      "color/ + depth/ + trajectory.log (redwood), results/ + traj.txt (replica), velodyne/ + "
      "image_2/ (kitti). Pass --format to say which.");
}

namespace {

// g2n-seq/1 through the sequence reader, with optional keyframe selection on top.
class SequenceSource : public KeyframeSource {
 public:
  SequenceSource(const fs::path& dir, const std::optional<KeyframeSelectionConfig>& selection,
                 const LabelSpace& labels)
      : reader_(dir, labels) {
    std::vector<Isometry3> T;
    for (const auto& p : reader_.poses()) T.push_back(p.T_world_sensor);
    KeyframeSelectionConfig cfg = selection.value_or(KeyframeSelectionConfig{});
    if (!selection) cfg.enabled = false;  // a g2n-seq holds keyframes already
    index_ = selectKeyframes(T, cfg);
  }
  std::string formatName() const override { return "g2n-seq"; }
  const SensorRig& rig() const override { return reader_.info().rig; }
  std::size_t size() const override { return index_.size(); }
  Keyframe keyframe(std::size_t i) const override { return reader_.keyframe(at(i)); }
  std::optional<PanopticGraph2D> psg(std::size_t i) const override {
    if (!reader_.hasPsg()) return std::nullopt;
    return reader_.psg(at(i));
  }
  std::vector<PoseUpdateBatch> poseUpdates() const override { return reader_.poseUpdates(); }
  std::optional<GroundTruth> groundTruth() const override { return reader_.groundTruth(); }

 private:
  std::size_t at(std::size_t i) const {
    if (i >= index_.size()) {
      throw std::out_of_range(reader_.dir().string() + ": keyframe " + std::to_string(i) +
                              " out of range (" + std::to_string(index_.size()) + " keyframes)");
    }
    return index_[i];
  }
  SequenceReader reader_;
  std::vector<std::size_t> index_;
};

}  // namespace

std::unique_ptr<KeyframeSource> openKeyframeSource(const fs::path& path, const std::string& format,
                                                   const DatasetOptions& options,
                                                   const LabelSpace& labels) {
  options.validate();
  const std::string f = format == "auto" ? detectKeyframeSourceFormat(path) : format;
  if (!fs::is_directory(path)) {
    throw std::runtime_error(path.string() + ": not a directory (a sequence or dataset folder)");
  }
  if (f == "g2n-seq") return std::make_unique<SequenceSource>(path, options.selection, labels);
  if (f == "tum") return tum::open(path, options, labels);
  if (f == "redwood") return redwood::open(path, options, labels);
  if (f == "replica") return replica::open(path, options, labels);
  if (f == "kitti") return kitti::open(path, options, labels);
  std::string known;
  for (const auto& k : keyframeSourceFormats()) known += " " + k;
  throw std::invalid_argument("unknown format '" + format + "' (known: auto" + known + ")");
}

std::unique_ptr<KeyframeSource> openKeyframeSource(const fs::path& path, const std::string& format,
                                                   const LabelSpace& labels) {
  return openKeyframeSource(path, format, DatasetOptions{}, labels);
}

}  // namespace g2n::io
