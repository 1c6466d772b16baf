#include "g2n/io/sequence.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/image_io.hpp"

namespace g2n::io {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw std::runtime_error(file.string() + ": " + what);
}

json parseJsonFile(const fs::path& file) {
  if (!fs::exists(file)) fail(file, "file not found");
  try {
    return json::parse(readFile(file));
  } catch (const json::parse_error& e) {
    fail(file, std::string("malformed JSON: ") + e.what());
  }
}

// Typed field access with errors naming the file and the field path.
template <typename T>
T field(const json& j, const char* key, const fs::path& file, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) fail(file, "missing field '" + where + key + "'");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception&) {
    fail(file, "field '" + where + key + "' has the wrong type");
  }
}

double finiteNumber(const json& j, const char* key, const fs::path& file,
                    const std::string& where) {
  const double x = field<double>(j, key, file, where);
  if (!std::isfinite(x)) fail(file, "field '" + where + key + "' is not finite");
  return x;
}

Vec3 vec3(const json& j, const fs::path& file, const std::string& where) {
  if (!j.is_array() || j.size() != 3) fail(file, "field '" + where + "' must be [x, y, z]");
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    if (!j[static_cast<std::size_t>(i)].is_number())
      fail(file, "field '" + where + "' must hold numbers");
    v[i] = j[static_cast<std::size_t>(i)].get<double>();
  }
  if (!v.allFinite()) fail(file, "field '" + where + "' is not finite");
  return v;
}

json toJson(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json poseToJson7(const Isometry3& T) {
  const Quat q(T.linear());
  const Vec3 t = T.translation();
  return json::array({t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
}

Isometry3 poseFromJson7(const json& j, const fs::path& file, const std::string& where) {
  if (!j.is_array() || j.size() != 7) {
    fail(file, where + ": pose must be [tx, ty, tz, qx, qy, qz, qw]");
  }
  double v[7];
  for (std::size_t i = 0; i < 7; ++i) {
    if (!j[i].is_number()) fail(file, where + ": pose entries must be numbers");
    v[i] = j[i].get<double>();
    if (!std::isfinite(v[i])) fail(file, where + ": pose has a non-finite value");
  }
  const double qn = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  if (qn < 1e-9) fail(file, where + ": quaternion has zero norm");
  return makePose(v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
}

json matrixToJson(const Isometry3& T) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c) row.push_back(T.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}

Isometry3 matrixFromJson(const json& j, const fs::path& file, const std::string& where) {
  if (!j.is_array() || j.size() != 4) fail(file, "field '" + where + "' must be a 4x4 matrix");
  Isometry3 T = Isometry3::Identity();
  for (std::size_t r = 0; r < 4; ++r) {
    if (!j[r].is_array() || j[r].size() != 4)
      fail(file, "field '" + where + "' must be a 4x4 matrix");
    for (std::size_t c = 0; c < 4; ++c) {
      if (!j[r][c].is_number()) fail(file, "field '" + where + "' must hold numbers");
      T.matrix()(static_cast<int>(r), static_cast<int>(c)) = j[r][c].get<double>();
    }
  }
  if (!isValidPose(T, 1e-5)) fail(file, "field '" + where + "' is not a rigid transform");
  return T;
}

std::string formatDouble(double x) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", x);
  return buf;
}

std::string dumpJson(const json& j) { return j.dump(1) + "\n"; }

}  // namespace

std::string frameFileName(KeyframeId frame, const std::string& ext) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06llu.", static_cast<unsigned long long>(frame));
  return buf + ext;
}

// ---------------------------------------------------------------- sequence.json

void writeSequenceInfo(const fs::path& dir, const SequenceInfo& info) {
  const auto& k = info.rig.camera;
  json j = {{"format", info.format},
            {"sensor", std::string(toString(info.rig.kind))},
            {"camera",
             {{"width", k.width},
              {"height", k.height},
              {"fx", k.fx},
              {"fy", k.fy},
              {"cx", k.cx},
              {"cy", k.cy},
              {"depth_scale", k.depth_scale},
              {"min_depth_m", k.min_depth_m},
              {"max_depth_m", k.max_depth_m}}},
            {"label_space", info.label_space},
            {"num_frames", info.num_frames},
            {"world", info.world},
            {"seed", info.seed},
            {"noise_profile", info.noise_profile}};
  if (info.rig.kind == SensorKind::kLidarCamera) {
    j["T_camera_lidar"] = matrixToJson(info.rig.T_camera_lidar);
    j["lidar"] = {{"min_range_m", info.rig.lidar_min_range_m},
                  {"max_range_m", info.rig.lidar_max_range_m}};
  }
  writeFileAtomic(dir / "sequence.json", dumpJson(j));
}

