#include "g2n/eval/evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace g2n::eval {

std::string_view toString(Environment e) {
  return e == Environment::kIndoor ? "indoor" : "outdoor";
}

Environment environmentOf(const io::GroundTruth& gt) {
  if (gt.regions.empty()) return Environment::kIndoor;
  for (const auto& r : gt.regions) {
    if (r.kind != "area") return Environment::kIndoor;
  }
  return Environment::kOutdoor;
}

void EvalConfig::validate() const {
  auto positive = [](double v, const char* field) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw std::invalid_argument(std::string("EvalConfig.") + field +
                                  ": must be finite and > 0, got " + std::to_string(v));
    }
  };
  if (gate_m) positive(*gate_m, "gate_m");
  positive(gate_indoor_m, "gate_indoor_m");
  positive(gate_outdoor_m, "gate_outdoor_m");
  positive(door_gate_m, "door_gate_m");
  if (appear_min_pixels < 1) {
    throw std::invalid_argument("EvalConfig.appear_min_pixels: must be >= 1, got " +
                                std::to_string(appear_min_pixels));
  }
  visibility.validate();
}

namespace {

void checkGroundTruthIds(const io::GroundTruth& gt) {
  std::set<std::uint64_t> ids;
  for (const auto& o : gt.objects) ids.insert(o.instance);
  for (std::size_t i = 0; i < gt.relations.size(); ++i) {
    const auto& r = gt.relations[i];
    for (const auto& [field, id] :
         {std::pair{"subject", r.subject}, std::pair{"object", r.object}}) {
      if (!ids.count(id)) {
        throw std::runtime_error("gt/relations.json: relations[" + std::to_string(i) + "]." +
                                 field + ": instance " + std::to_string(id) +
                                 " is not in gt/objects.json");
      }
    }
  }
}

void checkGraphIds(const SceneGraph& graph) {
  for (std::size_t i = 0; i < graph.relations().size(); ++i) {
    const auto& r = graph.relations()[i];
    for (const auto& [field, id] :
         {std::pair{"subject", r.subject}, std::pair{"object", r.object}}) {
      if (!graph.findObject(id)) {
        throw std::runtime_error("graph.json: relations[" + std::to_string(i) + "]." + field +
                                 ": object " + std::to_string(id) + " is not in objects");
      }
    }
  }
}

}  // namespace

