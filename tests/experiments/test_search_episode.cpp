#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <sstream>

#include "g2n/experiments/search_episode.hpp"
#include "g2n/experiments/search_scenario.hpp"
#include "g2n/planning/prior_table.hpp"
#include "g2n/sim/simulate.hpp"

namespace {

using namespace g2n;
using namespace g2n::experiments;

TEST(SearchScenario, LabHasThirteenLargeObjectsAndAPlacedTarget) {
  ScenarioOptions o;
  o.world = "lab";
  o.seed = 4;
  const auto s = makeSearchScenario(o);
  EXPECT_EQ(s.large_objects, 13u);
  EXPECT_GT(s.small_objects, 5u);
  EXPECT_EQ(s.target_class, "backpack");
  ASSERT_NE(s.world->find(s.target_instance), nullptr);
  EXPECT_EQ(s.world->find(s.target_instance)->gt.class_name, "backpack");
  EXPECT_FALSE(s.anchor_class.empty());
  EXPECT_TRUE(s.occupancy->free(s.start_xy));
  EXPECT_GE((s.start_xy - s.world->find(s.target_instance)->gt.centroid.head<2>()).norm(), 3.0);
  // Same seed, same scenario.
  const auto t = makeSearchScenario(o);
  EXPECT_EQ(t.anchor_instance, s.anchor_instance);
  EXPECT_EQ(t.start_xy, s.start_xy);
}

// Pixels of `instance` in a 360° look-around (12 views, 160×120) from xy at the robot's camera.
std::size_t pixelsSeenFrom(const SearchScenario& s, const Vec2& xy, std::uint64_t instance) {
  sim::RgbdSensorSpec spec;
  spec.noise = false;
  PinholeIntrinsics& k = spec.intrinsics;
  k.fx /= 4, k.fy /= 4, k.cx = (k.cx + 0.5) / 4 - 0.5, k.cy = (k.cy + 0.5) / 4 - 0.5;
  k.width = 160, k.height = 120;
  std::size_t n = 0;
  for (int v = 0; v < 12; ++v) {
    const Isometry3 T =
        makePoseXYYaw(xy.x(), xy.y(), 0.0, v * M_PI / 6.0) * sim::baseToCamera(1.0, 15.0);
    const auto f = s.renderer->renderRgbd(spec, T, 0, 0);
    for (int y = 0; y < f.instance_ids.height(); ++y)
      for (int x = 0; x < f.instance_ids.width(); ++x) n += f.instance_ids(x, y) == instance;
  }
  return n;
}

TEST(SearchScenario, ApartmentHasFourRoomsThirteenLargeObjectsAndAHiddenTarget) {
  ScenarioOptions o;
  o.world = "apartment";
  for (const std::uint64_t seed : {1u, 2u}) {
    o.seed = seed;
    const auto s = makeSearchScenario(o);
    EXPECT_EQ(s.large_objects, 13u) << "seed " << seed;
    EXPECT_GT(s.small_objects, 5u);
    EXPECT_EQ(s.target_class, seed % 2 ? "bottle" : "backpack");
    const auto& target = s.world->find(s.target_instance)->gt;
    EXPECT_GE((s.start_xy - target.centroid.head<2>()).norm(), o.min_start_distance_m);
    EXPECT_TRUE(s.occupancy->free(s.start_xy));
    // The start's look-around shows no pixel of the target.
    EXPECT_EQ(pixelsSeenFrom(s, s.start_xy, s.target_instance), 0u) << "seed " << seed;
  }
  std::set<std::string> rooms;
  for (const auto& r : searchWorldSpec("apartment").regions) rooms.insert(r.name);
  EXPECT_EQ(rooms, (std::set<std::string>{"living room", "kitchen", "bedroom", "bathroom"}));
  EXPECT_EQ(searchWorldSpec("apartment").doors.size(), 3u);
}

TEST(SearchEpisode, PlanTextNamesObjectsAsWholeWords) {
  // Before session 9 a stop's objects were matched as substrings, so "near chair_13" also put
  // chair_1 (wherever it stood) into the stop, in both modes.
  EXPECT_TRUE(textNamesObject("Look for the bottle near chair_13, dining_table_2", "chair_13"));
  EXPECT_FALSE(textNamesObject("Look for the bottle near chair_13, dining_table_2", "chair_1"));
  EXPECT_TRUE(
      textNamesObject("Look for the bottle near chair_13, dining_table_2", "dining_table_2"));
  EXPECT_FALSE(textNamesObject("near dining_table_25 (cup there)", "dining_table_2"));
  EXPECT_FALSE(textNamesObject("near big_chair_1", "chair_1"));
  EXPECT_TRUE(textNamesObject("chair_1", "chair_1"));
  EXPECT_TRUE(textNamesObject("Go to chair_1 (a backpack is in the map there)", "chair_1"));
  EXPECT_TRUE(textNamesObject("near chair_10; chair_1.", "chair_1"));
  EXPECT_FALSE(textNamesObject("anything", ""));
}

TEST(SearchScenario, BadInputs) {
  ScenarioOptions o;
  o.target_class = "zebra";
  EXPECT_THROW(makeSearchScenario(o), std::invalid_argument);
  o.target_class = "bottel";
  EXPECT_THROW(makeSearchScenario(o), std::invalid_argument);
  o.target_class = "bottle";
  o.world = "no_such_world";
  EXPECT_THROW(makeSearchScenario(o), std::invalid_argument);
}

TEST(SearchEpisode, FindsTheTargetBothWaysDeterministically) {
  ScenarioOptions o;
  o.world = "lab";
  o.seed = 5;
  const auto s = makeSearchScenario(o);
  SearchEpisodeConfig c;
  c.use_relations = true;
  const auto with = runSearchEpisode(s, c);
  c.use_relations = false;
  const auto without = runSearchEpisode(s, c);
  EXPECT_TRUE(with.success);
  EXPECT_TRUE(without.success);
  EXPECT_NEAR(with.time_s, with.motion_s + with.look_s + with.planning_s, 1e-9);
  EXPECT_GE(with.keyframes, 1u);
  EXPECT_GE(with.plans + without.plans, 0u);
  ASSERT_FALSE(with.trajectory.empty());
  EXPECT_EQ(with.trajectory.front().event, "start");
  std::printf("sim %.2f s, pipeline %.2f s, %zu keyframes, %zu large, %zu relations\n",
              with.sim_wall_s, with.pipeline_wall_s, with.keyframes, with.large_objects_in_graph,
              with.relations_in_graph);
  const auto again = runSearchEpisode(s, c);
  EXPECT_DOUBLE_EQ(again.time_s, without.time_s);
  EXPECT_EQ(again.keyframes, without.keyframes);
}

// Small classes related (ground truth) to `instance` or to a large thing related to it.
std::set<std::string> groundTruthContext(const sim::World& w, std::uint64_t instance) {
  const auto& labels = LabelSpace::psg();
  std::set<std::uint64_t> group{instance};
  for (const auto& r : w.relations) {
    if (r.subject != instance && r.object != instance) continue;
    const auto* o = w.find(r.subject == instance ? r.object : r.subject);
    if (o->gt.is_large && labels.isThing(o->gt.class_id) && !o->is_ground)
      group.insert(o->gt.instance);
  }
  std::set<std::string> out;
  for (const auto& r : w.relations) {
    for (const std::uint64_t m : group) {
      if (r.subject != m && r.object != m) continue;
      const auto* o = w.find(r.subject == m ? r.object : r.subject);
      if (!o->gt.is_large) out.insert(o->gt.class_name);
    }
  }
  return out;
}

TEST(SearchScenario, TargetIsPlacedByTheRelationalContext) {
  // With an overwhelming laptop boost the backpack goes to a desk that carries a laptop (or a
  // chair in front of one) whenever the lab has such a desk.
  const auto priors = planning::PriorTable::fromYaml(
      "targets: {backpack: {chair: {weight: 0.35, place: beside}, dining table: "
      "{weight: 0.1, place: beside}}}\ncontext: {backpack: {laptop: 1000000}}",
      "test-priors.yaml");
  int with_laptop_desk = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    ScenarioOptions o;
    o.world = "lab";
    o.seed = seed;
    o.target_class = "backpack";
    o.max_start_probes = 1;
    const auto s = makeSearchScenario(o, priors);
    bool any = false;
    for (const auto& obj : s.world->objects) {
      if (obj.gt.class_name == "chair" &&
          groundTruthContext(*s.world, obj.gt.instance).count("laptop"))
        any = true;
    }
    if (!any) continue;
    ++with_laptop_desk;
    EXPECT_EQ(groundTruthContext(*s.world, s.anchor_instance).count("laptop"), 1u)
        << "seed " << seed << ": backpack " << s.placement << " " << s.anchor_class;
  }
  EXPECT_GE(with_laptop_desk, 3);
}

