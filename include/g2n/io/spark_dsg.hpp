#pragma once
// Spark-DSG JSON export (the format Hydra / spark_dsg's DynamicSceneGraph.load read), matched
// against MIT-SPARK/Spark-DSG src/serialization/{graph_json_serialization,json_conversions,
// attribute_serialization}.cpp:
//   {"SPARK_DSG_header": {"project_name": "main", "version": {"major": 1, "minor": 0,
//    "patch": 2}}, "directed": false, "multigraph": false, "layer_ids": [2, 4, 5],
//    "layer_names": {...}, "metadata": {...}, "nodes": [...], "edges": [...]}
//   node: {"id", "layer", "partition": 0, "attributes": {"type": "ObjectNodeAttributes" |
//          "RoomNodeAttributes" | "SemanticNodeAttributes", "position", "name", "color",
//          "bounding_box": {"type": "AABB", "min", "max", "world_P_center", "world_R_center"},
//          "semantic_label", ...}}
//   edge: {"source", "target", "info": {"type": "EdgeAttributes", "weighted", "weight",
//          "metadata": {...}}}
// Version 1.0.2 is declared because it is the last one whose bounding boxes are min/max (AABB).
//
// Layers: OBJECTS = 2, ROOMS (our regions) = 4, BUILDINGS (our site) = 5. Node ids are Spark-DSG
// NodeSymbols: ASCII prefix in the top 8 bits, index below — 'O' objects (index = object id),
// 'R' regions (region id), 'S' the site (0). Edges: one per unordered object pair carrying all
// relation predicates of both directions in info.metadata.predicates; region→object and
// site→region parent edges; region–region connections with their door/road in metadata.
// Metadata holds the label space (class and predicate names).

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "g2n/core/label_space.hpp"
#include "g2n/graph/scene_graph.hpp"

namespace g2n::io {

inline constexpr int kSparkLayerObjects = 2;
inline constexpr int kSparkLayerRooms = 4;
inline constexpr int kSparkLayerBuildings = 5;

// NodeSymbol key: prefix << 56 | index (index < 2^56).
std::uint64_t sparkNodeId(char prefix, std::uint64_t index);
char sparkNodePrefix(std::uint64_t node_id);
std::uint64_t sparkNodeIndex(std::uint64_t node_id);

nlohmann::json sceneGraphToSparkDsg(const SceneGraph& graph, const LabelSpace& labels);
void writeSparkDsgJson(const std::filesystem::path& file, const SceneGraph& graph,
                       const LabelSpace& labels);

}  // namespace g2n::io
