#include "g2n/io/redwood.hpp"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "detail/rgbd_file_source.hpp"
#include "detail/text_parse.hpp"
#include "g2n/io/atomic_file.hpp"

namespace g2n::io::redwood {

namespace fs = std::filesystem;
using detail::at;

std::vector<LogEntry> readTrajectoryLog(const fs::path& file) {
  const auto lines = detail::readDataLines(file);
  if (lines.size() % 5 != 0) {
    throw std::runtime_error(file.string() + ": " + std::to_string(lines.size()) +
                             " data lines, expected a multiple of 5 (header + 4 matrix rows per "
                             "frame); the file looks truncated");
  }
  std::vector<LogEntry> out;
  for (std::size_t i = 0; i < lines.size(); i += 5) {
    const auto head = detail::splitWs(lines[i].text);
    if (head.size() != 3) {
      throw std::runtime_error(at(file, lines[i].number) +
                               ": expected a header of 3 integers 'id id frame', got '" +
                               lines[i].text + "'");
    }
    LogEntry e;
    e.frame = detail::parseInt(head[0], at(file, lines[i].number) + ": frame id");
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      const auto& L = lines[i + 1 + static_cast<std::size_t>(r)];
      const auto tok = detail::splitWs(L.text);
      if (tok.size() != 4) {
        throw std::runtime_error(at(file, L.number) + ": matrix row " + std::to_string(r) +
                                 " needs 4 numbers, got " + std::to_string(tok.size()));
      }
      for (int c = 0; c < 4; ++c) {
        M(r, c) = detail::parseDouble(
            tok[static_cast<std::size_t>(c)],
            at(file, L.number) + ": matrix(" + std::to_string(r) + "," + std::to_string(c) + ")");
      }
    }
    if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) {
      throw std::runtime_error(at(file, lines[i + 4].number) + ": last matrix row must be 0 0 0 1");
    }
    const Mat3 R = M.topLeftCorner<3, 3>();
    if ((R * R.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3) {
      throw std::runtime_error(at(file, lines[i + 1].number) + ": rotation of frame " +
                               std::to_string(e.frame) + " is not orthonormal");
    }
    e.T_world_camera = detail::orthonormalized(R, M.topRightCorner<3, 1>());
    out.push_back(e);
  }
  if (out.empty()) throw std::runtime_error(file.string() + ": no poses");
  return out;
}

bool looksLikeRedwood(const fs::path& dir) {
  return fs::is_directory(dir / "color") && fs::is_directory(dir / "depth") &&
         fs::exists(dir / "trajectory.log");
}

namespace {

std::optional<PinholeIntrinsics> readOpen3dIntrinsic(const fs::path& file) {
  if (!fs::exists(file)) return std::nullopt;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(file));
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(file.string() + ": malformed JSON: " + e.what());
  }
  for (const char* key : {"width", "height", "intrinsic_matrix"}) {
    if (!j.contains(key)) throw std::runtime_error(file.string() + ": missing field '" + key + "'");
  }
  const auto& m = j["intrinsic_matrix"];
  if (!m.is_array() || m.size() != 9) {
    throw std::runtime_error(file.string() + ": field 'intrinsic_matrix' must hold 9 numbers");
  }
  for (const auto& x : m) {
    if (!x.is_number()) {
      throw std::runtime_error(file.string() + ": field 'intrinsic_matrix' must hold numbers");
    }
  }
  PinholeIntrinsics k;
  k.width = j["width"].get<int>();
  k.height = j["height"].get<int>();
  // Column-major 3x3 (Open3D): [fx 0 0, 0 fy 0, cx cy 1].
  k.fx = m[0].get<double>();
  k.fy = m[4].get<double>();
  k.cx = m[6].get<double>();
  k.cy = m[7].get<double>();
  k.depth_scale = 1000.0;
  try {
    k.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  return k;
}

}  // namespace

