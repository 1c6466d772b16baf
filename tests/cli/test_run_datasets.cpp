// `graph2nav run` on dataset layouts with 2D graphs from files or a TorchScript model (issue 6).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/image_io.hpp"
#include "g2n/perception/torchscript_psg_model.hpp"
#include "support/test_support.hpp"

namespace g2n {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A Redwood-layout recording of a wall 2 m ahead with a chair box in the middle of each frame.
struct RedwoodRecording {
  test::TempDir tmp;
  fs::path dir = tmp / "living_room";
  fs::path boxes = tmp / "boxes";
  RedwoodRecording() {
    fs::create_directories(dir / "color");
    fs::create_directories(dir / "depth");
    std::string log;
    for (int i = 0; i < 3; ++i) {
      char name[16];
      std::snprintf(name, sizeof name, "%05d", i);
      io::writeRgbPng(dir / "color" / (std::string(name) + ".png"),
                      RgbImage(64, 48, Rgb8{90, 90, 90}));
      DepthImage depth(64, 48, 2.0f);
      for (int v = 16; v < 40; ++v)
        for (int u = 24; u < 40; ++u) depth(u, v) = 1.6f;
      io::writeDepthPng16(dir / "depth" / (std::string(name) + ".png"), depth, 1000);
      log += std::to_string(i) + " " + std::to_string(i) + " " + std::to_string(i + 1) +
             "\n1 0 0 " + std::to_string(0.02 * i) + "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
      test::writeText(boxes / (std::string(name) + ".json"),
                      R"([{"bbox": [24, 16, 39, 39], "label": "chair", "score": 0.9},
                          {"bbox": [0, 0, 63, 15], "label": "wall-other-merged", "score": 0.8}])");
    }
    test::writeText(dir / "trajectory.log", log);
    test::writeText(
        dir / "camera_intrinsic.json",
        R"({"width": 64, "height": 48, "intrinsic_matrix": [50, 0, 0, 0, 50, 0, 31.5, 23.5, 1]})");
  }
};

TEST(CliRunDatasets, RedwoodWithBoxFiles) {
  RedwoodRecording rec;
  const auto out = rec.tmp / "out";
  const auto r = test::runCli("run " + rec.dir.string() + " --format redwood --psg " +
                              rec.boxes.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_THAT(r.stdout_text, HasSubstr("3 keyframes"));
  EXPECT_THAT(r.stderr_text, HasSubstr("note: camera intrinsics"));
  const auto run = nlohmann::json::parse(io::readFile(out / "run.json"));
  EXPECT_EQ(run["source_format"], "redwood");
  EXPECT_TRUE(fs::exists(out / "graph.json"));
}

TEST(CliRunDatasets, BadFlagsAndInputs) {
  RedwoodRecording rec;
  const auto out = (rec.tmp / "out").string();
  auto r = test::runCli("run " + rec.dir.string() + " --format bag --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.stderr_text, HasSubstr("--format"));
  // Without --psg a dataset has no 2D graphs: the error names the keyframe.
  r = test::runCli("run " + rec.dir.string() + " --out " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.stderr_text, HasSubstr("no 2D scene graph"));
  r = test::runCli("run " + rec.dir.string() + " --psg " + (rec.tmp / "nothing").string() +
                   " --out " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.stderr_text, HasSubstr("nothing: not found"));
  r = test::runCli("run " + rec.dir.string() + " --psg " + rec.boxes.string() +
                   " --psg-kind lmdb --out " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.stderr_text, HasSubstr("unknown 2D graph file kind 'lmdb'"));
  r = test::runCli("run " + rec.dir.string() + " --psg " + rec.boxes.string() + " --psg-model " +
                   (rec.tmp / "m.pt").string() + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);  // one source of 2D graphs at a time
}

TEST(CliRunDatasets, PsgModelFlagSaysWhatIsWrong) {
  RedwoodRecording rec;
  test::writeText(rec.tmp / "broken.pt", "not a TorchScript archive");
  const auto r =
      test::runCli("run " + rec.dir.string() + " --psg-model " + (rec.tmp / "broken.pt").string() +
                   " --out " + (rec.tmp / "out").string());
  EXPECT_EQ(r.exit_code, 1);
  if (perception::torchScriptBackendAvailable()) {
    EXPECT_THAT(r.stderr_text, HasSubstr("broken.pt: cannot load TorchScript model"));
  } else {
    EXPECT_THAT(r.stderr_text, HasSubstr("built without LibTorch"));
  }
}

}  // namespace
}  // namespace g2n
