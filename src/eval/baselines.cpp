#include "g2n/eval/baselines.hpp"

#include <set>

namespace g2n::eval {

SingleImageBaseline singleImageBaseline(const std::vector<KeyframeObservations>& observations,
                                        const io::GroundTruth& gt, const ObjectMetrics& objects,
                                        const ClassCompatibility& compatibility) {
  std::map<std::uint64_t, const io::GtObject*> gt_objects;
  for (const auto& o : gt.objects) gt_objects[o.instance] = &o;
  std::map<ObjectId, const io::GtObject*> truth_of;  // graph object -> matched true object
  for (const auto& m : objects.matches) {
    const auto it = gt_objects.find(m.gt_instance);
    if (it != gt_objects.end()) truth_of[m.estimate] = it->second;
  }

  SingleImageBaseline b;
  std::map<std::uint64_t, std::vector<double>> errors;  // per true object, one per keyframe
  for (const auto& kf : observations) {
    std::map<std::uint64_t, const SegmentObservation*> view;  // true object -> largest segment
    for (const auto& s : kf.segments) {
      if (!s.centroid) continue;  // no labeled points: nothing to locate
      if (!s.object) {
        ++b.segments_unassociated;
        continue;
      }
      const auto it = truth_of.find(*s.object);
      if (it == truth_of.end()) continue;  // an unmatched graph object: no truth to compare with
      if (!compatibility.compatible(it->second->class_id, s.class_id_2d)) {
        ++b.segments_incompatible;
        continue;
      }
      auto& best = view[it->second->instance];
      if (!best || s.points > best->points) best = &s;
    }
    for (const auto& [instance, s] : view) {
      errors[instance].push_back((*s->centroid - gt_objects[instance]->centroid).norm());
      ++b.views;
    }
  }
  std::vector<double> per_object;
  std::map<std::string, std::vector<double>> per_class;
  for (const auto& [instance, errs] : errors) {
    const double mean = ErrorStats::of(errs).mean;
    b.per_object_error[instance] = mean;
    per_object.push_back(mean);
    per_class[gt_objects[instance]->class_name].push_back(mean);
  }
  b.objects = per_object.size();
  b.centroid_error = ErrorStats::of(std::move(per_object));
  for (auto& [name, errs] : per_class) b.per_class[name] = ErrorStats::of(std::move(errs));
  return b;
}

SingleFrameRelationBaseline singleFrameRelationBaseline(
    const std::vector<KeyframeRelations2D>& keyframes, const RelationMetrics& relations,
    int appear_min_pixels) {
  SingleFrameRelationBaseline b;
  b.gt_relations = relations.outcomes.size();
  b.appear_min_pixels = appear_min_pixels;
  for (const auto& kf : keyframes) {
    if (kf.pixels.empty() && !kf.visible.empty()) ++b.keyframes_without_pixels;
  }
  auto appears = [&](const KeyframeRelations2D& kf, std::uint64_t instance) {
    if (!kf.visible.count(instance)) return false;
    if (kf.pixels.empty()) return true;  // an older frames.jsonl: "visible" is all there is
    const auto it = kf.pixels.find(instance);
    return it != kf.pixels.end() && it->second >= appear_min_pixels;
  };
  std::map<std::string, std::vector<double>> per_predicate;
  double sum = 0.0;
  for (std::size_t i = 0; i < relations.outcomes.size(); ++i) {
    const io::GtRelation& t = relations.outcomes[i].gt;
    const bool symmetric = isSymmetricPredicate(t.predicate_name);
    std::size_t appear = 0, right = 0;
    RelationJudgements2D counts;
    for (const auto& kf : keyframes) {
      if (!appears(kf, t.subject) || !appears(kf, t.object)) continue;
      ++appear;
      const InstanceRelation2D* top = nullptr;
      for (const auto& r : kf.relations) {
        const bool forward = r.subject == t.subject && r.object == t.object;
        const bool backward = r.subject == t.object && r.object == t.subject;
        if (!forward && !backward) continue;
        if (!top || r.score > top->score) top = &r;
      }
      if (!top) {
        ++b.keyframes_without_label;  // missed object or no relation between them
        ++counts.without_label;
        continue;
      }
      if (top->predicate != t.predicate) {
        ++counts.wrong_predicate;
        continue;
      }
      if (top->subject == t.subject || symmetric) {
        ++right;
      } else {
        ++counts.wrong_direction;
      }
    }
    if (appear == 0) continue;
    counts.keyframes = appear;
    counts.right = right;
    b.per_relation[i] = counts;
    const double acc = static_cast<double>(right) / static_cast<double>(appear);
    ++b.coobserved;
    b.keyframe_judgements += appear;
    b.per_relation_accuracy[i] = acc;
    per_predicate[t.predicate_name].push_back(acc);
    sum += acc;
  }
  b.accuracy = b.coobserved == 0 ? 0.0 : sum / static_cast<double>(b.coobserved);
  for (const auto& [name, accs] : per_predicate) {
    b.per_predicate_accuracy[name] = ErrorStats::of(accs).mean;
  }
  return b;
}

}  // namespace g2n::eval
