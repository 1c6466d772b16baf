#include "g2n/sim/noise_profile.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace g2n::sim {

namespace {

// Pairs shared by the noisy profiles. PSG has no "desk" and no "bush": the nearest PSG classes
// are used ("table-merged" is what PSG calls tables that are not dining tables, "potted plant"
// is what a bush looks like to a COCO-trained detector next to "tree-merged").
std::vector<ClassConfusion> similarClassPairs(double scale) {
  return {
      {"chair", "couch", 0.06 * scale},
      {"chair", "bench", 0.04 * scale},
      {"dining table", "table-merged", 0.10 * scale},
      {"tv", "laptop", 0.06 * scale},
      {"potted plant", "tree-merged", 0.10 * scale},
      {"car", "truck", 0.08 * scale},
      {"bus", "truck", 0.05 * scale},
      {"cup", "bottle", 0.05 * scale},
      {"book", "remote", 0.03 * scale},
      {"floor-wood", "floor-other-merged", 0.08 * scale},
      {"pavement-merged", "road", 0.08 * scale},
      {"grass-merged", "dirt-merged", 0.05 * scale},
  };
}

std::vector<PredicateConfusion> spatialPredicatePairs(double scale) {
  return {
      {"beside", "in front of", 0.06 * scale},
      {"on", "over", 0.04 * scale},
      {"in", "on", 0.03 * scale},
  };
}

NoiseProfile cleanProfile() {
  NoiseProfile p;
  p.name = "clean";
  p.visible_min_pixels = 1;
  p.detect_p_max = 1.0;
  p.detect_area_half_px = 0.0;
  p.detect_range_half_m = 0.0;
  p.detect_truncation_penalty = 0.0;
  p.stuff_detect_p = 1.0;
  p.boundary_shift_mean_px = 0.0;
  p.boundary_shift_sigma_px = 0.0;
  p.bleed_probability = 0.0;
  p.fragment_probability = 0.0;
  p.min_segment_pixels = 1;
  p.class_confusions = {};
  p.random_class_probability = 0.0;
  p.score_correct_mean = 1.0;
  p.score_wrong_mean = 1.0;
  p.score_sigma = 0.0;
  p.score_small_penalty = 0.0;
  p.false_positives_per_frame = 0.0;
  p.relation_recall_max = 1.0;
  p.relation_visibility_exponent = 0.0;
  p.relation_viewpoint_penalty = 0.0;
  p.predicate_confusions = {};
  p.viewpoint_confusion_gain = 0.0;
  p.spurious_relations_per_frame = 0.0;
  return p;
}

// Calibrated on the synthetic calibration room (tests/sim/test_psg_emulator_calibration.cpp),
// viewed like the tours (1.0 m high, 10 deg down, 1-8 m): single-frame relation accuracy 64.8 %
// on pairs that appear (both >= 32x32 px; 56.9 % on all visible pairs), single-image centroid
// error 0.53 m (docs/noise_profiles.md).
NoiseProfile psgformerProfile() {
  NoiseProfile p;
  p.name = "psgformer";
  p.visible_min_pixels = 50;
  p.detect_p_max = 0.98;
  p.detect_area_half_px = 90.0;
  p.detect_area_slope = 1.5;
  p.detect_range_half_m = 15.0;
  p.detect_range_slope = 3.0;
  p.detect_truncation_penalty = 0.3;
  p.stuff_detect_p = 0.97;
  p.boundary_shift_mean_px = 0.5;
  p.boundary_shift_sigma_px = 1.5;
  p.bleed_probability = 0.6;
  p.bleed_width_frac = 0.25;
  p.bleed_sector_deg = 160.0;
  p.bleed_depth_margin_m = 0.15;
  p.fragment_probability = 0.08;
  p.fragment_fraction = 0.3;
  p.min_segment_pixels = 30;
  p.class_confusions = similarClassPairs(1.0);
  p.random_class_probability = 0.03;
  p.score_correct_mean = 0.8;
  p.score_wrong_mean = 0.5;
  p.score_sigma = 0.12;
  p.score_small_penalty = 0.2;
  p.false_positives_per_frame = 0.8;
  p.false_positive_min_area_px = 300.0;
  p.false_positive_max_area_px = 6000.0;
  p.relation_recall_max = 0.97;
  p.relation_visibility_exponent = 0.1;
  p.relation_full_visibility = 0.4;
  p.relation_viewpoint_penalty = 0.1;
  p.predicate_confusions = spatialPredicatePairs(1.0);
  p.viewpoint_confusion_gain = 0.5;
  p.spurious_relations_per_frame = 1.5;
  p.spurious_max_gap_px = 40.0;
  return p;
}

// psgformer outdoors (LiDAR-camera tours): the same network, so every rate is psgformer's except
// the range factor, calibrated on the outdoor calibration lot (makeCalibrationLot: cars, trucks,
// trees and benches seen from the lot's aisles like the outdoor tours) as psgformer's was on the
// room. A detector sees pixels (the area factor; COCO measures recall by area): psgformer's range
// factor, fitted on views no farther than 8 m, drops most cars of 1000-6000 px at 15-30 m and puts
// the lot at 32.0 %. Without it the lot's single-frame relation accuracy is 59.5 % (in the paper's
// band; half detection at 25 / 40 / 80 m: 52.1 / 57.3 / 59.3 %, docs/noise_profiles.md).
NoiseProfile psgformerOutdoorProfile() {
  NoiseProfile p = psgformerProfile();
  p.name = "psgformer-outdoor";
  p.detect_range_half_m = 0.0;
  return p;
}

NoiseProfile harshProfile() {
  NoiseProfile p = psgformerProfile();
  p.name = "harsh";
  p.visible_min_pixels = 80;
  p.detect_p_max = 0.9;
  p.detect_area_half_px = 300.0;
  p.detect_range_half_m = 8.0;
  p.detect_truncation_penalty = 0.6;
  p.stuff_detect_p = 0.9;
  p.boundary_shift_mean_px = 1.0;
  p.boundary_shift_sigma_px = 3.0;
  p.bleed_probability = 0.85;
  p.bleed_width_frac = 0.45;
  p.bleed_sector_deg = 220.0;
  p.fragment_probability = 0.2;
  p.fragment_fraction = 0.4;
  p.min_segment_pixels = 40;
  p.class_confusions = similarClassPairs(2.0);
  p.random_class_probability = 0.08;
  p.score_correct_mean = 0.7;
  p.score_wrong_mean = 0.55;
  p.score_sigma = 0.15;
  p.false_positives_per_frame = 2.5;
  p.relation_recall_max = 0.8;
  p.relation_visibility_exponent = 0.5;
  p.relation_viewpoint_penalty = 0.3;
  p.predicate_confusions = spatialPredicatePairs(1.5);
  p.viewpoint_confusion_gain = 1.0;
  p.spurious_relations_per_frame = 4.0;
  return p;
}

void requireIn(double v, double lo, double hi, const char* field) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    throw std::invalid_argument(std::string("NoiseProfile.") + field + ": must be in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                                std::to_string(v));
  }
}

