#include "g2n/io/kitti.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

#include "detail/rgbd_file_source.hpp"
#include "detail/text_parse.hpp"
#include "g2n/io/image_io.hpp"
#include "g2n/io/sequence.hpp"

namespace g2n::io::kitti {

namespace fs = std::filesystem;
using detail::at;

Isometry3 Calibration::T_rect_velo() const {
  Isometry3 R = Isometry3::Identity();
  R.linear() = R0_rect;
  return R * T_cam0_velo;
}

Isometry3 Calibration::T_cam2_velo() const {
  const Mat3 K = P2.leftCols<3>();
  Isometry3 T = Isometry3::Identity();
  T.translation() = K.inverse() * P2.col(3);
  return T * T_rect_velo();
}

PinholeIntrinsics Calibration::intrinsics(int width, int height) const {
  PinholeIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = P2(0, 0);
  k.fy = P2(1, 1);
  k.cx = P2(0, 2);
  k.cy = P2(1, 2);
  k.min_depth_m = 0.5;
  k.max_depth_m = 120.0;
  return k;
}

Calibration readCalibration(const fs::path& file) {
  std::map<std::string, std::pair<std::vector<double>, std::size_t>> keys;
  for (const auto& line : detail::readDataLines(file)) {
    const auto colon = line.text.find(':');
    if (colon == std::string::npos) {
      throw std::runtime_error(at(file, line.number) + ": expected 'KEY: numbers', got '" +
                               line.text + "'");
    }
    const std::string key = detail::trim(line.text.substr(0, colon));
    std::vector<double> vals;
    for (const auto& t : detail::splitWs(line.text.substr(colon + 1))) {
      vals.push_back(detail::parseDouble(t, at(file, line.number) + ": " + key));
    }
    keys[key] = {std::move(vals), line.number};
  }
  auto need = [&](const std::string& key, std::size_t n) -> const std::vector<double>& {
    const auto it = keys.find(key);
    if (it == keys.end()) {
      throw std::runtime_error(file.string() + ": missing calibration key '" + key + "'");
    }
    if (it->second.first.size() != n) {
      throw std::runtime_error(at(file, it->second.second) + ": key '" + key + "' needs " +
                               std::to_string(n) + " numbers, got " +
                               std::to_string(it->second.first.size()));
    }
    return it->second.first;
  };
  Calibration c;
  const auto& p2 = need("P2", 12);
  for (int k = 0; k < 12; ++k) c.P2(k / 4, k % 4) = p2[static_cast<std::size_t>(k)];
  if (!(c.P2(0, 0) > 0.0) || !(c.P2(1, 1) > 0.0) || c.P2(2, 2) != 1.0) {
    throw std::runtime_error(file.string() + ": key 'P2' is not a rectified projection matrix");
  }
  const bool object_layout = keys.count("Tr_velo_to_cam") > 0 || keys.count("R0_rect") > 0;
  Mat3 R0 = Mat3::Identity();
  if (object_layout) {
    const auto& r0 = need("R0_rect", 9);
    for (int k = 0; k < 9; ++k) R0(k / 3, k % 3) = r0[static_cast<std::size_t>(k)];
  }
  const std::string tr_key = object_layout ? "Tr_velo_to_cam" : "Tr";
  if (!object_layout && keys.count("Tr") == 0) {
    throw std::runtime_error(file.string() +
                             ": missing calibration key 'Tr_velo_to_cam' (object layout) or 'Tr' "
                             "(odometry layout)");
  }
  const auto& tr = need(tr_key, 12);
  Mat3 R;
  Vec3 t;
  for (int k = 0; k < 12; ++k) {
    const double v = tr[static_cast<std::size_t>(k)];
    if (k % 4 == 3) {
      t(k / 4) = v;
    } else {
      R(k / 4, k % 4) = v;
    }
  }
  for (const auto& [name, M] : {std::pair<std::string, Mat3>{"R0_rect", R0}, {tr_key, R}}) {
    if ((M * M.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3) {
      throw std::runtime_error(file.string() + ": key '" + name + "' is not a rotation");
    }
  }
  // The files carry 7 digits: make the rotations exactly orthonormal.
  c.R0_rect = detail::orthonormalized(R0, Vec3::Zero()).linear();
  c.T_cam0_velo = detail::orthonormalized(R, t);
  return c;
}

std::vector<Vec3f> readVelodyneBin(const fs::path& file, std::vector<float>* reflectance) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open Velodyne scan");
  in.seekg(0, std::ios::end);
  const auto bytes = static_cast<std::size_t>(in.tellg());
  in.seekg(0);
  if (bytes % 16 != 0) {
    throw std::runtime_error(file.string() + ": truncated Velodyne scan: " + std::to_string(bytes) +
                             " bytes is not a whole number of points (16 bytes: float32 x y z "
                             "reflectance)");
  }
  std::vector<float> raw(bytes / 4);
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw std::runtime_error(file.string() + ": read error");
  const std::size_t n = bytes / 16;
  std::vector<Vec3f> pts(n);
  if (reflectance) reflectance->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i] = Vec3f(raw[4 * i], raw[4 * i + 1], raw[4 * i + 2]);
    if (!pts[i].allFinite()) {
      throw std::runtime_error(file.string() + ": point " + std::to_string(i) +
                               " has a non-finite coordinate");
    }
    if (reflectance) (*reflectance)[i] = raw[4 * i + 3];
  }
  return pts;
}

