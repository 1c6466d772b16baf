// GraphBuilder::makeRecord: per-segment point counts, centroids and the deterministic subsample
// (every stride-th point of each segment, stride = ceil(points / max_samples_per_segment)),
// checked against a direct per-point reference on seeded random clouds whose segments come in runs
// of random length and interleave; and its bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

#include "g2n/graph/graph_builder.hpp"

namespace g2n {
namespace {

struct Expected {
  std::uint32_t points = 0;
  Vec3 sum = Vec3::Zero();
  std::vector<Vec3f> samples;
};

// The definition, one point at a time.
std::vector<Expected> reference(const LabeledCloud& cloud, const PanopticGraph2D& psg,
                                std::size_t cap) {
  std::map<SegmentId, std::size_t> index;
  for (std::size_t i = 0; i < psg.segments.size(); ++i) index[psg.segments[i].id] = i;
  std::vector<Expected> out(psg.segments.size());
  for (const auto& p : cloud.points) ++out[index.at(p.segment)].points;
  std::vector<std::uint32_t> seen(out.size(), 0);
  for (const auto& p : cloud.points) {
    Expected& e = out[index.at(p.segment)];
    e.sum += p.p_S.cast<double>();
    const auto stride =
        std::max<std::uint32_t>(1, static_cast<std::uint32_t>((e.points + cap - 1) / cap));
    if (seen[index.at(p.segment)]++ % stride == 0) e.samples.push_back(p.p_S);
  }
  return out;
}

TEST(GraphBuilderRecord, MatchesPerPointReferenceOnRandomRuns) {
  const auto& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  for (const unsigned seed : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u}) {
    std::mt19937 rng(seed);
    GraphBuilderConfig config;
    config.max_samples_per_segment = 1 + rng() % 80;
    const GraphBuilder builder(config, labels);
    PanopticGraph2D psg;
    const int num_segments = 1 + static_cast<int>(rng() % 12);
    for (int s = 0; s < num_segments; ++s) {
      psg.segments.push_back(Segment{static_cast<SegmentId>(10 + 7 * s), chair, 0.8f, true});
    }
    LabeledCloud cloud;
    std::uniform_real_distribution<float> coord(-4.0f, 4.0f);
    const std::size_t target = rng() % 20000;
    while (cloud.points.size() < target) {
      // A run of one segment (a row span in a depth image), 1..300 points; some segments unused.
      const auto& seg = psg.segments[rng() % psg.segments.size()];
      const std::size_t len = 1 + rng() % 300;
      for (std::size_t j = 0; j < len; ++j) {
        cloud.points.push_back(
            LabeledPoint{Vec3f(coord(rng), coord(rng), coord(rng)), seg.id, seg.class_id, 0.8f});
      }
    }
    const KeyframeRecord r = builder.makeRecord(7, 0.7, Isometry3::Identity(), cloud, psg);
    const auto expected = reference(cloud, psg, config.max_samples_per_segment);
    ASSERT_EQ(r.segments.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const SegmentRecord& s = r.segments[i];
      const Expected& e = expected[i];
      EXPECT_EQ(s.segment, psg.segments[i].id);
      EXPECT_EQ(s.points, e.points) << "seed " << seed << " segment " << i;
      if (e.points) {
        EXPECT_EQ(s.centroid_S, Vec3(e.sum / static_cast<double>(e.points)))
            << "seed " << seed << " segment " << i;
      }
      ASSERT_EQ(s.samples_S.size(), e.samples.size()) << "seed " << seed << " segment " << i;
      EXPECT_LE(s.samples_S.size(), config.max_samples_per_segment);
      EXPECT_TRUE(std::equal(s.samples_S.begin(), s.samples_S.end(), e.samples.begin()))
          << "seed " << seed << " segment " << i;
    }
  }
}

TEST(GraphBuilderRecord, PointOnUnlistedSegmentNamesKeyframeAndSegment) {
  const auto& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const GraphBuilder builder(GraphBuilderConfig{}, labels);
  PanopticGraph2D psg;
  psg.segments.push_back(Segment{3, chair, 0.9f, true});
  LabeledCloud cloud;
  for (int k = 0; k < 50; ++k) cloud.points.push_back({Vec3f(0, 0, 1), 3, chair, 0.9f});
  cloud.points.push_back({Vec3f(0, 0, 1), 44, chair, 0.9f});  // after a long run of a listed one
  try {
    (void)builder.makeRecord(12, 0.0, Isometry3::Identity(), cloud, psg);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("keyframe 12"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("segment 44"), std::string::npos) << e.what();
  }
}

TEST(GraphBuilderRecord, EmptyCloudGivesEmptySegments) {
  const auto& labels = LabelSpace::psg();
  const GraphBuilder builder(GraphBuilderConfig{}, labels);
  PanopticGraph2D psg;
  psg.segments.push_back(Segment{3, labels.requireClass("table"), 0.9f, true});
  const KeyframeRecord r = builder.makeRecord(1, 0.0, Isometry3::Identity(), LabeledCloud{}, psg);
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].points, 0u);
  EXPECT_TRUE(r.segments[0].samples_S.empty());
}

}  // namespace
}  // namespace g2n
