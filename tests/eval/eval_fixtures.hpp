#pragma once
// Hand-made ground truth and scene graphs for the metric tests.

#include <string>

#include "g2n/graph/scene_graph.hpp"
#include "g2n/io/sequence.hpp"

namespace g2n::eval::test {

inline io::GtObject gtObject(std::uint64_t instance, const std::string& cls, const Vec3& c,
                             bool large = true, std::optional<std::uint64_t> region = {}) {
  const auto& labels = LabelSpace::psg();
  io::GtObject o;
  o.instance = instance;
  o.class_id = labels.requireClass(cls);
  o.class_name = labels.className(o.class_id);
  o.centroid = c;
  o.aabb = {c - Vec3(0.3, 0.3, 0.3), c + Vec3(0.3, 0.3, 0.3)};
  o.region = region;
  o.is_large = large;
  return o;
}

inline io::GtRelation gtRelation(std::uint64_t s, const std::string& predicate, std::uint64_t o) {
  const auto& labels = LabelSpace::psg();
  return {s, labels.requirePredicate(predicate), predicate, o};
}

inline ObjectNode node(ObjectId id, const std::string& cls, const Vec3& c,
                       std::optional<RegionId> region = {}) {
  const auto& labels = LabelSpace::psg();
  ObjectNode n;
  n.id = id;
  n.class_id = labels.requireClass(cls);
  n.class_name = labels.className(n.class_id);
  n.name = labels.shortName(n.class_id) + "_" + std::to_string(id);
  n.confidence = 0.9;
  n.centroid = c;
  n.aabb = {c - Vec3(0.3, 0.3, 0.3), c + Vec3(0.3, 0.3, 0.3)};
  n.region = region;
  n.is_large = labels.isLarge(n.class_id);
  n.observations = 5;
  return n;
}

inline RelationEdge edge(ObjectId s, const std::string& predicate, ObjectId o,
                         double confidence = 0.8) {
  const auto& labels = LabelSpace::psg();
  RelationEdge e;
  e.subject = s;
  e.predicate = labels.requirePredicate(predicate);
  e.predicate_name = predicate;
  e.object = o;
  e.confidence = confidence;
  e.support = 4;
  e.covisible = 5;
  return e;
}

}  // namespace g2n::eval::test
