#include "g2n/pipeline/pipeline_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>

namespace g2n {

std::optional<RelationSource> relationSourceFromString(std::string_view s) {
  if (s == "2d") return RelationSource::k2d;
  if (s == "3d") return RelationSource::k3d;
  if (s == "fused") return RelationSource::kFused;
  return std::nullopt;
}

namespace {

// One description of the fields, walked by a reader and by a writer.
template <typename V>
void visitConfig(V& v, PipelineConfig& c) {
  v.section("projector", [&] {
    v.field("pixel_stride", c.projector.pixel_stride);
    v.field("lidar_point_stride", c.projector.lidar_point_stride);
    v.field("min_score", c.projector.min_score);
  });
  v.section("map", [&] {
    v.field("voxel_size_m", c.map.voxel_size_m);
    v.field("p_correct", c.map.p_correct);
    v.field("scale_by_score", c.map.scale_by_score);
    v.field("point_quantum_m", c.map.point_quantum_m);
    v.field("record_instance_evidence", c.map.record_instance_evidence);
  });
  v.section("objects", [&] {
    v.field("tolerance_voxels", c.objects.tolerance_voxels);
    v.field("min_voxels", c.objects.min_voxels);
    v.field("things_are_objects", c.objects.things_are_objects);
    v.field("stuff_object_classes", c.objects.stuff_object_classes);
    v.field("excluded_classes", c.objects.excluded_classes);
    v.field("min_probability", c.objects.min_probability);
    v.field("split_instances", c.objects.split_instances);
    v.field("min_split_keyframes", c.objects.min_split_keyframes);
    v.field("split_fraction", c.objects.split_fraction);
    v.field("split_segments", c.objects.split_segments);
    v.field("segment_samples", c.objects.segment_samples);
    v.field("segment_min_samples", c.objects.segment_min_samples);
    v.field("segment_gap_voxels", c.objects.segment_gap_voxels);
    v.field("segment_min_support", c.objects.segment_min_support);
    v.field("segment_majority", c.objects.segment_majority);
  });
  v.section("graph", [&] {
    auto& g = c.graph;
    v.field("relations", g.relations);
    v.field("no_fusion", g.no_fusion);
    v.field("max_samples_per_segment", g.max_samples_per_segment);
    v.field("min_overlap_points", g.min_overlap_points);
    v.field("min_overlap_fraction", g.min_overlap_fraction);
    v.field("label_check", g.label_check);
    v.field("label_check_min_confidence", g.label_check_min_confidence);
    v.field("label_check_min_observations", g.label_check_min_observations);
    v.field("min_support", g.min_support);
    v.field("min_confidence", g.min_confidence);
    v.field("tie_margin", g.tie_margin);
    v.field("geometry_only_predicates", g.geometry_only_predicates);
    v.field("front_min_concentration", g.front_min_concentration);
    v.field("min_observations", g.min_observations);
    v.field("min_views", g.min_views);
    v.field("centroid_from_aabb", g.centroid_from_aabb);
    v.field("box_trim_fraction", g.box_trim_fraction);
    v.field("large_min_extent_m", g.large_min_extent_m);
    v.field("amodal_centroids", g.amodal_centroids);
    v.field("small_object_evidence", g.small_object_evidence);
    v.field("small_evidence_min_support", g.small_evidence_min_support);
    v.section("amodal", [&] {
      auto& a = g.amodal;
      v.field("min_view_concentration", a.min_view_concentration);
      v.field("min_axis_alignment", a.min_axis_alignment);
      v.field("max_oversize_ratio", a.max_oversize_ratio);
      v.field("min_points", a.min_points);
      v.field("yaw_step_deg", a.yaw_step_deg);
      v.field("extent_trim_fraction", a.extent_trim_fraction);
    });
    v.section("geometry", [&] {
      auto& q = g.geometry;
      v.field("contact_tolerance_m", q.contact_tolerance_m);
      v.field("min_support_overlap", q.min_support_overlap);
      v.field("in_min_containment", q.in_min_containment);
      v.field("in_min_container_ratio", q.in_min_container_ratio);
      v.field("in_stuff_containers", q.in_stuff_containers);
      v.field("over_max_gap_m", q.over_max_gap_m);
      v.field("beside_max_gap_m", q.beside_max_gap_m);
      v.field("beside_max_extent_ratio", q.beside_max_extent_ratio);
      v.field("front_max_gap_m", q.front_max_gap_m);
      v.field("front_lateral_margin_m", q.front_lateral_margin_m);
    });
    v.section("regions", [&] {
      auto& r = g.regions;
      v.field("cell_size_m", r.cell_size_m);
      v.field("door_max_width_m", r.door_max_width_m);
      v.field("min_region_area_m2", r.min_region_area_m2);
      v.field("max_object_distance_m", r.max_object_distance_m);
      v.field("indoor_floor_classes", r.indoor_floor_classes);
      v.field("outdoor_ground_classes", r.outdoor_ground_classes);
      v.field("road_classes", r.road_classes);
      v.field("separator_classes", r.separator_classes);
      v.field("door_classes", r.door_classes);
    });
  });
  v.field("region_interval", c.region_interval);
}

class YamlReader {
 public:
  YamlReader(const YAML::Node& root, std::string source) : source_(std::move(source)) {
    stack_.push_back({root, "", {}});
  }

