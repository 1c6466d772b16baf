// The network-output contract (decodePsgOutputs), independent of LibTorch.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "g2n/perception/torchscript_psg_model.hpp"
#include "support/test_support.hpp"

namespace {

using namespace g2n;
using ::testing::HasSubstr;

perception::PsgNetworkOutputs threeSegments() {
  perception::PsgNetworkOutputs o;
  o.width = 3;
  o.height = 2;
  o.panoptic = {0, 1, 2, 3, 3, 1};
  o.segment_classes = {0, 56, 120};
  o.segment_scores = {0.9f, 0.1f, 0.8f};
  o.relations = {{0, 2, 3}, {1, 2, 0}, {2, 0, 5}, {0, 0, 1}};
  o.relation_scores = {0.5f, 0.9f, 0.95f, 0.99f};
  return o;
}

using ::g2n::test::errorOf;

TEST(PsgOutputs, ThresholdsReindexAndSortRelations) {
  perception::TorchScriptPsgConfig cfg;
  cfg.segment_score_threshold = 0.3f;
  const auto g = perception::decodePsgOutputs(threeSegments(), cfg, LabelSpace::psg(), "m.pt");
  ASSERT_EQ(g.segments.size(), 2u);  // segment 2 (score 0.1) dropped
  EXPECT_EQ(g.segments[0].id, 1u);
  EXPECT_EQ(g.segments[1].id, 3u);
  EXPECT_EQ(g.segment_ids(2, 0), kVoidSegment);  // was segment 2
  EXPECT_EQ(g.segment_ids(0, 1), 3u);
  // Relations touching the dropped segment and self-relations go; the rest best first.
  ASSERT_EQ(g.relations.size(), 2u);
  EXPECT_EQ(g.relations[0].predicate, 5);
  EXPECT_EQ(g.relations[0].subject, 1u);
  EXPECT_EQ(g.relations[0].object, 0u);
  EXPECT_EQ(g.relations[1].predicate, 3);
  EXPECT_NO_THROW(g.validate(LabelSpace::psg()));
  cfg.max_relations = 1;
  cfg.relation_score_threshold = 0.6f;
  const auto h = perception::decodePsgOutputs(threeSegments(), cfg, LabelSpace::psg(), "m.pt");
  ASSERT_EQ(h.relations.size(), 1u);
  EXPECT_EQ(h.relations[0].predicate, 5);
}

TEST(PsgOutputs, ContractViolationsNameTheField) {
  const perception::TorchScriptPsgConfig cfg;
  const auto& L = LabelSpace::psg();
  auto o = threeSegments();
  o.relation_scores.pop_back();
  EXPECT_THAT(errorOf([&] { perception::decodePsgOutputs(o, cfg, L, "m.pt"); }),
              HasSubstr("m.pt: output 'relation_scores' has 3 entries, relations has 4"));
  o = threeSegments();
  o.relations[1][2] = 56;
  EXPECT_THAT(errorOf([&] { perception::decodePsgOutputs(o, cfg, L, "m.pt"); }),
              HasSubstr("'relations' row 1 has predicate 56"));
  o = threeSegments();
  o.relations[0][1] = 3;
  EXPECT_THAT(errorOf([&] { perception::decodePsgOutputs(o, cfg, L, "m.pt"); }),
              HasSubstr("'relations' row 0 names segment 3"));
  o = threeSegments();
  o.segment_scores[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT(errorOf([&] { perception::decodePsgOutputs(o, cfg, L, "m.pt"); }),
              HasSubstr("'segment_scores' entry 2"));
  o = threeSegments();
  o.panoptic.pop_back();
  EXPECT_THAT(errorOf([&] { perception::decodePsgOutputs(o, cfg, L, "m.pt"); }),
              HasSubstr("'panoptic' must hold H x W"));
  o = threeSegments();
  o.segment_classes[1] = -1;
  EXPECT_THAT(errorOf([&] { perception::decodePsgOutputs(o, cfg, L, "m.pt"); }),
              HasSubstr("'segment_classes' entry 1 is class -1"));
}

TEST(PsgOutputs, ConfigValidation) {
  perception::TorchScriptPsgConfig cfg;
  cfg.segment_score_threshold = 1.5f;
  EXPECT_THAT(errorOf([&] { cfg.validate(); }), HasSubstr("segment_score_threshold"));
  cfg = {};
  cfg.num_threads = -2;
  EXPECT_THAT(errorOf([&] { cfg.validate(); }), HasSubstr("num_threads"));
}

}  // namespace
