#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "g2n/planning/heuristic_planner.hpp"
#include "planning/graph_fixtures.hpp"
#include "support/test_support.hpp"

namespace {

using namespace g2n;
using namespace g2n::planning;
using g2n::test::makeObject;
using g2n::test::makeRelation;

std::vector<ObjectId> anchors(const std::vector<SearchStop>& stops) {
  std::vector<ObjectId> out;
  for (const auto& s : stops) out.push_back(s.anchor);
  return out;
}

HeuristicPlanner makePlanner(bool relations) {
  HeuristicPlannerConfig c;
  c.use_relations = relations;
  return HeuristicPlanner(c, PriorTable::defaults());
}

TEST(HeuristicPlanner, PrefersLikelyAnchorsForTheTarget) {
  // Equidistant: a dining table, a bed and a chair around the robot.
  SceneGraph g;
  g.upsertObject(makeObject(1, "bed", 3, 0));
  g.upsertObject(makeObject(2, "dining table", -3, 0));
  g.upsertObject(makeObject(3, "chair", 0, 3));
  SearchState s{"bottle", Vec2::Zero(), 0.0, {}};
  EXPECT_EQ(anchors(makePlanner(false).rankStops(g, s)), (std::vector<ObjectId>{2, 3, 1}));
  s.target_class = "backpack";
  EXPECT_EQ(anchors(makePlanner(false).rankStops(g, s)), (std::vector<ObjectId>{3, 1, 2}));
}

TEST(HeuristicPlanner, DistanceBreaksEqualPriors) {
  SceneGraph g;
  g.upsertObject(makeObject(1, "chair", 6, 0));
  g.upsertObject(makeObject(2, "chair", 2, 0));
  g.upsertObject(makeObject(3, "chair", 4, 0));
  SearchState s{"backpack", Vec2::Zero(), 0.0, {}};
  // Greedy chain from the robot: nearest first, then onwards.
  EXPECT_EQ(anchors(makePlanner(false).rankStops(g, s)), (std::vector<ObjectId>{2, 3, 1}));
  s.inspected = {2};
  EXPECT_EQ(anchors(makePlanner(false).rankStops(g, s)), (std::vector<ObjectId>{3, 1}));
}

TEST(HeuristicPlanner, SmallObjectsAreNotStops) {
  SceneGraph g;
  g.upsertObject(makeObject(1, "chair", 2, 0));
  g.upsertObject(makeObject(2, "cup", 1, 0, /*large=*/false));
  SearchState s{"backpack", Vec2::Zero(), 0.0, {}};
  EXPECT_EQ(anchors(makePlanner(true).rankStops(g, s)), (std::vector<ObjectId>{1}));
}

// The paper's Fig. 5: a table with two chairs beside it, and a lone chair elsewhere. With
// relations the group is one stop (the table, covering both chairs); without, three stops.
SceneGraph figureFiveGraph() {
  SceneGraph g;
  g.upsertObject(makeObject(1, "dining table", 4, 0));
  g.upsertObject(makeObject(2, "chair", 4, 1));
  g.upsertObject(makeObject(3, "chair", 4, -1));
  g.upsertObject(makeObject(4, "chair", -4, 0));
  g.setRelations({makeRelation(2, "beside", 1), makeRelation(3, "beside", 1),
                  makeRelation(4, "beside", 1)});  // far apart: beyond coverage radius
  return g;
}

TEST(HeuristicPlanner, RelationsGroupNearbyObjectsIntoOneStop) {
  const SceneGraph g = figureFiveGraph();
  const SearchState s{"backpack", Vec2::Zero(), 0.0, {}};
  const auto with = makePlanner(true).rankStops(g, s);
  ASSERT_EQ(with.size(), 2u);
  EXPECT_EQ(with[0].anchor, 1u);  // the table's stop inspects both chairs: highest prior mass
  EXPECT_EQ(with[0].covers, (std::vector<ObjectId>{1, 2, 3}));
  EXPECT_EQ(with[1].anchor, 4u);  // the far chair's "beside" is beyond the coverage radius
  EXPECT_EQ(with[1].covers, (std::vector<ObjectId>{4}));
  const auto without = makePlanner(false).rankStops(g, s);
  EXPECT_EQ(without.size(), 4u);
  for (const auto& st : without) EXPECT_EQ(st.covers.size(), 1u);
}

TEST(HeuristicPlanner, LowConfidenceAndOtherPredicatesDoNotCover) {
  SceneGraph g;
  g.upsertObject(makeObject(1, "dining table", 2, 0));
  g.upsertObject(makeObject(2, "chair", 2, 1));
  g.upsertObject(makeObject(3, "chair", 2, -1));
  g.setRelations({makeRelation(2, "beside", 1, 0.1), makeRelation(3, "looking at", 1)});
  HeuristicPlannerConfig c;
  c.min_relation_confidence = 0.5;
  HeuristicPlanner p(c, PriorTable::defaults());
  EXPECT_EQ(p.coverageOf(g, 1, {}), (std::vector<ObjectId>{1}));
}

TEST(HeuristicPlanner, PlanTextNamesTheCoveredObjects) {
  SceneGraph g = figureFiveGraph();
  const auto plan = makePlanner(true).plan(g, {"backpack", Vec2::Zero(), 0.0, {}});
  ASSERT_EQ(plan.steps.size(), 4u);
  EXPECT_EQ(plan.steps[0].action, PlanAction::kNavigate);
  EXPECT_DOUBLE_EQ(plan.steps[0].target->x(), 4.0);
  EXPECT_EQ(plan.steps[1].objects,
            (std::vector<std::string>{"backpack", "dining_table_1", "chair_2", "chair_3"}));
  EXPECT_NE(formatSayNav(plan).find("- navigate; (4.00, 0.00); Go to dining_table_1"),
            std::string::npos);
}

TEST(HeuristicPlanner, EmptyGraphGivesEmptyPlanAndConfigIsValidated) {
  SceneGraph g;
  EXPECT_TRUE(makePlanner(true).plan(g, {"bottle", Vec2::Zero(), 0.0, {}}).empty());
  HeuristicPlannerConfig c;
  c.speed_mps = 0;
  EXPECT_THROW(HeuristicPlanner(c, PriorTable::defaults()), std::invalid_argument);
}

TEST(HeuristicPlanner, Deterministic) {
  const SceneGraph g = figureFiveGraph();
  const SearchState s{"bottle", Vec2(1, 1), 0.0, {}};
  EXPECT_EQ(formatSayNav(makePlanner(true).plan(g, s)), formatSayNav(makePlanner(true).plan(g, s)));
}

}  // namespace

