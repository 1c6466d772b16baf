#include <gtest/gtest.h>

#include <string>

#include "g2n/graph/geometric_relations.hpp"

namespace g2n {
namespace {

GeometricBox box(Vec3 lo, Vec3 hi, std::optional<Vec2> front = std::nullopt) {
  GeometricBox b;
  b.aabb.min = lo;
  b.aabb.max = hi;
  b.centroid = b.aabb.center();
  b.front = front;
  return b;
}

class Geometry : public ::testing::Test {
 protected:
  const LabelSpace& labels = LabelSpace::psg();
  GeometricRelations geo{GeometricRelationConfig{}, labels};
  PredicateId p(const char* n) const { return labels.requirePredicate(n); }
};

TEST_F(Geometry, OnNeedsContactAndOverlap) {
  const auto table = box({0, 0, 0}, {1.2, 0.8, 0.75});
  const auto cup = box({0.5, 0.3, 0.75}, {0.6, 0.4, 0.87});
  auto v = geo.evaluate(cup, table);
  EXPECT_TRUE(v.holdsPredicate(p("on")));
  EXPECT_FALSE(v.rulesOut(p("on")));
  EXPECT_FALSE(v.holdsPredicate(p("beside")));
  EXPECT_TRUE(v.rulesOut(p("beside")));
  // Floating 0.5 m above: no contact → on is impossible, over holds.
  const auto lamp = box({0.5, 0.3, 1.25}, {0.6, 0.4, 1.4});
  v = geo.evaluate(lamp, table);
  EXPECT_TRUE(v.rulesOut(p("on")));
  EXPECT_TRUE(v.holdsPredicate(p("over")));
  // Beside the table on the floor: not on, not over.
  const auto bin = box({1.4, 0.0, 0.0}, {1.7, 0.3, 0.5});
  v = geo.evaluate(bin, table);
  EXPECT_TRUE(v.rulesOut(p("on")));
  EXPECT_TRUE(v.rulesOut(p("over")));
  EXPECT_TRUE(v.holdsPredicate(p("beside")));
}

TEST_F(Geometry, InIsContainment) {
  const auto shelf = box({0, 0, 0}, {1, 0.4, 2});
  const auto book = box({0.2, 0.1, 1.0}, {0.4, 0.3, 1.25});
  auto v = geo.evaluate(book, shelf);
  EXPECT_TRUE(v.holdsPredicate(p("in")));
  v = geo.evaluate(shelf, book);  // the larger one is never in the smaller
  EXPECT_TRUE(v.rulesOut(p("in")));
}

GeometricBox ofClass(GeometricBox b, ClassId c) {
  b.class_id = c;
  return b;
}

TEST_F(Geometry, NoCarInACarWhenOneEstimateSpansTwoNeighbours) {
  // Two cars parked side by side along x (0.6 m apart), reconstructed as one 4.5 m x 4.6 m
  // estimate, and the second car's own estimate: 90 % inside the merged box, but the merged box is
  // no longer than one car along y, so it cannot hold it.
  const ClassId car = labels.requireClass("car");
  const auto merged = box({0, 0, 0}, {4.4, 4.6, 1.5});
  const auto second = box({2.5, 0.05, 0}, {4.3, 4.55, 1.45});
  auto v = geo.evaluate(second, merged);
  EXPECT_FALSE(v.holdsPredicate(p("in")));
  EXPECT_FALSE(v.rulesOut(p("in"))) << "by size alone: not asserted, not vetoed";
  EXPECT_FALSE(v.rulesOut(p("beside"))) << "the 2D graph's beside must survive";
  // Same boxes with the class known: `in` is impossible, beside still possible.
  v = geo.evaluate(ofClass(second, car), ofClass(merged, car));
  EXPECT_FALSE(v.holdsPredicate(p("in")));
  EXPECT_TRUE(v.rulesOut(p("in")));
  EXPECT_FALSE(v.rulesOut(p("beside")));
  // A box narrower than its content along an axis cannot hold it, whatever the classes.
  EXPECT_TRUE(geo.evaluate(box({0.1, 0, 0}, {1.9, 4.5, 1.4}), box({0, 0.5, 0}, {4.4, 4.4, 1.5}))
                  .rulesOut(p("in")));
  // Four cars merged in a 2 x 2 block is larger along both axes, but a car still does not hold a
  // car: same class rules `in` out, without the class the size alone would assert it.
  const auto block = box({0, 0, 0}, {4.4, 9.6, 1.5});
  const auto corner = box({0.1, 0.1, 0}, {1.9, 4.6, 1.45});
  EXPECT_TRUE(geo.evaluate(corner, block).holdsPredicate(p("in")));
  v = geo.evaluate(ofClass(corner, car), ofClass(block, car));
  EXPECT_FALSE(v.holdsPredicate(p("in")));
  EXPECT_TRUE(v.rulesOut(p("in")));
  EXPECT_FALSE(v.rulesOut(p("beside")));
  // Two benches overlapping end to end: no bench in a bench.
  const ClassId bench = labels.requireClass("bench");
  const auto long_bench = box({0, 0, 0}, {3.6, 0.6, 0.9});
  const auto short_bench = box({1.9, 0.02, 0}, {3.5, 0.58, 0.85});
  EXPECT_FALSE(geo.evaluate(short_bench, long_bench).holdsPredicate(p("in")));
  EXPECT_FALSE(geo.evaluate(ofClass(short_bench, bench), ofClass(long_bench, bench))
                   .holdsPredicate(p("in")));
}

TEST_F(Geometry, ContainersOfAnotherClassStillHoldTheirContent) {
  // A book in a shelf (both classes known), a bottle in a cabinet, a cup in a bowl wider than it.
  const auto shelf = ofClass(box({0, 0, 0}, {1, 0.4, 2}), labels.requireClass("shelf"));
  const auto book = ofClass(box({0.2, 0.1, 1.0}, {0.4, 0.3, 1.25}), labels.requireClass("book"));
  EXPECT_TRUE(geo.evaluate(book, shelf).holdsPredicate(p("in")));
  const auto cabinet = ofClass(box({0, 0, 0}, {0.8, 0.5, 0.9}), labels.requireClass("cabinet"));
  const auto bottle =
      ofClass(box({0.3, 0.2, 0.1}, {0.38, 0.28, 0.4}), labels.requireClass("bottle"));
  EXPECT_TRUE(geo.evaluate(bottle, cabinet).holdsPredicate(p("in")));
  const auto bowl = ofClass(box({0, 0, 0.75}, {0.25, 0.25, 0.85}), labels.requireClass("bowl"));
  const auto cup = ofClass(box({0.07, 0.07, 0.76}, {0.17, 0.17, 0.84}), labels.requireClass("cup"));
  EXPECT_TRUE(geo.evaluate(cup, bowl).holdsPredicate(p("in")));
  // A container barely wider than its content (1.1x along y): neither asserted nor vetoed.
  const auto snug = box({0.1, 0.01, 1.0}, {0.3, 0.37, 1.25});
  const auto narrow_shelf = box({0, -0.01, 0}, {1, 0.395, 2});
  const auto w = geo.evaluate(snug, narrow_shelf);
  EXPECT_FALSE(w.holdsPredicate(p("in")));
  EXPECT_FALSE(w.rulesOut(p("in")));
}

TEST_F(Geometry, StuffHoldsThingsOnlyWhereItIsFurniture) {
  // A fence around a 40 m x 20 m lot: its box spans the lot, so a car's box lies inside it, but
  // the car is not in the fence. Neither asserted nor vetoed. Shelf is stuff too, and holds books.
  const auto fence = ofClass(box({0, 0, 0}, {40, 20, 1.6}), labels.requireClass("fence-merged"));
  const auto car = ofClass(box({10, 5, 0}, {14.5, 6.8, 1.5}), labels.requireClass("car"));
  auto v = geo.evaluate(car, fence);
  EXPECT_FALSE(v.holdsPredicate(p("in")));
  EXPECT_FALSE(v.rulesOut(p("in")));
  EXPECT_TRUE(geo.evaluate(box({10, 5, 0}, {14.5, 6.8, 1.5}), box({0, 0, 0}, {40, 20, 1.6}))
                  .holdsPredicate(p("in")))
      << "without classes the box decides";
  const auto shelf = ofClass(box({0, 0, 0}, {1, 0.4, 2}), labels.requireClass("shelf"));
  ASSERT_TRUE(labels.isStuff(*shelf.class_id));
  const auto book = ofClass(box({0.2, 0.1, 1.0}, {0.4, 0.3, 1.25}), labels.requireClass("book"));
  EXPECT_TRUE(geo.evaluate(book, shelf).holdsPredicate(p("in")));
  // Without shelf in the list, the shelf no longer holds the book.
  GeometricRelationConfig c;
  c.in_stuff_containers = {"cabinet-merged"};
  const GeometricRelations strict(c, labels);
  EXPECT_FALSE(strict.evaluate(book, shelf).holdsPredicate(p("in")));
  // A misspelt class is an error naming the field, not a silently shorter list.
  c.in_stuff_containers = {"cabinet-merged", "shelve"};
  try {
    const GeometricRelations bad(c, labels);
    ADD_FAILURE() << "an unknown class was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("in_stuff_containers"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("shelve"), std::string::npos) << e.what();
  }
}

TEST_F(Geometry, BesideNeedsSmallGapAndComparableExtent) {
  const auto a = box({0, 0, 0}, {0.5, 0.5, 0.9});
  EXPECT_TRUE(geo.evaluate(box({0.8, 0, 0}, {1.3, 0.5, 0.9}), a).holdsPredicate(p("beside")));
  EXPECT_FALSE(geo.evaluate(box({2.0, 0, 0}, {2.5, 0.5, 0.9}), a).holdsPredicate(p("beside")));
  EXPECT_TRUE(geo.evaluate(box({2.0, 0, 0}, {2.5, 0.5, 0.9}), a).rulesOut(p("beside")));
  // A 20 m wall next to a chair: not comparable.
  EXPECT_FALSE(geo.evaluate(a, box({0.6, -10, 0}, {0.7, 10, 2.5})).holdsPredicate(p("beside")));
}

TEST_F(Geometry, InFrontOfUsesTheObjectsFront) {
  // Desk facing -y (seen from there); chair at its front, another behind it.
  const auto desk = box({0, 0, 0}, {1.4, 0.7, 0.75}, Vec2(0, -1));
  const auto front_chair = box({0.5, -0.7, 0}, {1.0, -0.2, 0.9});
  const auto back_chair = box({0.5, 0.9, 0}, {1.0, 1.4, 0.9});
  EXPECT_TRUE(geo.evaluate(front_chair, desk).holdsPredicate(p("in front of")));
  EXPECT_FALSE(geo.evaluate(back_chair, desk).holdsPredicate(p("in front of")));
  // Behind the seen front it is not asserted, but not vetoed either: a camera on the far side
  // sees that chair in front of the desk.
  EXPECT_FALSE(geo.evaluate(back_chair, desk).rulesOut(p("in front of")));
  // Far away, or standing on the desk, it is impossible.
  EXPECT_TRUE(geo.evaluate(box({0.5, -3.5, 0}, {1.0, -3.0, 0.9}), desk).rulesOut(p("in front of")));
  EXPECT_TRUE(
      geo.evaluate(box({0.5, 0.1, 0.75}, {0.8, 0.4, 1.0}), desk).rulesOut(p("in front of")));
  // A chair at the desk's side (beyond its x extent, level with it) is not asserted, not vetoed.
  const auto side_chair = box({1.6, 0.1, 0}, {2.1, 0.6, 0.9});
  EXPECT_FALSE(geo.evaluate(side_chair, desk).holdsPredicate(p("in front of")));
  EXPECT_FALSE(geo.evaluate(side_chair, desk).rulesOut(p("in front of")));
  // Without a known front, neither asserted nor vetoed.
  const auto plain = box({0, 0, 0}, {1.4, 0.7, 0.75});
  EXPECT_FALSE(geo.evaluate(front_chair, plain).holdsPredicate(p("in front of")));
  EXPECT_FALSE(geo.evaluate(front_chair, plain).rulesOut(p("in front of")));
}

TEST_F(Geometry, OverlappingFootprintsAtOneHeightWithholdButDoNotVeto) {
  // A chair whose reconstructed box reaches 0.2 m under the table top: neither beside nor in front
  // of is asserted, and neither is ruled out (the 2D graph may say it).
  const auto table = box({0, 0, 0}, {1.6, 0.9, 0.75});
  const auto chair = box({1.4, 0.2, 0}, {1.9, 0.7, 0.9});
  const auto v = geo.evaluate(chair, table);
  EXPECT_FALSE(v.holdsPredicate(p("beside")));
  EXPECT_FALSE(v.rulesOut(p("beside")));
  EXPECT_FALSE(v.rulesOut(p("in front of")));
  // The same footprint one metre up (a lamp hanging over the table): both are impossible.
  const auto lamp = box({1.4, 0.2, 1.8}, {1.9, 0.7, 2.1});
  const auto w = geo.evaluate(lamp, table);
  EXPECT_TRUE(w.rulesOut(p("beside")));
}

TEST_F(Geometry, FarForAVetoScalesWithTheLargerObject) {
  // A bench 1.5 m from a 4 m tree crown: not asserted beside, but not impossible either; the same
  // gap between two chairs is.
  const auto tree = box({0, 0, 1.0}, {4, 4, 5.0});
  const auto bench = box({-3.5, 1.5, 0}, {-1.5, 2.0, 0.8});
  EXPECT_FALSE(geo.evaluate(bench, tree).holdsPredicate(p("beside")));
  EXPECT_FALSE(geo.evaluate(bench, tree).rulesOut(p("beside")));
  EXPECT_TRUE(geo.evaluate(bench, box({-3.5, 1.5, 8}, {-1.5, 2.0, 9})).rulesOut(p("beside")))
      << "over it is still impossible";
  const auto chair = box({0, 0, 0}, {0.5, 0.5, 0.9});
  EXPECT_TRUE(geo.evaluate(box({2.0, 0, 0}, {2.5, 0.5, 0.9}), chair).rulesOut(p("beside")));
  EXPECT_TRUE(geo.evaluate(box({9.0, 1.5, 0}, {10.0, 2.0, 0.8}), tree).rulesOut(p("beside")));
}

TEST_F(Geometry, ConfigValidation) {
  GeometricRelationConfig c;
  c.contact_tolerance_m = 0;
  EXPECT_THROW(GeometricRelations(c, labels), std::invalid_argument);
  c = {};
  c.min_support_overlap = 1.5;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.in_min_container_ratio = 0.9;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("in_min_container_ratio"), std::string::npos);
  }
  EXPECT_NEAR(horizontalGap(box({0, 0, 0}, {1, 1, 1}).aabb, box({4, 5, 0}, {5, 6, 1}).aabb), 5.0,
              1e-12);
  EXPECT_NEAR(footprintOverlapArea(box({0, 0, 0}, {2, 2, 1}).aabb, box({1, 1, 5}, {3, 3, 6}).aabb),
              1.0, 1e-12);
}

}  // namespace
}  // namespace g2n