std::vector<ObjectLabel> readLabels(const fs::path& file) {
  std::vector<ObjectLabel> out;
  for (const auto& line : detail::readDataLines(file)) {
    const auto tok = detail::splitWs(line.text);
    if (tok.size() != 15 && tok.size() != 16) {
      throw std::runtime_error(at(file, line.number) +
                               ": expected 15 fields (type truncated "
                               "occluded alpha x1 y1 x2 y2 h w l x y z rotation_y), got " +
                               std::to_string(tok.size()));
    }
    const std::string w = at(file, line.number);
    auto d = [&](std::size_t k, const char* field) {
      return detail::parseDouble(tok[k], w + ": " + field);
    };
    ObjectLabel o;
    o.type = tok[0];
    o.truncated = d(1, "truncated");
    o.occluded = static_cast<int>(detail::parseInt(tok[2], w + ": occluded"));
    o.alpha = d(3, "alpha");
    o.x1 = d(4, "x1"), o.y1 = d(5, "y1"), o.x2 = d(6, "x2"), o.y2 = d(7, "y2");
    o.h = d(8, "h"), o.w = d(9, "w"), o.l = d(10, "l");
    o.location_rect = Vec3(d(11, "x"), d(12, "y"), d(13, "z"));
    o.rotation_y = d(14, "rotation_y");
    if (o.type != "DontCare" && (o.x2 < o.x1 || o.y2 < o.y1)) {
      throw std::runtime_error(w + ": 2D box has x2 < x1 or y2 < y1");
    }
    out.push_back(o);
  }
  return out;
}

