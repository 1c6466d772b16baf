// Spark-DSG JSON: node ids, layers, one edge per unordered pair, predicates in metadata.
#include <gtest/gtest.h>

#include <set>

#include "g2n/io/spark_dsg.hpp"

namespace g2n {
namespace {

using nlohmann::json;

SceneGraph pairGraph() {
  const auto& labels = LabelSpace::psg();
  SceneGraph g;
  for (const auto& [id, cls] : std::vector<std::pair<ObjectId, const char*>>{
           {3, "chair"}, {4, "dining table"}, {7, "cup"}}) {
    ObjectNode o;
    o.id = id;
    o.class_id = labels.requireClass(cls);
    o.class_name = labels.className(o.class_id);
    o.name = labels.shortName(o.class_id) + "_" + std::to_string(id);
    o.centroid = Vec3(static_cast<double>(id), 1, 0.5);
    o.aabb.min = o.centroid - Vec3::Constant(0.2);
    o.aabb.max = o.centroid + Vec3::Constant(0.2);
    o.region = 1;
    g.upsertObject(o);
  }
  auto rel = [&](ObjectId s, const char* p, ObjectId o) {
    RelationEdge r;
    r.subject = s;
    r.object = o;
    r.predicate = labels.requirePredicate(p);
    r.predicate_name = p;
    r.confidence = 0.7;
    return r;
  };
  // Both directions of (3,4) must end up in one edge.
  g.setRelations({rel(3, "beside", 4), rel(4, "beside", 3), rel(7, "on", 4)});
  g.setRegions({RegionNode{1, RegionKind::kRoom, "office", {{0, 0}, {9, 0}, {9, 3}}, {3, 4, 7}},
                RegionNode{2, RegionKind::kRoom, "kitchen", {{9, 0}, {12, 0}, {12, 3}}, {}}},
               {RegionConnection{1, 2, "door", std::nullopt, Vec3(9, 1.5, 0)}});
  return g;
}

TEST(SparkDsg, NodeIdsCarryThePrefix) {
  const auto id = io::sparkNodeId('O', 42);
  EXPECT_EQ(id, (std::uint64_t{'O'} << 56) | 42u);
  EXPECT_EQ(io::sparkNodePrefix(id), 'O');
  EXPECT_EQ(io::sparkNodeIndex(id), 42u);
  EXPECT_THROW(io::sparkNodeId('O', 1ULL << 56), std::out_of_range);
}

TEST(SparkDsg, Structure) {
  const json doc = io::sceneGraphToSparkDsg(pairGraph(), LabelSpace::psg());
  EXPECT_EQ(doc["SPARK_DSG_header"]["project_name"], "main");
  EXPECT_EQ(doc["layer_ids"], json({2, 4, 5}));
  EXPECT_EQ(doc["directed"], false);
  EXPECT_EQ(doc["metadata"]["label_space"]["classes"].size(), LabelSpace::psg().numClasses());
  EXPECT_EQ(doc["metadata"]["label_space"]["predicates"].size(), LabelSpace::psg().numPredicates());

  std::map<std::uint64_t, int> layer_of;
  for (const auto& n : doc["nodes"]) {
    const auto id = n["id"].get<std::uint64_t>();
    EXPECT_TRUE(layer_of.emplace(id, n["layer"].get<int>()).second) << "duplicate node id";
    const char p = io::sparkNodePrefix(id);
    const int layer = n["layer"];
    EXPECT_EQ(layer, p == 'O' ? 2 : p == 'R' ? 4 : 5);
    const auto& bb = n["attributes"]["bounding_box"];
    EXPECT_EQ(bb["type"], "AABB");
    for (int a = 0; a < 3; ++a) EXPECT_LE(bb["min"][a].get<double>(), bb["max"][a].get<double>());
    EXPECT_TRUE(n["attributes"].contains("semantic_label"));
  }
  EXPECT_EQ(layer_of.size(), 3u + 2u + 1u);

  std::set<std::pair<std::uint64_t, std::uint64_t>> pairs;
  std::size_t object_edges = 0;
  for (const auto& e : doc["edges"]) {
    const auto s = e["source"].get<std::uint64_t>(), t = e["target"].get<std::uint64_t>();
    ASSERT_TRUE(layer_of.count(s) && layer_of.count(t));
    EXPECT_TRUE(pairs.insert({std::min(s, t), std::max(s, t)}).second) << "two edges for a pair";
    EXPECT_EQ(e["info"]["type"], "EdgeAttributes");
    if (layer_of[s] == 2 && layer_of[t] == 2) {
      ++object_edges;
      const auto& preds = e["info"]["metadata"]["predicates"];
      if (io::sparkNodeIndex(std::min(s, t)) == 3) {
        ASSERT_EQ(preds.size(), 2u);  // both directions of chair/table
        EXPECT_EQ(preds[0]["predicate"], "beside");
      } else {
        ASSERT_EQ(preds.size(), 1u);
        EXPECT_EQ(preds[0]["predicate"], "on");
        EXPECT_EQ(preds[0]["subject"], io::sparkNodeId('O', 7));
      }
    }
  }
  EXPECT_EQ(object_edges, 2u);
  // region→object (3), site→region (2), region–region (1), object pairs (2)
  EXPECT_EQ(doc["edges"].size(), 3u + 2u + 1u + 2u);
}

}  // namespace
}  // namespace g2n
