#include "g2n/io/tum_rgbd.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "detail/rgbd_file_source.hpp"
#include "detail/text_parse.hpp"

namespace g2n::io::tum {

namespace fs = std::filesystem;
using detail::at;
using detail::parseDouble;

std::vector<StampedFile> readFileList(const fs::path& list_txt) {
  std::vector<StampedFile> out;
  for (const auto& line : detail::readDataLines(list_txt)) {
    const auto tok = detail::splitWs(line.text);
    if (tok.size() < 2) {
      throw std::runtime_error(at(list_txt, line.number) +
                               ": expected 'timestamp filename', got '" + line.text + "'");
    }
    out.push_back(
        {parseDouble(tok[0], at(list_txt, line.number) + ": timestamp"), tok[1], line.number});
  }
  if (out.empty()) throw std::runtime_error(list_txt.string() + ": no entries");
  return out;
}

std::vector<StampedPose> readTrajectory(const fs::path& file) {
  std::vector<StampedPose> out;
  static const char* kFields[] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  for (const auto& line : detail::readDataLines(file)) {
    const auto tok = detail::splitWs(line.text);
    if (tok.size() != 8) {
      throw std::runtime_error(at(file, line.number) +
                               ": expected 8 values 'timestamp tx ty tz qx qy qz qw', got " +
                               std::to_string(tok.size()));
    }
    double v[8];
    for (int k = 0; k < 8; ++k)
      v[k] = parseDouble(tok[k], at(file, line.number) + ": " + kFields[k]);
    const double qn = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (qn < 1e-6) {
      throw std::runtime_error(at(file, line.number) + ": quaternion (qx qy qz qw) has zero norm");
    }
    StampedPose p;
    p.frame = out.size();
    p.stamp = v[0];
    p.T_world_sensor = makePose(v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
    out.push_back(p);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
  return out;
}

std::vector<Association> associate(const std::vector<StampedFile>& rgb,
                                   const std::vector<StampedFile>& depth, double max_dt_s) {
  // Greedy by smallest |dt| over all candidate pairs, as TUM's associate.py does.
  struct Cand {
    double dt;
    std::size_t r, d;
  };
  std::vector<std::size_t> order(depth.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return depth[a].stamp < depth[b].stamp; });
  std::vector<Cand> cands;
  for (std::size_t r = 0; r < rgb.size(); ++r) {
    const double s = rgb[r].stamp;
    auto lo = std::lower_bound(order.begin(), order.end(), s - max_dt_s,
                               [&](std::size_t d, double v) { return depth[d].stamp < v; });
    for (auto it = lo; it != order.end() && depth[*it].stamp <= s + max_dt_s; ++it) {
      cands.push_back({std::abs(depth[*it].stamp - s), r, *it});
    }
  }
  std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) {
    return a.dt != b.dt ? a.dt < b.dt : (a.r != b.r ? a.r < b.r : a.d < b.d);
  });
  std::vector<bool> used_r(rgb.size(), false), used_d(depth.size(), false);
  std::vector<Association> out;
  for (const auto& c : cands) {
    if (used_r[c.r] || used_d[c.d]) continue;
    used_r[c.r] = used_d[c.d] = true;
    out.push_back({c.r, c.d});
  }
  std::sort(out.begin(), out.end(),
            [](const Association& a, const Association& b) { return a.rgb < b.rgb; });
  return out;
}

std::optional<Isometry3> poseAt(const std::vector<StampedPose>& traj, double stamp,
                                double max_gap_s) {
  if (traj.empty()) return std::nullopt;
  auto hi = std::lower_bound(traj.begin(), traj.end(), stamp,
                             [](const StampedPose& p, double s) { return p.stamp < s; });
  if (hi != traj.end() && hi->stamp == stamp) return hi->T_world_sensor;
  if (hi != traj.end() && hi != traj.begin()) {
    const auto lo = std::prev(hi);
    const double gap = hi->stamp - lo->stamp;
    if (gap <= max_gap_s && gap > 0.0) {
      const double a = (stamp - lo->stamp) / gap;
      const Quat q0(lo->T_world_sensor.linear()), q1(hi->T_world_sensor.linear());
      const Vec3 t =
          (1.0 - a) * lo->T_world_sensor.translation() + a * hi->T_world_sensor.translation();
      return makePose(t, q0.slerp(a, q1));
    }
  }
  const StampedPose* best = nullptr;
  double best_dt = max_gap_s / 2.0;
  for (auto it : {hi == traj.begin() ? traj.end() : std::prev(hi), hi}) {
    if (it == traj.end()) continue;
    const double dt = std::abs(it->stamp - stamp);
    if (dt <= best_dt) {
      best_dt = dt;
      best = &*it;
    }
  }
  if (best) return best->T_world_sensor;
  return std::nullopt;
}

