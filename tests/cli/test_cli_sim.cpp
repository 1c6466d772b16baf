// `graph2nav sim`: a short run writes a sequence and a summary; bad flags give one clear error.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_support.hpp"

namespace {

using g2n::test::runCli;

TEST(CliSim, ShortRunWritesASequenceAndASummary) {
  g2n::test::TempDir dir;
  const auto out = dir / "seq";
  const auto r = runCli("sim --world apartment --seed 3 --noise clean --max-keyframes 3 --out " +
                        out.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("3 keyframes"), std::string::npos) << r.stdout_text;
  EXPECT_NE(r.stdout_text.find("world apartment"), std::string::npos) << r.stdout_text;
  for (const char* f : {"sequence.json", "poses.txt", "gt/objects.json", "rgb/000002.png",
                        "depth/000002.png", "psg/000002.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  }
}

TEST(CliSim, BadFlagsAndSpecsAreOneClearError) {
  g2n::test::TempDir dir;
  const std::string out = " --out " + (dir / "seq").string();
  auto r = runCli("sim --world moon" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("unknown preset 'moon'"), std::string::npos) << r.stderr_text;
  r = runCli("sim --noise gentle --max-keyframes 1" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("gentle"), std::string::npos) << r.stderr_text;
  r = runCli("sim --sensor sonar" + out);
  EXPECT_EQ(r.exit_code, 2);
  r = runCli("sim --length-m -5" + out);
  EXPECT_EQ(r.exit_code, 2);
  r = runCli("sim --world lab");  // --out is required
  EXPECT_EQ(r.exit_code, 2);
  g2n::test::writeText(dir / "bad.yaml",
                       "name: x\nregions:\n  - name: a\n    min: [0, 0]\n"
                       "    max: [4, 4]\n    groups:\n      - class: sofa\n");
  r = runCli("sim --world " + (dir / "bad.yaml").string() + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("regions[0].groups[0].class: unknown class 'sofa'"),
            std::string::npos)
      << r.stderr_text;
}

}  // namespace