TEST(SearchEpisode, FoundMeansDetectedWithinTheFoundRange) {
  ScenarioOptions o;
  o.world = "lab";
  o.seed = 7;
  const auto s = makeSearchScenario(o);
  const Vec2 target = s.world->find(s.target_instance)->gt.centroid.head<2>();
  SearchEpisodeConfig c;
  const auto r = runSearchEpisode(s, c);
  ASSERT_TRUE(r.success);
  ASSERT_FALSE(r.trajectory.empty());
  EXPECT_EQ(r.trajectory.back().event, "found");
  EXPECT_LE((r.trajectory.back().xy - target).norm(), c.found_range_m + 1e-9);
  c.found_range_m = -1.0;
  EXPECT_THROW(runSearchEpisode(s, c), std::invalid_argument);
  try {
    runSearchEpisode(s, c);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("found_range_m"), std::string::npos);
  }
}

// A robot that has mapped an object of its target class goes there next (both modes): after the
// log's first "mapped at" line, the next stop is that sighting, unless the target is confirmed on
// the way.
TEST(SearchEpisode, DrivesToAMappedTarget) {
  int sighted = 0;
  for (const std::uint64_t seed : {5000u, 5002u, 5004u, 5008u}) {
    ScenarioOptions o;
    o.world = "lab";
    o.seed = seed;
    o.target_class = "backpack";
    const auto s = makeSearchScenario(o);
    SearchEpisodeConfig c;
    c.use_relations = seed % 4 == 0;
    const auto r = runSearchEpisode(s, c);
    if (r.first_sighting_s < 0) continue;
    ++sighted;
    EXPECT_TRUE(r.success) << seed;
    EXPECT_LE(r.first_sighting_s, r.time_s);
    auto body = [](const std::string& line) { return line.substr(line.find("] ") + 2); };
    std::size_t k = 0;
    while (k < r.log.size() && r.log[k].find(" mapped at ") == std::string::npos) ++k;
    ASSERT_LT(k, r.log.size()) << seed;
    const std::string sighting = body(r.log[k]).substr(0, body(r.log[k]).find(' '));
    EXPECT_EQ(sighting.rfind("backpack_", 0), 0u) << r.log[k];
    for (++k; k < r.log.size(); ++k) {
      const std::string b = body(r.log[k]);
      if (b.rfind("target detected in keyframe", 0) == 0) break;
      if (b.rfind("at ", 0) == 0) {
        EXPECT_EQ(b.rfind("at backpack_", 0), 0u) << "seed " << seed << ": " << b;
        break;
      }
    }
  }
  EXPECT_GE(sighted, 1);
}

