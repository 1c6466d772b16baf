#pragma once
// Small hand-made scene graphs for planner tests.

#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/graph/scene_graph.hpp"

namespace g2n::test {

inline ObjectNode makeObject(ObjectId id, const std::string& psg_class, double x, double y,
                             bool large = true) {
  const auto& labels = LabelSpace::psg();
  ObjectNode o;
  o.id = id;
  o.class_id = labels.requireClass(psg_class);
  o.class_name = labels.className(o.class_id);
  o.name = labels.shortName(o.class_id) + "_" + std::to_string(id);
  o.centroid = Vec3(x, y, 0.5);
  o.aabb.min = o.centroid - Vec3::Constant(0.3);
  o.aabb.max = o.centroid + Vec3::Constant(0.3);
  o.is_large = large;
  o.confidence = 0.9;
  o.region = 1;
  return o;
}

inline RelationEdge makeRelation(ObjectId s, const std::string& predicate, ObjectId o,
                                 double confidence = 0.8) {
  RelationEdge r;
  r.subject = s;
  r.object = o;
  r.predicate = LabelSpace::psg().requirePredicate(predicate);
  r.predicate_name = predicate;
  r.confidence = confidence;
  return r;
}

inline void addRoom(SceneGraph& g, const std::string& name = "kitchen") {
  RegionNode r;
  r.id = 1;
  r.name = name;
  r.polygon = {Vec2(-10, -10), Vec2(10, -10), Vec2(10, 10), Vec2(-10, 10)};
  for (const auto& [id, o] : g.objects()) r.objects.push_back(id);
  g.setRegions({r}, {});
}

}  // namespace g2n::test