SequenceInfo readSequenceInfo(const fs::path& dir) {
  const fs::path file = dir / "sequence.json";
  const json j = parseJsonFile(file);
  SequenceInfo info;
  info.format = field<std::string>(j, "format", file, "");
  if (info.format != kSequenceFormat) {
    fail(file, "field 'format' is '" + info.format + "', expected '" + kSequenceFormat + "'");
  }
  const auto sensor = field<std::string>(j, "sensor", file, "");
  const auto kind = sensorKindFromString(sensor);
  if (!kind) fail(file, "field 'sensor' is '" + sensor + "', expected rgbd or lidar_camera");
  info.rig.kind = *kind;
  if (!j.contains("camera")) fail(file, "missing field 'camera'");
  const json& c = j["camera"];
  auto& k = info.rig.camera;
  k.width = field<int>(c, "width", file, "camera.");
  k.height = field<int>(c, "height", file, "camera.");
  k.fx = finiteNumber(c, "fx", file, "camera.");
  k.fy = finiteNumber(c, "fy", file, "camera.");
  k.cx = finiteNumber(c, "cx", file, "camera.");
  k.cy = finiteNumber(c, "cy", file, "camera.");
  k.depth_scale = finiteNumber(c, "depth_scale", file, "camera.");
  if (c.contains("min_depth_m")) k.min_depth_m = finiteNumber(c, "min_depth_m", file, "camera.");
  if (c.contains("max_depth_m")) k.max_depth_m = finiteNumber(c, "max_depth_m", file, "camera.");
  try {
    k.validate();
  } catch (const std::invalid_argument& e) {
    fail(file, e.what());
  }
  if (info.rig.kind == SensorKind::kLidarCamera) {
    if (!j.contains("T_camera_lidar")) fail(file, "missing field 'T_camera_lidar' (lidar_camera)");
    info.rig.T_camera_lidar = matrixFromJson(j["T_camera_lidar"], file, "T_camera_lidar");
    if (j.contains("lidar")) {
      info.rig.lidar_min_range_m = finiteNumber(j["lidar"], "min_range_m", file, "lidar.");
      info.rig.lidar_max_range_m = finiteNumber(j["lidar"], "max_range_m", file, "lidar.");
    }
  }
  if (j.contains("label_space")) info.label_space = field<std::string>(j, "label_space", file, "");
  if (info.label_space != "psg") {
    fail(file, "field 'label_space' is '" + info.label_space + "'; only 'psg' is supported");
  }
  if (j.contains("num_frames")) info.num_frames = field<std::size_t>(j, "num_frames", file, "");
  if (j.contains("world")) info.world = field<std::string>(j, "world", file, "");
  if (j.contains("seed")) info.seed = field<std::uint64_t>(j, "seed", file, "");
  if (j.contains("noise_profile"))
    info.noise_profile = field<std::string>(j, "noise_profile", file, "");
  return info;
}

// ---------------------------------------------------------------- poses (TUM)

void writePoses(const fs::path& file, const std::vector<StampedPose>& poses) {
  std::string out = "# stamp tx ty tz qx qy qz qw\n";
  for (const auto& p : poses) {
    const Quat q(p.T_world_sensor.linear());
    const Vec3 t = p.T_world_sensor.translation();
    out += formatDouble(p.stamp);
    for (double x : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) {
      out += ' ';
      out += formatDouble(x);
    }
    out += "\n";
  }
  writeFileAtomic(file, out);
}

