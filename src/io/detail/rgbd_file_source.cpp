#include "rgbd_file_source.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/image_io.hpp"
#include "g2n/io/sequence.hpp"

namespace g2n::io::detail {

namespace fs = std::filesystem;

RgbdFileSource::RgbdFileSource(std::string format, fs::path dir, SensorRig rig,
                               std::vector<RgbdFrameFiles> frames, std::size_t raw_frames,
                               std::vector<std::string> notes, const LabelSpace& labels)
    : format_(std::move(format)),
      dir_(std::move(dir)),
      rig_(std::move(rig)),
      frames_(std::move(frames)),
      raw_frames_(raw_frames),
      labels_(labels) {
  notes_ = std::move(notes);
}

namespace {

template <typename T>
void requireSize(const Image<T>& img, const PinholeIntrinsics& k, const fs::path& file,
                 const char* what) {
  if (!img.sameSize(k.width, k.height)) {
    throw std::runtime_error(file.string() + ": " + what + " is " + std::to_string(img.width()) +
                             "x" + std::to_string(img.height()) + ", camera (width x height) is " +
                             std::to_string(k.width) + "x" + std::to_string(k.height));
  }
}

}  // namespace

Keyframe RgbdFileSource::keyframe(std::size_t i) const {
  if (i >= frames_.size()) {
    throw std::out_of_range(dir_.string() + ": keyframe " + std::to_string(i) + " out of range (" +
                            std::to_string(frames_.size()) + " keyframes)");
  }
  const RgbdFrameFiles& f = frames_[i];
  Keyframe kf;
  kf.id = f.id;
  kf.stamp = f.stamp;
  kf.T_world_sensor = f.T_world_camera;
  kf.rgb = readRgbImage(f.rgb);
  requireSize(kf.rgb, rig_.camera, f.rgb, "colour image");
  kf.depth = readDepthPng16(f.depth, rig_.camera.depth_scale);
  requireSize(kf.depth, rig_.camera, f.depth, "depth image");
  return kf;
}

std::optional<PanopticGraph2D> RgbdFileSource::psg(std::size_t i) const {
  if (i >= frames_.size()) return std::nullopt;
  auto g = readDatasetPsg(dir_, frames_[i].id, labels_);
  if (g)
    requireSize(g->segment_ids, rig_.camera, dir_ / "psg" / frameFileName(frames_[i].id, "png"),
                "panoptic image");
  return g;
}

std::vector<RgbdFrameFiles> applySelection(std::vector<RgbdFrameFiles> frames,
                                           const KeyframeSelectionConfig& config,
                                           std::vector<std::string>& notes) {
  std::vector<Isometry3> poses;
  poses.reserve(frames.size());
  for (const auto& f : frames) poses.push_back(f.T_world_camera);
  const auto kept = selectKeyframes(poses, config);
  if (kept.size() == frames.size()) return frames;
  std::vector<RgbdFrameFiles> out;
  out.reserve(kept.size());
  for (std::size_t k : kept) out.push_back(std::move(frames[k]));
  notes.push_back("keyframe selection (moved >= " + std::to_string(config.min_translation_m) +
                  " m or turned >= " + std::to_string(config.min_rotation_deg) + " deg): kept " +
                  std::to_string(out.size()) + " of " + std::to_string(poses.size()) + " frames");
  return out;
}

std::optional<PanopticGraph2D> readDatasetPsg(const fs::path& dir, KeyframeId id,
                                              const LabelSpace& labels) {
  if (!fs::exists(dir / "psg" / frameFileName(id, "json"))) return std::nullopt;
  return readPsgFrame(dir, id, labels);
}

std::optional<PinholeIntrinsics> readIntrinsicsJson(const fs::path& file) {
  if (!fs::exists(file)) return std::nullopt;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(file));
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(file.string() + ": malformed JSON: " + e.what());
  }
  PinholeIntrinsics k;
  auto num = [&](const char* key, bool required, double& out) {
    if (!j.contains(key)) {
      if (required) throw std::runtime_error(file.string() + ": missing field '" + key + "'");
      return;
    }
    if (!j[key].is_number() || !std::isfinite(j[key].get<double>())) {
      throw std::runtime_error(file.string() + ": field '" + key + "' must be a finite number");
    }
    out = j[key].get<double>();
  };
  double w = 0, h = 0;
  num("width", true, w);
  num("height", true, h);
  k.width = static_cast<int>(w);
  k.height = static_cast<int>(h);
  num("fx", true, k.fx);
  num("fy", true, k.fy);
  num("cx", true, k.cx);
  num("cy", true, k.cy);
  num("depth_scale", false, k.depth_scale);
  num("min_depth_m", false, k.min_depth_m);
  num("max_depth_m", false, k.max_depth_m);
  try {
    k.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  return k;
}

PinholeIntrinsics chooseIntrinsics(const fs::path& dir, const DatasetOptions& options,
                                   const PinholeIntrinsics& fallback,
                                   const std::string& fallback_what,
                                   std::vector<std::string>& notes) {
  if (options.intrinsics) {
    options.intrinsics->validate();
    notes.push_back("camera intrinsics: given by the caller");
    return *options.intrinsics;
  }
  if (auto k = readIntrinsicsJson(dir / "intrinsics.json")) {
    notes.push_back("camera intrinsics: " + (dir / "intrinsics.json").string());
    return *k;
  }
  fallback.validate();
  notes.push_back("camera intrinsics: " + fallback_what);
  return fallback;
}

}  // namespace g2n::io::detail

namespace g2n::io {

std::optional<PinholeIntrinsics> readIntrinsicsOverride(const std::filesystem::path& dir) {
  return detail::readIntrinsicsJson(dir / "intrinsics.json");
}

}  // namespace g2n::io
