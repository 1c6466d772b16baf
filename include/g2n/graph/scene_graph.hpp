#pragma once
// The layered 3D scene graph: site (5) → regions (4) → objects (2), with object–object relation
// edges, region–region connections, and change tracking. Layer numbers follow Spark-DSG / Hydra.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/label_space.hpp"
#include "g2n/mapping/object3d.hpp"

namespace g2n {

enum class Layer : int { kObjects = 2, kRegions = 4, kSite = 5 };

using RegionId = std::uint64_t;

enum class RelationSource { k2d, k3d, kFused };
std::string_view toString(RelationSource s);  // "2d" | "3d" | "fused"

// A small class that the keyframes' 2D scene graphs relate to a large object ("cup on
// dining_table_4"), kept on the large object whether or not the small one became a 3D object of its
// own: a 2D graph names a cup on a table from the first glimpse of the table, long before a
// 1–3-voxel cup is an object (GraphBuilderConfig::small_object_evidence). One entry per (class,
// predicate); support = keyframes whose 2D graph voted for it.
struct SmallObjectEvidence {
  ClassId class_id = kNoClass;
  std::string class_name;  // PSG name, e.g. "cup"
  PredicateId predicate = 0;
  std::string predicate_name;  // the small object's relation to the large one: "on", "beside", …
  std::uint32_t support = 0;
  friend bool operator==(const SmallObjectEvidence&, const SmallObjectEvidence&) = default;
};

struct ObjectNode {
  ObjectId id = 0;
  ClassId class_id = kNoClass;
  std::string class_name;   // PSG name, e.g. "dining table"
  std::string name;         // short name + id, e.g. "dining_table_4" (prompts, viewer labels)
  double confidence = 0.0;  // fused class confidence in [0,1]
  Vec3 centroid = Vec3::Zero();
  Aabb aabb;
  std::size_t voxel_count = 0;
  std::uint32_t observations = 0;  // keyframes in which it was seen
  KeyframeId first_seen = 0;
  KeyframeId last_seen = 0;
  double first_seen_stamp = 0.0;
  double last_seen_stamp = 0.0;
  std::optional<RegionId> region;
  bool is_large = false;
  bool is_thing = true;  // PSG thing (countable object) vs stuff (wall, floor, door, ...)
  // Large objects only, and only with GraphBuilderConfig::small_object_evidence (else empty):
  // sorted by class name, then predicate name.
  std::vector<SmallObjectEvidence> small_objects;
};

struct RelationEdge {
  ObjectId subject = 0;
  PredicateId predicate = 0;
  std::string predicate_name;
  ObjectId object = 0;
  double confidence = 0.0;      // support / co-visibility for 2D votes; geometric score for 3D
  std::uint32_t support = 0;    // keyframes whose 2D graph voted for this triplet
  std::uint32_t covisible = 0;  // keyframes in which both objects were visible
  RelationSource source = RelationSource::kFused;
};

enum class RegionKind { kRoom, kArea };
std::string_view toString(RegionKind k);  // "room" | "area"

struct RegionNode {
  RegionId id = 0;
  RegionKind kind = RegionKind::kRoom;
  std::string name;               // "kitchen", "office", … or "area 3"
  std::vector<Vec2> polygon;      // world x/y, counter-clockwise
  std::vector<ObjectId> objects;  // members (objects whose centroid lies inside)
  Vec3 centroid = Vec3::Zero();   // of the region's free space (z: its floor height)
  double area_m2 = 0.0;
};

struct RegionConnection {
  RegionId a = 0;
  RegionId b = 0;
  std::string via;                  // "door" | "road" | "opening"
  std::optional<ObjectId> through;  // the door object, when there is one
  Vec3 position = Vec3::Zero();     // where the connection is
};

struct SiteNode {
  std::string name = "site";
  std::vector<RegionId> regions;
};

// What changed since the last takeChanges() call.
struct GraphChanges {
  std::vector<ObjectId> objects_added, objects_updated, objects_removed;
  std::vector<RegionId> regions_added, regions_updated, regions_removed;
  bool relations_changed = false;
  bool empty() const {
    return objects_added.empty() && objects_updated.empty() && objects_removed.empty() &&
           regions_added.empty() && regions_updated.empty() && regions_removed.empty() &&
           !relations_changed;
  }
};

class SceneGraph {
 public:
  // Objects
  void upsertObject(const ObjectNode& node);  // records added/updated
  bool removeObject(ObjectId id);             // also drops its relations; records removed
  const ObjectNode* findObject(ObjectId id) const;
  const std::map<ObjectId, ObjectNode>& objects() const { return objects_; }

  // Relations (object layer edges)
  void setRelations(std::vector<RelationEdge> relations);
  const std::vector<RelationEdge>& relations() const { return relations_; }
  std::vector<const RelationEdge*> relationsOf(ObjectId id) const;

  // Regions, connections, site
  void setRegions(std::vector<RegionNode> regions, std::vector<RegionConnection> connections);
  const std::map<RegionId, RegionNode>& regions() const { return regions_; }
  const std::vector<RegionConnection>& connections() const { return connections_; }
  const RegionNode* findRegion(RegionId id) const;
  SiteNode& site() { return site_; }
  const SiteNode& site() const { return site_; }

  GraphChanges takeChanges();
  void clear();

 private:
  std::map<ObjectId, ObjectNode> objects_;
  std::vector<RelationEdge> relations_;
  std::map<RegionId, RegionNode> regions_;
  std::vector<RegionConnection> connections_;
  SiteNode site_;
  GraphChanges pending_;
};

}  // namespace g2n
