#pragma once
// Error model of the 2D panoptic scene graph emulator (PsgEmulator): how far the emulated
// PSGFormer output departs from the truth. Named profiles "clean", "psgformer" and "harsh"; the
// rates of each are tabulated in docs/noise_profiles.md. Classes and predicates are named, never
// numbered: they are resolved against the LabelSpace when the emulator is built.

#include <string>
#include <vector>

namespace g2n::sim {

// Symmetric confusion between two classes: an object of class `a` is labelled `b` (and `b` as
// `a`) with `probability`, before any other error. Thing↔stuff pairs are allowed (PSG has no
// "desk" or "bush": "dining table"↔"table-merged", "potted plant"↔"tree-merged").
struct ClassConfusion {
  std::string a;
  std::string b;
  double probability = 0.0;
};

// Symmetric confusion between two predicates of an emitted true relation ("beside"↔"in front of").
struct PredicateConfusion {
  std::string a;
  std::string b;
  double probability = 0.0;  // at a perfect viewpoint; grows with viewpoint_confusion_gain
};

struct NoiseProfile {
  std::string name = "custom";

  // ---- visibility ----
  // A true object counts as visible in a frame (for detection and for the relation statistics)
  // when at least this many pixels of the true panoptic image belong to it.
  int visible_min_pixels = 50;

  // ---- detection of things ----
  // p_detect = detect_p_max · f_area · f_range · f_trunc, with
  //   f_area  = 1 / (1 + (detect_area_half_px / area_px)^detect_area_slope)   (0 below
  //             visible_min_pixels)
  //   f_range = 1 / (1 + (distance_m / detect_range_half_m)^detect_range_slope)
  //   f_trunc = 1 − detect_truncation_penalty · truncated_fraction, where truncated_fraction is the
  //             share of the object's projected 3D box that lies outside the image.
  double detect_p_max = 0.97;
  double detect_area_half_px = 400.0;
  double detect_area_slope = 1.5;
  double detect_range_half_m = 12.0;
  double detect_range_slope = 3.0;
  double detect_truncation_penalty = 0.5;

  // ---- detection of stuff (floor, wall, road, ...: one segment per stuff class per image) ----
  double stuff_detect_p = 0.98;  // per stuff class visible with >= visible_min_pixels

  // ---- mask errors of detected things ----
  // Boundary shift in pixels, drawn per object from N(mean, sigma) and rounded: > 0 dilates the
  // mask over neighbouring pixels (nearer things keep theirs), < 0 erodes it (pixels become void).
  double boundary_shift_mean_px = 0.0;
  double boundary_shift_sigma_px = 1.0;
  // Bleeding into the background behind the object: with bleed_probability the mask grows over
  // pixels whose true depth is at least bleed_depth_margin_m beyond the object's median depth,
  // up to bleed_width_frac · sqrt(mask area) pixels away, over a random angular sector of
  // bleed_sector_deg (one-sided blobs, as PSGFormer masks are). This is what biases single-image
  // centroids backwards.
  double bleed_probability = 0.0;
  double bleed_width_frac = 0.0;
  double bleed_sector_deg = 180.0;
  double bleed_depth_margin_m = 0.15;
  // Fragments: with fragment_probability a straight cut splits a share fragment_fraction of the
  // mask off into a second segment of the same (emitted) class; relations use the larger part.
  double fragment_probability = 0.0;
  double fragment_fraction = 0.3;
  // Segments left with fewer pixels than this after all mask errors are dropped (pixels void).
  int min_segment_pixels = 20;

  // ---- labels ----
  std::vector<ClassConfusion> class_confusions;  // pairs of similar classes
  // Any detected thing is relabelled to a uniformly drawn other thing class with this probability
  // (after the pair confusions had their chance).
  double random_class_probability = 0.0;

  // ---- scores ----
  // Segment and relation scores ~ N(mean, sigma) clamped to [score_min, 1]; the mean is
  // score_correct_mean for correct labels/relations and score_wrong_mean otherwise, so scores are
  // correlated with correctness. Small masks lose score_small_penalty · (1 − f_area).
  double score_correct_mean = 0.85;
  double score_wrong_mean = 0.55;
  double score_sigma = 0.08;
  double score_small_penalty = 0.2;
  double score_min = 0.05;

  // ---- false positives ----
  // Poisson number per frame of hallucinated thing blobs (ellipses of false_positive_min_area_px
  // .. false_positive_max_area_px pixels, uniform in log-area), labelled with a thing class drawn
  // from those present in the ground truth (any thing class when there are none).
  double false_positives_per_frame = 0.0;
  double false_positive_min_area_px = 300.0;
  double false_positive_max_area_px = 6000.0;

  // ---- relations ----
  // A true relation whose subject and object both ended up as segments is emitted with
  //   p = relation_recall_max · (vis_s · vis_o)^relation_visibility_exponent · f_view
  // where vis is the share of the object's projected 3D box covered by its true pixels
  // (occlusion; clamped to 1 after dividing by relation_full_visibility) and
  //   f_view = 1 − relation_viewpoint_penalty · |cos θ|,
  // θ the angle between the camera ray to the pair and the horizontal line joining the two
  // centroids (looking along the pair makes the relation hard to see).
  double relation_recall_max = 1.0;
  double relation_visibility_exponent = 0.5;
  double relation_full_visibility = 0.6;
  double relation_viewpoint_penalty = 0.0;
  // Predicate confusion of emitted true relations: pair probability · (1 + gain · |cos θ|).
  std::vector<PredicateConfusion> predicate_confusions;
  double viewpoint_confusion_gain = 0.0;
  // Spurious relations: Poisson number per frame between segment pairs whose 2D boxes are within
  // spurious_max_gap_px of each other, predicate drawn uniformly from spurious_predicates.
  double spurious_relations_per_frame = 0.0;
  double spurious_max_gap_px = 40.0;
  std::vector<std::string> spurious_predicates = {"beside", "in front of", "on", "over"};

  // "clean" | "psgformer" | "harsh"; throws std::invalid_argument naming the unknown name.
  static NoiseProfile named(const std::string& name);
  static std::vector<std::string> names();

  // Throws std::invalid_argument naming the field (e.g. "NoiseProfile.detect_p_max: must be in
  // [0, 1], got 1.2") when a value is impossible.
  void validate() const;
};

}  // namespace g2n::sim
