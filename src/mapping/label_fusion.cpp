#include "g2n/mapping/label_fusion.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace g2n {

LabelFusion::LabelFusion(double p_correct, std::size_t num_classes, bool scale_by_score)
    : p_correct_(p_correct), num_classes_(num_classes), scale_by_score_(scale_by_score), log_r_(0) {
  if (num_classes < 2) {
    throw std::invalid_argument("label fusion: need at least 2 classes, got " +
                                std::to_string(num_classes));
  }
  const double L = static_cast<double>(num_classes);
  if (!std::isfinite(p_correct) || p_correct <= 1.0 / L || p_correct >= 1.0) {
    throw std::invalid_argument("label fusion: field 'p_correct' must be in (1/L, 1) = (" +
                                std::to_string(1.0 / L) + ", 1), got " + std::to_string(p_correct));
  }
  log_r_ = std::log(p_correct * (L - 1.0) / (1.0 - p_correct));
}

std::uint32_t LabelFusion::observationWeight(float score) const {
  if (!scale_by_score_) return kWeightUnit;
  const long w = std::lround(static_cast<double>(score) * kWeightUnit);
  return w < 1 ? 1u : static_cast<std::uint32_t>(w);
}

ClassId LabelFusion::argmax(std::span<const ClassWeight> weights) {
  ClassId best = kNoClass;
  std::uint32_t best_w = 0;
  for (const ClassWeight& cw : weights) {
    if (cw.weight == 0) continue;
    if (cw.weight > best_w || (cw.weight == best_w && cw.class_id < best)) {
      best_w = cw.weight;
      best = cw.class_id;
    }
  }
  return best;
}

LabelFusion::Posterior LabelFusion::posterior(std::span<const ClassWeight> weights) const {
  Posterior best;
  best.class_id = argmax(weights);
  if (best.class_id == kNoClass) return best;
  best.probability = probabilityOf(best.class_id, weights);
  return best;
}

double LabelFusion::probabilityOf(ClassId c, std::span<const ClassWeight> weights) const {
  // P(c) = r^{n_c} / (sum_observed r^{n_k} + (L - K) r^0); computed relative to n_c for range.
  double n_c = 0.0;
  for (const ClassWeight& cw : weights) {
    if (cw.class_id == c) n_c = static_cast<double>(cw.weight) / kWeightUnit;
  }
  double denom = 0.0;
  std::size_t observed = 0;
  for (const ClassWeight& cw : weights) {
    if (cw.weight == 0) continue;
    ++observed;
    denom += std::exp(log_r_ * (static_cast<double>(cw.weight) / kWeightUnit - n_c));
  }
  denom += static_cast<double>(num_classes_ - observed) * std::exp(-log_r_ * n_c);
  return 1.0 / denom;
}

}  // namespace g2n