std::vector<StampedPose> readPoses(const fs::path& file) {
  if (!fs::exists(file)) fail(file, "file not found");
  std::istringstream in(readFile(file));
  std::vector<StampedPose> poses;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos) {
      continue;
    }
    std::istringstream ls(line);
    double v[8];
    for (double& x : v) {
      if (!(ls >> x)) {
        fail(file, "line " + std::to_string(line_no) +
                       ": expected 8 numbers 'stamp tx ty tz qx qy qz qw'");
      }
      if (!std::isfinite(x)) fail(file, "line " + std::to_string(line_no) + ": non-finite value");
    }
    std::string extra;
    if (ls >> extra)
      fail(file, "line " + std::to_string(line_no) + ": unexpected text '" + extra + "'");
    const double qn = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (qn < 1e-9) fail(file, "line " + std::to_string(line_no) + ": quaternion has zero norm");
    StampedPose p;
    p.frame = poses.size();
    p.stamp = v[0];
    p.T_world_sensor = makePose(v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
    poses.push_back(p);
  }
  return poses;
}

// ---------------------------------------------------------------- images, clouds

void writeRgb(const fs::path& dir, KeyframeId frame, const RgbImage& rgb) {
  writeRgbPng(dir / "rgb" / frameFileName(frame, "png"), rgb);
}

void writeDepth(const fs::path& dir, KeyframeId frame, const DepthImage& depth_m,
                double depth_scale) {
  writeDepthPng16(dir / "depth" / frameFileName(frame, "png"), depth_m, depth_scale);
}

RgbImage readRgb(const fs::path& dir, KeyframeId frame) {
  return readRgbImage(dir / "rgb" / frameFileName(frame, "png"));
}

DepthImage readDepth(const fs::path& dir, KeyframeId frame, double depth_scale) {
  return readDepthPng16(dir / "depth" / frameFileName(frame, "png"), depth_scale);
}

void writeCloud(const fs::path& dir, KeyframeId frame, const std::vector<Vec3f>& points_L) {
  std::string bytes(points_L.size() * 3 * sizeof(float), '\0');
  for (std::size_t i = 0; i < points_L.size(); ++i) {
    std::memcpy(bytes.data() + i * 3 * sizeof(float), points_L[i].data(), 3 * sizeof(float));
  }
  writeFileAtomic(dir / "cloud" / frameFileName(frame, "bin"), bytes);
}

std::vector<Vec3f> readCloud(const fs::path& dir, KeyframeId frame) {
  const fs::path file = dir / "cloud" / frameFileName(frame, "bin");
  if (!fs::exists(file)) fail(file, "file not found");
  const std::string bytes = readFile(file);
  constexpr std::size_t kStride = 3 * sizeof(float);
  if (bytes.size() % kStride != 0) {
    fail(file, "truncated point cloud: " + std::to_string(bytes.size()) +
                   " bytes is not a multiple of 12 (float32 x y z)");
  }
  std::vector<Vec3f> points(bytes.size() / kStride);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::memcpy(points[i].data(), bytes.data() + i * kStride, kStride);
    if (!points[i].allFinite()) {
      fail(file, "point " + std::to_string(i) + " is not finite");
    }
  }
  return points;
}

// ---------------------------------------------------------------- psg frames

void writePsgFrame(const fs::path& dir, KeyframeId frame, const PanopticGraph2D& g,
                   const LabelSpace& labels) {
  g.validate(labels, /*check_pixels=*/false);
  json segs = json::array();
  for (const auto& s : g.segments) {
    segs.push_back({{"id", s.id},
                    {"category_id", s.class_id},
                    {"isthing", s.is_thing ? 1 : 0},
                    {"score", s.score}});
  }
  json rels = json::array();
  for (const auto& r : g.relations) rels.push_back({r.subject, r.object, r.predicate, r.score});
  const json j = {{"segments_info", segs}, {"relations", rels}};
  writePanopticPng(dir / "psg" / frameFileName(frame, "png"), g.segment_ids);
  writeFileAtomic(dir / "psg" / frameFileName(frame, "json"), j.dump() + "\n");
}