TEST(SearchEpisode, GroupInspectRangeIsValidated) {
  SearchEpisodeConfig c;
  EXPECT_NO_THROW(c.validate());
  c.group_inspect_range_m = 1.8;
  EXPECT_NO_THROW(c.validate());
  c.group_inspect_range_m = -0.5;
  try {
    c.validate();
    FAIL() << "accepted a negative group_inspect_range_m";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("group_inspect_range_m"), std::string::npos) << e.what();
  }
}

std::size_t linesWith(const std::vector<std::string>& log, const std::string& text) {
  std::size_t n = 0;
  for (const auto& line : log) n += line.find(text) != std::string::npos ? 1 : 0;
  return n;
}

// The context diagnostics count what each plan knew, one "(truth) anchor" line per counted plan;
// the counts agree with those lines, and what is related to the anchor needs the anchor mapped.
TEST(SearchEpisode, ContextDiagnosticsAgreeWithTheLog) {
  std::size_t related = 0;
  for (const std::uint64_t seed : {5001u, 5003u}) {
    ScenarioOptions o;
    o.world = "lab";
    o.seed = seed;
    const auto s = makeSearchScenario(o);
    for (const bool relations : {false, true}) {
      SearchEpisodeConfig c;
      c.use_relations = relations;
      const auto r = runSearchEpisode(s, c);
      const auto& k = r.context;
      const std::string where = "seed " + std::to_string(seed) + (relations ? " on" : " off");
      EXPECT_EQ(linesWith(r.log, "(truth) anchor "), k.plans) << where;
      EXPECT_EQ(linesWith(r.log, "(truth) anchor not mapped"), k.plans - k.anchor_mapped) << where;
      EXPECT_EQ(linesWith(r.log, "related to it: none"), k.plans - k.context_related) << where;
      EXPECT_EQ(linesWith(r.log, "nearby: none"), k.plans - k.context_nearby) << where;
      EXPECT_EQ(linesWith(r.log, "first stop is the anchor"), k.anchor_first) << where;
      EXPECT_LE(k.context_related, k.anchor_mapped) << where;
      EXPECT_LE(k.anchor_first, k.anchor_mapped) << where;
      EXPECT_LE(k.plans, r.plans) << where;
      EXPECT_LE(r.context_objects_true, r.context_objects) << where;
      related += k.context_related;
    }
  }
  EXPECT_GE(related, 1u);
}

