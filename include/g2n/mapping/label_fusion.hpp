#pragma once
// Bayesian label fusion policy (confusion model) shared by the voxel map and its tests.
//
// Each observation of a voxel says "label l". With probability p_correct the 2D label is right,
// otherwise it is one of the other L-1 classes uniformly:
//   P(l | c) = p_correct                 if l == c
//            = (1 - p_correct) / (L - 1)  otherwise,      L = labels.numClasses().
// With a uniform prior and n_c = (weighted) number of observations labelled c, the posterior is
//   P(c | obs) ∝ r^{n_c},  r = p_correct (L - 1) / (1 - p_correct),
// so it depends only on the per-class counts: additive, order-independent, and exactly undone by
// subtracting a keyframe's counts. Observation weights are fixed-point integers
// (kWeightUnit = one full observation; a segment score s gives round(s * kWeightUnit), at least 1)
// so integrate / deintegrate are bit-exact and commutative.

#include <cstdint>
#include <span>

#include "g2n/core/label_space.hpp"

namespace g2n {

struct ClassWeight {
  ClassId class_id = kNoClass;
  std::uint32_t weight = 0;  // in kWeightUnit units
  friend bool operator==(const ClassWeight&, const ClassWeight&) = default;
};

class LabelFusion {
 public:
  static constexpr std::uint32_t kWeightUnit = 64;

  // Throws std::invalid_argument unless 1/L < p_correct < 1 and L >= 2.
  LabelFusion(double p_correct, std::size_t num_classes, bool scale_by_score);

  double pCorrect() const { return p_correct_; }
  double logRatio() const { return log_r_; }  // ln r
  std::size_t numClasses() const { return num_classes_; }

  // Fixed-point weight of one observation from a segment with this score.
  std::uint32_t observationWeight(float score) const;

  struct Posterior {
    ClassId class_id = kNoClass;  // argmax; ties go to the lower class id
    double probability = 0.0;
  };
  // Posterior argmax over the observed classes (weights > 0; order-independent). Classes never
  // observed keep n_c = 0 and still take their share of the normaliser.
  Posterior posterior(std::span<const ClassWeight> weights) const;
  // posterior(weights).class_id without the probability (no exp): kNoClass when nothing is
  // observed.
  static ClassId argmax(std::span<const ClassWeight> weights);
  // Posterior probability of one class given the observed weights.
  double probabilityOf(ClassId c, std::span<const ClassWeight> weights) const;

 private:
  double p_correct_;
  std::size_t num_classes_;
  bool scale_by_score_;
  double log_r_;
};

}  // namespace g2n
