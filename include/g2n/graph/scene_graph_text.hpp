#pragma once
// Scene graph → plain text for an LLM planner, SayNav style (shared/reference/saynav_sayplan.md):
// per region one line per object with its name and 2D position, the doors to other regions, and
// (switchable) the object–object relations.
//
//   Region: kitchen (room 2)
//   Objects:
//   refrigerator_7 (4.10, 1.20)
//   dining_table_1 (3.00, 2.00)
//   Doors:
//   door to office (6.00, 2.40)
//   Relations:
//   chair_3 beside dining_table_1
//
// Objects in no region are listed under a final "Region: unassigned" block.

#include <string>

#include "g2n/graph/scene_graph.hpp"

namespace g2n {

struct SceneGraphTextOptions {
  // The "Relations:" section (off: SayNav's original text); it also lists the large objects' 2D
  // small-object evidence ("cup on dining_table_4", ObjectNode::small_objects).
  bool include_relations = true;
  bool include_doors = true;             // "door to <region> (x, y)" lines
  bool include_small_objects = true;     // SayNav lists only large objects; we default to all
  double min_relation_confidence = 0.0;  // relations below this are left out
  int precision = 2;                     // decimals of coordinates

  void validate() const;  // throws std::invalid_argument naming the field
};

// One region's block (no trailing blank line). Throws std::out_of_range for an unknown id.
std::string describeRegion(const SceneGraph& graph, RegionId region,
                           const SceneGraphTextOptions& options = {});

// All regions in id order, blocks separated by a blank line, then unassigned objects.
std::string describeSceneGraph(const SceneGraph& graph, const SceneGraphTextOptions& options = {});

// "chair_3 (1.20, 0.80)"
std::string describeObject(const ObjectNode& object, int precision = 2);

}  // namespace g2n
