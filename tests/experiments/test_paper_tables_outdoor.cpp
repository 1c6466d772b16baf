// paper-tables outdoors: which noise profile each environment is simulated with.
#include <gtest/gtest.h>

#include "g2n/experiments/paper_tables.hpp"
#include "g2n/sim/noise_profile.hpp"

namespace g2n::experiments {
namespace {

TEST(PaperTablesOutdoor, PsgformerIsCalibratedPerSensor) {
  for (const PaperEnvironment& env : paperEnvironments()) {
    const std::string noise = environmentNoiseProfile(env, "psgformer");
    if (env.sensor == SensorKind::kLidarCamera) {
      EXPECT_EQ(noise, "psgformer-outdoor") << env.world;
    } else {
      EXPECT_EQ(noise, "psgformer") << env.world;
    }
    EXPECT_NO_THROW(sim::NoiseProfile::named(noise));
    // Any other profile applies to every environment as asked.
    EXPECT_EQ(environmentNoiseProfile(env, "harsh"), "harsh");
    EXPECT_EQ(environmentNoiseProfile(env, "psgformer-outdoor"), "psgformer-outdoor");
  }
}

}  // namespace
}  // namespace g2n::experiments
