#include <gtest/gtest.h>

#include "g2n/io/atomic_file.hpp"
#include "g2n/pipeline/pipeline_config.hpp"

namespace g2n {
namespace {

TEST(PipelineConfig, DefaultFileEqualsBuiltInDefaults) {
  const auto path = std::filesystem::path(G2N_SOURCE_DIR) / "config" / "graph2nav.yaml";
  const auto parsed = parsePipelineConfigYaml(io::readFile(path), path.string());
  EXPECT_EQ(pipelineConfigToYaml(parsed), pipelineConfigToYaml(PipelineConfig{}));
}

TEST(PipelineConfig, RoundTripAndOverrides) {
  PipelineConfig c;
  c.map.voxel_size_m = 0.1;
  c.graph.relations = RelationSource::k3d;
  c.graph.geometry_only_predicates = {"on"};
  c.graph.regions.door_max_width_m = 1.5;
  const auto back = parsePipelineConfigYaml(pipelineConfigToYaml(c), "x.yaml");
  EXPECT_EQ(pipelineConfigToYaml(back), pipelineConfigToYaml(c));
  const auto partial = parsePipelineConfigYaml("graph:\n  no_fusion: true\n", "p.yaml");
  EXPECT_TRUE(partial.graph.no_fusion);
  EXPECT_DOUBLE_EQ(partial.map.voxel_size_m, PipelineConfig{}.map.voxel_size_m);
  EXPECT_NO_THROW(parsePipelineConfigYaml("", "empty.yaml"));
}

TEST(PipelineConfig, BadInputNamesFileLineAndKey) {
  auto expectError = [](const std::string& yaml, const std::string& needle) {
    try {
      parsePipelineConfigYaml(yaml, "c.yaml");
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("graph:\n  relations: maybe\n",
              "c.yaml:2: graph.relations: expected 2d, 3d or fused");
  expectError("map:\n  voxel_size_m: big\n", "c.yaml:2: map.voxel_size_m: expected a number");
  expectError("graph:\n  geometry:\n    on_gap: 1\n",
              "c.yaml:3: graph.geometry.on_gap: unknown key");
  expectError("colour: red\n", "c.yaml:1: colour: unknown key");
  expectError("graph: [1, 2]\n", "graph: expected a mapping");
  expectError("objects:\n  min_voxels: -3\n", "objects.min_voxels");
  expectError("map:\n  voxel_size_m: -1\n", "voxel_size_m");
  expectError("graph:\n  box_trim_fraction: 0.4\n", "box_trim_fraction");
  expectError("map: {\n", "c.yaml:");
}

}  // namespace
}  // namespace g2n
