// Table II pooling: both rows on the same (co-observed) relations, the all-in-view figure beside.
#include <gtest/gtest.h>

#include "g2n/eval/evaluation.hpp"
#include "g2n/experiments/paper_tables.hpp"

namespace g2n::experiments {
namespace {

// A report with `n` evaluated true relations; `correct[i]` says whether the graph got relation i
// right; `baseline` maps the co-observed relations (indices) to their 2D-baseline accuracy.
eval::EvalReport report(const std::vector<bool>& correct,
                        const std::map<std::size_t, double>& baseline) {
  eval::EvalReport r;
  r.relations.gt_relations = correct.size();
  for (const bool c : correct) {
    eval::RelationOutcome o;
    o.correct = c;
    r.relations.outcomes.push_back(o);
    if (c) ++r.relations.correct;
  }
  eval::SingleFrameRelationBaseline b;
  b.per_relation_accuracy = baseline;
  b.coobserved = baseline.size();
  r.single_frame_2d = b;
  return r;
}

TEST(PoolRelations, ScoresTheGraphOnTheRelationsTheBaselineSaw) {
  // Relations 0..3; only 0 and 2 were ever seen together. The graph misses 1 and 2.
  const auto a = report({true, false, false, true}, {{0, 0.5}, {2, 0.75}});
  // A second environment: 1 relation, seen together, right in the graph.
  const auto b = report({true}, {{0, 0.25}});
  const PooledRelations p = poolRelations({&a, &b});
  EXPECT_EQ(p.relations, 5u);
  EXPECT_EQ(p.correct, 3u);
  EXPECT_DOUBLE_EQ(p.accuracy, 0.6);
  EXPECT_EQ(p.coobserved, 3u);
  EXPECT_EQ(p.correct_on_coobserved, 2u);  // a:0 and b:0; a:2 is wrong, a:3 is not co-observed
  EXPECT_DOUBLE_EQ(p.accuracy_on_coobserved, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.baseline_2d_accuracy, 0.5);  // (0.5 + 0.75 + 0.25) / 3
}

TEST(PoolRelations, WithoutA2DBaselineNothingIsCoObserved) {
  auto a = report({true, true}, {});
  a.single_frame_2d.reset();
  const PooledRelations p = poolRelations({&a});
  EXPECT_EQ(p.coobserved, 0u);
  EXPECT_EQ(p.correct_on_coobserved, 0u);
  EXPECT_DOUBLE_EQ(p.accuracy_on_coobserved, 0.0);
  EXPECT_DOUBLE_EQ(p.accuracy, 1.0);
}

TEST(PoolRelations, ABaselineIndexOutsideTheOutcomesIsAContractViolation) {
  const auto a = report({true}, {{3, 1.0}});
  EXPECT_THROW(poolRelations({&a}), std::out_of_range);
}

}  // namespace
}  // namespace g2n::experiments