EvalReport evaluate(const io::GroundTruth& gt, const SceneGraph& graph,
                    const std::optional<std::vector<KeyframeObservations>>& observations,
                    const std::optional<SensorRig>& rig, const EvalConfig& config,
                    const LabelSpace& labels,
                    const std::optional<std::vector<KeyframeRelations2D>>& keyframes_2d) {
  config.validate();
  checkGroundTruthIds(gt);
  checkGraphIds(graph);
  EvalReport report;
  report.environment = environmentOf(gt);
  report.selection = config.selection;

  std::optional<std::set<std::uint64_t>> in_view;
  if (rig && !gt.poses.empty()) {
    in_view = objectsInView(gt, *rig, config.visibility);
    report.visibility_filtered = true;
  }
  const bool frames_have_pixels =
      keyframes_2d && !keyframes_2d->empty() &&
      std::all_of(keyframes_2d->begin(), keyframes_2d->end(),
                  [](const KeyframeRelations2D& kf) { return !kf.pixels.empty(); });
  if (frames_have_pixels) {
    // The simulator's true images list what each keyframe really shows (occlusion included): an
    // object hidden behind others in every keyframe is out of view, whatever its centroid does.
    // Only frame truth with pixel counts (simulator, since session 4) is taken as that complete
    // record; older or hand-written frames.jsonl files keep the geometric filter alone.
    std::map<std::uint64_t, int> views;
    for (const auto& kf : *keyframes_2d) {
      for (const std::uint64_t instance : kf.visible) ++views[instance];
    }
    std::set<std::uint64_t> seen;
    for (const auto& [instance, n] : views) {
      if (n >= config.visibility.min_views && (!in_view || in_view->count(instance))) {
        seen.insert(instance);
      }
    }
    in_view = std::move(seen);
    report.visibility_filtered = true;
    report.occlusion_filtered = true;
  }
  ObjectMatchConfig match_config;
  match_config.selection = config.selection;
  match_config.gate_m = config.gate_m.value_or(
      report.environment == Environment::kIndoor ? config.gate_indoor_m : config.gate_outdoor_m);
  match_config.similar_classes = config.similar_classes;
  report.objects = evaluateObjects(gt, graph, match_config, in_view, labels);

  std::set<std::uint64_t> evaluated_gt;
  for (const auto& o : gt.objects) {
    if (isEvaluatedGtObject(o, config.selection, labels) &&
        (!in_view || in_view->count(o.instance))) {
      evaluated_gt.insert(o.instance);
    }
  }
  std::set<ObjectId> evaluated_estimates;
  for (const auto& [id, o] : graph.objects()) {
    if (isEvaluatedEstimate(o, config.selection, labels)) evaluated_estimates.insert(id);
  }
  report.relations =
      evaluateRelations(gt, graph, report.objects, evaluated_gt, evaluated_estimates);
  report.regions = evaluateRegions(gt, graph, report.objects, config.door_gate_m);

  if (observations) {
    checkObservationsAgainstGraph(*observations, graph, "observations.jsonl");
    const ClassCompatibility compat = config.similar_classes
                                          ? ClassCompatibility::withSimilarClasses(labels)
                                          : ClassCompatibility::strict();
    report.single_image = singleImageBaseline(*observations, gt, report.objects, compat);
    double graph_sum = 0.0, single_sum = 0.0;
    for (const auto& m : report.objects.matches) {
      const auto it = report.single_image->per_object_error.find(m.gt_instance);
      if (it == report.single_image->per_object_error.end()) continue;
      ++report.paired_objects;
      graph_sum += m.error_m;
      single_sum += it->second;
    }
    if (report.paired_objects > 0) {
      report.paired_graph_error_m = graph_sum / static_cast<double>(report.paired_objects);
      report.paired_single_image_error_m = single_sum / static_cast<double>(report.paired_objects);
    }
  }
  if (keyframes_2d) {
    report.single_frame_2d =
        singleFrameRelationBaseline(*keyframes_2d, report.relations, config.appear_min_pixels);
    std::size_t correct = 0;
    for (const auto& [index, acc] : report.single_frame_2d->per_relation_accuracy) {
      if (report.relations.outcomes[index].correct) ++correct;
    }
    const std::size_t n = report.single_frame_2d->per_relation_accuracy.size();
    report.relation_accuracy_on_coobserved =
        n == 0 ? 0.0 : static_cast<double>(correct) / static_cast<double>(n);
  }
  return report;
}

namespace {

using json = nlohmann::json;

json toJson(const ErrorStats& s) {
  return {{"count", s.count}, {"mean", s.mean}, {"median", s.median}, {"max", s.max}};
}

}  // namespace

