// GraphBuilder, fused relations: one car estimate spans two neighbouring parked cars (an
// over-merged object), so the other car's estimate lies inside its box. The 2D graphs say "beside"
// in every keyframe; the fused graph must keep it instead of the geometric "car in car", which is
// not physically possible (geometric_relations.hpp, `in`).
#include <gtest/gtest.h>

#include "g2n/graph/graph_builder.hpp"
#include "graph/voxel_objects.hpp"

namespace g2n {
namespace {

using test::objectOfVoxels;
using VoxelIndex = test::VoxelObjectIndex;

// A sparse lattice of voxels (every `step`-th key from `offset`) filling [lo, lo + n) per axis:
// the box of a large object without a quarter of a million voxels.
std::vector<VoxelKey> lattice(VoxelKey lo, VoxelKey n, int step, int offset) {
  std::vector<VoxelKey> out;
  for (int x = offset; x < n.x; x += step)
    for (int y = offset; y < n.y; y += step)
      for (int z = offset; z < n.z; z += step) out.push_back({lo.x + x, lo.y + y, lo.z + z});
  return out;
}

SceneGraph runCars(const LabelSpace& labels, ClassId second_class, PredicateId predicate_2d,
                   RelationSource source) {
  const ClassId car = labels.requireClass("car");
  // Merged estimate: two cars side by side along x, 4.4 m x 4.6 m x 1.5 m. The second car's own
  // estimate: x 2.5..4.3 m, y 0.1..4.5 m, inside the merged box.
  VoxelIndex index;
  index.add(objectOfVoxels(2, car, lattice({0, 0, 0}, {88, 92, 30}, 4, 0)));
  index.add(objectOfVoxels(1, second_class, lattice({50, 2, 0}, {36, 88, 28}, 4, 2)));
  GraphBuilderConfig cfg;
  cfg.relations = source;
  return test::pairGraph(cfg, labels, index, predicate_2d);
}

TEST(GeometricInFusion, MergedCarEstimateDoesNotHoldItsNeighbour) {
  const auto& labels = LabelSpace::psg();
  const ClassId car = labels.requireClass("car");
  const PredicateId beside = labels.requirePredicate("beside");
  const SceneGraph fused = runCars(labels, car, beside, RelationSource::kFused);
  ASSERT_EQ(fused.objects().size(), 2u);
  ASSERT_EQ(fused.relations().size(), 1u);
  EXPECT_EQ(fused.relations().front().predicate_name, "beside");
  // Geometry alone says nothing about the pair (neither beside, overlapping, nor in).
  const SceneGraph geometric = runCars(labels, car, beside, RelationSource::k3d);
  for (const auto& e : geometric.relations()) EXPECT_NE(e.predicate_name, "in");
}

TEST(GeometricInFusion, SizeAloneWithholdsInButDoesNotVetoIt) {
  // The same boxes with a motorcycle inside (another class): the outer box is no wider than it
  // along y (4.45 m against 4.25 m, under in_min_container_ratio), so geometry does not assert
  // `in` and the 2D beside stands; but it is not narrower either, so a 2D "in" is not vetoed.
  const auto& labels = LabelSpace::psg();
  const ClassId moto = labels.requireClass("motorcycle");
  const SceneGraph fused =
      runCars(labels, moto, labels.requirePredicate("beside"), RelationSource::kFused);
  ASSERT_EQ(fused.relations().size(), 1u);
  EXPECT_EQ(fused.relations().front().predicate_name, "beside");
  const SceneGraph voted_in =
      runCars(labels, moto, labels.requirePredicate("in"), RelationSource::kFused);
  ASSERT_EQ(voted_in.relations().size(), 1u);
  EXPECT_EQ(voted_in.relations().front().predicate_name, "in");
}

}  // namespace
}  // namespace g2n
