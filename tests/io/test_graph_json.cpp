// graph2nav/1: round trip, validation against docs/graph2nav-1.schema.json, bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/graph_json.hpp"
#include "support/test_support.hpp"

namespace g2n {
namespace {

using nlohmann::json;

// A small JSON Schema checker for the keywords our schema uses: type, const, enum, required,
// properties, items, minItems, maxItems, minimum, maximum, exclusiveMinimum, minLength, $ref
// (to #/$defs/...). Returns the first violation as "path: problem", or "" when valid.
class SchemaChecker {
 public:
  explicit SchemaChecker(json schema) : root_(std::move(schema)) {}
  std::string check(const json& v) const { return check(v, root_, "$"); }

 private:
  static bool isType(const json& v, const std::string& t) {
    if (t == "object") return v.is_object();
    if (t == "array") return v.is_array();
    if (t == "string") return v.is_string();
    if (t == "integer") return v.is_number_integer();
    if (t == "number") return v.is_number();
    if (t == "boolean") return v.is_boolean();
    if (t == "null") return v.is_null();
    ADD_FAILURE() << "schema uses unknown type " << t;
    return false;
  }
  std::string check(const json& v, const json& s, const std::string& path) const {
    if (s.contains("$ref")) {
      const std::string ref = s["$ref"];
      const std::string prefix = "#/$defs/";
      if (ref.rfind(prefix, 0) != 0) return path + ": unsupported $ref " + ref;
      return check(v, root_.at("$defs").at(ref.substr(prefix.size())), path);
    }
    for (const auto& [key, value] : s.items()) {
      static const std::set<std::string> known{
          "$schema",   "$id",      "title",    "description", "type",
          "const",     "enum",     "required", "properties",  "items",
          "minItems",  "maxItems", "minimum",  "maximum",     "exclusiveMinimum",
          "minLength", "$defs"};
      if (!known.count(key)) return path + ": checker does not know keyword " + key;
    }
    if (s.contains("type")) {
      bool ok = false;
      if (s["type"].is_array()) {
        for (const auto& t : s["type"]) ok = ok || isType(v, t);
      } else {
        ok = isType(v, s["type"]);
      }
      if (!ok) return path + ": expected type " + s["type"].dump() + ", got " + v.dump();
    }
    if (s.contains("const") && v != s["const"]) return path + ": expected " + s["const"].dump();
    if (s.contains("enum")) {
      bool ok = false;
      for (const auto& e : s["enum"]) ok = ok || v == e;
      if (!ok) return path + ": " + v.dump() + " not in " + s["enum"].dump();
    }
    if (v.is_number()) {
      const double d = v.get<double>();
      if (s.contains("minimum") && d < s["minimum"].get<double>()) return path + ": below minimum";
      if (s.contains("maximum") && d > s["maximum"].get<double>()) return path + ": above maximum";
      if (s.contains("exclusiveMinimum") && d <= s["exclusiveMinimum"].get<double>()) {
        return path + ": not above exclusiveMinimum";
      }
    }
    if (v.is_string() && s.contains("minLength") &&
        v.get<std::string>().size() < s["minLength"].get<std::size_t>()) {
      return path + ": too short";
    }
    if (v.is_object()) {
      if (s.contains("required")) {
        for (const auto& k : s["required"]) {
          if (!v.contains(k.get<std::string>())) return path + ": missing " + k.get<std::string>();
        }
      }
      if (s.contains("properties")) {
        for (const auto& [k, sub] : s["properties"].items()) {
          if (v.contains(k)) {
            if (auto e = check(v[k], sub, path + "." + k); !e.empty()) return e;
          }
        }
      }
    }
    if (v.is_array()) {
      if (s.contains("minItems") && v.size() < s["minItems"].get<std::size_t>()) {
        return path + ": too few items";
      }
      if (s.contains("maxItems") && v.size() > s["maxItems"].get<std::size_t>()) {
        return path + ": too many items";
      }
      if (s.contains("items")) {
        for (std::size_t i = 0; i < v.size(); ++i) {
          if (auto e = check(v[i], s["items"], path + "[" + std::to_string(i) + "]"); !e.empty()) {
            return e;
          }
        }
      }
    }
    return "";
  }
  json root_;
};

json loadSchema() {
  return json::parse(
      io::readFile(std::filesystem::path(G2N_SOURCE_DIR) / "docs" / "graph2nav-1.schema.json"));
}

SceneGraph sampleGraph() {
  const auto& labels = LabelSpace::psg();
  SceneGraph g;
  auto obj = [&](ObjectId id, const char* cls, Vec3 c, std::optional<RegionId> region) {
    ObjectNode o;
    o.id = id;
    o.class_id = labels.requireClass(cls);
    o.class_name = labels.className(o.class_id);
    o.name = labels.shortName(o.class_id) + "_" + std::to_string(id);
    o.confidence = 0.9;
    o.centroid = c;
    o.aabb.min = c - Vec3(0.3, 0.3, 0.3);
    o.aabb.max = c + Vec3(0.3, 0.3, 0.3);
    o.voxel_count = 120;
    o.observations = 7;
    o.first_seen = 1;
    o.last_seen = 9;
    o.first_seen_stamp = 0.5;
    o.last_seen_stamp = 4.5;
    o.region = region;
    o.is_large = labels.isLarge(o.class_id);
    o.is_thing = labels.isThing(o.class_id);
    g.upsertObject(o);
  };
  obj(3, "chair", {1.2, 0.8, 0.45}, 1);
  obj(4, "dining table", {1.6, 1.0, 0.4}, 1);
  obj(9, "door-stuff", {6.0, 2.4, 1.0}, std::nullopt);
  {  // 2D small-object evidence on the table (graph.small_object_evidence)
    ObjectNode t = *g.findObject(4);
    SmallObjectEvidence e;
    e.class_id = labels.requireClass("cup");
    e.class_name = "cup";
    e.predicate = labels.requirePredicate("on");
    e.predicate_name = "on";
    e.support = 3;
    t.small_objects.push_back(e);
    g.upsertObject(t);
  }
  RelationEdge r;
  r.subject = 3;
  r.object = 4;
  r.predicate = labels.requirePredicate("beside");
  r.predicate_name = "beside";
  r.confidence = 0.8;
  r.support = 12;
  r.covisible = 15;
  r.source = RelationSource::kFused;
  g.setRelations({r});
  RegionNode a{1,      RegionKind::kRoom, "office", {{0, 0}, {6, 0}, {6, 5}, {0, 5}},
               {3, 4}, Vec3(3, 2.5, 0),   30.0};
  RegionNode b{2,  RegionKind::kRoom, "kitchen", {{6, 0}, {9, 0}, {9, 5}, {6, 5}},
               {}, Vec3(7.5, 2.5, 0), 15.0};
  g.setRegions({a, b}, {RegionConnection{1, 2, "door", ObjectId{9}, Vec3(6.0, 2.4, 1.0)}});
  g.site().name = "lab";
  return g;
}

TEST(GraphJson, WrittenDocumentMatchesSchema) {
  io::GraphJsonExtras extras;
  extras.trajectory = {{0, 0, 1}, {1, 0, 1}};
  extras.voxels = io::VoxelCloud{0.2, {{Vec3(1, 1, 0), 56}}};
  extras.stats = {{"keyframes", 2}};
  const json doc = io::graphToJson(sampleGraph(), LabelSpace::psg(), extras);
  const SchemaChecker checker(loadSchema());
  EXPECT_EQ(checker.check(doc), "");
  EXPECT_EQ(doc["format"], "graph2nav/1");
  EXPECT_EQ(doc["objects"][0]["layer"], "large");
  EXPECT_TRUE(doc["objects"][2]["region"].is_null());
  EXPECT_EQ(doc["connections"][0]["through"], 9);
  EXPECT_EQ(doc["objects"][1]["small_objects"][0]["class"], "cup");
  EXPECT_EQ(doc["objects"][1]["small_objects"][0]["support"], 3);
  EXPECT_FALSE(doc["objects"][0].contains("small_objects")) << "written only when there is some";
}

TEST(GraphJson, SchemaCheckerCatchesViolations) {
  const SchemaChecker checker(loadSchema());
  json doc = io::graphToJson(sampleGraph(), LabelSpace::psg());
  json bad = doc;
  bad["objects"][0].erase("centroid");
  EXPECT_NE(checker.check(bad).find("missing centroid"), std::string::npos);
  bad = doc;
  bad["relations"][0]["source"] = "guess";
  EXPECT_NE(checker.check(bad), "");
  bad = doc;
  bad["objects"][1]["centroid"] = {1, 2};
  EXPECT_NE(checker.check(bad), "");
  bad = doc;
  bad["objects"][1]["small_objects"][0]["support"] = 0;
  EXPECT_NE(checker.check(bad), "");
  bad = doc;
  bad["objects"][1]["small_objects"][0].erase("predicate");
  EXPECT_NE(checker.check(bad), "");
  bad = doc;
  bad["format"] = "graph2nav/2";
  EXPECT_NE(checker.check(bad), "");
}

TEST(GraphJson, RoundTrip) {
  test::TempDir dir;
  const auto g = sampleGraph();
  io::GraphJsonExtras extras;
  extras.trajectory = {{0, 0, 1}, {1, 2, 1}};
  extras.voxels = io::VoxelCloud{0.2, {{Vec3(1, 1, 0), 56}, {Vec3(2, 1, 0), 60}}};
  io::writeGraphJson(dir / "graph.json", g, LabelSpace::psg(), extras);
  io::GraphJsonExtras back_extras;
  const auto back = io::readGraphJson(dir / "graph.json", LabelSpace::psg(), &back_extras);
  ASSERT_EQ(back.objects().size(), g.objects().size());
  for (const auto& [id, o] : g.objects()) {
    const auto* b = back.findObject(id);
    ASSERT_TRUE(b);
    EXPECT_EQ(b->name, o.name);
    EXPECT_EQ(b->class_id, o.class_id);
    EXPECT_TRUE(b->centroid.isApprox(o.centroid));
    EXPECT_TRUE(b->aabb.min.isApprox(o.aabb.min));
    EXPECT_EQ(b->region, o.region);
    EXPECT_EQ(b->is_large, o.is_large);
    EXPECT_EQ(b->is_thing, o.is_thing);
    EXPECT_EQ(b->observations, o.observations);
    EXPECT_DOUBLE_EQ(b->last_seen_stamp, o.last_seen_stamp);
    EXPECT_EQ(b->small_objects, o.small_objects);
  }
  ASSERT_EQ(back.relations().size(), 1u);
  EXPECT_EQ(back.relations()[0].support, 12u);
  EXPECT_EQ(back.relations()[0].source, RelationSource::kFused);
  ASSERT_EQ(back.regions().size(), 2u);
  EXPECT_EQ(back.findRegion(1)->polygon.size(), 4u);
  EXPECT_EQ(back.findRegion(1)->objects, (std::vector<ObjectId>{3, 4}));
  ASSERT_EQ(back.connections().size(), 1u);
  EXPECT_EQ(back.connections()[0].through, ObjectId{9});
  EXPECT_EQ(back.site().name, "lab");
  EXPECT_EQ(back_extras.trajectory.size(), 2u);
  ASSERT_TRUE(back_extras.voxels);
  EXPECT_EQ(back_extras.voxels->points.size(), 2u);
  // Writing what was read gives the same document.
  EXPECT_EQ(io::graphToJson(back, LabelSpace::psg(), back_extras),
            io::graphToJson(g, LabelSpace::psg(), extras));
}

TEST(GraphJson, BadInputNamesTheField) {
  const auto& labels = LabelSpace::psg();
  const json good = io::graphToJson(sampleGraph(), labels);
  auto expectError = [&](json doc, const std::string& needle) {
    try {
      io::graphFromJson(doc, labels, "g.json");
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("g.json: ", 0), 0u) << e.what();
    }
  };
  json d = good;
  d["format"] = "other";
  expectError(d, "format");
  d = good;
  d["objects"][1]["centroid"] = {1, "x", 3};
  expectError(d, "objects[1].centroid[1]");
  d = good;
  d["objects"][0]["class"] = "sofa";
  expectError(d, "objects[0].class");
  d = good;
  d["objects"][0]["class_id"] = 999;
  expectError(d, "objects[0].class_id");
  d = good;
  d["relations"][0]["object"] = 77;
  expectError(d, "relations[0].object");
  d = good;
  d["relations"][0]["predicate_id"] = 4000;
  expectError(d, "relations[0].predicate_id");
  d = good;
  d["objects"][1]["id"] = 3;
  expectError(d, "duplicate object id");
  d = good;
  d["connections"][0]["b"] = 5;
  expectError(d, "connections[0].b");
  d = good;
  d["regions"][0]["objects"] = {3, 55};
  expectError(d, "regions[0].objects[1]");
  d = good;
  d["objects"][1]["small_objects"][0]["class"] = "mug";
  expectError(d, "objects[1].small_objects[0].class");
  d = good;
  d["objects"][1]["small_objects"][0]["predicate_id"] = 4000;
  expectError(d, "objects[1].small_objects[0].predicate");
  d = good;
  d["objects"][1]["small_objects"] = 5;
  expectError(d, "objects[1].small_objects");
  d = good;
  d.erase("objects");
  expectError(d, "objects: missing");

  test::TempDir dir;
  test::writeText(dir / "broken.json", "{\"format\": ");
  EXPECT_THROW(io::readGraphJson(dir / "broken.json"), std::runtime_error);
  EXPECT_THROW(io::readGraphJson(dir / "absent.json"), std::runtime_error);
}

}  // namespace
}  // namespace g2n