PanopticGraph2D readPsgFrame(const fs::path& dir, KeyframeId frame, const LabelSpace& labels) {
  const fs::path png = dir / "psg" / frameFileName(frame, "png");
  const fs::path file = dir / "psg" / frameFileName(frame, "json");
  PanopticGraph2D g;
  const json j = parseJsonFile(file);
  if (!j.contains("segments_info") || !j["segments_info"].is_array()) {
    fail(file, "missing array 'segments_info'");
  }
  const json& segs = j["segments_info"];
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const std::string where = "segments_info[" + std::to_string(i) + "].";
    Segment s;
    s.id = field<SegmentId>(segs[i], "id", file, where);
    s.class_id = field<ClassId>(segs[i], "category_id", file, where);
    if (!labels.validClass(s.class_id)) {
      fail(file, "field '" + where + "category_id' = " + std::to_string(s.class_id) +
                     " is not a class of the label space (0.." +
                     std::to_string(labels.numClasses() - 1) + ")");
    }
    s.is_thing = segs[i].contains("isthing") ? field<int>(segs[i], "isthing", file, where) != 0
                                             : labels.isThing(s.class_id);
    s.score = segs[i].contains("score")
                  ? static_cast<float>(finiteNumber(segs[i], "score", file, where))
                  : 1.0f;
    g.segments.push_back(s);
  }
  if (j.contains("relations")) {
    const json& rels = j["relations"];
    if (!rels.is_array()) fail(file, "field 'relations' must be an array");
    for (std::size_t i = 0; i < rels.size(); ++i) {
      const json& r = rels[i];
      const std::string where = "relations[" + std::to_string(i) + "]";
      if (!r.is_array() || r.size() < 3 || r.size() > 4) {
        fail(file, where + ": expected [subject_idx, object_idx, predicate_idx, score?]");
      }
      for (const auto& x : r) {
        if (!x.is_number()) fail(file, where + ": entries must be numbers");
      }
      const auto sub = r[0].get<long long>();
      const auto obj = r[1].get<long long>();
      if (sub < 0 || obj < 0 || static_cast<std::size_t>(sub) >= g.segments.size() ||
          static_cast<std::size_t>(obj) >= g.segments.size()) {
        fail(file, where + ": segment index out of range (" + std::to_string(g.segments.size()) +
                       " segments)");
      }
      Relation2D rel;
      rel.subject = static_cast<std::size_t>(sub);
      rel.object = static_cast<std::size_t>(obj);
      rel.predicate = r[2].get<PredicateId>();
      rel.score = r.size() == 4 ? r[3].get<float>() : 1.0f;
      g.relations.push_back(rel);
    }
  }
  g.segment_ids = readPanopticPng(png);
  // Every listed segment must be in the image, and every image id must be listed.
  std::unordered_set<SegmentId> present;
  SegmentId last = kVoidSegment;
  for (const SegmentId id : g.segment_ids.pixels()) {
    if (id != last) {
      present.insert(id);
      last = id;
    }
  }
  for (std::size_t i = 0; i < g.segments.size(); ++i) {
    if (!present.count(g.segments[i].id)) {
      fail(file, "segments_info[" + std::to_string(i) + "].id " + std::to_string(g.segments[i].id) +
                     " does not occur in " + png.filename().string());
    }
  }
  // The pixel scan above already has every id in the image, so validate() need not scan again.
  std::unordered_set<SegmentId> listed;
  for (const auto& s : g.segments) listed.insert(s.id);
  for (const SegmentId id : present) {
    if (id != kVoidSegment && !listed.count(id)) {
      fail(file, "panoptic image: pixel id " + std::to_string(id) +
                     " is not listed in segments_info (" + png.filename().string() + ")");
    }
  }
  try {
    g.validate(labels, /*check_pixels=*/false);
  } catch (const std::invalid_argument& e) {
    fail(file, e.what());
  }
  return g;
}

// ---------------------------------------------------------------- pose updates

void writePoseUpdates(const fs::path& file, const std::vector<PoseUpdateBatch>& batches) {
  std::string out;
  for (const auto& b : batches) {
    json poses = json::array();
    for (const auto& p : b.poses)
      poses.push_back({{"frame", p.frame}, {"pose", poseToJson7(p.T_world_sensor)}});
    out += json{{"after_frame", b.after_frame}, {"poses", poses}}.dump() + "\n";
  }
  writeFileAtomic(file, out);
}

