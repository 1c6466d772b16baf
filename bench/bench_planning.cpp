// Planning speed (issue 8): SayNav prompt building, plan parsing (SayNav text and JSON), the
// heuristic planner, and A* on the search worlds' occupancy grids. Graph sizes are those the
// search episodes reach (a room: ~15 large / 30 small objects) and a whole building (4× that).
#include <benchmark/benchmark.h>

#include <random>
#include <string>

#include "g2n/core/label_space.hpp"
#include "g2n/experiments/search_scenario.hpp"
#include "g2n/graph/scene_graph.hpp"
#include "g2n/planning/heuristic_planner.hpp"
#include "g2n/planning/nav_grid.hpp"
#include "g2n/planning/plan_parser.hpp"
#include "g2n/planning/prompt_builder.hpp"
#include "g2n/planning/viewpoint.hpp"

namespace {

using namespace g2n;

// `groups` tables with two chairs "in front of" each, plus sofas/shelves/fridges, and two small
// objects on each table; one region per 4 groups. Seeded layout in a 6 m grid of groups.
SceneGraph syntheticGraph(int groups) {
  const auto& labels = LabelSpace::psg();
  SceneGraph g;
  std::vector<RelationEdge> rel;
  ObjectId next = 1;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  auto add = [&](const std::string& cls, double x, double y, bool large, int region) {
    ObjectNode o;
    o.id = next++;
    o.class_id = labels.requireClass(cls);
    o.class_name = labels.className(o.class_id);
    o.name = labels.shortName(o.class_id) + "_" + std::to_string(o.id);
    o.centroid = Vec3(x, y, large ? 0.5 : 0.8);
    const double h = large ? 0.4 : 0.08;
    o.aabb.min = o.centroid - Vec3::Constant(h);
    o.aabb.max = o.centroid + Vec3::Constant(h);
    o.is_large = large;
    o.confidence = 0.9;
    o.region = region;
    g.upsertObject(o);
    return o.id;
  };
  auto relate = [&](ObjectId s, const std::string& p, ObjectId o) {
    RelationEdge r;
    r.subject = s;
    r.object = o;
    r.predicate = labels.requirePredicate(p);
    r.predicate_name = p;
    r.confidence = 0.8;
    rel.push_back(r);
  };
  const char* others[] = {"couch", "shelf", "refrigerator", "bed"};
  for (int k = 0; k < groups; ++k) {
    const double x = 3.0 * (k % 6) + jitter(rng), y = 3.0 * (k / 6) + jitter(rng);
    const int region = 1 + k / 4;
    const ObjectId table = add("dining table", x, y, true, region);
    relate(add("chair", x + 0.6, y, true, region), "in front of", table);
    relate(add("chair", x - 0.6, y, true, region), "in front of", table);
    relate(add("cup", x + 0.1, y, false, region), "on", table);
    relate(add("book", x - 0.1, y + 0.1, false, region), "on", table);
    const ObjectId other = add(others[k % 4], x + 1.4, y + 1.2, true, region);
    relate(add("pillow", x + 1.4, y + 1.2, false, region), "on", other);
  }
  g.setRelations(std::move(rel));
  std::vector<RegionNode> regions;
  for (int r = 1; r <= (groups + 3) / 4; ++r) {
    RegionNode n;
    n.id = static_cast<RegionId>(r);
    n.name = "room " + std::to_string(r);
    n.polygon = {Vec2(-2, -2), Vec2(20, -2), Vec2(20, 20), Vec2(-2, 20)};
    for (const auto& [id, o] : g.objects())
      if (o.region == n.id) n.objects.push_back(id);
    regions.push_back(std::move(n));
  }
  g.setRegions(std::move(regions), {});
  return g;
}

planning::SearchState searchState() { return {"bottle", Vec2(0.5, 0.5), 0.0, {}}; }

// Args: large-object groups (5 groups = 15 large objects, 15 small).
void BM_BuildSearchPrompt(benchmark::State& state) {
  const SceneGraph g = syntheticGraph(static_cast<int>(state.range(0)));
  planning::PromptOptions opt;
  opt.include_relations = state.range(1) != 0;
  std::size_t chars = 0;
  for (auto _ : state) {
    const auto messages = planning::buildSearchPrompt(g, searchState(), opt);
    chars = messages.back().content.size();
    benchmark::DoNotOptimize(chars);
  }
  state.counters["prompt_chars"] = static_cast<double>(chars);
  state.counters["relations"] = static_cast<double>(g.relations().size());
}
BENCHMARK(BM_BuildSearchPrompt)
    ->ArgNames({"groups", "relations"})
    ->Args({5, 0})
    ->Args({5, 1})
    ->Args({20, 0})
    ->Args({20, 1})
    ->Unit(benchmark::kMicrosecond);

// A 20-step answer in SayNav text, with prose, a code fence and an "If" line the parser skips.
std::string sayNavAnswer(int stops) {
  std::string s = "Sure! Here is the plan.\n```\n";
  for (int i = 0; i < stops; ++i) {
    s += "- navigate; (" + std::to_string(1.25 * i) + ", " + std::to_string(0.5 * i) +
         "); Go to dining_table_" + std::to_string(i) + "\n";
    s += "- look; (bottle, dining_table_" + std::to_string(i) + ", chair_" + std::to_string(i + 1) +
         "); Look for the bottle on the table\n";
  }
  s += "If the bottle is not found, explore the kitchen.\n```\n";
  return s;
}

std::string jsonAnswer(int stops) {
  std::string s = "```json\n{\"plan\": [";
  for (int i = 0; i < stops; ++i) {
    s += std::string(i ? ", " : "") + "{\"action\": \"navigate\", \"target\": [" +
         std::to_string(1.25 * i) + ", " + std::to_string(0.5 * i) +
         "], \"comment\": \"Go to dining_table_" + std::to_string(i) + "\"}";
    s += ", {\"action\": \"look\", \"objects\": [\"bottle\", \"chair_" + std::to_string(i) + "\"]}";
  }
  s += "]}\n```";
  return s;
}

// Both plan formats go through the same parser entry point; only the answer text differs.
void parsePlanBench(benchmark::State& state, std::string (*answer)(int)) {
  const std::string text = answer(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto r = planning::parsePlan(text);
    benchmark::DoNotOptimize(r.plan.steps.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}

void BM_ParseSayNavPlan(benchmark::State& state) { parsePlanBench(state, sayNavAnswer); }
BENCHMARK(BM_ParseSayNavPlan)->ArgName("stops")->Arg(10)->Unit(benchmark::kMicrosecond);

void BM_ParseJsonPlan(benchmark::State& state) { parsePlanBench(state, jsonAnswer); }
BENCHMARK(BM_ParseJsonPlan)->ArgName("stops")->Arg(10)->Unit(benchmark::kMicrosecond);

void BM_HeuristicPlan(benchmark::State& state) {
  const SceneGraph g = syntheticGraph(static_cast<int>(state.range(0)));
  planning::HeuristicPlannerConfig c;
  c.use_relations = state.range(1) != 0;
  const planning::HeuristicPlanner planner(c, planning::PriorTable::defaults());
  std::size_t steps = 0;
  for (auto _ : state) {
    const auto plan = planner.plan(g, searchState());
    steps = plan.steps.size();
    benchmark::DoNotOptimize(steps);
  }
  state.counters["plan_steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_HeuristicPlan)
    ->ArgNames({"groups", "relations"})
    ->Args({5, 0})
    ->Args({5, 1})
    ->Args({20, 0})
    ->Args({20, 1})
    ->Unit(benchmark::kMicrosecond);

// The search world's grids: where the robot may stand (inflated) and what blocks sight (raw).
struct WorldGrids {
  std::string label;
  planning::NavGrid nav, sight;
};
WorldGrids worldGrids(bool apartment) {
  experiments::ScenarioOptions o;
  o.world = apartment ? "apartment" : "lab";
  o.seed = 1;
  const auto s = experiments::makeSearchScenario(o);
  const auto& occ = *s.occupancy;
  WorldGrids g{o.world + " " + std::to_string(occ.width()) + "x" + std::to_string(occ.height()),
               planning::NavGrid(occ.origin(), occ.resolution(), occ.width(), occ.height()),
               planning::NavGrid(occ.origin(), occ.resolution(), occ.width(), occ.height())};
  for (int y = 0; y < occ.height(); ++y) {
    for (int x = 0; x < occ.width(); ++x) {
      g.nav.setBlocked(x, y, occ.blocked({x, y}));
      g.sight.setBlocked(x, y, occ.obstacle({x, y}));
    }
  }
  return g;
}

// A* across the search world (corner to opposite corner, through the doors in the apartment).
void BM_GridAStar(benchmark::State& state) {
  const WorldGrids g = worldGrids(state.range(0) != 0);
  const Vec2 from = *g.nav.nearestFree(g.nav.centerOf(2, 2), 3.0);
  const Vec2 to = *g.nav.nearestFree(g.nav.centerOf(g.nav.width() - 3, g.nav.height() - 3), 3.0);
  double length = 0.0;
  for (auto _ : state) {
    const auto path = planning::planGridPath(g.nav, from, to, 1.0);
    length = path ? path->length_m : -1.0;
    benchmark::DoNotOptimize(length);
  }
  state.SetLabel(g.label);
  state.counters["path_m"] = length;
}
BENCHMARK(BM_GridAStar)->ArgName("apartment")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Standing points for a three-object group (a table and two chairs) in the middle of the world:
// 2 rings × 4 distances × 24 headings, each with sight lines to the three footprints.
void BM_RankViewpoints(benchmark::State& state) {
  const WorldGrids g = worldGrids(state.range(0) != 0);
  const Vec2 c = g.nav.centerOf(g.nav.width() / 2, g.nav.height() / 2);
  auto box = [](ObjectId id, Vec2 lo, Vec2 hi) {
    planning::ViewTarget t;
    t.id = id;
    t.min = lo;
    t.max = hi;
    return t;
  };
  const std::vector<planning::ViewTarget> group = {
      box(1, c - Vec2(0.4, 0.7), c + Vec2(0.4, 0.7)),
      box(2, c + Vec2(0.6, -0.25), c + Vec2(1.1, 0.25)),
      box(3, c - Vec2(1.1, 0.25), c - Vec2(0.6, -0.25))};
  const planning::ViewpointConfig config;
  std::size_t sees = 0;
  for (auto _ : state) {
    const auto ranked = planning::rankViewpoints(g.nav, g.sight, group, Vec2(1.0, 1.0), config);
    sees = ranked.empty() ? 0 : ranked.front().sees.size();
    benchmark::DoNotOptimize(sees);
  }
  state.SetLabel(g.label);
  state.counters["best_sees"] = static_cast<double>(sees);
}
BENCHMARK(BM_RankViewpoints)->ArgName("apartment")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
