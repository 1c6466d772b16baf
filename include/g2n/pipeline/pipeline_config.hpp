#pragma once
// PipelineConfig ↔ YAML (config/graph2nav.yaml is the default run config). Parsing works on text
// so the pipeline stays free of file I/O; the CLI reads the file.
//
// Layout: top-level sections projector, map, objects, graph (with graph.geometry and
// graph.regions) plus region_interval; keys are the struct field names. Every key is optional
// (defaults apply); unknown keys and mistyped values are errors.

#include <string>

#include "g2n/pipeline/graph2nav.hpp"

namespace g2n {

// Applies the YAML document on top of `base`. Throws std::invalid_argument
// "<source>:<line>: <section.key>: <problem>" on unknown keys, wrong types or invalid values
// (the result is validated).
PipelineConfig parsePipelineConfigYaml(const std::string& yaml_text, const std::string& source,
                                       const PipelineConfig& base = {});
// Every field, in the same layout (parsing the result gives the same config).
std::string pipelineConfigToYaml(const PipelineConfig& config);

std::optional<RelationSource> relationSourceFromString(std::string_view s);

}  // namespace g2n
