#include <gtest/gtest.h>

#include "g2n/planning/prior_table.hpp"
#include "support/test_support.hpp"

namespace {

using g2n::planning::PriorTable;

TEST(PriorTable, DefaultsMatchTheDocumentedTable) {
  const auto& t = PriorTable::defaults();
  EXPECT_TRUE(t.hasTarget("bottle"));
  EXPECT_TRUE(t.hasTarget("backpack"));
  EXPECT_GT(t.weight("bottle", "dining table"), t.weight("bottle", "bed"));
  EXPECT_GT(t.weight("backpack", "chair"), t.weight("backpack", "refrigerator"));
  EXPECT_DOUBLE_EQ(t.weight("backpack", "toilet"), t.defaultWeight());  // not listed
  EXPECT_DOUBLE_EQ(t.weight("zebra", "chair"), 0.0);                    // unknown target
  const auto& e = t.entries("bottle");
  ASSERT_FALSE(e.empty());
  for (std::size_t i = 1; i < e.size(); ++i) EXPECT_GE(e[i - 1].weight, e[i].weight);
  // Loading the shipped file gives the same table as the compiled-in copy.
  const auto file = PriorTable::load(std::string(G2N_SOURCE_DIR) + "/config/planning/priors.yaml");
  EXPECT_EQ(file.targets(), t.targets());
}

TEST(PriorTable, BadTablesNameTheField) {
  auto msg = [](const std::string& yaml) {
    try {
      PriorTable::fromYaml(yaml, "p.yaml");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("targets: {bottle: {sofa: 0.3}}").find("p.yaml: targets.bottle.sofa"),
            std::string::npos);
  EXPECT_NE(msg("targets: {bottel: {chair: 0.3}}").find("unknown PSG class 'bottel'"),
            std::string::npos);
  EXPECT_NE(msg("targets: {bottle: {chair: -1}}").find("must be > 0"), std::string::npos);
  EXPECT_NE(msg("targets: {bottle: {chair: abc}}").find("must be a number"), std::string::npos);
  EXPECT_NE(msg("targets: {bottle: {chair: {weight: 1, place: under}}}").find(".place"),
            std::string::npos);
  EXPECT_NE(msg("format: other/1\ntargets: {bottle: {chair: 1}}").find("format"),
            std::string::npos);
  EXPECT_NE(msg("targets: [").find("invalid YAML"), std::string::npos);
  EXPECT_NE(msg("default_weight: 1").find("targets"), std::string::npos);
  EXPECT_THROW(PriorTable::load("/nonexistent/priors.yaml"), std::runtime_error);
}

TEST(PriorTable, ContextSectionBoostsDistinctCoOccurringClasses) {
  const auto& t = PriorTable::defaults();
  EXPECT_GT(t.contextBoost("bottle", "cup"), 0.0);
  EXPECT_GT(t.contextBoost("backpack", "laptop"), 0.0);
  EXPECT_DOUBLE_EQ(t.contextBoost("backpack", "pillow"), 0.0);  // not listed
  EXPECT_DOUBLE_EQ(t.contextBoost("zebra", "cup"), 0.0);
  EXPECT_TRUE(t.context("dog").empty());
  const auto p = PriorTable::fromYaml(
      "targets: {bottle: {chair: 1}}\ncontext: {bottle: {cup: 1.5, bowl: 0.5}}", "p.yaml");
  EXPECT_DOUBLE_EQ(p.contextFactor("bottle", {}), 1.0);
  EXPECT_DOUBLE_EQ(p.contextFactor("bottle", {"cup"}), 2.5);
  // A class counts once however many of it there are; unlisted classes add nothing.
  EXPECT_DOUBLE_EQ(p.contextFactor("bottle", {"cup", "bowl", "cup", "pillow"}), 3.0);
  EXPECT_DOUBLE_EQ(p.contextFactor("backpack", {"cup"}), 1.0);
}

TEST(PriorTable, BadContextSectionsNameTheField) {
  auto msg = [](const std::string& context) {
    try {
      PriorTable::fromYaml("targets: {bottle: {chair: 1}}\ncontext: " + context, "p.yaml");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("[cup]").find("p.yaml: context"), std::string::npos);
  EXPECT_NE(msg("{bottel: {cup: 1}}").find("context.bottel"), std::string::npos);
  EXPECT_NE(msg("{backpack: {cup: 1}}").find("not a target listed"), std::string::npos);
  EXPECT_NE(msg("{bottle: [cup]}").find("context.bottle"), std::string::npos);
  EXPECT_NE(msg("{bottle: {cupp: 1}}").find("unknown PSG class 'cupp'"), std::string::npos);
  EXPECT_NE(msg("{bottle: {cup: 0}}").find("context.bottle.cup (line 2): must be > 0"),
            std::string::npos);
  EXPECT_NE(msg("{bottle: {cup: many}}").find("must be a number"), std::string::npos);
  EXPECT_EQ(msg("{bottle: {cup: 1}}"), "no error");
}

}  // namespace
