// `graph2nav run` latency outputs: latency.csv (one row per keyframe, the samples run.json's
// percentiles summarise) and run.json's latency_windows.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/sequence.hpp"
#include "support/test_support.hpp"
#include "two_room_sequence.hpp"

namespace g2n {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

TEST(RunLatencyOutputs, CsvRowsMatchRunJsonSamples) {
  test::TempDir dir;
  const fs::path seq = dir / "seq";
  const auto poses = test::writeTwoRoomSequence(seq, 96, 72);

  const fs::path out = dir / "out";
  const auto r = test::runCli("run '" + seq.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("latency.csv"), std::string::npos) << r.stdout_text;
  const json run = json::parse(io::readFile(out / "run.json"));

  std::ifstream csv(out / "latency.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const auto header = splitCsv(line);
  auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    ADD_FAILURE() << "no column " << name << " in " << line;
    return std::size_t{0};
  };
  const std::size_t c_index = column("index"), c_total = column("total_ms"),
                    c_cpu = column("cpu_total_ms"), c_fusion = column("fusion_ms"),
                    c_regions = column("region_update"), c_voxels = column("voxels");
  std::vector<double> totals;
  std::size_t rows = 0, region_updates = 0;
  double max_total = 0.0, last_voxels = 0.0;
  while (std::getline(csv, line)) {
    const auto cells = splitCsv(line);
    ASSERT_EQ(cells.size(), header.size()) << line;
    EXPECT_EQ(std::stoul(cells[c_index]), rows);
    const double total = std::stod(cells[c_total]);
    EXPECT_GE(total, std::stod(cells[c_fusion]));
    EXPECT_GE(std::stod(cells[c_cpu]), 0.0);
    max_total = std::max(max_total, total);
    region_updates += cells[c_regions] == "1" ? 1 : 0;
    const double voxels = std::stod(cells[c_voxels]);
    EXPECT_GE(voxels, last_voxels);  // no loop closure here: the map only grows
    last_voxels = voxels;
    ++rows;
  }
  EXPECT_EQ(rows, poses.size());
  EXPECT_EQ(rows, run["latency_ms"]["total"]["count"].get<std::size_t>());
  EXPECT_NEAR(max_total, run["latency_ms"]["total"]["max"].get<double>(), 1e-3);
  // Region updates every region_interval (50) keyframes: none in a 38-keyframe run.
  EXPECT_EQ(region_updates, run["latency_ms"].contains("regions") ? 1u : 0u);
  EXPECT_EQ(last_voxels, run["counts"]["voxels"].get<double>());

  const json& lw = run["latency_windows"];
  EXPECT_EQ(lw["window"], 100);
  ASSERT_EQ(lw["windows"].size(), 1u);
  EXPECT_EQ(lw["windows"][0]["first"], 0);
  EXPECT_EQ(lw["windows"][0]["last"], rows - 1);
  EXPECT_NEAR(lw["windows"][0]["p95"].get<double>(), run["latency_ms"]["total"]["p95"], 1e-9);
  EXPECT_TRUE(lw["growth"].is_null());  // under 250 keyframes
  EXPECT_TRUE(lw["cpu_growth"].is_null());
}

}  // namespace
}  // namespace g2n
