#include "g2n/io/replica.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "detail/rgbd_file_source.hpp"
#include "detail/text_parse.hpp"
#include "g2n/io/atomic_file.hpp"

namespace g2n::io::replica {

namespace fs = std::filesystem;
using detail::at;

PinholeIntrinsics readCamParams(const fs::path& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(file));
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(file.string() + ": malformed JSON: " + e.what());
  }
  if (!j.contains("camera") || !j["camera"].is_object()) {
    throw std::runtime_error(file.string() + ": missing object 'camera'");
  }
  const auto& c = j["camera"];
  auto num = [&](const char* key) {
    if (!c.contains(key)) {
      throw std::runtime_error(file.string() + ": missing field 'camera." + key + "'");
    }
    if (!c[key].is_number() || !std::isfinite(c[key].get<double>())) {
      throw std::runtime_error(file.string() + ": field 'camera." + key +
                               "' must be a finite number");
    }
    return c[key].get<double>();
  };
  PinholeIntrinsics k;
  k.width = static_cast<int>(num("w"));
  k.height = static_cast<int>(num("h"));
  k.fx = num("fx");
  k.fy = num("fy");
  k.cx = num("cx");
  k.cy = num("cy");
  k.depth_scale = num("scale");
  try {
    k.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  return k;
}

std::vector<Isometry3> readTrajectory(const fs::path& file, std::size_t max_lines) {
  std::vector<Isometry3> out;
  for (const auto& line : detail::readDataLines(file)) {
    if (max_lines > 0 && out.size() >= max_lines) break;
    const auto tok = detail::splitWs(line.text);
    if (tok.size() != 16) {
      throw std::runtime_error(at(file, line.number) +
                               ": expected 16 numbers (row-major 4x4), got " +
                               std::to_string(tok.size()));
    }
    Eigen::Matrix4d M;
    for (int k = 0; k < 16; ++k) {
      M(k / 4, k % 4) =
          detail::parseDouble(tok[static_cast<std::size_t>(k)],
                              at(file, line.number) + ": matrix entry " + std::to_string(k));
    }
    const Mat3 R = M.topLeftCorner<3, 3>();
    if ((R * R.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3 ||
        (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) {
      throw std::runtime_error(at(file, line.number) + ": not a rigid transform");
    }
    out.push_back(detail::orthonormalized(R, M.topRightCorner<3, 1>()));
  }
  return out;
}

std::optional<fs::path> findCamParams(const fs::path& scene_dir) {
  for (const fs::path& p :
       {scene_dir / "cam_params.json",
        fs::absolute(scene_dir).lexically_normal().parent_path() / "cam_params.json"}) {
    if (fs::exists(p)) return p;
  }
  return std::nullopt;
}

bool looksLikeReplica(const fs::path& dir) {
  return fs::is_directory(dir / "results") && fs::exists(dir / "traj.txt");
}

std::unique_ptr<DatasetSource> open(const fs::path& dir, const DatasetOptions& options,
                                    const LabelSpace& labels) {
  options.validate();
  if (!fs::is_directory(dir / "results")) {
    throw std::runtime_error((dir / "results").string() +
                             ": not found (Replica/NICE-SLAM layout needs results/ and traj.txt)");
  }
  std::vector<std::string> notes;
  SensorRig rig;
  rig.kind = SensorKind::kRgbd;
  const auto cam_file = findCamParams(dir);
  if (!cam_file && !options.intrinsics && !fs::exists(dir / "intrinsics.json")) {
    throw std::runtime_error((dir / "cam_params.json").string() +
                             ": not found (nor in the parent folder); Replica needs it for the "
                             "intrinsics and the depth scale");
  }
  PinholeIntrinsics fallback;
  std::string what;
  if (cam_file) {
    fallback = readCamParams(*cam_file);
    what = cam_file->string();
  }
  rig.camera = detail::chooseIntrinsics(dir, options, fallback, what, notes);

  const auto colors = detail::listFiles(dir / "results", {".jpg", ".jpeg", ".png"}, "frame");
  if (colors.empty()) {
    throw std::runtime_error((dir / "results").string() + ": no frame*.jpg images");
  }
  const auto traj = readTrajectory(dir / "traj.txt");
  std::vector<detail::RgbdFrameFiles> frames;
  for (const auto& c : colors) {
    const long long n = detail::trailingNumber(c.stem().string());
    if (n < 0) throw std::runtime_error(c.string() + ": file name has no frame number");
    const std::string digits = c.stem().string().substr(5);  // after "frame"
    const fs::path depth = dir / "results" / ("depth" + digits + ".png");
    if (!fs::exists(depth)) {
      throw std::runtime_error(depth.string() + ": depth image not found (needed for " +
                               c.filename().string() + ")");
    }
    if (static_cast<std::size_t>(n) >= traj.size()) {
      throw std::runtime_error((dir / "traj.txt").string() + ": no pose for frame " +
                               std::to_string(n) + " (file has " + std::to_string(traj.size()) +
                               " poses)");
    }
    detail::RgbdFrameFiles f;
    f.id = static_cast<KeyframeId>(n);
    f.stamp = static_cast<double>(n) / 30.0;  // rendered sequence without stamps
    f.rgb = c;
    f.depth = depth;
    f.T_world_camera = traj[static_cast<std::size_t>(n)];
    frames.push_back(std::move(f));
  }
  const std::size_t raw = frames.size();
  if (options.selection)
    frames = detail::applySelection(std::move(frames), *options.selection, notes);
  return std::make_unique<detail::RgbdFileSource>("replica", dir, rig, std::move(frames), raw,
                                                  std::move(notes), labels);
}

}  // namespace g2n::io::replica
