#include <gtest/gtest.h>

#include "g2n/experiments/search_episode.hpp"
#include "g2n/experiments/search_scenario.hpp"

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

}  // namespace
