#pragma once
// World specifications: what a world contains, before the seeded procedural layout. Built-in
// presets (lab, cafeteria, apartment, courtyard, parking) are WorldSpecs too; YAML files in
// config/worlds/ use the same fields (see config/worlds/README.md for the schema):
//
//   name: small_lab
//   indoor: true                # rooms get walls, a ceiling and door openings
//   wall_height: 2.6
//   regions:
//     - name: office
//       kind: room              # room | area
//       min: [0, 0]             # xy corner, metres
//       max: [6, 5]
//       ground: floor-wood      # PSG stuff class of the floor / ground slab
//       groups:
//         - class: dining table
//           count: 2
//           placement: wall     # wall | center | grid | rows | scatter | perimeter
//           size: [1.4, 0.7, 0.75]   # optional, metres (x along the object's front, y, z)
//           ground_relation: on      # optional relation to the region's ground object
//           children:
//             - {class: laptop, relation: on, count: 1}
//             - {class: chair, relation: in front of}
//             - {class: car, relation: beside, gap: [0.5, 0.9], ground_relation: parked on}
//   doors:
//     - {between: [office, corridor], width: 1.0}
//
// Child relations: on, in, beside, in front of, leaning on, over (also "hanging from" the
// ceiling indoors). Group placements "wall" put the back of the object to a wall; wall-mounted
// classes (tv on a wall, mirror, clock, towel) use placement "wall_mounted" and get "attached to"
// the wall. Placement "rows" lays a parking lot out: rows of bays along the region's longer side,
// an `aisle` (metres) between neighbouring rows and at both ends of every row, each object's front
// to the aisle on its side of the row (rows alternate), its floor children ("beside": the next
// bays) along the row. Every "rows" group of a region shares the region's rows; a row is as deep
// as the region's longest "rows" object.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/transform.hpp"

namespace g2n::sim {

struct ChildSpec {
  std::string class_name;
  std::string relation = "on";  // predicate linking child (subject) to parent (object)
  int count = 1;
  double probability = 1.0;  // each child is placed with this probability
  std::optional<Vec3> size;
  // "beside" only: the free gap to the parent, drawn uniformly from [min, max] metres (default
  // 0.1-0.35 m, furniture; cars in adjacent parking bays stand 0.5-0.9 m apart).
  std::optional<Vec2> gap_m;
  std::optional<std::string> ground_relation;  // e.g. "parked on" to the region ground
};

struct GroupSpec {
  std::string class_name;
  int count = 1;
  // wall | wall_mounted | center | grid | rows | scatter | perimeter
  std::string placement = "center";
  std::optional<Vec3> size;                    // length along facing (x), width (y), height (z)
  std::optional<std::string> ground_relation;  // e.g. "on", "parked on" to the region ground
  std::vector<ChildSpec> children;
  double clearance_m = 0.3;  // free margin kept around the object's footprint
  double aisle_m = 6.0;      // "rows" only: the driving aisle between rows of bays
};

struct RegionSpec {
  std::string name;
  std::string kind = "room";  // room | area
  Vec2 min = Vec2::Zero();
  Vec2 max = Vec2::Zero();
  std::string ground = "floor-wood";
  std::string wall = "wall-other-merged";  // indoor only
  std::vector<GroupSpec> groups;
};

struct DoorSpec {
  std::string region_a;
  std::string region_b;
  double width_m = 1.0;
  double offset = 0.5;  // where along the shared wall, 0..1
};

struct WorldSpec {
  std::string name;
  std::string source;  // where the spec came from ("preset lab", a file path): prefixes errors
  bool indoor = true;
  double wall_height_m = 2.6;
  bool ceiling = true;
  double occupancy_resolution_m = 0.1;  // grid for path planning
  std::vector<RegionSpec> regions;
  std::vector<DoorSpec> doors;  // indoor; outdoor areas sharing an edge are connected anyway

  // Throws std::invalid_argument naming the field ("regions[1].groups[0].class: unknown class
  // 'sofa'") for unknown classes/predicates/placements, negative or zero sizes and counts,
  // overlapping rooms, doors between rooms that do not share a wall, duplicate names.
  void validate() const;
};

// Names of the built-in presets.
const std::vector<std::string>& presetNames();
// The preset's spec; throws std::invalid_argument listing the presets on an unknown name.
WorldSpec presetSpec(const std::string& name);
// Parses a YAML world spec; errors name the file and the field. Validates.
WorldSpec loadWorldSpec(const std::filesystem::path& yaml_file);
WorldSpec parseWorldSpec(const std::string& yaml_text, const std::string& source_name);
// A preset name, or a path to a .yaml spec.
WorldSpec resolveWorldSpec(const std::string& name_or_path);

}  // namespace g2n::sim