  template <typename F>
  void section(const std::string& name, F&& body) {
    Frame& top = stack_.back();
    top.known.insert(name);
    const YAML::Node n = top.node.IsMap() ? top.node[name] : YAML::Node();
    if (!n || n.IsNull()) return;
    const std::string path = join(top.path, name);
    if (!n.IsMap()) fail(n, path, "expected a mapping");
    stack_.push_back({n, path, {}});
    body();
    checkUnknown();
    stack_.pop_back();
  }

  template <typename T>
  void field(const std::string& name, T& out) {
    Frame& top = stack_.back();
    top.known.insert(name);
    const YAML::Node n = top.node.IsMap() ? top.node[name] : YAML::Node();
    if (!n) return;
    convert(n, join(top.path, name), out);
  }

  void checkUnknown() const {
    const Frame& top = stack_.back();
    if (!top.node.IsMap()) return;
    for (const auto& kv : top.node) {
      const std::string key = kv.first.as<std::string>();
      if (!top.known.count(key)) {
        std::string known;
        for (const auto& k : top.known) known += (known.empty() ? "" : ", ") + k;
        fail(kv.first, join(top.path, key), "unknown key (known: " + known + ")");
      }
    }
  }

  [[noreturn]] void fail(const YAML::Node& n, const std::string& path,
                         const std::string& what) const {
    std::ostringstream msg;
    msg << source_;
    if (n.Mark().line >= 0) msg << ":" << n.Mark().line + 1;
    msg << ": " << path << ": " << what;
    throw std::invalid_argument(msg.str());
  }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    std::set<std::string> known;
  };
  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }
  template <typename T>
  T scalar(const YAML::Node& n, const std::string& path, const char* what) const {
    if (!n.IsScalar()) fail(n, path, std::string("expected ") + what);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(n, path, std::string("expected ") + what + ", got '" + n.Scalar() + "'");
    }
  }
  void convert(const YAML::Node& n, const std::string& p, double& out) const {
    out = scalar<double>(n, p, p == "map.voxel_size_m" ? "a number or auto" : "a number");
  }
  void convert(const YAML::Node& n, const std::string& p, float& out) const {
    out = scalar<float>(n, p, "a number");
  }
  void convert(const YAML::Node& n, const std::string& p, bool& out) const {
    out = scalar<bool>(n, p, "true or false");
  }
  void convert(const YAML::Node& n, const std::string& p, int& out) const {
    out = scalar<int>(n, p, "an integer");
  }
  void convert(const YAML::Node& n, const std::string& p, std::uint32_t& out) const {
    const long long v = scalar<long long>(n, p, "a non-negative integer");
    if (v < 0 || v > 0xFFFFFFFFLL) fail(n, p, "expected a non-negative integer");
    out = static_cast<std::uint32_t>(v);
  }
  void convert(const YAML::Node& n, const std::string& p, std::size_t& out) const {
    const long long v = scalar<long long>(n, p, "a non-negative integer");
    if (v < 0) fail(n, p, "expected a non-negative integer");
    out = static_cast<std::size_t>(v);
  }
  void convert(const YAML::Node& n, const std::string& p, std::vector<std::string>& out) const {
    if (!n.IsSequence()) fail(n, p, "expected a list of names");
    out.clear();
    for (const auto& e : n) out.push_back(scalar<std::string>(e, p, "a name"));
  }
  void convert(const YAML::Node& n, const std::string& p, RelationSource& out) const {
    const auto s = scalar<std::string>(n, p, "2d, 3d or fused");
    const auto r = relationSourceFromString(s);
    if (!r) fail(n, p, "expected 2d, 3d or fused, got '" + s + "'");
    out = *r;
  }

  std::string source_;
  std::vector<Frame> stack_;
};

class YamlWriter {
 public:
  YamlWriter() { out_ << YAML::BeginMap; }
  template <typename F>
  void section(const std::string& name, F&& body) {
    out_ << YAML::Key << name << YAML::Value << YAML::BeginMap;
    body();
    out_ << YAML::EndMap;
  }
  template <typename T>
  void field(const std::string& name, const T& value) {
    out_ << YAML::Key << name << YAML::Value;
    emit(value);
  }
  std::string str() {
    out_ << YAML::EndMap;
    return std::string(out_.c_str()) + "\n";
  }

