// latencyGrowth: median of the last 100 samples over the median of samples [50, 150).
#include <gtest/gtest.h>

#include <vector>

#include "g2n/pipeline/latency.hpp"

namespace g2n {
namespace {

TEST(LatencyGrowth, FlatSeriesIsOne) {
  std::vector<double> v(400, 10.0);
  ASSERT_TRUE(latencyGrowth(v));
  EXPECT_DOUBLE_EQ(*latencyGrowth(v), 1.0);
}

TEST(LatencyGrowth, ComparesTheLastHundredWithKeyframesFiftyToHundredFifty) {
  std::vector<double> v(300, 0.0);
  for (std::size_t i = 0; i < 50; ++i) v[i] = 1000.0;  // start-up keyframes: not counted
  for (std::size_t i = 50; i < 150; ++i) v[i] = 8.0;
  for (std::size_t i = 150; i < 200; ++i) v[i] = 50.0;  // neither window
  for (std::size_t i = 200; i < 300; ++i) v[i] = 12.0;
  ASSERT_TRUE(latencyGrowth(v));
  EXPECT_DOUBLE_EQ(*latencyGrowth(v), 1.5);
  const auto windows = latencyGrowthWindows(v);
  ASSERT_TRUE(windows);
  EXPECT_DOUBLE_EQ(windows->early_ms, 8.0);
  EXPECT_DOUBLE_EQ(windows->late_ms, 12.0);
  // A slow tail shows up.
  for (std::size_t i = 240; i < 300; ++i) v[i] = 24.0;
  EXPECT_DOUBLE_EQ(*latencyGrowth(v), 3.0);
}

TEST(LatencyGrowth, UndefinedForShortRunsOrZeroBaseline) {
  EXPECT_FALSE(latencyGrowth(std::vector<double>(249, 5.0)));
  EXPECT_FALSE(latencyGrowth({}));
  EXPECT_FALSE(latencyGrowthWindows(std::vector<double>(249, 5.0)));
  std::vector<double> v(300, 0.0);
  EXPECT_FALSE(latencyGrowth(v));
}

}  // namespace
}  // namespace g2n