namespace {

// A table with chairs on both sides, related only through the table ("in front of"): a stop at
// one chair inspects the whole group.
TEST(HeuristicPlanner, GroupCoverageFollowsRelationsTransitively) {
  SceneGraph g;
  g.upsertObject(makeObject(1, "dining table", 3, 0));
  g.upsertObject(makeObject(2, "chair", 2.3, 0));
  g.upsertObject(makeObject(3, "chair", 3.7, 0));
  g.upsertObject(makeObject(4, "couch", 3, 6));
  g.setRelations({makeRelation(2, "in front of", 1), makeRelation(3, "in front of", 1)});
  EXPECT_EQ(makePlanner(true).coverageOf(g, 2, {}), (std::vector<ObjectId>{2, 1, 3}));
  EXPECT_EQ(makePlanner(false).coverageOf(g, 2, {}), (std::vector<ObjectId>{2}));
  // Backpack: the chair group first (two chairs + table), then the couch; one stop each.
  const SearchState s{"backpack", Vec2(0, 0), 0.0, {}};
  const auto with = makePlanner(true).rankStops(g, s);
  ASSERT_EQ(with.size(), 2u);
  EXPECT_EQ(with[0].covers.size(), 3u);
  EXPECT_EQ(with[1].anchor, 4u);
  // Without relations the same objects need four stops, chairs (higher prior) before the table.
  const auto without = makePlanner(false).rankStops(g, s);
  ASSERT_EQ(without.size(), 4u);
  EXPECT_EQ(without[0].anchor, 2u);
  EXPECT_EQ(without[1].anchor, 3u);
}

// The map may split one table into two graph nodes. Both modes take the fragments as one object:
// one stop, prior counted once, both marked inspected.
TEST(HeuristicPlanner, FragmentsOfOneObjectAreOneStopInBothModes) {
  SceneGraph g;
  g.upsertObject(makeObject(1, "dining table", 2, 0));
  g.upsertObject(makeObject(2, "dining table", 2.4, 0.1));  // overlapping footprint
  g.upsertObject(makeObject(3, "dining table", 2, 3));      // another table
  g.upsertObject(makeObject(4, "chair", 2.4, 0.1));         // other class: not a fragment
  for (const bool relations : {false, true}) {
    const auto planner = makePlanner(relations);
    EXPECT_TRUE(planner.sameObject(*g.findObject(1), *g.findObject(2)));
    EXPECT_FALSE(planner.sameObject(*g.findObject(1), *g.findObject(3)));
    EXPECT_FALSE(planner.sameObject(*g.findObject(2), *g.findObject(4)));
    const auto stops = planner.rankStops(g, {"bottle", Vec2(0, 0), 0.0, {}});
    ASSERT_EQ(stops.size(), 3u) << "relations " << relations;
    EXPECT_EQ(stops[0].covers, (std::vector<ObjectId>{1, 2}));
    EXPECT_NEAR(stops[0].prior, PriorTable::defaults().weight("bottle", "dining table"), 1e-12);
    // An inspected fragment leaves its twin inspected too.
    const auto later = planner.rankStops(g, {"bottle", Vec2(0, 0), 0.0, {2}});
    for (const auto& st : later) EXPECT_NE(st.anchor, 1u);
  }
}

TEST(HeuristicPlanner, DuplicateMergeDistanceIsValidated) {
  HeuristicPlannerConfig c;
  c.duplicate_merge_m = -1;
  EXPECT_THROW(HeuristicPlanner(c, PriorTable::defaults()), std::invalid_argument);
}

// Two desks (a table with a chair in front): the near one bare, the far one with a laptop on it.
// The relation "laptop on table" (and "chair in front of table") is what points at the far desk.
SceneGraph twoDesksGraph() {
  SceneGraph g;
  g.upsertObject(makeObject(1, "dining table", 2, 0));
  g.upsertObject(makeObject(6, "chair", 2, 1));
  g.upsertObject(makeObject(2, "dining table", -4, 0));
  g.upsertObject(makeObject(3, "chair", -4, 1));
  g.upsertObject(makeObject(4, "laptop", -4, 0, /*large=*/false));
  g.upsertObject(makeObject(5, "cup", 2.2, 0, /*large=*/false));
  g.setRelations({makeRelation(4, "on", 2), makeRelation(3, "in front of", 2),
                  makeRelation(6, "in front of", 1)});
  return g;
}

TEST(HeuristicPlanner, RelationalContextPointsAtTheDeskWithALaptop) {
  const SceneGraph g = twoDesksGraph();
  const SearchState s{"backpack", Vec2::Zero(), 0.0, {}};
  const HeuristicPlanner with = makePlanner(true), without = makePlanner(false);
  EXPECT_EQ(with.contextClassesOf(g, 2), (std::vector<std::string>{"laptop"}));
  // The chair inherits its table's context through the relation group.
  EXPECT_EQ(with.contextClassesOf(g, 3), (std::vector<std::string>{"laptop"}));
  EXPECT_TRUE(with.contextClassesOf(g, 1).empty());  // the cup beside it has no relation
  const auto factors = with.contextFactors(g, "backpack");
  EXPECT_EQ(factors.size(), 2u);
  EXPECT_DOUBLE_EQ(factors.at(2), PriorTable::defaults().contextFactor("backpack", {"laptop"}));
  // With relations the far desk (table and chair in one stop) goes first; without, the near
  // chair does (the likeliest class, nearest).
  const auto first = with.rankStops(g, s).front();
  EXPECT_TRUE(first.anchor == 2u || first.anchor == 3u) << first.anchor;
  EXPECT_EQ(first.covers.size(), 2u);
  EXPECT_EQ(without.rankStops(g, s).front().anchor, 6u);
  // Without relations nothing is known about what the laptop stands on.
  EXPECT_TRUE(without.contextClassesOf(g, 2).empty());
  EXPECT_TRUE(without.contextFactors(g, "backpack").empty());
  // The plan says why.
  const auto plan = with.plan(g, s);
  ASSERT_GE(plan.steps.size(), 2u);
  EXPECT_NE(plan.steps[1].comment.find("(laptop there)"), std::string::npos);
}

// The same two desks, but the laptop is no 3D object: only the far table's 2D small-object
// evidence ("laptop on dining_table_2", ObjectNode::small_objects) says it is there.
TEST(HeuristicPlanner, TwoDSmallObjectEvidenceIsContextWithRelationsOnly) {
  SceneGraph g;
  g.upsertObject(makeObject(1, "dining table", 2, 0));
  g.upsertObject(makeObject(6, "chair", 2, 1));
  ObjectNode far = makeObject(2, "dining table", -4, 0);
  far.small_objects.push_back(
      SmallObjectEvidence{LabelSpace::psg().requireClass("laptop"), "laptop",
                          LabelSpace::psg().requirePredicate("on"), "on", 3});
  g.upsertObject(far);
  g.upsertObject(makeObject(3, "chair", -4, 1));
  g.setRelations({makeRelation(3, "in front of", 2), makeRelation(6, "in front of", 1)});
  const SearchState s{"backpack", Vec2::Zero(), 0.0, {}};
  const HeuristicPlanner with = makePlanner(true), without = makePlanner(false);
  EXPECT_EQ(with.contextClassesOf(g, 2), (std::vector<std::string>{"laptop"}));
  EXPECT_EQ(with.contextClassesOf(g, 3), (std::vector<std::string>{"laptop"}));  // its group
  EXPECT_TRUE(with.contextClassesOf(g, 1).empty());
  const auto first = with.rankStops(g, s).front();
  EXPECT_TRUE(first.anchor == 2u || first.anchor == 3u) << first.anchor;
  // Without relations the evidence is not read: the near chair first, as without it.
  EXPECT_TRUE(without.contextClassesOf(g, 2).empty());
  EXPECT_TRUE(without.contextFactors(g, "backpack").empty());
  EXPECT_EQ(without.rankStops(g, s).front().anchor, 6u);
}

TEST(HeuristicPlanner, ContextOnlyRaisesClassesTheTableListsForTheTarget) {
  // A pillow on the far table is no context for a bottle: the near table stays first.
  SceneGraph g;
  g.upsertObject(makeObject(1, "dining table", 2, 0));
  g.upsertObject(makeObject(2, "dining table", -4, 0));
  g.upsertObject(makeObject(3, "pillow", -4, 0, /*large=*/false));
  g.setRelations({makeRelation(3, "on", 2)});
  const SearchState s{"bottle", Vec2::Zero(), 0.0, {}};
  EXPECT_TRUE(makePlanner(true).contextFactors(g, "bottle").empty());
  EXPECT_EQ(makePlanner(true).rankStops(g, s).front().anchor, 1u);
  // A cup there is.
  g.upsertObject(makeObject(4, "cup", -4.1, 0, /*large=*/false));
  g.setRelations({makeRelation(3, "on", 2), makeRelation(4, "on", 2)});
  EXPECT_EQ(makePlanner(true).rankStops(g, s).front().anchor, 2u);
}

}  // namespace

