// PSG emulator statistics converge to the documented rates of a profile (each effect isolated on
// hand-painted frames, over many frame ids).

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "g2n/sim/noise_profile.hpp"
#include "g2n/sim/psg_emulator.hpp"
#include "sim/test_psg_emulator_support.hpp"

namespace g2n::sim {
namespace {

using test::PaintedScene;

constexpr int kFrames = 2000;

// A profile with every error switched off; tests switch on one at a time.
NoiseProfile quiet() {
  NoiseProfile p = NoiseProfile::named("clean");
  p.name = "quiet";
  return p;
}

// Binomial tolerance: 4 standard deviations of a rate p over n trials, plus slack for the
// rounding of pixel geometry.
double tol(double p, double n, double slack = 0.0) {
  return 4.0 * std::sqrt(std::max(p * (1.0 - p), 1e-4) / n) + slack;
}

// The same true frame under another frame id: what the emulator draws depends only on the id.
EmulationResult emulateAs(const PsgEmulator& emu, TrueFrame& frame, int id,
                          const io::GroundTruth& gt) {
  frame.frame = static_cast<KeyframeId>(id);
  return emu.emulateWithStats(frame, gt);
}

double fArea(const NoiseProfile& p, double area) {
  return 1.0 / (1.0 + std::pow(p.detect_area_half_px / area, p.detect_area_slope));
}

TEST(PsgEmulatorStats, DetectionRateFollowsAreaDistanceAndTruncation) {
  NoiseProfile prof = quiet();
  prof.visible_min_pixels = 20;
  prof.detect_p_max = 0.9;
  prof.detect_area_half_px = 300.0;
  prof.detect_area_slope = 1.5;
  prof.detect_range_half_m = 8.0;
  prof.detect_range_slope = 3.0;
  prof.detect_truncation_penalty = 0.6;
  PaintedScene s(160, 120);
  s.add({1, "chair", 2, 2, 9, 9, 3.0f});        // 64 px
  s.add({2, "chair", 14, 2, 25, 13, 3.0f});     // 144 px
  s.add({3, "chair", 30, 2, 49, 21, 3.0f});     // 400 px
  s.add({4, "chair", 55, 2, 94, 41, 3.0f});     // 1600 px
  s.add({5, "chair", 100, 2, 139, 41, 9.0f});   // 1600 px, far
  s.add({6, "chair", 2, 60, 41, 99, 14.0f});    // 1600 px, farther
  s.add({7, "chair", 120, 60, 199, 99, 3.0f});  // half outside the image
  const PsgEmulator emu(prof, LabelSpace::psg(), 3);
  std::map<std::uint64_t, int> detected;
  EmulationStats total;
  TrueFrame frame = s.frame(0);
  for (int f = 0; f < kFrames; ++f) {
    const EmulationResult r = emulateAs(emu, frame, f, s.gt());
    total += r.stats;
    for (const SegmentSource& src : r.sources) ++detected[src.instance];
  }
  EXPECT_EQ(total.visible_things, 7u * kFrames);
  const Isometry3 T_camera_world = s.frame(0).T_world_camera.inverse();
  auto expected = [&](std::uint64_t inst, double area, double truncated) {
    const io::GtObject& o = s.gt().objects[inst - 1];
    const double d = (T_camera_world * o.centroid).norm();
    const double f_range = 1.0 / (1.0 + std::pow(d / prof.detect_range_half_m, 3.0));
    return prof.detect_p_max * fArea(prof, area) * f_range *
           (1.0 - prof.detect_truncation_penalty * truncated);
  };
  const std::map<std::uint64_t, std::pair<double, double>> cases = {
      {1, {64, 0}},   {2, {144, 0}},  {3, {400, 0}},         {4, {1600, 0}},
      {5, {1600, 0}}, {6, {1600, 0}}, {7, {1600.0 / 2, 0.5}}};
  for (const auto& [inst, c] : cases) {
    const double p = expected(inst, c.first, c.second);
    const double measured = static_cast<double>(detected[inst]) / kFrames;
    EXPECT_NEAR(measured, p, tol(p, kFrames, 0.01)) << "instance " << inst;
  }
  // The shape of the curve: larger and nearer is easier.
  EXPECT_LT(detected[1], detected[2]);
  EXPECT_LT(detected[2], detected[3]);
  EXPECT_LT(detected[3], detected[4]);
  EXPECT_GT(detected[4], detected[5]);
  EXPECT_GT(detected[5], detected[6]);
  EXPECT_GT(detected[4], detected[7]);
}

TEST(PsgEmulatorStats, ClassConfusionRates) {
  NoiseProfile prof = quiet();
  prof.class_confusions = {{"chair", "couch", 0.2}, {"tv", "laptop", 0.1}};
  prof.random_class_probability = 0.05;
  PaintedScene s(160, 120);
  s.add({1, "chair", 10, 10, 40, 40, 3.0f});
  s.add({2, "tv", 60, 10, 100, 40, 3.0f});
  s.add({3, "cup", 110, 10, 140, 40, 3.0f});
  const LabelSpace& labels = LabelSpace::psg();
  const PsgEmulator emu(prof, labels, 4);
  std::map<std::uint64_t, std::map<std::string, int>> labelled;
  TrueFrame frame = s.frame(0);
  for (int f = 0; f < kFrames; ++f) {
    const EmulationResult r = emulateAs(emu, frame, f, s.gt());
    for (std::size_t i = 0; i < r.sources.size(); ++i) {
      ++labelled[r.sources[i].instance][labels.className(r.graph.segments[i].class_id)];
    }
  }
  auto rate = [&](std::uint64_t inst, const std::string& cls) {
    return static_cast<double>(labelled[inst][cls]) / kFrames;
  };
  EXPECT_NEAR(rate(1, "couch"), 0.2, tol(0.2, kFrames));
  EXPECT_NEAR(rate(1, "chair"), 0.75, tol(0.75, kFrames));
  EXPECT_NEAR(rate(2, "laptop"), 0.1, tol(0.1, kFrames));
  EXPECT_NEAR(rate(2, "tv"), 0.85, tol(0.85, kFrames));
  EXPECT_NEAR(rate(3, "cup"), 0.95, tol(0.95, kFrames));  // only the random confusion
  EXPECT_EQ(labelled[3]["cup"] + static_cast<int>(labelled[3].size() - 1) > 0, true);
  EXPECT_GT(labelled[3].size(), 10u) << "random confusions spread over many classes";
}

TEST(PsgEmulatorStats, RelationRecallAndPredicateConfusionRates) {
  NoiseProfile prof = quiet();
  prof.relation_recall_max = 0.7;
  prof.predicate_confusions = {{"beside", "in front of", 0.25}};
  PaintedScene s(160, 120);
  s.add({1, "dining table", 40, 40, 120, 80, 3.0f});
  s.add({2, "chair", 10, 40, 35, 90, 3.0f});
  s.add({3, "chair", 125, 40, 150, 90, 3.0f});
  s.add({4, "cup", 60, 30, 70, 39, 3.0f});
  s.relate(2, "beside", 1);
  s.relate(3, "beside", 1);
  s.relate(4, "on", 1);
  const PsgEmulator emu(prof, LabelSpace::psg(), 5);
  EmulationStats total;
  TrueFrame frame = s.frame(0);
  for (int f = 0; f < kFrames; ++f) {
    total += emulateAs(emu, frame, f, s.gt()).stats;
  }
  const double n = static_cast<double>(total.true_relations_visible);
  ASSERT_EQ(total.true_relations_visible, 3u * kFrames);
  EXPECT_NEAR(total.true_relations_emitted / n, 0.7, tol(0.7, n));
  // Two of the three relations are "beside" and may be confused.
  const double expected_correct = 0.7 * (1.0 - 0.25 * 2.0 / 3.0);
  EXPECT_NEAR(total.true_relations_correct / n, expected_correct, tol(expected_correct, n));
  EXPECT_NEAR(static_cast<double>(total.predicate_confusions) / total.true_relations_emitted,
              0.25 * 2.0 / 3.0, tol(0.25 * 2.0 / 3.0, total.true_relations_emitted));
  EXPECT_EQ(total.spurious_relations, 0u);
  EXPECT_EQ(total.relations_emitted, total.true_relations_emitted);  // precision 1 here
}

TEST(PsgEmulatorStats, ViewpointAlongThePairLowersRecall) {
  NoiseProfile prof = quiet();
  prof.relation_viewpoint_penalty = 0.5;
  PaintedScene s(160, 120);
  // The camera looks along world +x. Pair A side by side across the view, pair B one behind the
  // other along the view, both centred on the optical axis.
  s.add({1, "chair", 40, 80, 70, 110, 3.0f});
  s.add({2, "chair", 90, 80, 120, 110, 3.0f});
  s.add({3, "chair", 70, 40, 90, 70, 2.0f});
  s.add({4, "chair", 70, 10, 90, 39, 5.0f});
  s.relate(1, "beside", 2);
  s.relate(3, "in front of", 4);
  const PsgEmulator emu(prof, LabelSpace::psg(), 6);
  int across = 0, along = 0;
  TrueFrame frame = s.frame(0);
  for (int f = 0; f < kFrames; ++f) {
    const EmulationResult r = emulateAs(emu, frame, f, s.gt());
    for (const Relation2D& rel : r.graph.relations) {
      (r.sources[rel.subject].instance == 1 ? across : along) += 1;
    }
  }
  // Expected 1 - 0.5 |cos θ| from the true centroids.
  const Vec3 eye = s.frame(0).T_world_camera.translation();
  auto f_view = [&](std::uint64_t a, std::uint64_t b) {
    const Vec3 ca = s.gt().objects[a - 1].centroid, cb = s.gt().objects[b - 1].centroid;
    const Vec2 d = (cb - ca).head<2>(), ray = (0.5 * (ca + cb) - eye).head<2>();
    return 1.0 - 0.5 * std::abs(d.dot(ray)) / (d.norm() * ray.norm());
  };
  EXPECT_NEAR(static_cast<double>(across) / kFrames, f_view(1, 2), tol(f_view(1, 2), kFrames));
  EXPECT_NEAR(static_cast<double>(along) / kFrames, f_view(3, 4), tol(f_view(3, 4), kFrames));
  EXPECT_LT(f_view(3, 4), 0.6);
  EXPECT_GT(f_view(1, 2), 0.9);
}

TEST(PsgEmulatorStats, SpuriousRelationsAndFalsePositivesPerFrame) {
  NoiseProfile prof = quiet();
  prof.spurious_relations_per_frame = 2.0;
  prof.spurious_max_gap_px = 200.0;
  prof.false_positives_per_frame = 1.5;
  prof.false_positive_min_area_px = 300.0;
  prof.false_positive_max_area_px = 600.0;
  PaintedScene s(160, 120);
  for (int i = 0; i < 6; ++i) {
    s.add({static_cast<std::uint64_t>(i + 1), i % 2 ? "chair" : "bottle", 5 + 25 * i, 50,
           20 + 25 * i, 80, 3.0f});
  }
  const PsgEmulator emu(prof, LabelSpace::psg(), 7);
  EmulationStats total;
  std::size_t fp_segments = 0;
  TrueFrame frame = s.frame(0);
  for (int f = 0; f < kFrames; ++f) {
    const EmulationResult r = emulateAs(emu, frame, f, s.gt());
    total += r.stats;
    for (const SegmentSource& src : r.sources) fp_segments += src.instance == 0;
  }
  // A few draws collide with an earlier identical triple or are painted over by a later blob.
  EXPECT_NEAR(static_cast<double>(total.spurious_relations) / kFrames, 2.0, 0.12);
  EXPECT_NEAR(static_cast<double>(total.false_positives) / kFrames, 1.5, 0.12);
  EXPECT_EQ(total.false_positives, fp_segments);
  EXPECT_EQ(total.true_relations_visible, 0u);
}

TEST(PsgEmulatorStats, FragmentRateAndShare) {
  NoiseProfile prof = quiet();
  prof.fragment_probability = 0.3;
  prof.fragment_fraction = 0.25;
  PaintedScene s(160, 120);
  s.add({1, "couch", 20, 20, 100, 80, 3.0f});
  const PsgEmulator emu(prof, LabelSpace::psg(), 8);
  int fragments = 0;
  double share = 0.0;
  TrueFrame frame = s.frame(0);
  for (int f = 0; f < kFrames; ++f) {
    const EmulationResult r = emulateAs(emu, frame, f, s.gt());
    ASSERT_LE(r.graph.segments.size(), 2u);
    if (r.graph.segments.size() == 2) {
      ++fragments;
      ASSERT_TRUE(r.sources[1].fragment);
      EXPECT_EQ(r.graph.segments[1].class_id, r.graph.segments[0].class_id);
      int px = 0;
      for (const std::uint32_t id : r.graph.segment_ids.pixels()) px += id == 2;
      share += static_cast<double>(px) / (81 * 61);
    }
  }
  EXPECT_NEAR(static_cast<double>(fragments) / kFrames, 0.3, tol(0.3, kFrames));
  EXPECT_NEAR(share / fragments, 0.25, 0.01);
}

TEST(PsgEmulatorStats, BoundaryErosionAndDilation) {
  PaintedScene s(160, 120);
  s.add({1, "wall-other-merged", 0, 0, 159, 119, 6.0f});
  s.add({2, "tv", 40, 30, 79, 69, 3.0f});  // 40 x 40
  for (const int shift : {-3, 3}) {
    NoiseProfile prof = quiet();
    prof.boundary_shift_mean_px = shift;
    const PsgEmulator emu(prof, LabelSpace::psg(), 9);
    const EmulationResult r = emu.emulateWithStats(s.frame(0), s.gt());
    ASSERT_EQ(r.graph.segments.size(), 2u);
    const std::uint32_t tv_id = r.sources[0].instance == 2 ? 1 : 2;
    int px = 0, voids = 0;
    for (const std::uint32_t id : r.graph.segment_ids.pixels()) {
      px += id == tv_id;
      voids += id == 0;
    }
    if (shift < 0) {
      EXPECT_EQ(px, 34 * 34);  // exact: a rectangle eroded by 3 px on every side
      EXPECT_EQ(voids, 40 * 40 - 34 * 34);
    } else {
      EXPECT_LE(px, 46 * 46);  // at most the grown square, less its rounded corners
      EXPECT_GE(px, 46 * 46 - 4 * 9);
      EXPECT_EQ(voids, 0);
    }
  }
}

TEST(PsgEmulatorStats, BleedingTakesOnlyFartherSurfacesAndPullsTheCentroidBack) {
  NoiseProfile prof = quiet();
  prof.bleed_probability = 1.0;
  prof.bleed_width_frac = 0.3;
  prof.bleed_sector_deg = 360.0;
  prof.bleed_depth_margin_m = 0.2;
  PaintedScene s(160, 120);
  s.add({1, "wall-other-merged", 0, 0, 159, 119, 6.0f});
  s.add({2, "chair", 60, 40, 89, 79, 3.0f});
  s.add({3, "person", 90, 30, 120, 90, 2.0f});  // nearer, touching the chair's right side
  const PsgEmulator emu(prof, LabelSpace::psg(), 10);
  const TrueFrame frame = s.frame(0);
  const EmulationResult r = emu.emulateWithStats(frame, s.gt());
  std::uint32_t chair_id = 0;
  for (std::size_t i = 0; i < r.sources.size(); ++i) {
    if (r.sources[i].instance == 2) chair_id = static_cast<std::uint32_t>(i + 1);
  }
  ASSERT_NE(chair_id, 0u);
  EXPECT_EQ(r.stats.bled_things, 2u);  // the person bleeds too (over the chair behind it)
  int bled = 0;
  double depth_sum = 0.0;
  int count = 0;
  for (int v = 0; v < 120; ++v) {
    for (int u = 0; u < 160; ++u) {
      if (r.graph.segment_ids(u, v) != chair_id) continue;
      depth_sum += frame.depth_m(u, v);
      ++count;
      if (frame.instance_ids(u, v) != 2) {
        ++bled;
        EXPECT_EQ(frame.instance_ids(u, v), 1u) << "only the wall behind is taken";
      }
    }
  }
  // Up to 0.3 * sqrt(1200) ~ 10 px around three free sides of the chair.
  EXPECT_GT(bled, 400);
  EXPECT_GT(depth_sum / count, 3.0 + 0.5);  // single-image depth pulled towards the wall
}

TEST(PsgEmulatorStats, StuffIsOneSegmentPerClassDetectedAtItsRate) {
  NoiseProfile prof = quiet();
  prof.stuff_detect_p = 0.8;
  PaintedScene s(160, 120);
  s.add({1, "floor-wood", 0, 60, 79, 119, 3.0f});
  s.add({2, "floor-wood", 80, 60, 159, 119, 3.0f});  // a second instance of the same class
  s.add({3, "wall-other-merged", 0, 0, 159, 59, 6.0f});
  const PsgEmulator emu(prof, LabelSpace::psg(), 11);
  EmulationStats total;
  TrueFrame frame = s.frame(0);
  for (int f = 0; f < kFrames; ++f) {
    const EmulationResult r = emulateAs(emu, frame, f, s.gt());
    total += r.stats;
    std::map<ClassId, int> per_class;
    for (const Segment& seg : r.graph.segments) {
      EXPECT_FALSE(seg.is_thing);
      ++per_class[seg.class_id];
    }
    for (const auto& [cls, n] : per_class) EXPECT_EQ(n, 1) << "class " << cls;
  }
  EXPECT_EQ(total.visible_stuff_classes, 2u * kFrames);
  EXPECT_NEAR(static_cast<double>(total.detected_stuff_classes) / total.visible_stuff_classes, 0.8,
              tol(0.8, 2.0 * kFrames));
}

TEST(PsgEmulatorStats, ScoresAreCorrelatedWithCorrectness) {
  const LabelSpace& labels = LabelSpace::psg();
  const PsgEmulator emu(NoiseProfile::named("harsh"), labels, 12);
  const PaintedScene s = test::officeScene(320, 240);
  double right = 0, wrong = 0, rel_right = 0, rel_wrong = 0;
  int n_right = 0, n_wrong = 0, nr_right = 0, nr_wrong = 0;
  std::map<std::pair<std::uint64_t, std::uint64_t>, PredicateId> truth;
  for (const io::GtRelation& rel : s.gt().relations)
    truth[{rel.subject, rel.object}] = rel.predicate;
  TrueFrame frame = s.frame(0);
  for (int f = 0; f < 500; ++f) {
    const EmulationResult r = emulateAs(emu, frame, f, s.gt());
    for (std::size_t i = 0; i < r.sources.size(); ++i) {
      const bool ok =
          r.sources[i].instance != 0 && r.graph.segments[i].class_id == r.sources[i].true_class;
      (ok ? right : wrong) += r.graph.segments[i].score;
      ++(ok ? n_right : n_wrong);
    }
    for (const Relation2D& rel : r.graph.relations) {
      const auto it = truth.find({r.sources[rel.subject].instance, r.sources[rel.object].instance});
      const bool ok = it != truth.end() && it->second == rel.predicate;
      (ok ? rel_right : rel_wrong) += rel.score;
      ++(ok ? nr_right : nr_wrong);
    }
  }
  ASSERT_GT(n_wrong, 100);
  ASSERT_GT(nr_wrong, 100);
  EXPECT_GT(right / n_right, wrong / n_wrong + 0.1);
  EXPECT_GT(rel_right / nr_right, rel_wrong / nr_wrong + 0.1);
}

}  // namespace
}  // namespace g2n::sim
