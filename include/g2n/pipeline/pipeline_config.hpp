#pragma once
// PipelineConfig ↔ YAML (config/graph2nav.yaml is the default run config). Parsing works on text
// so the pipeline stays free of file I/O; the CLI reads the file.
//
// Layout: top-level sections projector, map, objects, graph (with graph.geometry and
// graph.regions) plus region_interval; keys are the struct field names. Every key is optional
// (defaults apply); unknown keys and mistyped values are errors. `map.voxel_size_m: auto` (or the
// key left out) asks for the sensor's default voxel size (sensorDefaultVoxelSize below).

#include <string>
#include <vector>

#include "g2n/pipeline/graph2nav.hpp"

namespace g2n {

// Applies the YAML document on top of `base`. Throws std::invalid_argument
// "<source>:<line>: <section.key>: <problem>" on unknown keys, wrong types or invalid values
// (the result is validated).
// `voxel_size_auto`, when given, is set to whether map.voxel_size_m was left out or "auto" (then
// the result holds base's value, for the caller to replace with the sensor default).
PipelineConfig parsePipelineConfigYaml(const std::string& yaml_text, const std::string& source,
                                       const PipelineConfig& base = {},
                                       bool* voxel_size_auto = nullptr);
// Every field, in the same layout (parsing the result gives the same config).
std::string pipelineConfigToYaml(const PipelineConfig& config);

std::optional<RelationSource> relationSourceFromString(std::string_view s);

// ---- per-sensor voxel size (map.voxel_size_m: auto) ----
// RGB-D: 5 cm (depth pixels at 1-8 m lie millimetres to centimetres apart; 5 cm keeps chair legs
// and 0.3 m gaps between chairs). LiDAR-camera: the point spacing of the LiDAR at
// kLidarVoxelReferenceRangeM, so that an object's returns out to that range land in touching
// voxels and form one connected component (ObjectExtractor links 26-neighbours), clamped to
// [kRgbdVoxelSizeM, kLidarMaxVoxelSizeM]: above 0.2 m neighbouring objects a few decimetres
// apart (parked cars, a bench by a tree) share voxels.
inline constexpr double kRgbdVoxelSizeM = 0.05;
inline constexpr double kLidarVoxelReferenceRangeM = 10.0;
inline constexpr double kLidarMaxVoxelSizeM = 0.2;

// Mean angle (radians) between neighbouring returns of one LiDAR sweep, points in the LiDAR
// frame: the solid angle the returns cover (a 1-degree grid of directions, cells holding a return;
// sky and out-of-range directions return nothing and are not counted) over their number.
// std::nullopt for fewer than 100 usable points.
std::optional<double> lidarAngularSpacingRad(const std::vector<Vec3f>& points_L);

// The voxel size for map.voxel_size_m: auto. `first_sweep_L` is one sweep of the sequence (the
// first keyframe's points); used only for kLidarCamera. Throws std::invalid_argument when a
// LiDAR rig has no usable sweep (fewer than 100 points) to measure the spacing on.
double sensorDefaultVoxelSize(SensorKind kind, const std::vector<Vec3f>& first_sweep_L);

}  // namespace g2n