namespace {

// A mapped object of the target class comes first in both modes (nearest first), then the large
// objects; once inspected it is no longer a stop.
TEST(HeuristicPlanner, MappedTargetIsVisitedFirstInBothModes) {
  SceneGraph g;
  g.upsertObject(makeObject(1, "chair", 1, 0));
  g.upsertObject(makeObject(2, "backpack", 6, 0, /*large=*/false));
  g.upsertObject(makeObject(3, "backpack", 4, 3, /*large=*/false));
  g.upsertObject(makeObject(4, "cup", 2, 0, /*large=*/false));
  SearchState s{"backpack", Vec2::Zero(), 0.0, {}};
  for (const bool relations : {false, true}) {
    const auto p = makePlanner(relations);
    EXPECT_EQ(anchors(p.rankStops(g, s)), (std::vector<ObjectId>{3, 2, 1})) << relations;
    const Plan plan = p.plan(g, s);
    ASSERT_GE(plan.steps.size(), 2u);
    EXPECT_EQ(plan.steps[0].action, PlanAction::kNavigate);
    EXPECT_NEAR(plan.steps[0].target->x(), 4.0, 1e-9);
    EXPECT_EQ(plan.steps[1].action, PlanAction::kLook);
    EXPECT_EQ(plan.steps[1].objects, (std::vector<std::string>{"backpack", "backpack_3"}));
  }
  s.inspected = {3};
  EXPECT_EQ(anchors(makePlanner(true).rankStops(g, s)), (std::vector<ObjectId>{2, 1}));
  s.target_class = "bottle";  // no bottle mapped: only large objects
  EXPECT_EQ(anchors(makePlanner(true).rankStops(g, s)), (std::vector<ObjectId>{1}));
}

HeuristicPlanner tourPlanner(bool relations) {
  HeuristicPlannerConfig c;
  c.use_relations = relations;
  c.order = "tour";
  return HeuristicPlanner(c, PriorTable::defaults());
}

TEST(HeuristicPlanner, TourTakesTheNearStopOnTheWayToALikelyFarOne) {
  // Robot at 0; a chair at 1 m behind it (low prior for a bottle) and, 6 m ahead, a dining table,
  // then a counter 1 m past the table. Greedy takes the best prior per second from where it is;
  // the tour orders the stops for the least expected time over the whole route.
  SceneGraph g;
  g.upsertObject(makeObject(1, "chair", -1, 0));
  g.upsertObject(makeObject(2, "dining table", 6, 0));
  g.upsertObject(makeObject(3, "counter", 7, 0));
  const SearchState s{"bottle", Vec2::Zero(), 0.0, {}};
  const auto tour = tourPlanner(false).rankStops(g, s);
  ASSERT_EQ(tour.size(), 3u);
  // Expected time of an order = sum over legs of (leg time × prior mass not yet looked at):
  // check the tour's order is the best of all six by brute force.
  const PriorTable& pt = PriorTable::defaults();
  const std::map<ObjectId, double> w = {{1, pt.weight("bottle", "chair")},
                                        {2, pt.weight("bottle", "dining table")},
                                        {3, pt.weight("bottle", "counter")}};
  auto expected = [&](std::vector<ObjectId> order) {
    double left = w.at(1) + w.at(2) + w.at(3), total = 0.0;
    Vec2 at = Vec2::Zero();
    for (const ObjectId id : order) {
      const Vec2 p = g.findObject(id)->centroid.head<2>();
      total += ((p - at).norm() / 0.5 + 3.0) * left;
      left -= w.at(id);
      at = p;
    }
    return total;
  };
  std::vector<ObjectId> order = {1, 2, 3}, best;
  double best_cost = 1e18;
  do {
    const double e = expected(order);
    if (e < best_cost - 1e-9) best_cost = e, best = order;
  } while (std::next_permutation(order.begin(), order.end()));
  EXPECT_EQ(anchors(tour), best);
  EXPECT_NEAR(expected(anchors(tour)), best_cost, 1e-9);
  EXPECT_LE(best_cost, expected(anchors(makePlanner(false).rankStops(g, s))) + 1e-9);
}

TEST(HeuristicPlanner, TourKeepsGroupsAsOneStopAndSightingsFirst) {
  // The paper's Fig. 5 group with relations is one stop anchored at the table (it covers the
  // most); without relations every object is its own stop. A mapped target still comes first.
  SceneGraph g = figureFiveGraph();
  const SearchState s{"backpack", Vec2::Zero(), 0.0, {}};
  const auto with = tourPlanner(true).rankStops(g, s);
  ASSERT_EQ(with.size(), 2u);
  EXPECT_EQ(with[0].anchor, 1u);
  EXPECT_EQ(with[0].covers, (std::vector<ObjectId>{1, 2, 3}));
  EXPECT_EQ(tourPlanner(false).rankStops(g, s).size(), 4u);
  g.upsertObject(makeObject(9, "backpack", -2, 0, /*large=*/false));
  const auto sighted = tourPlanner(true).rankStops(g, s);
  ASSERT_EQ(sighted.size(), 3u);
  EXPECT_EQ(sighted[0].anchor, 9u);
  // Every candidate appears once, whatever tour_size cuts the exact part to.
  for (const std::size_t n : {1u, 2u, 14u}) {
    HeuristicPlannerConfig c;
    c.use_relations = false;
    c.order = "tour";
    c.tour_size = n;
    const auto stops = HeuristicPlanner(c, PriorTable::defaults()).rankStops(figureFiveGraph(), s);
    EXPECT_EQ(stops.size(), 4u) << n;
    std::set<ObjectId> seen;
    for (const auto& st : stops) seen.insert(st.anchor);
    EXPECT_EQ(seen.size(), 4u) << n;
  }
}

TEST(HeuristicPlanner, GroupLookFractionMakesAGroupCheaper) {
  const SceneGraph g = figureFiveGraph();
  const SearchState s{"backpack", Vec2::Zero(), 0.0, {}};
  HeuristicPlannerConfig c;
  const auto full = HeuristicPlanner(c, PriorTable::defaults()).rankStops(g, s);
  c.group_look_fraction = 0.0;
  const auto shared = HeuristicPlanner(c, PriorTable::defaults()).rankStops(g, s);
  ASSERT_EQ(full[0].anchor, shared[0].anchor);
  // Three objects: 3 looks vs 1 look of 3 s, same travel.
  EXPECT_NEAR(full[0].cost_s - shared[0].cost_s, 6.0, 1e-9);
}

TEST(HeuristicPlanner, TourOptionsAreValidated) {
  auto expectBad = [](auto edit, const std::string& field) {
    test::expectInvalidField<HeuristicPlannerConfig>(edit, field);
  };
  expectBad([](HeuristicPlannerConfig& c) { c.order = "random"; }, "order");
  expectBad([](HeuristicPlannerConfig& c) { c.tour_size = 0; }, "tour_size");
  expectBad([](HeuristicPlannerConfig& c) { c.tour_size = 15; }, "tour_size");
  expectBad([](HeuristicPlannerConfig& c) { c.group_look_fraction = 1.5; }, "group_look_fraction");
}

}  // namespace
