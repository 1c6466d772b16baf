#include <gtest/gtest.h>

#include "g2n/graph/regions.hpp"

namespace g2n {
namespace {

constexpr double kVoxel = 0.1;

struct VoxelWorld {
  double voxel = kVoxel;
  std::vector<RegionVoxel> voxels;
  void fill(const LabelSpace& labels, const char* cls, Vec3 lo, Vec3 hi) {
    const ClassId c = labels.requireClass(cls);
    for (double x = lo.x(); x < hi.x() - 1e-9; x += voxel) {
      for (double y = lo.y(); y < hi.y() - 1e-9; y += voxel) {
        for (double z = lo.z(); z < hi.z() - 1e-9; z += voxel) {
          voxels.push_back({voxelKeyOf(Vec3(x, y, z) + Vec3::Constant(voxel / 2), 1.0 / voxel), c});
        }
      }
    }
  }
};

ObjectNode node(ObjectId id, const char* cls, Vec3 c) {
  const auto& labels = LabelSpace::psg();
  ObjectNode o;
  o.id = id;
  o.class_id = labels.requireClass(cls);
  o.class_name = labels.className(o.class_id);
  o.centroid = c;
  return o;
}

TEST(Regions, RoomsCutAtTheDoorOpening) {
  const auto& labels = LabelSpace::psg();
  VoxelWorld w;
  w.fill(labels, "floor-wood", {0, 0, -0.1}, {10, 5, 0});
  w.fill(labels, "wall-other-merged", {-0.1, -0.1, 0}, {10.1, 0, 2});
  w.fill(labels, "wall-other-merged", {-0.1, 5, 0}, {10.1, 5.1, 2});
  w.fill(labels, "wall-other-merged", {-0.1, 0, 0}, {0, 5, 2});
  w.fill(labels, "wall-other-merged", {10, 0, 0}, {10.1, 5, 2});
  w.fill(labels, "wall-other-merged", {6, 0, 0}, {6.1, 2, 2});
  w.fill(labels, "wall-other-merged", {6, 3, 0}, {6.1, 5, 2});
  std::map<ObjectId, ObjectNode> objects{{1, node(1, "bed", {8, 1, 0.3})},
                                         {2, node(2, "oven", {1, 4, 0.5})},
                                         {3, node(3, "toilet", {30, 30, 0})}};  // off the map
  const RegionSegmenter seg(RegionConfig{}, labels);
  const auto r = seg.segment(w.voxels, kVoxel, objects);
  ASSERT_EQ(r.regions.size(), 2u);
  EXPECT_EQ(r.regions[0].name, "kitchen");
  EXPECT_EQ(r.regions[1].name, "bedroom");
  EXPECT_EQ(r.regions[0].kind, RegionKind::kRoom);
  EXPECT_NEAR(r.regions[0].area_m2, 30.0, 3.0);
  EXPECT_EQ(r.object_region.at(1), r.regions[1].id);
  EXPECT_EQ(r.object_region.at(2), r.regions[0].id);
  EXPECT_FALSE(r.object_region.count(3));
  ASSERT_EQ(r.connections.size(), 1u);
  EXPECT_EQ(r.connections[0].via, "door");
  EXPECT_NEAR(r.connections[0].position.y(), 2.5, 0.3);
  EXPECT_NEAR(r.connections[0].position.x(), 6.05, 0.3);
  // Polygons cover the rooms.
  EXPECT_TRUE(pointInPolygon(Vec2(3, 2.5), r.regions[0].polygon));
  EXPECT_FALSE(pointInPolygon(Vec2(8, 2.5), r.regions[0].polygon));
  // Deterministic whatever the voxel order.
  auto shuffled = w.voxels;
  std::reverse(shuffled.begin(), shuffled.end());
  const auto again = seg.segment(shuffled, kVoxel, objects);
  ASSERT_EQ(again.regions.size(), 2u);
  EXPECT_EQ(again.regions[1].polygon, r.regions[1].polygon);
}

void expectRoadCutsAreas(double voxel_size) {
  const auto& labels = LabelSpace::psg();
  VoxelWorld w;
  w.voxel = voxel_size;
  w.fill(labels, "grass-merged", {0, 0, -0.1}, {10, 8, 0});
  w.fill(labels, "road", {0, 8, -0.1}, {10, 12, 0});
  w.fill(labels, "pavement-merged", {0, 12, -0.1}, {10, 20, 0});
  std::map<ObjectId, ObjectNode> objects{{5, node(5, "car", {5, 15, 0.7})}};
  const auto r = RegionSegmenter(RegionConfig{}, labels).segment(w.voxels, voxel_size, objects);
  ASSERT_EQ(r.regions.size(), 3u);
  std::map<std::string, RegionId> by_name;
  for (const auto& g : r.regions) {
    EXPECT_EQ(g.kind, RegionKind::kArea);
    by_name[g.name] = g.id;
  }
  ASSERT_TRUE(by_name.count("road"));
  ASSERT_TRUE(by_name.count("parking lot"));
  ASSERT_TRUE(by_name.count("area 1"));
  bool across = false;
  for (const auto& c : r.connections) {
    if (c.via == "road") {
      across = true;
      EXPECT_NEAR(c.position.y(), 10.0, 1.0);
      EXPECT_EQ(std::set<RegionId>({c.a, c.b}),
                std::set<RegionId>({by_name["parking lot"], by_name["area 1"]}));
    }
  }
  EXPECT_TRUE(across);
}

TEST(Regions, RoadCutsAreasAndConnectsAcross) { expectRoadCutsAreas(kVoxel); }

// LiDAR maps use voxels coarser than the region grid (map.voxel_size_m: auto gives 0.2 m on the
// outdoor tours); one voxel per 2 x 2 cells must not leave the unobserved cells between them
// open to the map's edge, which left no free space and no region at all.
TEST(Regions, VoxelsCoarserThanTheGridGiveTheSameAreas) { expectRoadCutsAreas(0.2); }

// A cell whose columns hold several ground classes takes the most frequent one (ties: the lower
// class id): a strip of stacked road and grass voxels is a road, cutting the grass in two, only
// where road wins the cell.
std::size_t regionsWithMixedStrip(int road_layers, int grass_layers) {
  const auto& labels = LabelSpace::psg();
  VoxelWorld w;
  w.fill(labels, "grass-merged", {0, 0, -0.1}, {10, 8, 0});
  w.fill(labels, "grass-merged", {0, 12, -0.1}, {10, 20, 0});
  double z = 0.0;
  for (int i = 0; i < road_layers; ++i, z -= kVoxel)
    w.fill(labels, "road", {0, 8, z - kVoxel}, {10, 12, z});
  for (int i = 0; i < grass_layers; ++i, z -= kVoxel)
    w.fill(labels, "grass-merged", {0, 8, z - kVoxel}, {10, 12, z});
  return RegionSegmenter(RegionConfig{}, labels).segment(w.voxels, kVoxel, {}).regions.size();
}

TEST(Regions, MixedGroundCellsTakeTheMostFrequentClass) {
  const auto& labels = LabelSpace::psg();
  ASSERT_LT(labels.requireClass("road"), labels.requireClass("grass-merged"));
  EXPECT_EQ(regionsWithMixedStrip(1, 0), 3u);  // grass, road, grass
  EXPECT_EQ(regionsWithMixedStrip(2, 1), 3u);
  EXPECT_EQ(regionsWithMixedStrip(1, 2), 1u);  // grass wins: one area
  EXPECT_EQ(regionsWithMixedStrip(2, 2), 3u);  // a tie goes to the lower id, road
}

TEST(Regions, EmptyAndBadConfig) {
  const auto& labels = LabelSpace::psg();
  EXPECT_TRUE(RegionSegmenter(RegionConfig{}, labels).segment({}, 0.05, {}).regions.empty());
  RegionConfig c;
  c.cell_size_m = 0;
  EXPECT_THROW(RegionSegmenter(c, labels), std::invalid_argument);
  EXPECT_EQ(convexHull({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}}).size(), 4u);
}

}  // namespace
}  // namespace g2n