std::vector<PoseUpdateBatch> readPoseUpdates(const fs::path& file) {
  if (!fs::exists(file)) return {};
  std::istringstream in(readFile(file));
  std::vector<PoseUpdateBatch> batches;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = "line " + std::to_string(line_no);
    json j;
    try {
      j = json::parse(line);
    } catch (const json::parse_error&) {
      fail(file, where + ": malformed JSON");
    }
    PoseUpdateBatch b;
    b.after_frame = field<KeyframeId>(j, "after_frame", file, where + ": ");
    if (!j.contains("poses") || !j["poses"].is_array())
      fail(file, where + ": missing array 'poses'");
    for (std::size_t i = 0; i < j["poses"].size(); ++i) {
      const json& p = j["poses"][i];
      const std::string pw = where + ": poses[" + std::to_string(i) + "]";
      StampedPose sp;
      sp.frame = field<KeyframeId>(p, "frame", file, pw + ".");
      if (!p.contains("pose")) fail(file, pw + ": missing field 'pose'");
      sp.T_world_sensor = poseFromJson7(p["pose"], file, pw);
      b.poses.push_back(sp);
    }
    batches.push_back(std::move(b));
  }
  return batches;
}

// ---------------------------------------------------------------- ground truth

void writeGroundTruth(const fs::path& gt_dir, const GroundTruth& gt) {
  json objects = json::array();
  for (const auto& o : gt.objects) {
    objects.push_back({{"instance", o.instance},
                       {"class", o.class_name},
                       {"class_id", o.class_id},
                       {"centroid", toJson(o.centroid)},
                       {"aabb", {{"min", toJson(o.aabb.min)}, {"max", toJson(o.aabb.max)}}},
                       {"region", o.region ? json(*o.region) : json(nullptr)},
                       {"is_large", o.is_large}});
  }
  json relations = json::array();
  for (const auto& r : gt.relations) {
    relations.push_back({{"subject", r.subject},
                         {"predicate", r.predicate_name},
                         {"predicate_id", r.predicate},
                         {"object", r.object}});
  }
  json regions = json::array();
  for (const auto& r : gt.regions) {
    json poly = json::array();
    for (const auto& p : r.polygon) poly.push_back({p.x(), p.y()});
    regions.push_back({{"id", r.id}, {"kind", r.kind}, {"name", r.name}, {"polygon", poly}});
  }
  json doors = json::array();
  for (const auto& d : gt.doors) {
    doors.push_back({{"instance", d.instance},
                     {"region_a", d.region_a},
                     {"region_b", d.region_b},
                     {"position", toJson(d.position)}});
  }
  writeFileAtomic(gt_dir / "objects.json", dumpJson({{"objects", objects}}));
  writeFileAtomic(gt_dir / "relations.json", dumpJson({{"relations", relations}}));
  writeFileAtomic(gt_dir / "regions.json", dumpJson({{"regions", regions}, {"doors", doors}}));
  writePoses(gt_dir / "poses.txt", gt.poses);
}