std::vector<Isometry3> readPoses(const fs::path& file) {
  std::vector<Isometry3> out;
  for (const auto& line : detail::readDataLines(file)) {
    const auto tok = detail::splitWs(line.text);
    if (tok.size() != 12) {
      throw std::runtime_error(at(file, line.number) + ": expected 12 numbers (3x4 pose), got " +
                               std::to_string(tok.size()));
    }
    Mat3 R;
    Vec3 t;
    for (int k = 0; k < 12; ++k) {
      const double v = detail::parseDouble(tok[static_cast<std::size_t>(k)],
                                           at(file, line.number) + ": entry " + std::to_string(k));
      if (k % 4 == 3) {
        t(k / 4) = v;
      } else {
        R(k / 4, k % 4) = v;
      }
    }
    if ((R * R.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3) {
      throw std::runtime_error(at(file, line.number) + ": rotation is not orthonormal");
    }
    out.push_back(detail::orthonormalized(R, t));
  }
  return out;
}

Frame readFrame(const fs::path& dir, const std::string& stem) {
  Frame f;
  f.calib = readCalibration(dir / "calib" / (stem + ".txt"));
  f.image = readRgbImage(dir / "image_2" / (stem + ".png"));
  f.points_velo = readVelodyneBin(dir / "velodyne" / (stem + ".bin"));
  const fs::path label = dir / "label_2" / (stem + ".txt");
  if (fs::exists(label)) f.labels = readLabels(label);
  return f;
}

bool looksLikeKitti(const fs::path& dir) {
  return fs::is_directory(dir / "velodyne") && fs::is_directory(dir / "image_2");
}

namespace {

bool sameCalibration(const Calibration& a, const Calibration& b) {
  return (a.P2 - b.P2).cwiseAbs().maxCoeff() < 1e-9 &&
         (a.R0_rect - b.R0_rect).cwiseAbs().maxCoeff() < 1e-9 &&
         (a.T_cam0_velo.matrix() - b.T_cam0_velo.matrix()).cwiseAbs().maxCoeff() < 1e-9;
}

// KITTI's odometry world is camera 0 at frame 0: x right, y down, z forward. The map, regions
// and support relations need gravity along -z, so the world is turned to x forward, y left,
// z up (the LiDAR's own axes); frame 0's LiDAR then sits at the origin, nearly unrotated.
Isometry3 T_world_odom() {
  Mat3 R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Isometry3 T = Isometry3::Identity();
  T.linear() = R;
  return T;
}

struct KittiFrameFiles {
  KeyframeId id = 0;
  double stamp = 0.0;
  fs::path bin, image, calib;  // calib empty: the sequence calib.txt
  Isometry3 T_world_velo = Isometry3::Identity();
};

class KittiSource : public DatasetSource {
 public:
  KittiSource(fs::path dir, SensorRig rig, Calibration calib0, std::vector<KittiFrameFiles> frames,
              std::size_t raw, std::vector<std::string> notes, const LabelSpace& labels)
      : dir_(std::move(dir)),
        rig_(std::move(rig)),
        calib0_(calib0),
        frames_(std::move(frames)),
        raw_(raw),
        labels_(labels) {
    notes_ = std::move(notes);
  }
  std::string formatName() const override { return "kitti"; }
  const SensorRig& rig() const override { return rig_; }
  std::size_t size() const override { return frames_.size(); }
  std::size_t rawFrameCount() const override { return raw_; }

  Keyframe keyframe(std::size_t i) const override {
    if (i >= frames_.size()) {
      throw std::out_of_range(dir_.string() + ": keyframe " + std::to_string(i) + " out of range");
    }
    const auto& f = frames_[i];
    if (!f.calib.empty() && i > 0 && !sameCalibration(readCalibration(f.calib), calib0_)) {
      throw std::runtime_error(
          f.calib.string() +
          ": calibration (P2 / R0_rect / Tr_velo_to_cam) differs from the "
          "first frame's; these are independent frames (KITTI object layout), a sequence needs "
          "one calibration. Read such frames one by one (g2n::io::kitti::readFrame).");
    }
    Keyframe kf;
    kf.id = f.id;
    kf.stamp = f.stamp;
    kf.T_world_sensor = f.T_world_velo;
    kf.rgb = readRgbImage(f.image);
    if (!kf.rgb.sameSize(rig_.camera.width, rig_.camera.height)) {
      throw std::runtime_error(f.image.string() + ": image is " + std::to_string(kf.rgb.width()) +
                               "x" + std::to_string(kf.rgb.height()) +
                               ", the sequence's camera "
                               "(width x height) is " +
                               std::to_string(rig_.camera.width) + "x" +
                               std::to_string(rig_.camera.height));
    }
    kf.points_L = readVelodyneBin(f.bin);
    return kf;
  }

  std::optional<PanopticGraph2D> psg(std::size_t i) const override {
    if (i >= frames_.size()) return std::nullopt;
    return detail::readDatasetPsg(dir_, frames_[i].id, labels_);
  }

 private:
  fs::path dir_;
  SensorRig rig_;
  Calibration calib0_;
  std::vector<KittiFrameFiles> frames_;
  std::size_t raw_;
  const LabelSpace& labels_;
};

}  // namespace

std::unique_ptr<DatasetSource> open(const fs::path& dir, const DatasetOptions& options,
                                    const LabelSpace& labels) {
  options.validate();
  for (const char* sub : {"velodyne", "image_2"}) {
    if (!fs::is_directory(dir / sub)) {
      throw std::runtime_error((dir / sub).string() +
                               ": not found (KITTI layout needs velodyne/ and image_2/)");
    }
  }
  const bool per_frame_calib = fs::is_directory(dir / "calib");
  if (!per_frame_calib && !fs::exists(dir / "calib.txt")) {
    throw std::runtime_error(dir.string() +
                             ": no calibration (calib/NNNNNN.txt per frame or calib.txt)");
  }
  const auto bins = detail::listFiles(dir / "velodyne", {".bin"});
  if (bins.empty()) throw std::runtime_error((dir / "velodyne").string() + ": no .bin scans");
  std::vector<std::string> notes;

  std::vector<double> times;
  if (fs::exists(dir / "times.txt")) {
    for (const auto& line : detail::readDataLines(dir / "times.txt")) {
      times.push_back(
          detail::parseDouble(line.text, at(dir / "times.txt", line.number) + ": time"));
    }
  }
  std::vector<Isometry3> poses;
  fs::path pose_file;
  const fs::path abs = fs::absolute(dir).lexically_normal();
  for (const fs::path& p : {dir / "poses.txt", abs.parent_path().parent_path() / "poses" /
                                                   (abs.filename().string() + ".txt")}) {
    if (fs::exists(p)) {
      pose_file = p;
      poses = readPoses(p);
      break;
    }
  }
  std::vector<KittiFrameFiles> frames;
  for (const auto& bin : bins) {
    const std::string stem = bin.stem().string();
    KittiFrameFiles f;
    const long long n = detail::trailingNumber(stem);
    if (n < 0) throw std::runtime_error(bin.string() + ": file name has no frame number");
    f.id = static_cast<KeyframeId>(n);
    f.bin = bin;
    f.image = dir / "image_2" / (stem + ".png");
    if (!fs::exists(f.image))
      throw std::runtime_error(f.image.string() + ": camera image not found");
    if (per_frame_calib) {
      f.calib = dir / "calib" / (stem + ".txt");
      if (!fs::exists(f.calib))
        throw std::runtime_error(f.calib.string() + ": calibration not found");
    }
    f.stamp = f.id < times.size() ? times[f.id] : static_cast<double>(f.id) * 0.1;
    frames.push_back(std::move(f));
  }
  const Calibration calib0 =
      readCalibration(per_frame_calib ? frames.front().calib : dir / "calib.txt");
  if (!pose_file.empty()) {
    for (auto& f : frames) {
      if (f.id >= poses.size()) {
        throw std::runtime_error(pose_file.string() + ": no pose for frame " +
                                 std::to_string(f.id) + " (file has " +
                                 std::to_string(poses.size()) + " poses)");
      }
      f.T_world_velo = T_world_odom() * poses[f.id] * calib0.T_cam0_velo;
    }
    notes.push_back("poses: " + pose_file.string() +
                    " (camera 0 poses, composed with Tr; world turned z-up)");
  } else {
    notes.push_back(
        "no KITTI poses file (looked for poses.txt and ../../poses/<sequence>.txt): "
        "every frame is placed at the origin; only use this for single frames");
  }
  const RgbImage first = readRgbImage(frames.front().image);
  SensorRig rig;
  rig.kind = SensorKind::kLidarCamera;
  rig.camera = calib0.intrinsics(first.width(), first.height());
  if (options.intrinsics) {
    notes.push_back("camera intrinsics: given by the caller (P2 ignored)");
    rig.camera = *options.intrinsics;
  }
  rig.camera.validate();
  rig.T_camera_lidar = calib0.T_cam2_velo();
  rig.lidar_min_range_m = 1.0;
  rig.lidar_max_range_m = 120.0;
  const std::size_t raw = frames.size();
  if (options.selection && !pose_file.empty()) {
    std::vector<Isometry3> T;
    for (const auto& f : frames) T.push_back(f.T_world_velo);
    const auto kept = selectKeyframes(T, *options.selection);
    std::vector<KittiFrameFiles> sel;
    for (auto k : kept) sel.push_back(frames[k]);
    if (sel.size() != frames.size()) {
      notes.push_back("keyframe selection: kept " + std::to_string(sel.size()) + " of " +
                      std::to_string(frames.size()) + " frames");
    }
    frames = std::move(sel);
  }
  return std::make_unique<KittiSource>(dir, rig, calib0, std::move(frames), raw, std::move(notes),
                                       labels);
}

}  // namespace g2n::io::kitti
