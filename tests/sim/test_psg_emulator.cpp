// PSG emulator: profiles, determinism, the clean profile, validity of the output, bad input.

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "g2n/sim/noise_profile.hpp"
#include "g2n/sim/psg_emulator.hpp"
#include "sim/test_psg_emulator_support.hpp"

namespace g2n::sim {
namespace {

using test::officeScene;
using test::PaintedScene;

bool sameGraph(const PanopticGraph2D& a, const PanopticGraph2D& b) {
  if (!(a.segment_ids == b.segment_ids) || a.segments.size() != b.segments.size() ||
      a.relations.size() != b.relations.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    const Segment &x = a.segments[i], &y = b.segments[i];
    if (x.id != y.id || x.class_id != y.class_id || x.score != y.score || x.is_thing != y.is_thing)
      return false;
  }
  for (std::size_t i = 0; i < a.relations.size(); ++i) {
    const Relation2D &x = a.relations[i], &y = b.relations[i];
    if (x.subject != y.subject || x.object != y.object || x.predicate != y.predicate ||
        x.score != y.score)
      return false;
  }
  return true;
}

TEST(NoiseProfile, NamedProfilesValidate) {
  for (const std::string& name : NoiseProfile::names()) {
    const NoiseProfile p = NoiseProfile::named(name);
    EXPECT_EQ(p.name, name);
    EXPECT_NO_THROW(p.validate()) << name;
    EXPECT_NO_THROW(PsgEmulator(p, LabelSpace::psg(), 1)) << name;
  }
}

TEST(NoiseProfile, OutdoorPsgformerDiffersOnlyByTheRangeFactor) {
  const NoiseProfile indoor = NoiseProfile::named("psgformer");
  NoiseProfile outdoor = NoiseProfile::named("psgformer-outdoor");
  // Calibrated on the outdoor lot: detection by apparent size alone.
  EXPECT_DOUBLE_EQ(outdoor.detect_range_half_m, 0.0);
  EXPECT_GT(indoor.detect_range_half_m, 0.0);
  // Given psgformer's range factor back, it is psgformer: every other rate is the same.
  outdoor.detect_range_half_m = indoor.detect_range_half_m;
  outdoor.name = indoor.name;
  const PsgEmulator a(indoor, LabelSpace::psg(), 3), b(outdoor, LabelSpace::psg(), 3);
  const PaintedScene scene = officeScene(160, 120);
  for (KeyframeId f = 0; f < 20; ++f) {
    EXPECT_TRUE(
        sameGraph(a.emulate(scene.frame(f), scene.gt()), b.emulate(scene.frame(f), scene.gt())))
        << "frame " << f;
  }
}

TEST(NoiseProfile, UnknownNameIsOneClearError) {
  try {
    (void)NoiseProfile::named("psgformr");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown noise profile 'psgformr'"), std::string::npos)
        << e.what();
  }
}

TEST(NoiseProfile, ValidateNamesTheBadField) {
  struct Case {
    const char* field;
    void (*mutate)(NoiseProfile&);
  };
  const Case cases[] = {
      {"detect_p_max", [](NoiseProfile& p) { p.detect_p_max = 1.2; }},
      {"visible_min_pixels", [](NoiseProfile& p) { p.visible_min_pixels = 0; }},
      {"bleed_probability", [](NoiseProfile& p) { p.bleed_probability = -0.1; }},
      {"fragment_fraction", [](NoiseProfile& p) { p.fragment_fraction = 0.9; }},
      {"score_sigma", [](NoiseProfile& p) { p.score_sigma = std::nan(""); }},
      {"false_positive_max_area_px",
       [](NoiseProfile& p) { p.false_positive_max_area_px = p.false_positive_min_area_px / 2; }},
      {"class_confusions[0].probability",
       [](NoiseProfile& p) {
         p.class_confusions = {{"chair", "couch", 1.5}};
       }},
      {"predicate_confusions[0]",
       [](NoiseProfile& p) {
         p.predicate_confusions = {{"on", "on", 0.1}};
       }},
      {"spurious_predicates", [](NoiseProfile& p) {
         p.spurious_relations_per_frame = 1.0;
         p.spurious_predicates.clear();
       }}};
  for (const Case& c : cases) {
    NoiseProfile p = NoiseProfile::named("psgformer");
    c.mutate(p);
    try {
      p.validate();
      ADD_FAILURE() << "no error for " << c.field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("NoiseProfile.") + c.field),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(PsgEmulator, ConstructorRejectsNamesMissingFromTheLabelSpace) {
  const LabelSpace tiny({"chair", "table", "floor"}, 2, {"on", "beside"});
  NoiseProfile p = NoiseProfile::named("clean");
  p.class_confusions = {{"chair", "couch", 0.1}};
  try {
    PsgEmulator e(p, tiny, 1);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'couch' is not in the label space"), std::string::npos)
        << e.what();
  }
  p = NoiseProfile::named("clean");
  p.class_confusions = {{"chair", "table", 0.7}};
  p.random_class_probability = 0.5;
  EXPECT_THROW(PsgEmulator(p, tiny, 1), std::invalid_argument);  // sums to 1.2 for chair
}

TEST(PsgEmulator, CleanProfileReproducesTheTruth) {
  const PaintedScene scene = officeScene();
  const LabelSpace& labels = LabelSpace::psg();
  const PsgEmulator emu(NoiseProfile::named("clean"), labels, 7);
  const TrueFrame frame = scene.frame(3);
  const EmulationResult r = emu.emulateWithStats(frame, scene.gt());
  ASSERT_NO_THROW(r.graph.validate(labels));
  ASSERT_EQ(r.graph.segments.size(), scene.gt().objects.size());
  ASSERT_EQ(r.sources.size(), r.graph.segments.size());
  std::map<std::uint64_t, std::size_t> segment_of_instance;
  for (std::size_t i = 0; i < r.graph.segments.size(); ++i) {
    const Segment& s = r.graph.segments[i];
    EXPECT_EQ(s.id, i + 1);  // fresh ids, not the instance ids
    EXPECT_EQ(s.class_id, r.sources[i].true_class);
    EXPECT_EQ(s.is_thing, labels.isThing(s.class_id));
    EXPECT_FLOAT_EQ(s.score, 1.0f);
    EXPECT_FALSE(r.sources[i].fragment);
    segment_of_instance[r.sources[i].instance] = i;
  }
  for (int v = 0; v < frame.instance_ids.height(); ++v) {
    for (int u = 0; u < frame.instance_ids.width(); ++u) {
      const std::uint32_t inst = frame.instance_ids(u, v);
      const std::uint32_t seg = r.graph.segment_ids(u, v);
      ASSERT_NE(seg, 0u);
      ASSERT_EQ(r.sources[seg - 1].instance, inst) << "pixel " << u << "," << v;
    }
  }
  // Exactly the true relations, mapped onto the segments.
  std::set<std::tuple<std::size_t, std::size_t, PredicateId>> expected, got;
  for (const io::GtRelation& rel : scene.gt().relations) {
    expected.emplace(segment_of_instance.at(rel.subject), segment_of_instance.at(rel.object),
                     rel.predicate);
  }
  for (const Relation2D& rel : r.graph.relations) {
    got.emplace(rel.subject, rel.object, rel.predicate);
    EXPECT_FLOAT_EQ(rel.score, 1.0f);
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(r.stats.true_relations_visible, scene.gt().relations.size());
  EXPECT_EQ(r.stats.true_relations_correct, scene.gt().relations.size());
  EXPECT_EQ(r.stats.spurious_relations, 0u);
  EXPECT_EQ(r.stats.false_positives, 0u);
  EXPECT_EQ(r.stats.confused_things, 0u);
}

TEST(PsgEmulator, VisiblePixelsAndFrameTruthLineCountTheTruePixels) {
  // A 640x480 office: the cup (20 x 20 px) is smaller than kAppearMinPixels, the rest larger.
  const PaintedScene scene = officeScene(640, 480);
  const PsgEmulator emu(NoiseProfile::named("clean"), LabelSpace::psg(), 7);
  const TrueFrame frame = scene.frame(3);
  const EmulationResult r = emu.emulateWithStats(frame, scene.gt());
  std::map<std::uint64_t, int> truth;
  for (int v = 0; v < frame.instance_ids.height(); ++v) {
    for (int u = 0; u < frame.instance_ids.width(); ++u) ++truth[frame.instance_ids(u, v)];
  }
  ASSERT_EQ(r.visible_pixels.size(), r.visible_instances.size());
  ASSERT_EQ(r.visible_instances.size(), truth.size());
  std::string pixels_json;
  for (std::size_t i = 0; i < r.visible_instances.size(); ++i) {
    EXPECT_EQ(r.visible_pixels[i], truth.at(r.visible_instances[i])) << r.visible_instances[i];
    if (i) pixels_json += ", ";
    pixels_json += std::to_string(r.visible_pixels[i]);
  }
  EXPECT_LT(truth.at(12), kAppearMinPixels);  // the cup
  EXPECT_GT(truth.at(10), kAppearMinPixels);  // the table
  const std::string line = frameTruthJsonLine(3, r);
  EXPECT_NE(line.find("\"pixels\": [" + pixels_json + "]"), std::string::npos) << line;
  // The relation on the cup does not "appear"; the other five do, and all are right.
  std::size_t appearing = 0;
  for (const io::GtRelation& rel : scene.gt().relations) {
    if (truth.at(rel.subject) >= kAppearMinPixels && truth.at(rel.object) >= kAppearMinPixels) {
      ++appearing;
    }
  }
  EXPECT_EQ(appearing, 5u);
  EXPECT_EQ(r.stats.true_relations_appearing, appearing);
  EXPECT_EQ(r.stats.true_relations_appearing_correct, appearing);
  EXPECT_EQ(r.stats.true_relations_visible, scene.gt().relations.size());
}

TEST(PsgEmulator, SameSeedAndFrameGiveIdenticalOutputInAnyOrder) {
  const PaintedScene scene = officeScene();
  const PsgEmulator a(NoiseProfile::named("harsh"), LabelSpace::psg(), 42);
  const PsgEmulator b(NoiseProfile::named("harsh"), LabelSpace::psg(), 42);
  std::vector<PanopticGraph2D> forward;
  for (KeyframeId f = 0; f < 12; ++f) forward.push_back(a.emulate(scene.frame(f), scene.gt()));
  for (KeyframeId f = 12; f-- > 0;) {
    EXPECT_TRUE(sameGraph(b.emulate(scene.frame(f), scene.gt()), forward[f])) << "frame " << f;
    EXPECT_TRUE(sameGraph(a.emulate(scene.frame(f), scene.gt()), forward[f])) << "frame " << f;
  }
  // Different frames and different seeds give different errors.
  std::size_t distinct_frames = 0;
  for (KeyframeId f = 1; f < 12; ++f) distinct_frames += !sameGraph(forward[f], forward[0]);
  EXPECT_GE(distinct_frames, 8u);
  const PsgEmulator c(NoiseProfile::named("harsh"), LabelSpace::psg(), 43);
  std::size_t distinct_seeds = 0;
  for (KeyframeId f = 0; f < 12; ++f) {
    distinct_seeds += !sameGraph(c.emulate(scene.frame(f), scene.gt()), forward[f]);
  }
  EXPECT_GE(distinct_seeds, 8u);
}

TEST(PsgEmulator, OutputAlwaysValidates) {
  const LabelSpace& labels = LabelSpace::psg();
  for (const std::string& name : NoiseProfile::names()) {
    const PsgEmulator emu(NoiseProfile::named(name), labels, 5);
    for (int size : {32, 160}) {
      const PaintedScene scene = officeScene(size, size * 3 / 4);
      for (KeyframeId f = 0; f < 60; ++f) {
        const EmulationResult r = emu.emulateWithStats(scene.frame(f), scene.gt());
        ASSERT_NO_THROW(r.graph.validate(labels)) << name << " frame " << f;
        ASSERT_EQ(r.sources.size(), r.graph.segments.size());
        std::set<std::tuple<std::size_t, std::size_t, PredicateId>> triples;
        for (const Relation2D& rel : r.graph.relations) {
          EXPECT_TRUE(triples.emplace(rel.subject, rel.object, rel.predicate).second)
              << "duplicate relation, " << name << " frame " << f;
        }
        EXPECT_LE(r.stats.true_relations_correct, r.stats.true_relations_emitted);
        EXPECT_LE(r.stats.true_relations_emitted, r.stats.true_relations_visible);
        EXPECT_EQ(r.stats.relations_emitted, r.graph.relations.size());
      }
    }
  }
}

TEST(PsgEmulator, EmptyFrameGivesAnEmptyGraph) {
  PaintedScene scene(40, 30);
  const PsgEmulator emu(NoiseProfile::named("clean"), LabelSpace::psg(), 1);
  const PanopticGraph2D g = emu.emulate(scene.frame(0), scene.gt());
  EXPECT_TRUE(g.segments.empty());
  EXPECT_TRUE(g.relations.empty());
  EXPECT_EQ(g.segment_ids.width(), 40);
  EXPECT_NO_THROW(g.validate(LabelSpace::psg()));
}

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(PsgEmulator, BadInputIsOneClearError) {
  const PaintedScene scene = officeScene();
  const PsgEmulator emu(NoiseProfile::named("psgformer"), LabelSpace::psg(), 1);

  TrueFrame f = scene.frame(9);
  f.depth_m = DepthImage(10, 10, 1.0f);
  EXPECT_NE(errorOf([&] {
              (void)emu.emulate(f, scene.gt());
            }).find("frame 9: depth_m is 10x10 but the camera is 160x120"),
            std::string::npos);

  f = scene.frame(9);
  f.instance_ids = SegmentIdImage(161, 120, 0);
  EXPECT_NE(errorOf([&] {
              (void)emu.emulate(f, scene.gt());
            }).find("instance_ids is 161x120 but the camera is 160x120"),
            std::string::npos);

  f = scene.frame(9);
  f.instance_ids(5, 7) = 99;
  EXPECT_NE(errorOf([&] {
              (void)emu.emulate(f, scene.gt());
            }).find("pixel (5, 7) has instance id 99 that gt.objects lacks"),
            std::string::npos);

  io::GroundTruth gt = scene.gt();
  gt.relations.push_back(io::GtRelation{11, 0, "over", 12345});
  EXPECT_NE(errorOf([&] {
              (void)emu.emulate(scene.frame(9), gt);
            }).find("names instance 12345 that gt.objects lacks"),
            std::string::npos);

  gt = scene.gt();
  gt.objects.push_back(gt.objects.front());
  EXPECT_NE(errorOf([&] { (void)emu.emulate(scene.frame(9), gt); }).find("duplicate instance 1"),
            std::string::npos);

  f = scene.frame(9);
  f.T_world_camera.linear() *= 2.0;
  EXPECT_NE(errorOf([&] { (void)emu.emulate(f, scene.gt()); }).find("T_world_camera"),
            std::string::npos);
}

}  // namespace
}  // namespace g2n::sim
