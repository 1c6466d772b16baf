#include <gtest/gtest.h>

#include "g2n/planning/search_planner.hpp"
#include "planning/fake_llm_server.hpp"
#include "planning/graph_fixtures.hpp"

namespace {

using namespace g2n;
using namespace g2n::planning;
using g2n::test::FakeLlmServer;
using g2n::test::makeObject;
using g2n::test::makeRelation;

SceneGraph kitchen() {
  SceneGraph g;
  g.upsertObject(makeObject(1, "dining table", 3, 2));
  g.upsertObject(makeObject(2, "chair", 3, 2.8));
  g.upsertObject(makeObject(4, "refrigerator", 8, 1));
  g.upsertObject(makeObject(9, "couch", 1, 6));
  g.upsertObject(makeObject(5, "cup", 3, 2, /*large=*/false));
  g.setRelations({makeRelation(2, "beside", 1), makeRelation(5, "on", 1)});
  g2n::test::addRoom(g);
  return g;
}

LlmConfig localConfig(const FakeLlmServer& server) {
  LlmConfig c;
  c.base_url = server.baseUrl();
  c.model = "fake-model";
  c.timeout_s = 0.5;
  c.max_retries = 0;
  c.backoff_initial_s = 0.0;
  return c;
}

HeuristicPlanner fallback(bool relations) {
  HeuristicPlannerConfig c;
  c.use_relations = relations;
  return HeuristicPlanner(c, PriorTable::defaults());
}

TEST(Prompt, SayNavLinesRelationsSwitchGoalAndPosition) {
  const SceneGraph g = kitchen();
  SearchState s{"bottle", Vec2(1, 1), 0.0, {4}};
  PromptOptions o;
  const std::string with = searchUserPrompt(g, s, o);
  EXPECT_NE(with.find("Room description\nRegion: kitchen"), std::string::npos);
  EXPECT_NE(with.find("dining_table_1 (3.00, 2.00)"), std::string::npos);
  EXPECT_EQ(with.find("cup_5 (3.00"), std::string::npos);  // small objects are not listed
  EXPECT_NE(with.find("chair_2 beside dining_table_1"), std::string::npos);
  EXPECT_NE(with.find("Goal: Find a bottle"), std::string::npos);
  EXPECT_NE(with.find("Robot position: (1.00, 1.00)"), std::string::npos);
  EXPECT_NE(with.find("Already searched near: refrigerator_4"), std::string::npos);
  o.include_relations = false;
  const std::string without = searchUserPrompt(g, s, o);
  EXPECT_EQ(without.find("Relations:"), std::string::npos);
  EXPECT_EQ(searchSystemPrompt(o).find("Relations section"), std::string::npos);
  o.include_relations = true;
  EXPECT_NE(searchSystemPrompt(o).find("Relations section"), std::string::npos);
  const auto msgs = buildSearchPrompt(g, s, o);
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_EQ(msgs[0].role, "system");
  EXPECT_EQ(msgs[1].role, "user");
}

TEST(LlmPlanner, UsesAValidAnswer) {
  FakeLlmServer server;
  server.pushFixture("good_saynav");
  auto client = makeOpenAiClient(localConfig(server));
  LlmSearchPlanner p(*client, fallback(true), {});
  const auto out = p.plan(kitchen(), {"bottle", Vec2(1, 1), 0.0, {}});
  EXPECT_EQ(out.source, "llm");
  EXPECT_EQ(out.llm_calls, 1);
  ASSERT_EQ(out.plan.steps.size(), 4u);
  EXPECT_DOUBLE_EQ(out.plan.steps[2].target->x(), 8.0);
  EXPECT_GT(out.prompt_tokens, 0);
  // What reached the server is the SayNav prompt.
  const auto body = server.requests().at(0);
  EXPECT_NE(body["messages"][1]["content"].get<std::string>().find("Goal: Find a bottle"),
            std::string::npos);
}

TEST(LlmPlanner, MalformedAnswerIsReaskedOnce) {
  FakeLlmServer server;
  server.pushFixture("malformed");
  server.pushFixture("good_json");
  auto client = makeOpenAiClient(localConfig(server));
  LlmSearchPlanner p(*client, fallback(true), {});
  const auto out = p.plan(kitchen(), {"bottle", Vec2(1, 1), 0.0, {}});
  EXPECT_EQ(out.source, "llm-reask");
  EXPECT_EQ(out.llm_calls, 2);
  ASSERT_EQ(out.plan.steps.size(), 2u);
  const auto second = server.requests().at(1);
  ASSERT_EQ(second["messages"].size(), 4u);  // system, user, the bad answer, the re-ask
  EXPECT_EQ(second["messages"][2]["role"], "assistant");
  EXPECT_NE(second["messages"][3]["content"].get<std::string>().find("could not be used"),
            std::string::npos);
}

TEST(LlmPlanner, TwoMalformedAnswersFallBackToTheHeuristic) {
  FakeLlmServer server;
  server.pushFixture("malformed");
  server.pushFixture("malformed");
  auto client = makeOpenAiClient(localConfig(server));
  LlmSearchPlanner p(*client, fallback(true), {});
  const SceneGraph g = kitchen();
  const SearchState s{"bottle", Vec2(1, 1), 0.0, {}};
  const auto out = p.plan(g, s);
  EXPECT_EQ(out.source, "fallback-heuristic");
  EXPECT_EQ(out.llm_calls, 2);
  EXPECT_EQ(formatSayNav(out.plan), formatSayNav(fallback(true).plan(g, s)));
  EXPECT_FALSE(out.notes.empty());
}

TEST(LlmPlanner, TimeoutFallsBackWithoutReask) {
  FakeLlmServer server;
  server.pushFixture("timeout");
  auto client = makeOpenAiClient(localConfig(server));
  LlmSearchPlanner p(*client, fallback(false), {});
  const auto out = p.plan(kitchen(), {"backpack", Vec2(1, 1), 0.0, {}});
  EXPECT_EQ(out.source, "fallback-heuristic");
  EXPECT_EQ(out.llm_calls, 0);
  ASSERT_FALSE(out.notes.empty());
  EXPECT_NE(out.notes[0].find("timeout"), std::string::npos);
  EXPECT_FALSE(out.plan.empty());
}

TEST(LlmPlanner, ResolvesObjectNamesAndDropsUnknownOnes) {
  FakeLlmServer server;
  server.pushFixture("named_targets");
  auto client = makeOpenAiClient(localConfig(server));
  LlmSearchPlanner p(*client, fallback(true), {});
  const auto out = p.plan(kitchen(), {"backpack", Vec2(1, 1), 0.0, {}});
  EXPECT_EQ(out.source, "llm");
  ASSERT_EQ(out.plan.steps.size(), 3u);
  ASSERT_TRUE(out.plan.steps[0].target);
  EXPECT_DOUBLE_EQ(out.plan.steps[0].target->x(), 1.0);  // couch_9
  EXPECT_DOUBLE_EQ(out.plan.steps[2].target->y(), 2.5);

  Plan bad;
  PlanStep n;
  n.target_name = "piano_77";
  bad.steps.push_back(n);
  PlanStep far;
  far.target = Vec2(1e6, 0);
  bad.steps.push_back(far);
  const auto notes = resolvePlan(bad, kitchen());
  EXPECT_TRUE(bad.steps.empty());
  EXPECT_EQ(notes.size(), 2u);
}

}  // namespace