PinholeIntrinsics defaultIntrinsics(const fs::path& dir, std::string& what) {
  PinholeIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.depth_scale = 5000.0;
  const std::string name =
      fs::absolute(dir).lexically_normal().filename().string().empty()
          ? fs::absolute(dir).lexically_normal().parent_path().filename().string()
          : fs::absolute(dir).lexically_normal().filename().string();
  // Calibrated values published with the benchmark (file_formats page, "Intrinsic Camera
  // Calibration of the Kinect").
  if (name.find("freiburg1") != std::string::npos) {
    k.fx = 517.3, k.fy = 516.5, k.cx = 318.6, k.cy = 255.3;
    what = "TUM Freiburg 1 calibration (from the folder name " + name + "), depth scale 5000";
  } else if (name.find("freiburg2") != std::string::npos) {
    k.fx = 520.9, k.fy = 521.0, k.cx = 325.1, k.cy = 249.7;
    what = "TUM Freiburg 2 calibration (from the folder name " + name + "), depth scale 5000";
  } else if (name.find("freiburg3") != std::string::npos) {
    k.fx = 535.4, k.fy = 539.2, k.cx = 320.1, k.cy = 247.6;
    what = "TUM Freiburg 3 calibration (from the folder name " + name + "), depth scale 5000";
  } else {
    k.fx = 525.0, k.fy = 525.0, k.cx = 319.5, k.cy = 239.5;
    what =
        "TUM ROS default 525/525/319.5/239.5 (folder name names no Freiburg sensor; put an "
        "intrinsics.json beside rgb.txt to override), depth scale 5000";
  }
  return k;
}

bool looksLikeTum(const fs::path& dir) {
  return fs::exists(dir / "rgb.txt") && fs::exists(dir / "depth.txt");
}

std::unique_ptr<DatasetSource> open(const fs::path& dir, const DatasetOptions& options,
                                    const LabelSpace& labels) {
  options.validate();
  for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt"}) {
    if (!fs::exists(dir / f)) {
      throw std::runtime_error((dir / f).string() + ": file not found (TUM RGB-D layout needs " +
                               "rgb.txt, depth.txt and groundtruth.txt)");
    }
  }
  const auto rgb = readFileList(dir / "rgb.txt");
  const auto depth = readFileList(dir / "depth.txt");
  const auto traj = readTrajectory(dir / "groundtruth.txt");
  if (traj.empty()) throw std::runtime_error((dir / "groundtruth.txt").string() + ": no poses");

  std::vector<std::string> notes;
  std::string what;
  const PinholeIntrinsics fallback = defaultIntrinsics(dir, what);
  SensorRig rig;
  rig.kind = SensorKind::kRgbd;
  rig.camera = detail::chooseIntrinsics(dir, options, fallback, what, notes);

  const auto pairs = associate(rgb, depth, options.tum_max_association_dt_s);
  std::vector<detail::RgbdFrameFiles> frames;
  std::size_t no_pose = 0, missing_file = 0;
  for (const auto& a : pairs) {
    const auto T = poseAt(traj, rgb[a.rgb].stamp, options.tum_max_pose_gap_s);
    if (!T) {
      ++no_pose;
      continue;
    }
    detail::RgbdFrameFiles f;
    f.id = a.rgb;  // line order in rgb.txt: name psg/NNNNNN files by it
    f.stamp = rgb[a.rgb].stamp;
    f.rgb = dir / rgb[a.rgb].file;
    f.depth = dir / depth[a.depth].file;
    if (!fs::exists(f.rgb) || !fs::exists(f.depth)) {
      ++missing_file;
      if (missing_file == 1) {
        notes.push_back("skipped frames whose image file is missing, first: " +
                        (fs::exists(f.rgb) ? f.depth : f.rgb).string());
      }
      continue;
    }
    f.T_world_camera = *T;
    frames.push_back(std::move(f));
  }
  const std::size_t unpaired = rgb.size() - pairs.size();
  if (unpaired > 0) {
    notes.push_back(std::to_string(unpaired) + " of " + std::to_string(rgb.size()) +
                    " colour frames have no depth frame within " +
                    std::to_string(options.tum_max_association_dt_s) + " s: skipped");
  }
  if (no_pose > 0) {
    notes.push_back(std::to_string(no_pose) + " frames have no ground-truth pose within " +
                    std::to_string(options.tum_max_pose_gap_s) + " s: skipped");
  }
  if (missing_file > 0) {
    notes.push_back(std::to_string(missing_file) + " frames skipped: image file missing");
  }
  if (frames.empty()) {
    throw std::runtime_error(dir.string() +
                             ": no usable frames (no colour/depth pair with a ground-truth pose; "
                             "check the timestamps in rgb.txt, depth.txt and groundtruth.txt)");
  }
  const KeyframeSelectionConfig sel = options.selection.value_or(KeyframeSelectionConfig{});
  frames = detail::applySelection(std::move(frames), sel, notes);
  return std::make_unique<detail::RgbdFileSource>("tum", dir, rig, std::move(frames), rgb.size(),
                                                  std::move(notes), labels);
}

}  // namespace g2n::io::tum