std::unique_ptr<DatasetSource> open(const fs::path& dir, const DatasetOptions& options,
                                    const LabelSpace& labels) {
  options.validate();
  for (const char* f : {"color", "depth", "trajectory.log"}) {
    if (!fs::exists(dir / f)) {
      throw std::runtime_error((dir / f).string() +
                               ": not found (Redwood layout needs color/, depth/, trajectory.log)");
    }
  }
  std::vector<std::string> notes;
  PinholeIntrinsics fallback;
  fallback.width = 640, fallback.height = 480;
  fallback.fx = fallback.fy = 525.0;
  fallback.cx = 319.5, fallback.cy = 239.5;
  fallback.depth_scale = 1000.0;
  std::string what = "PrimeSense default 640x480 fx=fy=525 cx=319.5 cy=239.5, depth in mm";
  if (auto k = readOpen3dIntrinsic(dir / "camera_intrinsic.json")) {
    fallback = *k;
    what = (dir / "camera_intrinsic.json").string() + ", depth in mm";
  }
  SensorRig rig;
  rig.kind = SensorKind::kRgbd;
  rig.camera = detail::chooseIntrinsics(dir, options, fallback, what, notes);

  // Pairs (depth, colour), by rgbd.match or by sorted order.
  std::vector<std::pair<fs::path, fs::path>> pairs;
  const fs::path match = dir / "rgbd.match";
  if (fs::exists(match)) {
    for (const auto& line : detail::readDataLines(match)) {
      const auto tok = detail::splitWs(line.text);
      if (tok.size() != 2) {
        throw std::runtime_error(at(match, line.number) + ": expected 'depth_file color_file'");
      }
      pairs.emplace_back(dir / tok[0], dir / tok[1]);
    }
  } else {
    const auto colors = detail::listFiles(dir / "color", {".jpg", ".jpeg", ".png"});
    const auto depths = detail::listFiles(dir / "depth", {".png"});
    if (colors.size() != depths.size()) {
      throw std::runtime_error(dir.string() + ": color/ has " + std::to_string(colors.size()) +
                               " images but depth/ has " + std::to_string(depths.size()) +
                               " (each colour frame needs its depth frame; add an rgbd.match "
                               "to pair them explicitly)");
    }
    for (std::size_t i = 0; i < colors.size(); ++i) pairs.emplace_back(depths[i], colors[i]);
  }
  if (pairs.empty()) throw std::runtime_error((dir / "color").string() + ": no images");
  for (const auto& [d, c] : pairs) {
    if (!fs::exists(d)) throw std::runtime_error(d.string() + ": depth image not found");
    if (!fs::exists(c)) throw std::runtime_error(c.string() + ": colour image not found");
  }

  const auto log = readTrajectoryLog(dir / "trajectory.log");
  std::map<long long, Isometry3> pose_of;
  for (const auto& e : log) pose_of[e.frame] = e.T_world_camera;
  std::vector<detail::RgbdFrameFiles> frames;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    // The log's frame ids count the listed frames from 0; the file stem is the frame number.
    const auto it = pose_of.find(static_cast<long long>(i));
    if (it == pose_of.end()) {
      throw std::runtime_error((dir / "trajectory.log").string() + ": no pose for frame " +
                               std::to_string(i) + " (" + pairs[i].second.filename().string() +
                               "); the log has " + std::to_string(log.size()) + " poses");
    }
    detail::RgbdFrameFiles f;
    const long long num = detail::trailingNumber(pairs[i].second.stem().string());
    f.id = num >= 0 ? static_cast<KeyframeId>(num) : i;
    f.stamp = static_cast<double>(i) / 30.0;  // Redwood records at 30 Hz and stores no stamps
    f.rgb = pairs[i].second;
    f.depth = pairs[i].first;
    f.T_world_camera = it->second;
    frames.push_back(std::move(f));
  }
  if (log.size() > pairs.size()) {
    notes.push_back("trajectory.log has " + std::to_string(log.size()) + " poses for " +
                    std::to_string(pairs.size()) + " frames: extra poses ignored");
  }
  const std::size_t raw = frames.size();
  if (options.selection)
    frames = detail::applySelection(std::move(frames), *options.selection, notes);
  return std::make_unique<detail::RgbdFileSource>("redwood", dir, rig, std::move(frames), raw,
                                                  std::move(notes), labels);
}

}  // namespace g2n::io::redwood