nlohmann::json toJson(const EvalReport& r) {
  json j;
  j["environment"] = std::string(toString(r.environment));
  j["selection"] = std::string(toString(r.selection));
  j["visibility_filtered"] = r.visibility_filtered;
  j["occlusion_filtered"] = r.occlusion_filtered;

  const auto& o = r.objects;
  json per_class = json::object();
  for (const auto& [name, c] : o.per_class) {
    per_class[name] = {{"gt", c.gt},
                       {"gt_matched", c.gt_matched},
                       {"estimated", c.estimated},
                       {"estimated_matched", c.estimated_matched},
                       {"centroid_error_m", toJson(c.error)}};
  }
  json matches = json::array();
  for (const auto& m : o.matches) {
    matches.push_back({{"gt", m.gt_instance},
                       {"estimate", m.estimate},
                       {"error_m", m.error_m},
                       {"same_class", m.same_class}});
  }
  j["objects"] = {{"gate_m", o.gate_m},
                  {"gt", o.gt_objects},
                  {"gt_out_of_view", o.gt_out_of_view},
                  {"estimated", o.estimated},
                  {"matched", o.matched},
                  {"matched_in_view", o.matched_in_view},
                  {"precision", o.precision},
                  {"recall", o.recall},
                  {"class_accuracy", o.class_accuracy},
                  {"centroid_error_m", toJson(o.centroid_error)},
                  {"per_class", per_class},
                  {"matches", matches}};

  const auto& rel = r.relations;
  json per_pred = json::object();
  for (const auto& [name, p] : rel.per_predicate) {
    per_pred[name] = {
        {"gt", p.gt},
        {"correct", p.correct},
        {"accuracy", p.gt == 0 ? json(nullptr) : json(double(p.correct) / double(p.gt))},
        {"reported", p.reported},
        {"reported_correct", p.reported_correct}};
  }
  json outcomes = json::array();
  for (std::size_t i = 0; i < rel.outcomes.size(); ++i) {
    const auto& out = rel.outcomes[i];
    auto ref = [](const std::optional<ObjectId>& id) { return id ? json(*id) : json(nullptr); };
    // The 2D-graph baseline's judgements of this relation (null: never appeared together).
    json judged = nullptr;
    if (r.single_frame_2d) {
      const auto it = r.single_frame_2d->per_relation.find(i);
      if (it != r.single_frame_2d->per_relation.end()) {
        const auto& c = it->second;
        judged = {{"keyframes", c.keyframes},
                  {"right", c.right},
                  {"without_label", c.without_label},
                  {"wrong_predicate", c.wrong_predicate},
                  {"wrong_direction", c.wrong_direction}};
      }
    }
    outcomes.push_back({{"subject", out.gt.subject},
                        {"predicate", out.gt.predicate_name},
                        {"object", out.gt.object},
                        {"subject_estimate", ref(out.subject)},
                        {"object_estimate", ref(out.object)},
                        {"label", out.label ? json(*out.label) : json(nullptr)},
                        {"correct", out.correct},
                        {"found", out.found},
                        {"single_frame_2d", judged}});
  }
  j["relations"] = {{"gt", rel.gt_relations},
                    {"gt_pairs_matched", rel.gt_pairs_matched},
                    {"correct", rel.correct},
                    {"found", rel.found},
                    {"accuracy", rel.accuracy},
                    {"recall", rel.recall},
                    {"precision", rel.precision},
                    {"reported", rel.reported},
                    {"reported_judged", rel.reported_judged},
                    {"reported_correct", rel.reported_correct},
                    {"reported_unjudged", rel.reported_unjudged},
                    {"accuracy_on_coobserved", r.relation_accuracy_on_coobserved
                                                   ? json(*r.relation_accuracy_on_coobserved)
                                                   : json(nullptr)},
                    {"per_predicate", per_pred},
                    {"outcomes", outcomes}};

  const auto& g = r.regions;
  json region_map = json::object();
  for (const auto& [id, gt_id] : g.region_map) {
    region_map[std::to_string(id)] = gt_id ? json(*gt_id) : json(nullptr);
  }
  j["regions"] = {{"gt", g.gt_regions},
                  {"estimated", g.regions},
                  {"gt_covered", g.gt_regions_covered},
                  {"object_region_accuracy", g.object_region_accuracy},
                  {"objects_judged", g.objects_judged},
                  {"objects_in_right_region", g.objects_in_right_region},
                  {"connections_gt", g.gt_connections},
                  {"connections_found", g.connections_found},
                  {"connection_recall", g.connection_recall},
                  {"region_map", region_map}};

  json baselines;
  if (r.single_image) {
    const auto& s = *r.single_image;
    json cls = json::object();
    for (const auto& [name, e] : s.per_class) cls[name] = {{"centroid_error_m", toJson(e)}};
    baselines["single_image"] = {{"objects", s.objects},
                                 {"views", s.views},
                                 {"segments_unassociated", s.segments_unassociated},
                                 {"segments_incompatible", s.segments_incompatible},
                                 {"centroid_error_m", toJson(s.centroid_error)},
                                 {"per_class", cls}};
  } else {
    baselines["single_image"] = nullptr;
  }
  if (r.single_frame_2d) {
    const auto& s = *r.single_frame_2d;
    baselines["single_frame_2d"] = {{"relations",
                                     {{"accuracy", s.accuracy},
                                      {"gt", s.gt_relations},
                                      {"coobserved", s.coobserved},
                                      {"keyframe_judgements", s.keyframe_judgements},
                                      {"keyframes_without_label", s.keyframes_without_label},
                                      {"appear_min_pixels", s.appear_min_pixels},
                                      {"keyframes_without_pixels", s.keyframes_without_pixels},
                                      {"per_predicate", s.per_predicate_accuracy}}}};
  } else {
    baselines["single_frame_2d"] = nullptr;
  }
  j["baselines"] = baselines;
  j["paired"] = {{"objects", r.paired_objects},
                 {"graph_error_m", r.paired_graph_error_m},
                 {"single_image_error_m", r.paired_single_image_error_m}};
  return j;
}

