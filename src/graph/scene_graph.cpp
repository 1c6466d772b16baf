#include "g2n/graph/scene_graph.hpp"

#include <algorithm>

namespace g2n {

std::string_view toString(RelationSource s) {
  switch (s) {
    case RelationSource::k2d:
      return "2d";
    case RelationSource::k3d:
      return "3d";
    case RelationSource::kFused:
      return "fused";
  }
  return "fused";
}

std::string_view toString(RegionKind k) { return k == RegionKind::kRoom ? "room" : "area"; }

namespace {
template <typename T>
void eraseValue(std::vector<T>& v, const T& x) {
  v.erase(std::remove(v.begin(), v.end(), x), v.end());
}
template <typename T>
void pushUnique(std::vector<T>& v, const T& x) {
  if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
}
}  // namespace

void SceneGraph::upsertObject(const ObjectNode& node) {
  auto [it, inserted] = objects_.insert_or_assign(node.id, node);
  (void)it;
  if (inserted) {
    pushUnique(pending_.objects_added, node.id);
    eraseValue(pending_.objects_removed, node.id);
  } else if (std::find(pending_.objects_added.begin(), pending_.objects_added.end(), node.id) ==
             pending_.objects_added.end()) {
    pushUnique(pending_.objects_updated, node.id);
  }
}

bool SceneGraph::removeObject(ObjectId id) {
  if (objects_.erase(id) == 0) return false;
  const auto before = relations_.size();
  relations_.erase(
      std::remove_if(relations_.begin(), relations_.end(),
                     [id](const RelationEdge& r) { return r.subject == id || r.object == id; }),
      relations_.end());
  if (relations_.size() != before) pending_.relations_changed = true;
  const bool was_new = std::find(pending_.objects_added.begin(), pending_.objects_added.end(),
                                 id) != pending_.objects_added.end();
  eraseValue(pending_.objects_added, id);
  eraseValue(pending_.objects_updated, id);
  if (!was_new) pushUnique(pending_.objects_removed, id);
  return true;
}

const ObjectNode* SceneGraph::findObject(ObjectId id) const {
  const auto it = objects_.find(id);
  return it == objects_.end() ? nullptr : &it->second;
}

void SceneGraph::setRelations(std::vector<RelationEdge> relations) {
  relations_ = std::move(relations);
  pending_.relations_changed = true;
}

std::vector<const RelationEdge*> SceneGraph::relationsOf(ObjectId id) const {
  std::vector<const RelationEdge*> out;
  for (const auto& r : relations_) {
    if (r.subject == id || r.object == id) out.push_back(&r);
  }
  return out;
}

void SceneGraph::setRegions(std::vector<RegionNode> regions,
                            std::vector<RegionConnection> connections) {
  std::map<RegionId, RegionNode> next;
  for (auto& r : regions) next.emplace(r.id, std::move(r));
  for (const auto& [id, r] : regions_) {
    if (!next.count(id)) pushUnique(pending_.regions_removed, id);
  }
  for (const auto& [id, r] : next) {
    const auto old = regions_.find(id);
    if (old == regions_.end()) {
      pushUnique(pending_.regions_added, id);
    } else if (old->second.name != r.name || old->second.objects != r.objects ||
               old->second.polygon.size() != r.polygon.size()) {
      pushUnique(pending_.regions_updated, id);
    }
  }
  regions_ = std::move(next);
  connections_ = std::move(connections);
  site_.regions.clear();
  for (const auto& [id, r] : regions_) site_.regions.push_back(id);
}

const RegionNode* SceneGraph::findRegion(RegionId id) const {
  const auto it = regions_.find(id);
  return it == regions_.end() ? nullptr : &it->second;
}

GraphChanges SceneGraph::takeChanges() {
  GraphChanges out = std::move(pending_);
  pending_ = GraphChanges{};
  return out;
}

void SceneGraph::clear() {
  for (const auto& [id, o] : objects_) pushUnique(pending_.objects_removed, id);
  for (const auto& [id, r] : regions_) pushUnique(pending_.regions_removed, id);
  pending_.objects_added.clear();
  pending_.objects_updated.clear();
  pending_.relations_changed = pending_.relations_changed || !relations_.empty();
  objects_.clear();
  relations_.clear();
  regions_.clear();
  connections_.clear();
  site_.regions.clear();
}

}  // namespace g2n