// Names of the small objects of the prior table's context classes that any plan's graph held
// (graph names are the class with '_' for ' ', then '_' and a number).
std::set<std::string> contextObjectsInLog(const std::vector<std::string>& log) {
  std::vector<std::string> prefixes;
  const auto& priors = planning::PriorTable::defaults();
  for (const auto& target : priors.targets()) {
    for (const auto& [cls, boost] : priors.context(target)) {
      std::string p = cls + "_";
      std::replace(p.begin(), p.end(), ' ', '_');
      prefixes.push_back(p);
    }
  }
  std::set<std::string> out;
  const std::string key = "graph: small objects: ";
  for (const auto& line : log) {
    const auto at = line.find(key);
    if (at == std::string::npos) continue;
    std::stringstream names(line.substr(at + key.size()));
    for (std::string name; std::getline(names, name, ',');) {
      if (!name.empty() && name.front() == ' ') name.erase(0, 1);
      for (const auto& p : prefixes)
        if (name.rfind(p, 0) == 0 &&
            name.find_first_not_of("0123456789", p.size()) == std::string::npos)
          out.insert(name);
    }
  }
  return out;
}

// context_min_voxels lets small context objects (a keyboard, a cup: a few voxels of the 0.1 m
// map) into the episode's graph; the default leaves the graph as it was.
TEST(SearchEpisode, ContextMinVoxelsMapsSmallContextObjects) {
  ScenarioOptions o;
  o.world = "lab";
  o.seed = 5015;
  const auto s = makeSearchScenario(o);
  SearchEpisodeConfig c;
  const auto plain = contextObjectsInLog(runSearchEpisode(s, c).log);
  c.context_min_voxels = 2;
  const auto r = runSearchEpisode(s, c);
  const auto small = contextObjectsInLog(r.log);
  EXPECT_GT(small.size(), plain.size());
  // The final graph's context objects are counted, and most have a true object beside them.
  EXPECT_GE(r.context_objects, 1u);
  EXPECT_GE(2 * r.context_objects_true, r.context_objects);
  c.min_voxels = 0;
  try {
    c.validate();
    FAIL() << "accepted min_voxels 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("min_voxels"), std::string::npos) << e.what();
  }
}

// small_object_evidence: the episode's graph gains 2D small-object evidence on its large objects
// ("keyboard on dining_table_5"), the relations planner reads it, and the planner without
// relations does not: its episode is exactly the one without the evidence.
TEST(SearchEpisode, SmallObjectEvidenceReachesOnlyTheRelationsPlanner) {
  ScenarioOptions o;
  o.world = "lab";
  o.seed = 5003;
  const auto s = makeSearchScenario(o);
  // The scenario's diagnostic chances of the true anchor (class prior alone, with its context).
  EXPECT_GT(s.anchor_prior_p, 0.0);
  EXPECT_LE(s.anchor_prior_p, 1.0);
  EXPECT_GT(s.anchor_context_p, 0.0);
  EXPECT_LE(s.anchor_context_p, 1.0);
  if (s.anchor_context.empty()) {
    EXPECT_LE(s.anchor_context_p, s.anchor_prior_p + 1e-12);
  }
  SearchEpisodeConfig c;
  c.use_relations = false;
  const auto plain = runSearchEpisode(s, c);
  c.small_object_evidence = true;
  const auto with_evidence = runSearchEpisode(s, c);
  EXPECT_DOUBLE_EQ(plain.time_s, with_evidence.time_s);
  EXPECT_EQ(plain.stops, with_evidence.stops);
  EXPECT_DOUBLE_EQ(plain.path_length_m, with_evidence.path_length_m);
  auto evidenceLines = [](const std::vector<std::string>& log) {
    std::size_t n = 0;
    for (const auto& l : log) n += l.find("graph: 2D small objects:") != std::string::npos;
    return n;
  };
  EXPECT_EQ(evidenceLines(plain.log), 0u);
  EXPECT_GE(evidenceLines(with_evidence.log), 1u) << "the graph holds the evidence in both modes";
  c.small_evidence_min_support = 0;
  try {
    c.validate();
    FAIL() << "accepted small_evidence_min_support 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("small_evidence_min_support"), std::string::npos)
        << e.what();
  }
}

}  // namespace
