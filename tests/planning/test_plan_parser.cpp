#include <gtest/gtest.h>

#include "g2n/planning/plan_parser.hpp"

namespace {

using namespace g2n::planning;

TEST(PlanParser, SayNavExample) {
  const auto r = parsePlan(
      "- navigate; (3.4, 2.6); Go to DiningTable\n"
      "- look; (apple, bowl); Look for apple and bowl near the DiningTable\n");
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.plan.steps.size(), 2u);
  EXPECT_EQ(r.plan.steps[0].action, PlanAction::kNavigate);
  ASSERT_TRUE(r.plan.steps[0].target);
  EXPECT_DOUBLE_EQ(r.plan.steps[0].target->x(), 3.4);
  EXPECT_DOUBLE_EQ(r.plan.steps[0].target->y(), 2.6);
  EXPECT_EQ(r.plan.steps[0].comment, "Go to DiningTable");
  EXPECT_EQ(r.plan.steps[1].action, PlanAction::kLook);
  EXPECT_EQ(r.plan.steps[1].objects, (std::vector<std::string>{"apple", "bowl"}));
  EXPECT_EQ(r.plan.steps[1].comment, "Look for apple and bowl near the DiningTable");
  EXPECT_TRUE(r.warnings.empty());
}

TEST(PlanParser, ExtraSpacesMissingCommentAndCase) {
  const auto r = parsePlan("   -   NAVIGATE ;  (  -1.5 ,   2 )   \n-look;(bottle)\n");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.plan.steps.size(), 2u);
  EXPECT_DOUBLE_EQ(r.plan.steps[0].target->x(), -1.5);
  EXPECT_DOUBLE_EQ(r.plan.steps[0].target->y(), 2.0);
  EXPECT_TRUE(r.plan.steps[0].comment.empty());
  EXPECT_EQ(r.plan.steps[1].objects, (std::vector<std::string>{"bottle"}));
}

TEST(PlanParser, SkipsIfLinesProseAndCodeFences) {
  const auto r = parsePlan(
      "Here is my plan:\n```\n- navigate; (1, 2); first\nIf the bottle is not there, go on.\n"
      "- If not found; (0, 0); skip\n- look; (bottle)\n```\nGood luck!");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.plan.steps.size(), 2u);
  EXPECT_EQ(r.plan.steps[0].comment, "first");
}

TEST(PlanParser, UnicodeMinusFullWidthAndNumberFormats) {
  // U+2212 minus, full-width parentheses/semicolon, exponent, leading '+' and '.5'.
  const auto r = parsePlan(
      "\xE2\x80\xA2 navigate\xEF\xBC\x9B \xEF\xBC\x88\xE2\x88\x92"
      "2.5, 1e1\xEF\xBC\x89; caf\xC3\xA9\n"
      "- navigate; [+3, .5]; x\n- navigate; x=4.25, y=-0.75\n");
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.plan.steps.size(), 3u);
  EXPECT_DOUBLE_EQ(r.plan.steps[0].target->x(), -2.5);
  EXPECT_DOUBLE_EQ(r.plan.steps[0].target->y(), 10.0);
  EXPECT_EQ(r.plan.steps[0].comment, "caf\xC3\xA9");
  EXPECT_DOUBLE_EQ(r.plan.steps[1].target->x(), 3.0);
  EXPECT_DOUBLE_EQ(r.plan.steps[1].target->y(), 0.5);
  EXPECT_DOUBLE_EQ(r.plan.steps[2].target->x(), 4.25);
  EXPECT_DOUBLE_EQ(r.plan.steps[2].target->y(), -0.75);
}

TEST(PlanParser, NumberedListsAndTupleForm) {
  const auto r =
      parsePlan("1. navigate; (1.0, 2.0); a\n2) (look, (bottle))\nStep 3: go to; (4, 5)\n");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.plan.steps.size(), 3u);
  EXPECT_EQ(r.plan.steps[1].action, PlanAction::kLook);
  EXPECT_EQ(r.plan.steps[1].objects, (std::vector<std::string>{"bottle"}));
  EXPECT_DOUBLE_EQ(r.plan.steps[2].target->x(), 4.0);
}