GroundTruth readGroundTruth(const fs::path& gt_dir, const LabelSpace& labels) {
  GroundTruth gt;
  std::set<std::uint64_t> instances;
  {
    const fs::path file = gt_dir / "objects.json";
    const json j = parseJsonFile(file);
    if (!j.contains("objects") || !j["objects"].is_array()) fail(file, "missing array 'objects'");
    for (std::size_t i = 0; i < j["objects"].size(); ++i) {
      const json& o = j["objects"][i];
      const std::string where = "objects[" + std::to_string(i) + "].";
      GtObject g;
      g.instance = field<std::uint64_t>(o, "instance", file, where);
      if (!instances.insert(g.instance).second) {
        fail(file,
             "field '" + where + "instance': duplicate instance " + std::to_string(g.instance));
      }
      g.class_name = field<std::string>(o, "class", file, where);
      const auto cid = labels.classId(g.class_name);
      if (!cid) fail(file, "field '" + where + "class': unknown class '" + g.class_name + "'");
      g.class_id = *cid;
      if (o.contains("class_id") && field<ClassId>(o, "class_id", file, where) != g.class_id) {
        fail(file, "field '" + where + "class_id' does not match class '" + g.class_name + "'");
      }
      if (!o.contains("centroid")) fail(file, "missing field '" + where + "centroid'");
      g.centroid = vec3(o["centroid"], file, where + "centroid");
      if (!o.contains("aabb")) fail(file, "missing field '" + where + "aabb'");
      g.aabb.min = vec3(o["aabb"].value("min", json()), file, where + "aabb.min");
      g.aabb.max = vec3(o["aabb"].value("max", json()), file, where + "aabb.max");
      if ((g.aabb.max.array() < g.aabb.min.array()).any()) {
        fail(file, "field '" + where + "aabb': max < min");
      }
      if (o.contains("region") && !o["region"].is_null()) {
        g.region = field<std::uint64_t>(o, "region", file, where);
      }
      if (o.contains("is_large")) g.is_large = field<bool>(o, "is_large", file, where);
      gt.objects.push_back(std::move(g));
    }
  }
  {
    const fs::path file = gt_dir / "relations.json";
    const json j = parseJsonFile(file);
    if (!j.contains("relations") || !j["relations"].is_array())
      fail(file, "missing array 'relations'");
    for (std::size_t i = 0; i < j["relations"].size(); ++i) {
      const json& r = j["relations"][i];
      const std::string where = "relations[" + std::to_string(i) + "].";
      GtRelation g;
      g.subject = field<std::uint64_t>(r, "subject", file, where);
      g.object = field<std::uint64_t>(r, "object", file, where);
      g.predicate_name = field<std::string>(r, "predicate", file, where);
      const auto pid = labels.predicateId(g.predicate_name);
      if (!pid)
        fail(file, "field '" + where + "predicate': unknown predicate '" + g.predicate_name + "'");
      g.predicate = *pid;
      if (!instances.count(g.subject)) {
        fail(file,
             "field '" + where + "subject': no object with instance " + std::to_string(g.subject));
      }
      if (!instances.count(g.object)) {
        fail(file,
             "field '" + where + "object': no object with instance " + std::to_string(g.object));
      }
      gt.relations.push_back(std::move(g));
    }
  }
  {
    const fs::path file = gt_dir / "regions.json";
    const json j = parseJsonFile(file);
    if (!j.contains("regions") || !j["regions"].is_array()) fail(file, "missing array 'regions'");
    std::set<std::uint64_t> region_ids;
    for (std::size_t i = 0; i < j["regions"].size(); ++i) {
      const json& r = j["regions"][i];
      const std::string where = "regions[" + std::to_string(i) + "].";
      GtRegion g;
      g.id = field<std::uint64_t>(r, "id", file, where);
      region_ids.insert(g.id);
      g.kind = field<std::string>(r, "kind", file, where);
      if (g.kind != "room" && g.kind != "area") {
        fail(file, "field '" + where + "kind' must be 'room' or 'area'");
      }
      g.name = field<std::string>(r, "name", file, where);
      if (!r.contains("polygon") || !r["polygon"].is_array() || r["polygon"].size() < 3) {
        fail(file, "field '" + where + "polygon' must hold at least 3 points");
      }
      for (const auto& p : r["polygon"]) {
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
          fail(file, "field '" + where + "polygon' points must be [x, y]");
        }
        g.polygon.emplace_back(p[0].get<double>(), p[1].get<double>());
      }
      gt.regions.push_back(std::move(g));
    }
    if (j.contains("doors")) {
      for (std::size_t i = 0; i < j["doors"].size(); ++i) {
        const json& d = j["doors"][i];
        const std::string where = "doors[" + std::to_string(i) + "].";
        GtDoor g;
        g.instance = field<std::uint64_t>(d, "instance", file, where);
        g.region_a = field<std::uint64_t>(d, "region_a", file, where);
        g.region_b = field<std::uint64_t>(d, "region_b", file, where);
        if (!region_ids.count(g.region_a) || !region_ids.count(g.region_b)) {
          fail(file, "field '" + where + "region_a/region_b' names an unknown region");
        }
        if (!d.contains("position")) fail(file, "missing field '" + where + "position'");
        g.position = vec3(d["position"], file, where + "position");
        gt.doors.push_back(g);
      }
    }
  }
  const fs::path poses = gt_dir / "poses.txt";
  if (fs::exists(poses)) gt.poses = readPoses(poses);
  return gt;
}