void requireNonNegative(double v, const char* field) {
  if (!std::isfinite(v) || v < 0.0) {
    throw std::invalid_argument(std::string("NoiseProfile.") + field +
                                ": must be finite and >= 0, got " + std::to_string(v));
  }
}

}  // namespace

std::vector<std::string> NoiseProfile::names() {
  return {"clean", "psgformer", "psgformer-outdoor", "harsh"};
}

NoiseProfile NoiseProfile::named(const std::string& name) {
  if (name == "clean") return cleanProfile();
  if (name == "psgformer") return psgformerProfile();
  if (name == "psgformer-outdoor") return psgformerOutdoorProfile();
  if (name == "harsh") return harshProfile();
  throw std::invalid_argument("unknown noise profile '" + name +
                              "' (expected clean, psgformer, psgformer-outdoor or harsh)");
}

void NoiseProfile::validate() const {
  if (visible_min_pixels < 1) {
    throw std::invalid_argument("NoiseProfile.visible_min_pixels: must be >= 1, got " +
                                std::to_string(visible_min_pixels));
  }
  if (min_segment_pixels < 1) {
    throw std::invalid_argument("NoiseProfile.min_segment_pixels: must be >= 1, got " +
                                std::to_string(min_segment_pixels));
  }
  requireIn(detect_p_max, 0.0, 1.0, "detect_p_max");
  requireNonNegative(detect_area_half_px, "detect_area_half_px");
  requireIn(detect_area_slope, 0.1, 20.0, "detect_area_slope");
  requireNonNegative(detect_range_half_m, "detect_range_half_m");
  requireIn(detect_range_slope, 0.1, 20.0, "detect_range_slope");
  requireIn(detect_truncation_penalty, 0.0, 1.0, "detect_truncation_penalty");
  requireIn(stuff_detect_p, 0.0, 1.0, "stuff_detect_p");
  requireIn(boundary_shift_mean_px, -20.0, 20.0, "boundary_shift_mean_px");
  requireIn(boundary_shift_sigma_px, 0.0, 20.0, "boundary_shift_sigma_px");
  requireIn(bleed_probability, 0.0, 1.0, "bleed_probability");
  requireIn(bleed_width_frac, 0.0, 2.0, "bleed_width_frac");
  requireIn(bleed_sector_deg, 0.0, 360.0, "bleed_sector_deg");
  requireNonNegative(bleed_depth_margin_m, "bleed_depth_margin_m");
  requireIn(fragment_probability, 0.0, 1.0, "fragment_probability");
  requireIn(fragment_fraction, 0.0, 0.5, "fragment_fraction");
  for (std::size_t i = 0; i < class_confusions.size(); ++i) {
    const ClassConfusion& c = class_confusions[i];
    const std::string where = "NoiseProfile.class_confusions[" + std::to_string(i) + "]";
    if (c.a.empty() || c.b.empty()) throw std::invalid_argument(where + ": empty class name");
    if (c.a == c.b) throw std::invalid_argument(where + ": a class cannot be confused with itself");
    if (!std::isfinite(c.probability) || c.probability < 0.0 || c.probability > 1.0) {
      throw std::invalid_argument(where + ".probability: must be in [0, 1]");
    }
  }
  requireIn(random_class_probability, 0.0, 1.0, "random_class_probability");
  requireIn(score_correct_mean, 0.0, 1.0, "score_correct_mean");
  requireIn(score_wrong_mean, 0.0, 1.0, "score_wrong_mean");
  requireIn(score_sigma, 0.0, 1.0, "score_sigma");
  requireIn(score_small_penalty, 0.0, 1.0, "score_small_penalty");
  requireIn(score_min, 0.0, 1.0, "score_min");
  requireIn(false_positives_per_frame, 0.0, 100.0, "false_positives_per_frame");
  requireIn(false_positive_min_area_px, 1.0, 1e7, "false_positive_min_area_px");
  requireIn(false_positive_max_area_px, 1.0, 1e7, "false_positive_max_area_px");
  if (false_positive_max_area_px < false_positive_min_area_px) {
    throw std::invalid_argument(
        "NoiseProfile.false_positive_max_area_px: must be >= false_positive_min_area_px");
  }
  requireIn(relation_recall_max, 0.0, 1.0, "relation_recall_max");
  requireIn(relation_visibility_exponent, 0.0, 10.0, "relation_visibility_exponent");
  requireIn(relation_full_visibility, 0.01, 1.0, "relation_full_visibility");
  requireIn(relation_viewpoint_penalty, 0.0, 1.0, "relation_viewpoint_penalty");
  for (std::size_t i = 0; i < predicate_confusions.size(); ++i) {
    const PredicateConfusion& c = predicate_confusions[i];
    const std::string where = "NoiseProfile.predicate_confusions[" + std::to_string(i) + "]";
    if (c.a.empty() || c.b.empty()) throw std::invalid_argument(where + ": empty predicate name");
    if (c.a == c.b) {
      throw std::invalid_argument(where + ": a predicate cannot be confused with itself");
    }
    if (!std::isfinite(c.probability) || c.probability < 0.0 || c.probability > 1.0) {
      throw std::invalid_argument(where + ".probability: must be in [0, 1]");
    }
  }
  requireIn(viewpoint_confusion_gain, 0.0, 10.0, "viewpoint_confusion_gain");
  requireIn(spurious_relations_per_frame, 0.0, 100.0, "spurious_relations_per_frame");
  requireNonNegative(spurious_max_gap_px, "spurious_max_gap_px");
  if (spurious_relations_per_frame > 0.0 && spurious_predicates.empty()) {
    throw std::invalid_argument(
        "NoiseProfile.spurious_predicates: must not be empty when spurious_relations_per_frame > "
        "0");
  }
}

}  // namespace g2n::sim
