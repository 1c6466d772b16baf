// GraphBuilder, fused relations: a table whose voxel cluster took in a sheet of bled voxels on the
// side where a chair stands. The 2D graphs say "chair in front of table" in every keyframe; the
// fused graph must keep that instead of reading the stretched hull as "chair in table".
#include <gtest/gtest.h>

#include "g2n/graph/graph_builder.hpp"
#include "graph/voxel_objects.hpp"

namespace g2n {
namespace {

using test::objectOfVoxels;
using test::voxelBlock;
using VoxelIndex = test::VoxelObjectIndex;

TEST(GraphBuilderFusion, BledTableHullDoesNotSwallowTheChairInFrontOfIt) {
  const auto& labels = LabelSpace::psg();
  const ClassId chair_c = labels.requireClass("chair");
  const ClassId table_c = labels.requireClass("dining table");
  const PredicateId front = labels.requirePredicate("in front of");

  // Table: x 0..1.6 m, y 0..0.9 m, a 5 cm top at 0.70..0.75 m on four legs.
  auto table_voxels = voxelBlock({0, 0, 14}, 32, 18, 1);
  for (const VoxelKey leg :
       {VoxelKey{0, 0, 0}, VoxelKey{30, 0, 0}, VoxelKey{0, 16, 0}, VoxelKey{30, 16, 0}}) {
    const auto l = voxelBlock(leg, 2, 2, 14);
    table_voxels.insert(table_voxels.end(), l.begin(), l.end());
  }
  // Chair: x 1.75..2.2 m, y 0.2..0.65 m, up to 0.9 m; a thin bled sheet of table-class voxels
  // lies on its far side (x 2.2 m), so the table's hull reaches over the whole chair.
  const auto chair_voxels = voxelBlock({35, 4, 0}, 9, 9, 18);
  const auto sheet = voxelBlock({44, 6, 4}, 1, 4, 6);
  table_voxels.insert(table_voxels.end(), sheet.begin(), sheet.end());
  VoxelIndex index;
  index.add(objectOfVoxels(1, chair_c, chair_voxels));
  index.add(objectOfVoxels(2, table_c, table_voxels));
  ASSERT_GT(index.objects().at(2).aabb.max.x(), index.objects().at(1).aabb.max.x());

  auto run = [&](double trim) {
    GraphBuilderConfig cfg;
    cfg.box_trim_fraction = trim;
    return test::pairGraph(cfg, labels, index, front, 7);
  };

  const SceneGraph trimmed = run(0.04);
  ASSERT_EQ(trimmed.objects().size(), 2u);
  // The table's node box ends at its own edge, not at the bled sheet.
  EXPECT_NEAR(trimmed.objects().at(2).aabb.max.x(), 1.6, 1e-9);
  ASSERT_EQ(trimmed.relations().size(), 1u);
  const RelationEdge& e = trimmed.relations().front();
  EXPECT_EQ(e.subject, 1u);
  EXPECT_EQ(e.object, 2u);
  EXPECT_EQ(e.predicate_name, "in front of");

  // On the raw hull the chair sits inside the table's box: geometry vetoes the 2D vote (chair
  // and table "stacked") and asserts "in" instead. This is the failure the trimmed box prevents.
  const SceneGraph hull = run(0.0);
  ASSERT_FALSE(hull.relations().empty());
  EXPECT_NE(hull.relations().front().predicate_name, "in front of");
}

}  // namespace
}  // namespace g2n