TEST(PlanParser, NamedTargetsIgnoreDigitsInNames) {
  const auto r = parsePlan("- navigate; chair_3; go\n- navigate; chair_3 (1.20, 0.80); echo\n");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.plan.steps.size(), 2u);
  EXPECT_FALSE(r.plan.steps[0].target);
  EXPECT_EQ(r.plan.steps[0].target_name, "chair_3");
  ASSERT_TRUE(r.plan.steps[1].target);
  EXPECT_DOUBLE_EQ(r.plan.steps[1].target->x(), 1.2);
}

TEST(PlanParser, JunkAndUnsupportedLinesBecomeWarnings) {
  const auto r = parsePlan(
      "- open; (fridge); open it\n- navigate; (1, 2, 3); 3D?\n- navigate;\n"
      "- dance wildly\n- look; (cup)\n");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.plan.steps.size(), 1u);
  EXPECT_EQ(r.warnings.size(), 4u);
  EXPECT_NE(r.warnings[0].find("line 1"), std::string::npos);
  EXPECT_NE(r.warnings[0].find("open"), std::string::npos);
}

TEST(PlanParser, EmptyAndProseOnlyAnswersAreErrors) {
  EXPECT_FALSE(parsePlan("").ok());
  EXPECT_EQ(parsePlan("   \n\t").error, "empty answer");
  const auto r = parsePlan("I am sorry, I cannot help with that.");
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.error.empty());
  EXPECT_FALSE(parsePlan("```\n```").ok());
}

TEST(PlanParser, JsonVariant) {
  const auto r = parsePlan(
      "```json\n{\"plan\": [{\"action\": \"navigate\", \"target\": [1.5, -2], \"comment\": \"go\"},"
      " {\"action\": \"look\", \"objects\": [\"bottle\", \"cup\"]},"
      " {\"action\": \"navigate\", \"target\": {\"x\": 3, \"y\": 4}},"
      " {\"action\": \"navigate\", \"object\": \"sink_2\"},"
      " {\"action\": \"fly\"}, 7]}\n```");
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.plan.steps.size(), 4u);
  EXPECT_DOUBLE_EQ(r.plan.steps[0].target->y(), -2.0);
  EXPECT_EQ(r.plan.steps[0].comment, "go");
  EXPECT_EQ(r.plan.steps[1].objects.size(), 2u);
  EXPECT_DOUBLE_EQ(r.plan.steps[2].target->x(), 3.0);
  EXPECT_EQ(r.plan.steps[3].target_name, "sink_2");
  EXPECT_EQ(r.warnings.size(), 2u);
}

TEST(PlanParser, JsonBareArrayAndBrokenJson) {
  const auto a = parseJsonPlan("[{\"action\": \"look\", \"objects\": \"bottle and cup\"}]");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.plan.steps[0].objects, (std::vector<std::string>{"bottle", "cup"}));
  const auto b = parseJsonPlan("{\"plan\": [{\"action\": \"navigate\", \"target\": [1, }");
  EXPECT_FALSE(b.ok());
  EXPECT_FALSE(parseJsonPlan("{\"plan\": 3}").ok());
  EXPECT_FALSE(parseJsonPlan("{\"plan\": [{\"action\": \"navigate\"}]}").ok());
}

TEST(PlanParser, FormatRoundTrip) {
  Plan p;
  PlanStep n;
  n.target = g2n::Vec2(1.25, -3.5);
  n.comment = "Go to table_1";
  p.steps.push_back(n);
  PlanStep l;
  l.action = PlanAction::kLook;
  l.objects = {"bottle", "chair_3"};
  l.comment = "look";
  p.steps.push_back(l);
  const auto r = parsePlan(formatSayNav(p));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.plan.steps.size(), 2u);
  EXPECT_DOUBLE_EQ(r.plan.steps[0].target->x(), 1.25);
  EXPECT_DOUBLE_EQ(r.plan.steps[0].target->y(), -3.5);
  EXPECT_EQ(r.plan.steps[0].comment, "Go to table_1");
  EXPECT_EQ(r.plan.steps[1].objects, l.objects);
}

TEST(PlanParser, PointParser) {
  EXPECT_TRUE(parsePoint("(1, 2)"));
  EXPECT_FALSE(parsePoint("(1, 2, 3)"));
  EXPECT_FALSE(parsePoint("(3,4, 2,6)"));  // decimal commas: ambiguous
  EXPECT_FALSE(parsePoint("table_1"));
  EXPECT_FALSE(parsePoint("(nan, 1)"));
  EXPECT_FALSE(parsePoint("(1e999, 1)"));
}

}  // namespace
