#include "g2n/eval/object_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "g2n/core/pinhole_camera.hpp"
#include "g2n/eval/assignment.hpp"

namespace g2n::eval {

std::string_view toString(ObjectSelection s) {
  return s == ObjectSelection::kLarge ? "large" : "all";
}

std::optional<ObjectSelection> objectSelectionFromString(std::string_view s) {
  if (s == "large") return ObjectSelection::kLarge;
  if (s == "all") return ObjectSelection::kAll;
  return std::nullopt;
}

bool isEvaluatedGtObject(const io::GtObject& o, ObjectSelection s, const LabelSpace& labels) {
  if (o.is_large) return true;
  return s == ObjectSelection::kAll && labels.isThing(o.class_id);
}

bool isEvaluatedEstimate(const ObjectNode& o, ObjectSelection s, const LabelSpace& labels) {
  if (o.is_large || labels.isLarge(o.class_id)) return true;
  return s == ObjectSelection::kAll && labels.isThing(o.class_id);
}

void VisibilityConfig::validate() const {
  if (min_views < 1) {
    throw std::invalid_argument("VisibilityConfig.min_views: must be >= 1, got " +
                                std::to_string(min_views));
  }
  if (max_range_m && !(std::isfinite(*max_range_m) && *max_range_m > 0.0)) {
    throw std::invalid_argument("VisibilityConfig.max_range_m: must be finite and > 0");
  }
}

std::set<std::uint64_t> objectsInView(const io::GroundTruth& gt, const SensorRig& rig,
                                      const VisibilityConfig& config) {
  config.validate();
  const PinholeCamera camera(rig.camera);
  const bool lidar = rig.kind == SensorKind::kLidarCamera;
  const double max_range =
      config.max_range_m.value_or(lidar ? rig.lidar_max_range_m : rig.camera.max_depth_m);
  const Isometry3 T_sensor_camera = lidar ? rig.T_camera_lidar.inverse() : Isometry3::Identity();

  std::vector<Isometry3> T_camera_world;
  T_camera_world.reserve(gt.poses.size());
  for (const auto& pose : gt.poses) {
    T_camera_world.push_back((pose.T_world_sensor * T_sensor_camera).inverse());
  }
  std::set<std::uint64_t> visible;
  for (const auto& o : gt.objects) {
    int views = 0;
    for (const auto& T : T_camera_world) {
      const Vec3 p_C = T * o.centroid;
      if (p_C.z() <= 0.0 || p_C.norm() > max_range) continue;
      if (!camera.projectToPixel(p_C)) continue;
      if (++views >= config.min_views) break;
    }
    if (views >= config.min_views) visible.insert(o.instance);
  }
  return visible;
}

std::optional<ObjectId> ObjectMetrics::estimateOf(std::uint64_t gt_instance) const {
  const auto it =
      std::lower_bound(matches.begin(), matches.end(), gt_instance,
                       [](const ObjectMatch& m, std::uint64_t id) { return m.gt_instance < id; });
  if (it == matches.end() || it->gt_instance != gt_instance) return std::nullopt;
  return it->estimate;
}

std::optional<std::uint64_t> ObjectMetrics::gtOf(ObjectId estimate) const {
  for (const auto& m : matches) {
    if (m.estimate == estimate) return m.gt_instance;
  }
  return std::nullopt;
}

void ObjectMatchConfig::validate() const {
  if (!(std::isfinite(gate_m) && gate_m > 0.0)) {
    throw std::invalid_argument("ObjectMatchConfig.gate_m: must be finite and > 0, got " +
                                std::to_string(gate_m));
  }
}

namespace {
double ratio(std::size_t num, std::size_t den) {
  return den == 0 ? 0.0 : static_cast<double>(num) / static_cast<double>(den);
}
}  // namespace

ObjectMetrics evaluateObjects(const io::GroundTruth& gt, const SceneGraph& graph,
                              const ObjectMatchConfig& config,
                              const std::optional<std::set<std::uint64_t>>& in_view,
                              const LabelSpace& labels) {
  config.validate();
  const ClassCompatibility compat = config.similar_classes
                                        ? ClassCompatibility::withSimilarClasses(labels)
                                        : ClassCompatibility::strict();
  std::vector<const io::GtObject*> gts;
  for (const auto& o : gt.objects) {
    if (isEvaluatedGtObject(o, config.selection, labels)) gts.push_back(&o);
  }
  std::vector<const ObjectNode*> ests;
  for (const auto& [id, o] : graph.objects()) {
    if (isEvaluatedEstimate(o, config.selection, labels)) ests.push_back(&o);
  }
  auto inView = [&](std::uint64_t instance) { return !in_view || in_view->count(instance) > 0; };

  CostMatrix cost(gts.size(), std::vector<std::optional<double>>(ests.size()));
  for (std::size_t r = 0; r < gts.size(); ++r) {
    for (std::size_t c = 0; c < ests.size(); ++c) {
      if (!compat.compatible(gts[r]->class_id, ests[c]->class_id)) continue;
      const double d = (gts[r]->centroid - ests[c]->centroid).norm();
      if (std::isfinite(d) && d <= config.gate_m) cost[r][c] = d;
    }
  }
  const auto assignment = assignMinCost(cost);

  ObjectMetrics m;
  m.gate_m = config.gate_m;
  m.estimated = ests.size();
  std::vector<double> errors;
  std::map<std::string, std::vector<double>> class_errors;
  std::size_t same_class = 0;
  for (std::size_t r = 0; r < gts.size(); ++r) {
    const auto& g = *gts[r];
    const bool visible = inView(g.instance);
    auto& cls = m.per_class[g.class_name];
    if (visible) {
      ++m.gt_objects;
      ++cls.gt;
    } else {
      ++m.gt_out_of_view;
    }
    if (!assignment[r]) continue;
    const auto& e = *ests[*assignment[r]];
    ObjectMatch match{g.instance, e.id, (g.centroid - e.centroid).norm(), g.class_id == e.class_id};
    m.matches.push_back(match);
    ++m.matched;
    if (visible) {
      ++m.matched_in_view;
      ++cls.gt_matched;
    }
    if (match.same_class) ++same_class;
    errors.push_back(match.error_m);
    class_errors[g.class_name].push_back(match.error_m);
  }
  std::set<ObjectId> matched_estimates;
  for (const auto& match : m.matches) matched_estimates.insert(match.estimate);
  for (const auto* e : ests) {
    const std::string name =
        labels.validClass(e->class_id) ? labels.className(e->class_id) : e->class_name;
    auto& cls = m.per_class[name];
    ++cls.estimated;
    if (matched_estimates.count(e->id)) ++cls.estimated_matched;
  }
  for (auto& [name, errs] : class_errors) m.per_class[name].error = ErrorStats::of(errs);
  std::sort(m.matches.begin(), m.matches.end(), [](const ObjectMatch& a, const ObjectMatch& b) {
    return a.gt_instance < b.gt_instance;
  });
  m.precision = ratio(m.matched, m.estimated);
  m.recall = ratio(m.matched_in_view, m.gt_objects);
  m.class_accuracy = ratio(same_class, m.matched);
  m.centroid_error = ErrorStats::of(std::move(errors));
  return m;
}

}  // namespace g2n::eval
