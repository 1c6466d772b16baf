#pragma once
// A simulated world: objects built from primitives (boxes, cylinders, ellipsoids), each carrying a
// PSG class and a ground-truth instance, plus regions (rooms / outdoor areas), doors and the
// ground-truth relations among objects. Worlds come from world_builder.hpp; the renderer
// (renderer.hpp) ray-casts them, occupancy_grid.hpp rasterises their free space.
//
// World frame: x east, y north, z up, metres; the floor / ground surface is z = 0.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/core/transform.hpp"
#include "g2n/io/sequence.hpp"
#include "g2n/mapping/object3d.hpp"

namespace g2n::sim {

enum class PrimitiveKind { kBox, kCylinder, kEllipsoid };

// One solid shape. T_world_primitive places the shape's centre; a cylinder's axis is its local z.
// half_extents: box half sizes; cylinder (radius, radius, half height); ellipsoid semi-axes.
struct Primitive {
  PrimitiveKind kind = PrimitiveKind::kBox;
  Isometry3 T_world_primitive = Isometry3::Identity();
  Vec3 half_extents = Vec3::Constant(0.5);

  Aabb aabb() const;  // world-frame bounding box
  double surfaceArea() const;
};

// A horizontal surface other objects can be put on ("on") or in ("in": inside a shelf).
struct SupportSurface {
  double z = 0.0;           // height of the surface (world z)
  Vec2 min = Vec2::Zero();  // usable area (world xy, axis-aligned)
  Vec2 max = Vec2::Zero();
  bool inside = false;  // true when the surface is inside the object (shelf boards)
};

struct WorldObject {
  io::GtObject gt;                       // instance, class, centroid, aabb, region, is_large
  std::vector<Primitive> primitives;     // world frame
  std::vector<SupportSurface> supports;  // surfaces for "on"/"in" placements
  double yaw = 0.0;                      // facing direction (local +x) of the object, radians
  bool is_ground = false;                // floor / ground slabs: walkable, not an obstacle
  bool is_overhead = false;              // ceilings, lamps: above the robot, not an obstacle
};

class World {
 public:
  std::string name;
  bool indoor = true;
  double wall_height_m = 2.6;             // indoor: ceiling height
  std::vector<WorldObject> objects;       // objects[i].gt.instance == i + 1
  std::vector<io::GtRelation> relations;  // subject/object are instances
  std::vector<io::GtRegion> regions;      // ids 1..N, axis-aligned rectangles as polygons
  std::vector<io::GtDoor> doors;          // doors (indoor) or area connections (outdoor)

  // The object with this instance, or nullptr.
  const WorldObject* find(std::uint64_t instance) const;
  WorldObject* find(std::uint64_t instance);
  // Region whose polygon contains the xy point (first match), if any.
  std::optional<std::uint64_t> regionAt(const Vec2& p_xy) const;
  const io::GtRegion* region(std::uint64_t id) const;
  // xy bounds of all regions.
  Aabb bounds() const;

  // Appends an object (instance assigned = size()+1), computing its GT centroid (surface-area
  // weighted over primitives), AABB, region (of the centroid) and is_large from `labels`.
  std::uint64_t addObject(WorldObject object, const LabelSpace& labels);
  // Adds a relation by predicate name; throws std::invalid_argument on unknown names/instances.
  void addRelation(std::uint64_t subject, const std::string& predicate, std::uint64_t object,
                   const LabelSpace& labels);

  // Ground truth for gt/ (objects, relations, regions, doors; poses left empty).
  io::GroundTruth groundTruth() const;
};

}  // namespace g2n::sim