std::string formatReport(const EvalReport& r) {
  std::string s;
  const auto& o = r.objects;
  s += fmt::format("Environment: {} (objects: {}, gate {:.2f} m, in-view filter {})\n\n",
                   toString(r.environment), toString(r.selection), o.gate_m,
                   r.visibility_filtered ? "on" : "off (no rig or true poses)");
  s += "Objects\n";
  s += fmt::format("  ground truth in view  {:>6}   (+{} never in view)\n", o.gt_objects,
                   o.gt_out_of_view);
  s += fmt::format("  graph objects         {:>6}\n", o.estimated);
  s += fmt::format("  matched               {:>6}\n", o.matched);
  s += fmt::format("  precision             {:>6.1f} %\n", 100.0 * o.precision);
  s += fmt::format("  recall                {:>6.1f} %\n", 100.0 * o.recall);
  s += fmt::format("  class accuracy        {:>6.1f} %\n", 100.0 * o.class_accuracy);
  s += fmt::format("  centroid error        mean {:.3f} m, median {:.3f} m, max {:.3f} m\n",
                   o.centroid_error.mean, o.centroid_error.median, o.centroid_error.max);
  if (r.single_image) {
    s += fmt::format(
        "  single image baseline mean {:.3f} m, median {:.3f} m ({} objects, {} views)\n",
        r.single_image->centroid_error.mean, r.single_image->centroid_error.median,
        r.single_image->objects, r.single_image->views);
    s += fmt::format("  paired ({} objects)   graph {:.3f} m vs single image {:.3f} m\n",
                     r.paired_objects, r.paired_graph_error_m, r.paired_single_image_error_m);
  }
  s += fmt::format("\n  {:<24} {:>4} {:>7} {:>5} {:>10}\n", "class", "gt", "matched", "est",
                   "error (m)");
  for (const auto& [name, c] : o.per_class) {
    s += fmt::format("  {:<24} {:>4} {:>7} {:>5} {:>10}\n", name, c.gt, c.gt_matched, c.estimated,
                     c.error.count ? fmt::format("{:.3f}", c.error.mean) : "-");
  }
  const auto& rel = r.relations;
  s += "\nRelations\n";
  s += fmt::format("  ground truth          {:>6}   ({} with both ends matched)\n",
                   rel.gt_relations, rel.gt_pairs_matched);
  s += fmt::format("  accuracy              {:>6.1f} %   ({}/{})\n", 100.0 * rel.accuracy,
                   rel.correct, rel.gt_relations);
  s += fmt::format("  recall                {:>6.1f} %\n", 100.0 * rel.recall);
  s += fmt::format("  precision             {:>6.1f} %   ({}/{} judged, {} not judged)\n",
                   100.0 * rel.precision, rel.reported_correct, rel.reported_judged,
                   rel.reported_unjudged);
  if (r.single_frame_2d) {
    s += fmt::format(
        "  2D graph baseline     {:>6.1f} %   ({} relations seen together with >= {} px each, {} "
        "keyframe judgements)\n",
        100.0 * r.single_frame_2d->accuracy, r.single_frame_2d->coobserved,
        r.single_frame_2d->appear_min_pixels, r.single_frame_2d->keyframe_judgements);
    s += fmt::format("  graph on those        {:>6.1f} %\n",
                     100.0 * r.relation_accuracy_on_coobserved.value_or(0.0));
  }
  s += fmt::format("\n  {:<16} {:>4} {:>8} {:>9}\n", "predicate", "gt", "correct", "reported");
  for (const auto& [name, p] : rel.per_predicate) {
    s += fmt::format("  {:<16} {:>4} {:>8} {:>9}\n", name, p.gt, p.correct, p.reported);
  }
  const auto& g = r.regions;
  s += "\nRegions\n";
  s += fmt::format("  regions               {} in graph, {} true, {} covered\n", g.regions,
                   g.gt_regions, g.gt_regions_covered);
  s += fmt::format("  objects in right region {:.1f} % ({}/{})\n", 100.0 * g.object_region_accuracy,
                   g.objects_in_right_region, g.objects_judged);
  s += fmt::format("  connection recall     {:.1f} % ({}/{})\n", 100.0 * g.connection_recall,
                   g.connections_found, g.gt_connections);
  return s;
}

}  // namespace g2n::eval