 private:
  void emit(double v) { out_ << v; }
  void emit(float v) { out_ << static_cast<double>(v); }
  void emit(bool v) { out_ << v; }
  void emit(int v) { out_ << v; }
  void emit(std::uint32_t v) { out_ << v; }
  void emit(std::size_t v) { out_ << v; }
  void emit(const std::vector<std::string>& v) {
    out_ << YAML::Flow << YAML::BeginSeq;
    for (const auto& s : v) out_ << s;
    out_ << YAML::EndSeq;
  }
  void emit(RelationSource s) { out_ << std::string(toString(s)); }
  YAML::Emitter out_;
};

}  // namespace

PipelineConfig parsePipelineConfigYaml(const std::string& yaml_text, const std::string& source,
                                       const PipelineConfig& base, bool* voxel_size_auto) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ":" + std::to_string(e.mark.line + 1) +
                                ": not valid YAML (" + e.msg + ")");
  }
  PipelineConfig c = base;
  if (voxel_size_auto) *voxel_size_auto = true;
  if (!root || root.IsNull()) return c;
  if (!root.IsMap()) throw std::invalid_argument(source + ": expected a mapping at the top level");
  // "auto" is taken out before the typed walk, which then keeps base's value.
  if (YAML::Node map = root["map"]; map && map.IsMap()) {
    const YAML::Node v = map["voxel_size_m"];
    if (v && v.IsScalar() && v.Scalar() == "auto") {
      map.remove("voxel_size_m");
    } else if (v && voxel_size_auto) {
      *voxel_size_auto = false;
    }
  }
  YamlReader reader(root, source);
  visitConfig(reader, c);
  reader.checkUnknown();
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return c;
}

std::optional<double> lidarAngularSpacingRad(const std::vector<Vec3f>& points_L) {
  // 3-degree cells hold ~9 returns of a 20k-point 360 x 59 deg sweep, so a covered cell is almost
  // never empty by chance; one cell's solid angle is d_azimuth * (sin el1 - sin el0).
  constexpr double kPi = 3.141592653589793;
  constexpr double kCell = 3.0 * kPi / 180.0;
  const int n_az = static_cast<int>(std::ceil(2.0 * kPi / kCell));
  const int n_el = static_cast<int>(std::ceil(kPi / kCell));
  std::vector<char> covered(static_cast<std::size_t>(n_az) * static_cast<std::size_t>(n_el), 0);
  std::size_t usable = 0;
  for (const Vec3f& p : points_L) {
    const double r = p.cast<double>().norm();
    if (!std::isfinite(r) || r < 1e-6) continue;
    const double az = std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x())) + kPi;
    const double el = std::asin(std::clamp(static_cast<double>(p.z()) / r, -1.0, 1.0)) + kPi / 2;
    const int a = std::min(n_az - 1, static_cast<int>(az / kCell));
    const int e = std::min(n_el - 1, static_cast<int>(el / kCell));
    covered[static_cast<std::size_t>(e) * static_cast<std::size_t>(n_az) +
            static_cast<std::size_t>(a)] = 1;
    ++usable;
  }
  if (usable < 100) return std::nullopt;
  double solid_angle = 0.0;
  for (int e = 0; e < n_el; ++e) {
    const double el0 = e * kCell - kPi / 2, el1 = std::min(kPi / 2, (e + 1) * kCell - kPi / 2);
    const double cell_sr = (2.0 * kPi / n_az) * (std::sin(el1) - std::sin(el0));
    for (int a = 0; a < n_az; ++a) {
      if (covered[static_cast<std::size_t>(e) * static_cast<std::size_t>(n_az) +
                  static_cast<std::size_t>(a)]) {
        solid_angle += cell_sr;
      }
    }
  }
  return std::sqrt(solid_angle / static_cast<double>(usable));
}

double sensorDefaultVoxelSize(SensorKind kind, const std::vector<Vec3f>& first_sweep_L) {
  if (kind == SensorKind::kRgbd) return kRgbdVoxelSizeM;
  const auto spacing = lidarAngularSpacingRad(first_sweep_L);
  if (!spacing) {
    throw std::invalid_argument(
        "map.voxel_size_m: auto needs a LiDAR sweep of at least 100 points to measure the point "
        "spacing on (the first keyframe has " +
        std::to_string(first_sweep_L.size()) + "); set map.voxel_size_m explicitly");
  }
  return std::clamp(*spacing * kLidarVoxelReferenceRangeM, kRgbdVoxelSizeM, kLidarMaxVoxelSizeM);
}

std::string pipelineConfigToYaml(const PipelineConfig& config) {
  YamlWriter w;
  PipelineConfig copy = config;
  visitConfig(w, copy);
  return w.str();
}

}  // namespace g2n
