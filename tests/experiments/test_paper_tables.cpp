// paper-tables: the parallel pipeline runner equals a sequential run, the simulator's
// gt/frames.jsonl agrees with its psg/ frames, and a tiny end-to-end run writes its outputs.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "g2n/eval/keyframe_relations_2d.hpp"
#include "g2n/experiments/paper_tables.hpp"
#include "g2n/io/graph_json.hpp"
#include "g2n/sim/simulate.hpp"
#include "support/test_support.hpp"

namespace g2n::experiments {
namespace {

namespace fs = std::filesystem;

// A short lab sequence, simulated once for the whole suite.
const fs::path& labSequence() {
  static test::TempDir dir;
  static const fs::path seq = [] {
    sim::SimulateOptions o;
    o.world = "lab";
    o.seed = 2;
    o.length_m = 2.5;
    o.max_keyframes = 10;  // short: six pipeline runs in the parallel test
    sim::simulate(o, dir / "lab", nullptr);
    return dir / "lab";
  }();
  return seq;
}

std::vector<PipelineConfig> variantConfigs() {
  std::vector<PipelineConfig> configs;
  for (const auto v : relationVariants()) {
    PipelineConfig c;
    c.graph.relations = v;
    configs.push_back(c);
  }
  return configs;
}

TEST(PaperTables, ParallelPipelinesEqualASequentialRun) {
  const auto parallel = runPipelines(labSequence(), variantConfigs(), nullptr);
  std::vector<SequenceRun> sequential;
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    sequential = runPipelines(labSequence(), variantConfigs(), nullptr);
  }
  ASSERT_EQ(parallel.size(), 3u);
  for (std::size_t v = 0; v < parallel.size(); ++v) {
    EXPECT_GT(parallel[v].graph.objects().size(), 0u);
    EXPECT_EQ(io::graphToJson(parallel[v].graph, LabelSpace::psg()).dump(),
              io::graphToJson(sequential[v].graph, LabelSpace::psg()).dump())
        << "variant " << v;
    EXPECT_EQ(eval::formatObservations(parallel[v].observations),
              eval::formatObservations(sequential[v].observations));
  }
}

// A short lab sequence with frequent loop closures (each batch corrects every keyframe so far).
const fs::path& labSequenceWithClosures() {
  static test::TempDir dir;
  static const fs::path seq = [] {
    sim::SimulateOptions o;
    o.world = "lab";
    o.seed = 3;
    o.length_m = 4.0;
    o.max_keyframes = 14;
    o.slam.loop_radius_m = 100.0;
    o.slam.loop_max_yaw_deg = 180.0;
    o.slam.loop_min_separation = 4;
    o.slam.loop_min_gap = 4;
    const auto summary = sim::simulate(o, dir / "lab", nullptr);
    EXPECT_GE(summary.loop_closures, 2u);
    return dir / "lab";
  }();
  return seq;
}

// The three relation variants share one map in runPipelines; each equals a pipeline of its own.
TEST(PaperTables, VariantsOnOneMapEqualSeparatePipelines) {
  const auto configs = variantConfigs();
  const auto shared = runPipelines(labSequenceWithClosures(), configs, nullptr);
  ASSERT_EQ(shared.size(), configs.size());
  for (std::size_t v = 0; v < configs.size(); ++v) {
    const auto alone = runPipelines(labSequenceWithClosures(), {configs[v]}, nullptr);
    ASSERT_EQ(alone.size(), 1u);
    EXPECT_GT(alone[0].graph.objects().size(), 0u);
    EXPECT_EQ(io::graphToJson(shared[v].graph, LabelSpace::psg()).dump(),
              io::graphToJson(alone[0].graph, LabelSpace::psg()).dump())
        << "variant " << v;
    EXPECT_EQ(eval::formatObservations(shared[v].observations),
              eval::formatObservations(alone[0].observations));
  }
  // A config that differs on the mapping side gets a pipeline of its own.
  auto mixed = configs;
  mixed[1].map.voxel_size_m = 0.08;
  const auto runs = runPipelines(labSequenceWithClosures(), mixed, nullptr);
  const auto coarse = runPipelines(labSequenceWithClosures(), {mixed[1]}, nullptr);
  EXPECT_EQ(io::graphToJson(runs[1].graph, LabelSpace::psg()).dump(),
            io::graphToJson(coarse[0].graph, LabelSpace::psg()).dump());
  EXPECT_EQ(io::graphToJson(runs[2].graph, LabelSpace::psg()).dump(),
            io::graphToJson(shared[2].graph, LabelSpace::psg()).dump());
}

TEST(PaperTables, FrameTruthMatchesThePsgFrames) {
  const auto k = eval::loadKeyframeRelations2D(labSequence());
  ASSERT_TRUE(k);
  const io::SequenceReader reader(labSequence());
  ASSERT_EQ(k->size(), reader.size());
  std::size_t visible = 0, related = 0;
  for (const auto& f : *k) {
    visible += f.visible.size();
    for (const auto& r : f.relations) {
      if (r.subject != 0 && r.object != 0) ++related;
    }
  }
  EXPECT_GT(visible, reader.size());
  EXPECT_GT(related, 0u);
}

}  // namespace
}  // namespace g2n::experiments
