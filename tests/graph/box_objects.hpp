#pragma once
// Objects as axis-aligned boxes and one-segment keyframe records, for the graph-builder tests
// that need no real voxels.

#include <map>
#include <optional>
#include <vector>

#include "g2n/graph/graph_builder.hpp"

namespace g2n::test {

// objectAt answers by box (the first box, by id, that holds the point).
class BoxObjectIndex final : public ObjectIndex {
 public:
  void add(ObjectId id, ClassId c, const Vec3& lo, const Vec3& hi) {
    Object3D o;
    o.id = id;
    o.class_id = c;
    o.confidence = 0.9;
    o.aabb.min = lo;
    o.aabb.max = hi;
    o.centroid = o.aabb.center();
    o.voxels.resize(10);
    o.observation_count = 5;
    objects_[id] = o;
  }
  void remove(ObjectId id) { objects_.erase(id); }
  const std::map<ObjectId, Object3D>& objects() const override { return objects_; }
  std::optional<ObjectId> objectAt(const Vec3& p_W) const override {
    for (const auto& [id, o] : objects_) {
      if (o.aabb.contains(p_W)) return id;
    }
    return std::nullopt;
  }

 private:
  std::map<ObjectId, Object3D> objects_;
};

// Another index's objects and lookups without its change log (voxelChanges() stays nullopt):
// a builder fed this counts every association afresh, the reference for the vote cache.
class UntrackedIndex final : public ObjectIndex {
 public:
  explicit UntrackedIndex(const ObjectIndex& inner) : inner_(inner) {}
  const std::map<ObjectId, Object3D>& objects() const override { return inner_.objects(); }
  std::optional<ObjectId> objectAt(const Vec3& p_W) const override { return inner_.objectAt(p_W); }

 private:
  const ObjectIndex& inner_;
};

// A keyframe with one segment of class `c` whose points are `points_W` (identity pose: sensor =
// world).
inline KeyframeRecord singleSegmentRecord(const GraphBuilder& b, KeyframeId id, ClassId c,
                                          const std::vector<Vec3>& points_W) {
  PanopticGraph2D psg;
  psg.segments.push_back(Segment{1, c, 0.9f, true});
  LabeledCloud cloud;
  for (const auto& p : points_W) cloud.points.push_back({p.cast<float>(), 1, c, 0.9f});
  return b.makeRecord(id, 0.1 * static_cast<double>(id), Isometry3::Identity(), cloud, psg);
}

}  // namespace g2n::test
