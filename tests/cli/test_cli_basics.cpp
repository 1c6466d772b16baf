#include <gtest/gtest.h>

#include "support/test_support.hpp"

namespace g2n {
namespace {

TEST(Cli, HelpListsSubcommands) {
  const auto r = test::runCli("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.stdout_text.find("labels"), std::string::npos) << r.stdout_text;
}

TEST(Cli, NoSubcommandIsAUsageError) {
  const auto r = test::runCli("");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(Cli, UnknownSubcommandOrFlagIsAUsageError) {
  EXPECT_EQ(test::runCli("frobnicate").exit_code, 2);
  const auto r = test::runCli("labels --no-such-flag");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.stderr_text.find("no-such-flag"), std::string::npos) << r.stderr_text;
}

TEST(Cli, LabelsPrintsTheLabelSpace) {
  const auto r = test::runCli("labels");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.stdout_text.find("133 classes (80 things, 53 stuff), 56 predicates"),
            std::string::npos);
  const auto p = test::runCli("labels --predicates");
  ASSERT_EQ(p.exit_code, 0);
  EXPECT_NE(p.stdout_text.find("parked on"), std::string::npos);
}

}  // namespace
}  // namespace g2n
