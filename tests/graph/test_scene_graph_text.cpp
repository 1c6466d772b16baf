#include <gtest/gtest.h>

#include "g2n/graph/scene_graph_text.hpp"

namespace g2n {
namespace {

ObjectNode object(ObjectId id, const std::string& name, double x, double y, RegionId region,
                  bool large = true) {
  ObjectNode o;
  o.id = id;
  o.name = name;
  o.centroid = Vec3(x, y, 0.4);
  o.region = region;
  o.is_large = large;
  return o;
}

SceneGraph twoRooms() {
  SceneGraph g;
  g.upsertObject(object(3, "chair_3", 1.2, 0.8, 1));
  g.upsertObject(object(1, "dining_table_1", 1.5, 1.0, 1));
  g.upsertObject(object(5, "cup_5", 1.5, 1.1, 1, false));
  g.upsertObject(object(7, "refrigerator_7", 8.0, 1.0, 2));
  g.upsertObject(object(9, "bottle_9", 20.0, 1.0, 99, false));  // region not in the graph
  RegionNode a{1, RegionKind::kRoom, "dining room", {}, {3, 1, 5}};
  RegionNode b{2, RegionKind::kRoom, "kitchen", {}, {7}};
  RegionConnection c{1, 2, "door", 11, Vec3(6.0, 2.4, 1.0)};
  g.setRegions({a, b}, {c});
  RelationEdge r;
  r.subject = 3;
  r.object = 1;
  r.predicate_name = "beside";
  r.confidence = 0.8;
  RelationEdge low = r;
  low.subject = 5;
  low.predicate_name = "on";
  low.confidence = 0.2;
  g.setRelations({r, low});
  return g;
}

TEST(SceneGraphText, RegionBlockListsObjectsDoorsAndRelations) {
  const auto g = twoRooms();
  const std::string text = describeRegion(g, 1);
  EXPECT_EQ(text,
            "Region: dining room (room 1)\n"
            "Objects:\n"
            "chair_3 (1.20, 0.80)\n"
            "dining_table_1 (1.50, 1.00)\n"
            "cup_5 (1.50, 1.10)\n"
            "Doors:\n"
            "door to kitchen (6.00, 2.40)\n"
            "Relations:\n"
            "chair_3 beside dining_table_1\n"
            "cup_5 on dining_table_1");
}

TEST(SceneGraphText, OptionsSwitchSectionsOff) {
  const auto g = twoRooms();
  SceneGraphTextOptions opt;
  opt.include_relations = false;
  opt.include_small_objects = false;
  const std::string text = describeRegion(g, 1, opt);
  EXPECT_EQ(text.find("Relations:"), std::string::npos);
  EXPECT_EQ(text.find("cup_5"), std::string::npos);
  EXPECT_NE(text.find("door to kitchen"), std::string::npos);
  opt.include_relations = true;
  opt.include_small_objects = true;
  opt.min_relation_confidence = 0.5;
  const std::string filtered = describeRegion(g, 1, opt);
  EXPECT_NE(filtered.find("chair_3 beside dining_table_1"), std::string::npos);
  EXPECT_EQ(filtered.find("cup_5 on"), std::string::npos);
  opt.include_doors = false;
  EXPECT_EQ(describeRegion(g, 1, opt).find("Doors:"), std::string::npos);
}

// 2D small-object evidence on a large object (a cup the 2D graphs put on the table, no 3D object)
// is a relation line, in the Relations section only; a class an edge already names is not repeated.
TEST(SceneGraphText, SmallObjectEvidenceIsARelationLine) {
  auto g = twoRooms();
  ObjectNode table = *g.findObject(1);
  table.small_objects.push_back(SmallObjectEvidence{41, "cup", 0, "on", 3});
  table.small_objects.push_back(SmallObjectEvidence{63, "laptop", 0, "on", 2});
  g.upsertObject(table);
  ObjectNode cup = *g.findObject(5);
  cup.class_name = "cup";
  g.upsertObject(cup);
  SceneGraphTextOptions opt;
  opt.include_small_objects = false;  // SayNav's large-object lines
  const std::string text = describeRegion(g, 1, opt);
  EXPECT_NE(text.find("Relations:\nchair_3 beside dining_table_1\ncup on dining_table_1\n"
                      "laptop on dining_table_1"),
            std::string::npos)
      << text;
  opt.include_small_objects = true;  // cup_5 is listed and related: no second "cup on" line
  const std::string all = describeRegion(g, 1, opt);
  EXPECT_NE(all.find("cup_5 on dining_table_1"), std::string::npos) << all;
  EXPECT_EQ(all.find("\ncup on dining_table_1"), std::string::npos) << all;
  opt.include_relations = false;
  EXPECT_EQ(describeRegion(g, 1, opt).find("laptop"), std::string::npos);
}

TEST(SceneGraphText, WholeGraphHasEveryRegionAndUnassigned) {
  const auto g = twoRooms();
  const std::string text = describeSceneGraph(g);
  EXPECT_NE(text.find("Region: kitchen (room 2)\nObjects:\nrefrigerator_7 (8.00, 1.00)\n"
                      "Doors:\ndoor to dining room (6.00, 2.40)"),
            std::string::npos);
  EXPECT_NE(text.find("Region: unassigned\nObjects:\nbottle_9 (20.00, 1.00)"), std::string::npos);
  EXPECT_LT(text.find("dining room (room 1)"), text.find("kitchen (room 2)"));
}

TEST(SceneGraphText, BadInput) {
  const auto g = twoRooms();
  EXPECT_THROW(describeRegion(g, 42), std::out_of_range);
  SceneGraphTextOptions opt;
  opt.precision = -1;
  EXPECT_THROW(describeSceneGraph(g, opt), std::invalid_argument);
  EXPECT_EQ(describeSceneGraph(SceneGraph{}), "");
}

}  // namespace
}  // namespace g2n
