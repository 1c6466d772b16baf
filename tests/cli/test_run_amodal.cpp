// `graph2nav run --amodal-centroids on|off`: the flag reaches the graph (run.json, config.yaml) and
// bad values are refused with one line naming the flag.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/sequence.hpp"
#include "g2n/pipeline/pipeline_config.hpp"
#include "support/test_support.hpp"
#include "two_room_sequence.hpp"

namespace g2n {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

using test::quoted;

// A short two-room sequence (first 6 frames).
fs::path writeSequence(const test::TempDir& dir) {
  const fs::path seq = dir / "seq";
  test::writeTwoRoomSequence(seq, 120, 90, 6);
  return seq;
}

TEST(RunAmodalCentroids, FlagOverridesTheConfigAndIsRecorded) {
  test::TempDir dir;
  const fs::path seq = writeSequence(dir);
  for (const char* value : {"on", "off"}) {
    const fs::path out = dir / (std::string("out_") + value);
    const auto r = test::runCli("run " + quoted(seq) + " --out " + quoted(out) +
                                " -q --amodal-centroids " + value);
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    const json run = json::parse(io::readFile(out / "run.json"));
    EXPECT_EQ(run["amodal_centroids"], std::string(value) == "on") << value;
    const auto used = parsePipelineConfigYaml(io::readFile(out / "config.yaml"), "config.yaml");
    EXPECT_EQ(used.graph.amodal_centroids, std::string(value) == "on") << value;
  }
  // The config file's setting applies without the flag, and the flag wins over it.
  test::writeText(dir / "amodal.yaml", "graph:\n  amodal_centroids: true\n");
  auto r = test::runCli("run " + quoted(seq) + " --out " + quoted(dir / "cfg") + " -q --config " +
                        quoted(dir / "amodal.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(json::parse(io::readFile(dir / "cfg" / "run.json"))["amodal_centroids"], true);
  r = test::runCli("run " + quoted(seq) + " --out " + quoted(dir / "cfg_off") + " -q --config " +
                   quoted(dir / "amodal.yaml") + " --amodal-centroids off");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(json::parse(io::readFile(dir / "cfg_off" / "run.json"))["amodal_centroids"], false);
}

// Flags and the config are checked before the sequence is opened: no sequence needed.
TEST(RunAmodalCentroids, BadValuesAreRefused) {
  test::TempDir dir;
  const fs::path seq = dir / "seq";
  auto r = test::runCli("run " + quoted(seq) + " --out " + quoted(dir / "o") +
                        " --amodal-centroids maybe");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.stderr_text.find("--amodal-centroids"), std::string::npos) << r.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "o" / "graph.json"));

  test::writeText(dir / "bad.yaml", "graph:\n  amodal:\n    min_view_concentration: 2\n");
  r = test::runCli("run " + quoted(seq) + " --out " + quoted(dir / "o") + " --config " +
                   quoted(dir / "bad.yaml"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("min_view_concentration"), std::string::npos) << r.stderr_text;

  test::writeText(dir / "typo.yaml", "graph:\n  amodal:\n    min_view_concentraton: 0.5\n");
  r = test::runCli("run " + quoted(seq) + " --out " + quoted(dir / "o") + " --config " +
                   quoted(dir / "typo.yaml"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.stderr_text.find("typo.yaml:3: graph.amodal.min_view_concentraton: unknown key"),
            std::string::npos)
      << r.stderr_text;
}

}  // namespace
}  // namespace g2n
