#pragma once
// The graph2nav/1 scene graph JSON (docs/formats/graph2nav-1.md, schema
// docs/graph2nav-1.schema.json): writer and reader.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/graph/scene_graph.hpp"

namespace g2n::io {

inline constexpr const char* kGraphFormat = "graph2nav/1";

struct VoxelCloud {
  double size = 0.2;  // downsampled voxel edge, metres
  std::vector<std::pair<Vec3, ClassId>> points;
};

// The optional top-level keys.
struct GraphJsonExtras {
  std::vector<Vec3> trajectory;  // keyframe positions, processing order
  std::optional<VoxelCloud> voxels;
  nlohmann::json stats = nlohmann::json::object();
};

nlohmann::json graphToJson(const SceneGraph& graph, const LabelSpace& labels,
                           const GraphJsonExtras& extras = {});
// Writes atomically; throws std::runtime_error naming the path on failure.
void writeGraphJson(const std::filesystem::path& file, const SceneGraph& graph,
                    const LabelSpace& labels, const GraphJsonExtras& extras = {});

// Parses a graph2nav/1 document. Throws std::runtime_error "<source>: <field>: <problem>"
// (e.g. "graph.json: objects[2].centroid: expected 3 numbers") on anything malformed: wrong
// format tag, missing or mistyped fields, class names / ids that disagree with `labels`, relations
// or regions naming objects that do not exist, duplicate ids. Unknown keys are ignored.
SceneGraph graphFromJson(const nlohmann::json& doc, const LabelSpace& labels,
                         const std::string& source = "graph.json",
                         GraphJsonExtras* extras = nullptr);
SceneGraph readGraphJson(const std::filesystem::path& file,
                         const LabelSpace& labels = LabelSpace::psg(),
                         GraphJsonExtras* extras = nullptr);

}  // namespace g2n::io