// ---------------------------------------------------------------- reader

SequenceReader::SequenceReader(fs::path dir, const LabelSpace& labels)
    : dir_(std::move(dir)), labels_(labels) {
  if (!fs::is_directory(dir_)) throw std::runtime_error(dir_.string() + ": not a directory");
  info_ = readSequenceInfo(dir_);
  poses_ = readPoses(dir_ / "poses.txt");
  for (const auto& p : poses_) {
    if (!isValidPose(p.T_world_sensor)) {
      fail(dir_ / "poses.txt", "frame " + std::to_string(p.frame) + ": invalid pose");
    }
  }
  if (info_.num_frames != 0 && info_.num_frames != poses_.size()) {
    fail(dir_ / "sequence.json", "field 'num_frames' = " + std::to_string(info_.num_frames) +
                                     " but poses.txt has " + std::to_string(poses_.size()) +
                                     " poses");
  }
  updates_ = readPoseUpdates(dir_ / "pose_updates.jsonl");
  for (std::size_t b = 0; b < updates_.size(); ++b) {
    for (const auto& p : updates_[b].poses) {
      if (p.frame >= poses_.size() || p.frame > updates_[b].after_frame) {
        fail(dir_ / "pose_updates.jsonl", "line " + std::to_string(b + 1) +
                                              ": pose update for frame " + std::to_string(p.frame) +
                                              " which is not a keyframe processed by then");
      }
    }
  }
}

Keyframe SequenceReader::keyframe(std::size_t i) const {
  if (i >= poses_.size()) {
    throw std::out_of_range(dir_.string() + ": keyframe " + std::to_string(i) + " out of range");
  }
  Keyframe kf;
  kf.id = poses_[i].frame;
  kf.stamp = poses_[i].stamp;
  kf.T_world_sensor = poses_[i].T_world_sensor;
  const auto& k = info_.rig.camera;
  const fs::path rgb = dir_ / "rgb" / frameFileName(kf.id, "png");
  if (fs::exists(rgb)) {
    kf.rgb = readRgbImage(rgb);
    if (!kf.rgb.sameSize(k.width, k.height)) {
      fail(rgb, "image is " + std::to_string(kf.rgb.width()) + "x" +
                    std::to_string(kf.rgb.height()) + ", sequence.json says " +
                    std::to_string(k.width) + "x" + std::to_string(k.height));
    }
  }
  if (info_.rig.kind == SensorKind::kRgbd) {
    const fs::path depth = dir_ / "depth" / frameFileName(kf.id, "png");
    kf.depth = readDepthPng16(depth, k.depth_scale);
    if (!kf.depth.sameSize(k.width, k.height)) {
      fail(depth, "image is " + std::to_string(kf.depth.width()) + "x" +
                      std::to_string(kf.depth.height()) + ", sequence.json says " +
                      std::to_string(k.width) + "x" + std::to_string(k.height));
    }
  } else {
    kf.points_L = readCloud(dir_, kf.id);
  }
  return kf;
}

bool SequenceReader::hasPsg() const { return fs::is_directory(dir_ / "psg"); }

PanopticGraph2D SequenceReader::psg(std::size_t i) const {
  if (i >= poses_.size()) {
    throw std::out_of_range(dir_.string() + ": keyframe " + std::to_string(i) + " out of range");
  }
  PanopticGraph2D g = readPsgFrame(dir_, poses_[i].frame, labels_);
  const auto& k = info_.rig.camera;
  if (!g.segment_ids.sameSize(k.width, k.height)) {
    fail(dir_ / "psg" / frameFileName(poses_[i].frame, "png"),
         "panoptic image is " + std::to_string(g.segment_ids.width()) + "x" +
             std::to_string(g.segment_ids.height()) + ", camera is " + std::to_string(k.width) +
             "x" + std::to_string(k.height));
  }
  return g;
}

std::optional<GroundTruth> SequenceReader::groundTruth() const {
  if (!fs::is_directory(dir_ / "gt")) return std::nullopt;
  return readGroundTruth(dir_ / "gt", labels_);
}

}  // namespace g2n::io
