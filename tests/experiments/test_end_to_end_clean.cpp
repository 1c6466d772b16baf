// End to end on a small simulated sequence (issue 4, "What must be shown"): simulate a two-room
// world with the `clean` 2D profile, run the whole pipeline (with its loop closures) and evaluate
// against the simulator's ground truth: >= 90 % of the large objects in view found with the right
// class and the centroid within 0.3 m, the true relations among them recovered, and the regions
// are the world's rooms.
#include <gtest/gtest.h>

#include <fstream>

#include "g2n/eval/evaluation.hpp"
#include "g2n/experiments/paper_tables.hpp"
#include "g2n/io/sequence.hpp"
#include "g2n/sim/simulate.hpp"
#include "support/test_support.hpp"

namespace g2n {
namespace {

namespace fs = std::filesystem;

// Two rooms joined by a door; large furniture with "in front of" / "on" relations among it.
constexpr const char* kWorld = R"(name: two_rooms
indoor: true
wall_height: 2.7
regions:
  - name: kitchen
    min: [0, 0]
    max: [5, 4]
    ground: floor-wood
    groups:
      - class: dining table
        count: 1
        placement: center
        size: [0.9, 1.6, 0.74]
        children:
          - {class: chair, relation: in front of, count: 2}
      - {class: refrigerator, count: 1, placement: wall}
      - {class: potted plant, count: 1, placement: wall}
  - name: living room
    min: [5, 0]
    max: [10, 4]
    ground: floor-other-merged
    groups:
      - {class: couch, count: 1, placement: wall}
      - class: shelf
        count: 1
        placement: wall
      - {class: tv, count: 1, placement: wall_mounted}
doors:
  - {between: [kitchen, living room], width: 1.0, offset: 0.5}
)";

class EndToEndClean : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    const fs::path world = dir_->path() / "two_rooms.yaml";
    std::ofstream(world) << kWorld;
    sim::SimulateOptions o;
    o.world = world.string();
    o.seed = 3;
    o.noise = "clean";
    // Quarter VGA keeps the test short; the pipeline's voxel size (5 cm) is unchanged.
    PinholeIntrinsics& in = o.camera.intrinsics;
    in.width /= 2;
    in.height /= 2;
    in.fx /= 2;
    in.fy /= 2;
    in.cx = (in.cx + 0.5) / 2 - 0.5;
    in.cy = (in.cy + 0.5) / 2 - 0.5;
    summary_ = sim::simulate(o, dir_->path() / "seq");
    auto runs = experiments::runPipelines(dir_->path() / "seq", {PipelineConfig{}}, {});
    graph_ = new SceneGraph(std::move(runs.at(0).graph));
    const io::SequenceReader reader(dir_->path() / "seq");
    gt_ = new io::GroundTruth(*reader.groundTruth());
    report_ = new eval::EvalReport(
        eval::evaluate(*gt_, *graph_, std::nullopt, reader.info().rig, eval::EvalConfig{}));
  }
  static void TearDownTestSuite() {
    delete report_;
    delete gt_;
    delete graph_;
    delete dir_;
  }
  static test::TempDir* dir_;
  static sim::SimulateSummary summary_;
  static SceneGraph* graph_;
  static io::GroundTruth* gt_;
  static eval::EvalReport* report_;
};
test::TempDir* EndToEndClean::dir_ = nullptr;
sim::SimulateSummary EndToEndClean::summary_;
SceneGraph* EndToEndClean::graph_ = nullptr;
io::GroundTruth* EndToEndClean::gt_ = nullptr;
eval::EvalReport* EndToEndClean::report_ = nullptr;

TEST_F(EndToEndClean, FindsLargeObjectsWithClassAndCentroid) {
  const auto& m = report_->objects;
  ASSERT_GE(m.gt_objects, 6u) << "the world's large objects must be in view";
  std::size_t good = 0;
  std::string matches;
  for (const auto& match : m.matches) {
    if (match.same_class && match.error_m <= 0.3) ++good;
    const auto& n = graph_->objects().at(match.estimate);
    matches += "\n  gt " + std::to_string(match.gt_instance) + " -> " + n.class_name + " " +
               std::to_string(match.estimate) + ": " + std::to_string(match.error_m) + " m" +
               (match.same_class ? "" : " (other class)");
  }
  EXPECT_GE(static_cast<double>(good), 0.9 * static_cast<double>(m.gt_objects))
      << good << " of " << m.gt_objects << " large objects found with class and centroid"
      << matches;
  // Not over-segmented: no more graph objects than 1.5x the true ones.
  EXPECT_LE(static_cast<double>(m.estimated), 1.5 * static_cast<double>(m.gt_objects))
      << m.estimated << " large graph objects for " << m.gt_objects << " true ones";
}

TEST_F(EndToEndClean, RecoversTrueRelationsAmongLargeObjects) {
  const auto& r = report_->relations;
  ASSERT_GE(r.gt_relations, 2u);
  std::string outcomes;
  for (const auto& o : r.outcomes) {
    outcomes += "\n  " + o.gt.predicate_name + ": " + (o.label ? *o.label : std::string("none")) +
                (o.subject && o.object ? "" : " (an end unmatched)");
  }
  EXPECT_GE(r.accuracy, 0.8) << r.correct << " of " << r.gt_relations << " true relations"
                             << outcomes;
}

TEST_F(EndToEndClean, RegionsAreTheWorldsRooms) {
  const auto& g = report_->regions;
  EXPECT_EQ(g.gt_regions, 2u);
  EXPECT_EQ(g.regions, g.gt_regions);
  EXPECT_EQ(g.gt_regions_covered, g.gt_regions);
  std::set<std::uint64_t> mapped;
  for (const auto& [region, truth] : g.region_map) {
    ASSERT_TRUE(truth.has_value()) << "graph region " << region << " maps to no room";
    mapped.insert(*truth);
  }
  EXPECT_EQ(mapped.size(), g.gt_regions) << "two graph regions map to one room";
  EXPECT_EQ(g.connections_found, g.gt_connections);
  EXPECT_GE(g.object_region_accuracy, 0.9);
}

}  // namespace
}  // namespace g2n
