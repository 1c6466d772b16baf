// Calibration of the named noise profiles on the synthetic calibration room: single-frame relation
// accuracy and single-image centroid error (the paper's baselines, Tables I and II).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>

#include "g2n/sim/psg_calibration_scene.hpp"
#include "g2n/sim/psg_emulator.hpp"

namespace g2n::sim {
namespace {

struct Calibration {
  // True relations whose two objects both appear (>= kAppearMinPixels true pixels), right pair and
  // predicate: the statistic eval's 2D-graph baseline computes along a tour (docs/RESULTS.md).
  double relation_accuracy = 0.0;
  double visible_relation_accuracy = 0.0;  // the same over all visible (>= visible_min_pixels)
  double centroid_error_m = 0.0;           // mean over detected things, single image
  std::size_t relations = 0;
  std::size_t objects = 0;
  EmulationStats stats;
};

// Back-projects each detected thing's mask with the true depth (what a single-image baseline
// does with a depth camera) and compares its mean with the true centroid.
struct RenderedScene {
  CalibrationScene scene;
  std::vector<TrueFrame> frames;
};

RenderedScene render(CalibrationScene scene) {
  RenderedScene r{std::move(scene), {}};
  for (std::size_t v = 0; v < r.scene.views.size(); ++v) {
    r.frames.push_back(renderCalibrationView(r.scene, v, v));
  }
  return r;
}

// "room": the indoor calibration room (RGB-D environments); "lot": the outdoor calibration lot
// (LiDAR-camera environments); "lot-across": the same lot seen across its rows, along the cars,
// the way the parking world's tours saw their cars before its lots became rows of bays.
const RenderedScene& calibrationScene(const std::string& which) {
  static const RenderedScene room = render(makeCalibrationRoom(LabelSpace::psg(), 2024, 24));
  static const RenderedScene lot = render(makeCalibrationLot(LabelSpace::psg(), 2024, 60));
  if (which == "lot-across") {
    static const RenderedScene across =
        render(makeCalibrationLot(LabelSpace::psg(), 2024, 60, LotViews::kAcrossRows));
    return across;
  }
  return which == "lot" ? lot : room;
}

Calibration runCalibration(const std::string& where, const NoiseProfile& noise, std::size_t views,
                           std::size_t repeats) {
  const std::string& profile = noise.name;
  const LabelSpace& labels = LabelSpace::psg();
  const CalibrationScene& scene = calibrationScene(where).scene;
  const std::vector<TrueFrame>& frames = calibrationScene(where).frames;
  std::map<std::uint64_t, Vec3> centroid;
  for (const io::GtObject& o : scene.gt.objects) centroid[o.instance] = o.centroid;

  const PsgEmulator emu(noise, labels, 11);
  Calibration c;
  double error_sum = 0.0;
  for (std::size_t rep = 0; rep < repeats; ++rep) {
    for (std::size_t v = 0; v < std::min(views, frames.size()); ++v) {
      TrueFrame f = frames[v];
      f.frame = rep * 1000 + v;
      const EmulationResult r = emu.emulateWithStats(f, scene.gt);
      c.stats += r.stats;
      std::vector<Vec3> sum(r.graph.segments.size(), Vec3::Zero());
      std::vector<int> count(r.graph.segments.size(), 0);
      const int W = f.camera.width(), H = f.camera.height();
      for (int y = 0; y < H; ++y) {
        for (int x = 0; x < W; ++x) {
          const std::uint32_t id = r.graph.segment_ids(x, y);
          const float z = f.depth_m(x, y);
          if (id == 0 || !(z > 0.0f)) continue;
          sum[id - 1] += f.T_world_camera * f.camera.unproject(x, y, z);
          ++count[id - 1];
        }
      }
      for (std::size_t i = 0; i < r.graph.segments.size(); ++i) {
        const SegmentSource& s = r.sources[i];
        if (s.instance == 0 || s.fragment || !labels.isThing(s.true_class) || count[i] == 0) {
          continue;
        }
        error_sum += (sum[i] / count[i] - centroid.at(s.instance)).norm();
        ++c.objects;
      }
    }
  }
  c.relations = c.stats.true_relations_appearing;
  c.relation_accuracy =
      c.relations ? static_cast<double>(c.stats.true_relations_appearing_correct) / c.relations
                  : 0.0;
  c.visible_relation_accuracy =
      c.stats.true_relations_visible
          ? static_cast<double>(c.stats.true_relations_correct) / c.stats.true_relations_visible
          : 0.0;
  c.centroid_error_m = c.objects ? error_sum / c.objects : 0.0;
  std::printf(
      "[calibration] %-4s %-17s relation accuracy %.3f (%zu appearing true relations; %.3f over "
      "%zu "
      "visible), centroid error %.3f m (%zu objects), detection %.3f, confusion %.3f, "
      "spurious/frame %.2f, emitted %.3f, predicate right %.3f\n",
      where.c_str(), profile.c_str(), c.relation_accuracy, c.relations, c.visible_relation_accuracy,
      c.stats.true_relations_visible, c.centroid_error_m, c.objects,
      static_cast<double>(c.stats.detected_things) /
          std::max<std::size_t>(1, c.stats.visible_things),
      static_cast<double>(c.stats.confused_things) /
          std::max<std::size_t>(1, c.stats.detected_things),
      static_cast<double>(c.stats.spurious_relations) / (repeats * std::min(views, frames.size())),
      static_cast<double>(c.stats.true_relations_emitted) /
          std::max<std::size_t>(1, c.stats.true_relations_visible),
      static_cast<double>(c.stats.true_relations_correct) /
          std::max<std::size_t>(1, c.stats.true_relations_emitted));
  return c;
}

// Memoised: several tests look at the same run.
const Calibration& calibrate(const std::string& profile, std::size_t views, std::size_t repeats,
                             const std::string& where = "room") {
  static std::map<std::tuple<std::string, std::string, std::size_t, std::size_t>, Calibration>
      cache;
  const auto key = std::make_tuple(where, profile, views, repeats);
  auto it = cache.find(key);
  if (it == cache.end()) {
    it = cache.emplace(key, runCalibration(where, NoiseProfile::named(profile), views, repeats))
             .first;
  }
  return it->second;
}

TEST(PsgEmulatorCalibration, SceneIsConsistent) {
  const LabelSpace& labels = LabelSpace::psg();
  const CalibrationScene scene = makeCalibrationRoom(labels, 2024, 24);
  ASSERT_EQ(scene.views.size(), 24u);
  std::map<std::uint64_t, int> seen;
  for (std::size_t v = 0; v < scene.views.size(); ++v) {
    const TrueFrame f = renderCalibrationView(scene, v, v);
    for (int y = 0; y < f.camera.height(); ++y) {
      for (int x = 0; x < f.camera.width(); ++x) {
        ASSERT_NE(f.instance_ids(x, y), 0u) << "a closed room: every ray hits something";
        ASSERT_GT(f.depth_m(x, y), 0.0f);
        ++seen[f.instance_ids(x, y)];
      }
    }
  }
  // Every object is seen by some view.
  for (const io::GtObject& o : scene.gt.objects) EXPECT_GT(seen[o.instance], 0) << o.class_name;
}

TEST(PsgEmulatorCalibration, RendererDepthOfAKnownWall) {
  const LabelSpace& labels = LabelSpace::psg();
  CalibrationScene scene = makeCalibrationRoom(labels, 1, 1);
  // Stand 2 m from the +x wall (x = 8), looking straight at it from the middle of the room.
  Isometry3 T = Isometry3::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Vec3(6.0, 3.0, 2.0);
  scene.views = {T};
  const TrueFrame f = renderCalibrationView(scene, 0, 0);
  const int cu = f.camera.width() / 2, cv = f.camera.height() / 2;
  EXPECT_NEAR(f.depth_m(cu, cv), 2.0, 1e-4);
  EXPECT_EQ(labels.className(scene.gt.objects.at(f.instance_ids(cu, cv) - 1).class_id),
            "wall-other-merged");
}

TEST(PsgEmulatorCalibration, CleanProfileBaseline) {
  const Calibration& c = calibrate("clean", 24, 1);
  EXPECT_DOUBLE_EQ(c.relation_accuracy, 1.0);
  // Even perfect masks see only the near surfaces: the single-image centroid is biased.
  EXPECT_LT(c.centroid_error_m, 0.25);
}

TEST(PsgEmulatorCalibration, PsgformerSingleFrameRelationAccuracyIs55To65Percent) {
  const Calibration& c = calibrate("psgformer", 24, 20);
  ASSERT_GT(c.relations, 1000u);
  EXPECT_GE(c.relation_accuracy, 0.55);
  EXPECT_LE(c.relation_accuracy, 0.65);
}

TEST(PsgEmulatorCalibration, PsgformerSingleImageCentroidErrorIsInThePaperBand) {
  const Calibration& c = calibrate("psgformer", 24, 20);
  ASSERT_GT(c.objects, 500u);
  EXPECT_GE(c.centroid_error_m, 0.25);
  EXPECT_LE(c.centroid_error_m, 1.0);
}

TEST(PsgEmulatorCalibration, HarshIsWorseThanPsgformer) {
  const Calibration& p = calibrate("psgformer", 24, 20);
  const Calibration& h = calibrate("harsh", 24, 5);
  EXPECT_LT(h.relation_accuracy, p.relation_accuracy - 0.1);
  EXPECT_GT(h.centroid_error_m, p.centroid_error_m);
}

// ---- the outdoor calibration lot (LiDAR-camera environments) ----

TEST(PsgEmulatorCalibration, LotIsConsistent) {
  const LabelSpace& labels = LabelSpace::psg();
  const RenderedScene& lot = calibrationScene("lot");
  ASSERT_EQ(lot.frames.size(), 60u);
  std::map<std::uint64_t, int> seen;
  for (const TrueFrame& f : lot.frames) {
    for (int y = 0; y < f.camera.height(); ++y) {
      for (int x = 0; x < f.camera.width(); ++x) {
        const std::uint32_t id = f.instance_ids(x, y);
        // Sky: nothing hit, no depth.
        EXPECT_EQ(id == 0, f.depth_m(x, y) == 0.0f);
        if (id != 0) ++seen[id];
      }
    }
  }
  std::size_t vehicles = 0, vehicle_pairs = 0;
  for (const io::GtObject& o : lot.scene.gt.objects) {
    if (o.class_name == "car" || o.class_name == "truck") ++vehicles;
  }
  for (const io::GtRelation& r : lot.scene.gt.relations) {
    const auto& s = lot.scene.gt.objects.at(r.subject - 1);
    const auto& o = lot.scene.gt.objects.at(r.object - 1);
    EXPECT_EQ(r.predicate_name, "beside");
    EXPECT_TRUE(s.is_large && o.is_large) << s.class_name << " " << o.class_name;
    if (s.class_name != "bench") {
      ++vehicle_pairs;
      // Neighbouring bays: 0.5-0.9 m between the vehicles' sides.
      const double gap = std::max(s.aabb.min.x() - o.aabb.max.x(), o.aabb.min.x() - s.aabb.max.x());
      EXPECT_GE(gap, 0.5 - 1e-9);
      EXPECT_LE(gap, 0.9 + 1e-9);
    }
  }
  EXPECT_GE(vehicles, 35u);
  EXPECT_GE(vehicle_pairs, 20u);
  EXPECT_EQ(labels.className(lot.scene.gt.objects.front().class_id), "pavement-merged");
  // The views look at things 3-30 m away: both near and far vehicles are in the images.
  std::size_t seen_vehicles = 0;
  for (const io::GtObject& o : lot.scene.gt.objects) {
    if ((o.class_name == "car" || o.class_name == "truck") && seen[o.instance] > 0) ++seen_vehicles;
  }
  EXPECT_GE(seen_vehicles, vehicles * 2 / 3);
}

TEST(PsgEmulatorCalibration, LotCleanProfileBaseline) {
  const Calibration& c = calibrate("clean", 60, 1, "lot");
  ASSERT_GT(c.relations, 50u);
  // Trees are stuff ("tree-merged": one segment for all trees of a frame), so a bench's relation
  // can land on the segment of two trees; everything else is right.
  EXPECT_GE(c.relation_accuracy, 0.95);
}

TEST(PsgEmulatorCalibration, PsgformerOutdoorSingleFrameRelationAccuracyIs55To65Percent) {
  const Calibration& c = calibrate("psgformer-outdoor", 60, 20, "lot");
  ASSERT_GT(c.relations, 1000u);
  EXPECT_GE(c.relation_accuracy, 0.55);
  EXPECT_LE(c.relation_accuracy, 0.65);
}

TEST(PsgEmulatorCalibration, TheLotSeenAlongTheCarsIsFarKinder) {
  // The viewing direction alone moves the 2D baseline: neighbours side by side in the image
  // (heading along the cars) are right far more often than neighbours one behind the other
  // (along the aisles, as in a real lot). This is why the parking tours read ~72 % where the lot
  // reads 59.5 % while the parking world was a grid of 3-car islands driven along the cars
  // (docs/RESULTS.md, session 8, outdoor).
  const Calibration& aisles = calibrate("psgformer-outdoor", 60, 20, "lot");
  const Calibration& across = calibrate("psgformer-outdoor", 60, 10, "lot-across");
  ASSERT_GT(across.relations, 800u);
  EXPECT_GT(across.relation_accuracy, aisles.relation_accuracy + 0.1);
  EXPECT_GT(across.relation_accuracy, 0.65);  // above the band the aisle views are held to
}

TEST(PsgEmulatorCalibration, IndoorPsgformerLosesTheLotsFarVehicles) {
  // The indoor calibration's range factor (half detection at 15 m) is what the outdoor
  // calibration drops: on the lot it is far below the band (32 %).
  const Calibration& indoor = calibrate("psgformer", 60, 5, "lot");
  const Calibration& outdoor = calibrate("psgformer-outdoor", 60, 20, "lot");
  EXPECT_LT(indoor.relation_accuracy, outdoor.relation_accuracy - 0.1);
}

}  // namespace
}  // namespace g2n::sim
