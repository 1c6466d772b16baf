// Dataset readers on synthetic fixtures written by the tests: every format, the awkward cases
// (missing depth, stamps that do not associate, odd calibration) and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "g2n/io/datasets.hpp"
#include "g2n/io/image_io.hpp"
#include "g2n/io/keyframe_selection.hpp"
#include "g2n/io/kitti.hpp"
#include "g2n/io/redwood.hpp"
#include "g2n/io/replica.hpp"
#include "g2n/io/tum_rgbd.hpp"
#include "support/test_support.hpp"

namespace {

using namespace g2n;
namespace fs = std::filesystem;
using test::TempDir;
using test::writeText;
using ::testing::HasSubstr;

constexpr int kW = 8, kH = 6;

RgbImage colourImage(std::uint8_t shade) { return RgbImage(kW, kH, Rgb8{shade, 10, 20}); }
DepthImage depthImage(float metres) { return DepthImage(kW, kH, metres); }

void writeIntrinsics(const fs::path& dir, double depth_scale) {
  writeText(dir / "intrinsics.json",
            "{\"width\": 8, \"height\": 6, \"fx\": 10, \"fy\": 10, \"cx\": 3.5, \"cy\": 2.5, "
            "\"depth_scale\": " +
                std::to_string(depth_scale) + "}");
}

using ::g2n::test::errorOf;

// ---------------------------------------------------------------------------------- selection

TEST(KeyframeSelection, KeepsFramesThatMovedOrTurnedEnough) {
  std::vector<Isometry3> T;
  for (int i = 0; i < 10; ++i) T.push_back(makePose(0.04 * i, 0, 0, 0, 0, 0, 1));  // 4 cm steps
  T.push_back(makePoseXYYaw(0.36, 0, 0, 20.0 * std::numbers::pi / 180.0));         // a turn
  io::KeyframeSelectionConfig cfg;
  cfg.min_translation_m = 0.10;
  cfg.min_rotation_deg = 10.0;
  EXPECT_EQ(io::selectKeyframes(T, cfg), (std::vector<std::size_t>{0, 3, 6, 9, 10}));
  cfg.enabled = false;
  EXPECT_EQ(io::selectKeyframes(T, cfg).size(), T.size());
  cfg.enabled = true;
  cfg.min_translation_m = 100.0;
  cfg.min_rotation_deg = 180.0;
  cfg.max_gap_frames = 4;
  EXPECT_EQ(io::selectKeyframes(T, cfg), (std::vector<std::size_t>{0, 4, 8}));
  EXPECT_TRUE(io::selectKeyframes({}, cfg).empty());
}

TEST(KeyframeSelection, RejectsBadThresholds) {
  io::KeyframeSelectionConfig cfg;
  cfg.min_translation_m = -1;
  EXPECT_THAT(errorOf([&] { cfg.validate(); }), HasSubstr("min_translation_m"));
  cfg.min_translation_m = 0.1;
  cfg.min_rotation_deg = 200;
  EXPECT_THAT(errorOf([&] { cfg.validate(); }), HasSubstr("min_rotation_deg"));
}

// ---------------------------------------------------------------------------------- TUM RGB-D

struct TumFixture {
  TempDir tmp;
  fs::path dir = tmp.path() / "rgbd_dataset_freiburg1_test";
  TumFixture() {
    fs::create_directories(dir / "rgb");
    fs::create_directories(dir / "depth");
    std::string rgb = "# color images\n# file: 'x'\n# timestamp filename\n";
    std::string depth = "# depth maps\n";
    for (int i = 0; i < 6; ++i) {
      const double t = 100.0 + 0.1 * i;
      const std::string name = std::to_string(i) + ".png";
      io::writeRgbPng(dir / "rgb" / name, colourImage(static_cast<std::uint8_t>(i)));
      rgb += std::to_string(t) + " rgb/" + name + "\n";
      // Frame 3's depth is 50 ms late: it does not associate (max 20 ms).
      const double td = i == 3 ? t + 0.05 : t + 0.01;
      io::writeDepthPng16(dir / "depth" / name, depthImage(1.0f + 0.1f * static_cast<float>(i)),
                          5000);
      depth += std::to_string(td) + " depth/" + name + "\n";
    }
    writeText(dir / "rgb.txt", rgb);
    writeText(dir / "depth.txt", depth);
    // Ground truth every 50 ms from 99.95 to 100.40, moving 2 m/s along x: frame 5 (100.5) has
    // no pose.
    std::string gt = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
    for (int k = 0; k <= 9; ++k) {
      const double t = 99.95 + 0.05 * k;
      gt += std::to_string(t) + " " + std::to_string(2.0 * (t - 100.0)) + " 0 0 0 0 0 1\n";
    }
    writeText(dir / "groundtruth.txt", gt);
    writeIntrinsics(dir, 5000);
  }
};

TEST(TumRgbd, AssociatesByStampInterpolatesPosesAndSkipsWithNotes) {
  TumFixture fx;
  io::DatasetOptions opts;
  opts.selection = io::KeyframeSelectionConfig{};
  opts.selection->enabled = false;
  auto src = io::openKeyframeSource(fx.dir, "auto", opts);
  EXPECT_EQ(src->formatName(), "tum");
  auto* ds = dynamic_cast<io::DatasetSource*>(src.get());
  ASSERT_NE(ds, nullptr);
  EXPECT_EQ(ds->rawFrameCount(), 6u);
  ASSERT_EQ(src->size(), 4u);  // frame 3 has no depth partner, frame 5 no pose
  std::vector<KeyframeId> ids;
  for (std::size_t i = 0; i < src->size(); ++i) ids.push_back(src->keyframe(i).id);
  EXPECT_EQ(ids, (std::vector<KeyframeId>{0, 1, 2, 4}));
  const Keyframe kf = src->keyframe(1);
  EXPECT_NEAR(kf.stamp, 100.1, 1e-9);
  EXPECT_NEAR(kf.T_world_sensor.translation().x(), 0.2, 1e-6);  // interpolated
  EXPECT_NEAR(kf.depth(0, 0), 1.1f, 1e-3f);                     // depth scale 5000
  EXPECT_EQ(kf.rgb(0, 0).r, 1);
  std::string notes;
  for (const auto& n : ds->notes()) notes += n + "\n";
  EXPECT_THAT(notes, HasSubstr("no depth frame within"));
  EXPECT_THAT(notes, HasSubstr("no ground-truth pose"));
  EXPECT_THAT(notes, HasSubstr("intrinsics.json"));
}

TEST(TumRgbd, DefaultSelectionThinsADenseStream) {
  TumFixture fx;  // 20 cm steps: the default 10 cm threshold keeps them all ...
  auto src = io::openKeyframeSource(fx.dir, "tum");
  EXPECT_EQ(src->size(), 4u);
  io::DatasetOptions opts;  // ... a 50 cm one keeps x = 0 and x = 0.8
  opts.selection = io::KeyframeSelectionConfig{};
  opts.selection->min_translation_m = 0.5;
  auto sparse = io::openKeyframeSource(fx.dir, "tum", opts);
  EXPECT_EQ(sparse->size(), 2u);
}

TEST(TumRgbd, FreiburgIntrinsicsFromTheFolderName) {
  std::string what;
  auto k = io::tum::defaultIntrinsics("/data/rgbd_dataset_freiburg2_desk", what);
  EXPECT_DOUBLE_EQ(k.fx, 520.9);
  EXPECT_DOUBLE_EQ(k.depth_scale, 5000.0);
  EXPECT_THAT(what, HasSubstr("Freiburg 2"));
  k = io::tum::defaultIntrinsics("/data/my_recording", what);
  EXPECT_DOUBLE_EQ(k.fx, 525.0);
}

TEST(TumRgbd, WrongImageSizeNamesTheFile) {
  TumFixture fx;
  fs::remove(fx.dir / "intrinsics.json");  // Freiburg 1 default is 640x480, the images are 8x6
  auto src = io::openKeyframeSource(fx.dir, "tum");
  const std::string e = errorOf([&] { src->keyframe(0); });
  EXPECT_THAT(e, HasSubstr("rgb/0.png"));
  EXPECT_THAT(e, HasSubstr("8x6"));
  EXPECT_THAT(e, HasSubstr("640x480"));
}

TEST(TumRgbd, BadInput) {
  TumFixture fx;
  writeText(fx.dir / "groundtruth.txt", "1.0 0 0 0 0 0 0\n");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "tum"); }),
              HasSubstr("groundtruth.txt:1: expected 8 values"));
  writeText(fx.dir / "groundtruth.txt", "1.0 0 0 0 0 0 0 0\n");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "tum"); }), HasSubstr("zero norm"));
  writeText(fx.dir / "groundtruth.txt", "1.0 0 0 x 0 0 0 1\n");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "tum"); }),
              HasSubstr("groundtruth.txt:1: tz"));
  // Stamps from another recording: nothing associates with a pose.
  writeText(fx.dir / "groundtruth.txt", "5000 0 0 0 0 0 0 1\n");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "tum"); }),
              HasSubstr("no usable frames"));
  fs::remove(fx.dir / "depth.txt");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "tum"); }), HasSubstr("depth.txt"));
}

TEST(TumRgbd, CorruptPngNamesTheFile) {
  TumFixture fx;
  writeText(fx.dir / "rgb" / "1.png", "not a png at all");
  auto src = io::openKeyframeSource(fx.dir, "tum");
  const std::string e = errorOf([&] { src->keyframe(1); });
  EXPECT_THAT(e, HasSubstr("rgb/1.png"));
  EXPECT_THAT(e, HasSubstr("cannot decode"));
}

TEST(TumRgbd, AssociationIsOneToOneNearest) {
  std::vector<io::tum::StampedFile> rgb = {{1.00, "a", 1}, {1.03, "b", 2}, {1.06, "c", 3}};
  std::vector<io::tum::StampedFile> depth = {{1.031, "x", 1}, {1.065, "y", 2}};
  const auto pairs = io::tum::associate(rgb, depth, 0.02);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].rgb, 1u);
  EXPECT_EQ(pairs[0].depth, 0u);
  EXPECT_EQ(pairs[1].rgb, 2u);
  EXPECT_EQ(pairs[1].depth, 1u);
}

// ------------------------------------------------------------------------------------ Redwood

struct RedwoodFixture {
  TempDir tmp;
  fs::path dir = tmp.path() / "redwood";
  explicit RedwoodFixture(int n = 3) {
    fs::create_directories(dir / "color");
    fs::create_directories(dir / "depth");
    std::string log;
    for (int i = 0; i < n; ++i) {
      char name[16];
      std::snprintf(name, sizeof name, "%05d", i);
      io::writeRgbPng(dir / "color" / (std::string(name) + ".png"), colourImage(50));
      io::writeDepthPng16(dir / "depth" / (std::string(name) + ".png"), depthImage(2.0f), 1000);
      log += std::to_string(i) + " " + std::to_string(i) + " " + std::to_string(i + 1) + "\n";
      log += "1 0 0 " + std::to_string(0.5 * i) + "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
    }
    writeText(dir / "trajectory.log", log);
    writeText(dir / "camera_intrinsic.json",
              "{\"width\": 8, \"height\": 6, \"intrinsic_matrix\": [10, 0, 0, 0, 10, 0, 3.5, 2.5, "
              "1]}");
  }
};

TEST(Redwood, ReadsFramesPosesAndOpen3dIntrinsics) {
  RedwoodFixture fx;
  auto src = io::openKeyframeSource(fx.dir);
  EXPECT_EQ(src->formatName(), "redwood");
  ASSERT_EQ(src->size(), 3u);
  EXPECT_DOUBLE_EQ(src->rig().camera.fx, 10.0);
  EXPECT_DOUBLE_EQ(src->rig().camera.cx, 3.5);
  const Keyframe kf = src->keyframe(2);
  EXPECT_EQ(kf.id, 2u);
  EXPECT_NEAR(kf.T_world_sensor.translation().x(), 1.0, 1e-12);
  EXPECT_NEAR(kf.depth(3, 3), 2.0f, 1e-6f);
}

TEST(Redwood, MissingDepthFrameIsAnError) {
  RedwoodFixture fx;
  fs::remove(fx.dir / "depth" / "00001.png");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "redwood"); }),
              HasSubstr("color/ has 3 images but depth/ has 2"));
}

TEST(Redwood, BadTrajectoryLog) {
  RedwoodFixture fx;
  writeText(fx.dir / "trajectory.log", "0 0 1\n1 0 0 0\n0 1 0 0\n");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "redwood"); }), HasSubstr("truncated"));
  writeText(fx.dir / "trajectory.log", "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "redwood"); }),
              HasSubstr("no pose for frame 1"));
  writeText(fx.dir / "trajectory.log", "0 0 1\n2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "redwood"); }),
              HasSubstr("not orthonormal"));
}

TEST(Redwood, BadIntrinsicsFileNamesTheField) {
  RedwoodFixture fx;
  writeText(fx.dir / "camera_intrinsic.json", "{\"width\": 8, \"height\": 6}");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "redwood"); }),
              HasSubstr("intrinsic_matrix"));
}

// ------------------------------------------------------------------------------------ Replica

struct ReplicaFixture {
  TempDir tmp;
  fs::path root = tmp.path() / "Replica";
  fs::path dir = root / "room0";
  ReplicaFixture() {
    fs::create_directories(dir / "results");
    std::string traj;
    for (int i = 0; i < 3; ++i) {
      char name[16];
      std::snprintf(name, sizeof name, "%06d", i);
      io::writeRgbPng(dir / "results" / ("frame" + std::string(name) + ".png"), colourImage(9));
      io::writeDepthPng16(dir / "results" / ("depth" + std::string(name) + ".png"),
                          depthImage(1.5f), 6553.5);
    }
    for (int i = 0; i < 5; ++i) {  // more poses than frames, as in the real files
      traj += "1 0 0 0 0 1 0 " + std::to_string(0.1 * i) + " 0 0 1 0 0 0 0 1\n";
    }
    writeText(dir / "traj.txt", traj);
    writeText(root / "cam_params.json",
              "{\"camera\": {\"w\": 8, \"h\": 6, \"fx\": 10.0, \"fy\": 10.0, \"cx\": 3.5, \"cy\": "
              "2.5, \"scale\": 6553.5}}");
  }
};

TEST(Replica, ReadsNiceSlamLayoutWithCamParamsInTheParent) {
  ReplicaFixture fx;
  auto src = io::openKeyframeSource(fx.dir);
  EXPECT_EQ(src->formatName(), "replica");
  ASSERT_EQ(src->size(), 3u);
  EXPECT_DOUBLE_EQ(src->rig().camera.depth_scale, 6553.5);
  const Keyframe kf = src->keyframe(2);
  EXPECT_NEAR(kf.T_world_sensor.translation().y(), 0.2, 1e-12);
  EXPECT_NEAR(kf.depth(0, 0), 1.5f, 1e-3f);
}

TEST(Replica, MissingCamParamsKeyAndShortTrajectory) {
  ReplicaFixture fx;
  writeText(
      fx.root / "cam_params.json",
      "{\"camera\": {\"w\": 8, \"h\": 6, \"fx\": 10.0, \"fy\": 10.0, \"cx\": 3.5, \"cy\": 2.5}}");
  std::string e = errorOf([&] { io::openKeyframeSource(fx.dir, "replica"); });
  EXPECT_THAT(e, HasSubstr("cam_params.json"));
  EXPECT_THAT(e, HasSubstr("camera.scale"));
  fs::remove(fx.root / "cam_params.json");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fx.dir, "replica"); }),
              HasSubstr("cam_params.json: not found"));
  ReplicaFixture fy;
  writeText(fy.dir / "traj.txt", "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fy.dir, "replica"); }),
              HasSubstr("no pose for frame 1"));
  writeText(fy.dir / "traj.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fy.dir, "replica"); }),
              HasSubstr("traj.txt:1: expected 16 numbers"));
  fs::remove(fy.dir / "results" / "depth000001.png");
  writeText(fy.dir / "traj.txt", "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(fy.dir, "replica"); }),
              HasSubstr("depth000001.png: depth image not found"));
}

// -------------------------------------------------------------------------------------- KITTI

const char* kCalib =
    "P0: 700 0 4 0 0 700 3 0 0 0 1 0\n"
    "P2: 700 0 4 35 0 700 3 0.7 0 0 1 0.01\n"
    "R0_rect: 1 0 0 0 1 0 0 0 1\n"
    "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 -0.1 1 0 0 -0.3\n";

void writeBin(const fs::path& file, const std::vector<std::array<float, 4>>& pts) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  for (const auto& p : pts) out.write(reinterpret_cast<const char*>(p.data()), 16);
}

struct KittiFixture {
  TempDir tmp;
  fs::path dir = tmp.path() / "training";
  KittiFixture() {
    for (const char* stem : {"000000", "000001"}) {
      writeBin(dir / "velodyne" / (std::string(stem) + ".bin"),
               {{10, 0, 0, 0.5f}, {10, 0.1f, 0.05f, 0.2f}, {-5, 0, 0, 0.1f}});
      io::writeRgbPng(dir / "image_2" / (std::string(stem) + ".png"), colourImage(1));
      writeText(dir / "calib" / (std::string(stem) + ".txt"), kCalib);
    }
  }
};

TEST(Kitti, ObjectLayoutCalibrationAndScan) {
  KittiFixture fx;
  auto src = io::openKeyframeSource(fx.dir);
  EXPECT_EQ(src->formatName(), "kitti");
  ASSERT_EQ(src->size(), 2u);
  const auto& rig = src->rig();
  EXPECT_EQ(rig.kind, SensorKind::kLidarCamera);
  EXPECT_DOUBLE_EQ(rig.camera.fx, 700.0);
  EXPECT_EQ(rig.camera.width, kW);
  const Keyframe kf = src->keyframe(1);
  ASSERT_EQ(kf.points_L.size(), 3u);
  EXPECT_FLOAT_EQ(kf.points_L[1].y(), 0.1f);
  // A point 10 m ahead of the LiDAR: P2 * R0 * Tr * p, against our factorised camera.
  const auto calib = io::kitti::readCalibration(fx.dir / "calib" / "000000.txt");
  const Vec3 p_L(10, 0, 0);
  Eigen::Matrix4d R0 = Eigen::Matrix4d::Identity();
  const Eigen::Vector3d x = calib.P2 * R0 * calib.T_cam0_velo.matrix() * p_L.homogeneous();
  const auto uv = PinholeCamera(rig.camera).project(rig.T_camera_lidar * p_L);
  ASSERT_TRUE(uv.has_value());
  EXPECT_NEAR(uv->x(), x.x() / x.z(), 1e-9);
  EXPECT_NEAR(uv->y(), x.y() / x.z(), 1e-9);
  std::string notes;
  for (const auto& n : dynamic_cast<const io::DatasetSource&>(*src).notes()) notes += n;
  EXPECT_THAT(notes, HasSubstr("no KITTI poses file"));
}

TEST(Kitti, OdometryLayoutWithPosesAndTimes) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "dataset" / "sequences" / "07";
  for (const char* stem : {"000000", "000001", "000002"}) {
    writeBin(dir / "velodyne" / (std::string(stem) + ".bin"), {{5, 0, 0, 0}});
    io::writeRgbPng(dir / "image_2" / (std::string(stem) + ".png"), colourImage(2));
  }
  writeText(dir / "calib.txt", "P2: 700 0 4 0 0 700 3 0 0 0 1 0\nTr: 0 -1 0 0 0 0 -1 0 1 0 0 0\n");
  writeText(dir / "times.txt", "0.0\n0.1\n0.2\n");
  writeText(tmp.path() / "dataset" / "poses" / "07.txt",
            "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 1\n1 0 0 0 0 1 0 0 0 0 1 2\n");
  auto src = io::openKeyframeSource(dir, "kitti");
  ASSERT_EQ(src->size(), 3u);
  const Keyframe kf = src->keyframe(2);
  EXPECT_NEAR(kf.stamp, 0.2, 1e-12);
  // Camera 0 moved 2 m along its z (forward) = the LiDAR's x = the z-up world's x.
  EXPECT_TRUE((kf.T_world_sensor * Vec3::Zero()).isApprox(Vec3(2, 0, 0), 1e-9));
  // Cloud point 5 m ahead of the LiDAR lies 7 m ahead in the world.
  EXPECT_TRUE((kf.T_world_sensor * kf.points_L[0].cast<double>()).isApprox(Vec3(7, 0, 0), 1e-6));
  // Up and left stay up and left: with this Tr the LiDAR is not rotated in the world at all.
  EXPECT_TRUE(kf.T_world_sensor.linear().isApprox(Mat3::Identity(), 1e-9));
  EXPECT_NEAR((kf.T_world_sensor * Vec3(0, 0, 1.5)).z(), 1.5, 1e-9);
}

TEST(Kitti, BadCalibrationTruncatedScanAndChangingCalibration) {
  KittiFixture fx;
  writeText(fx.dir / "calib" / "000000.txt",
            "P2: 700 0 4 35 0 700 3 0.7 0 0 1 0.01\nTr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n");
  std::string e = errorOf([&] { io::openKeyframeSource(fx.dir, "kitti"); });
  EXPECT_THAT(e, HasSubstr("calib/000000.txt"));
  EXPECT_THAT(e, HasSubstr("missing calibration key 'R0_rect'"));
  writeText(fx.dir / "calib" / "000000.txt", "P2: 700 0 4 35\n");
  e = errorOf([&] { io::openKeyframeSource(fx.dir, "kitti"); });
  EXPECT_THAT(e, HasSubstr("key 'P2' needs 12 numbers, got 4"));

  KittiFixture fy;
  {
    std::ofstream out(fy.dir / "velodyne" / "000001.bin", std::ios::binary | std::ios::app);
    out.write("abc", 3);
  }
  auto src = io::openKeyframeSource(fy.dir, "kitti");
  e = errorOf([&] { src->keyframe(1); });
  EXPECT_THAT(e, HasSubstr("velodyne/000001.bin"));
  EXPECT_THAT(e, HasSubstr("truncated"));

  KittiFixture fz;
  writeText(fz.dir / "calib" / "000001.txt",
            std::string(kCalib).replace(std::string(kCalib).find("P2: 700"), 7, "P2: 701"));
  auto src2 = io::openKeyframeSource(fz.dir, "kitti");
  EXPECT_NO_THROW(src2->keyframe(0));
  EXPECT_THAT(errorOf([&] { src2->keyframe(1); }), HasSubstr("differs from the first frame"));
}

TEST(Kitti, LabelsParseAndBadLabelLine) {
  TempDir tmp;
  writeText(tmp / "000000.txt",
            "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n"
            "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n");
  const auto labels = io::kitti::readLabels(tmp / "000000.txt");
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels[0].type, "Car");
  EXPECT_NEAR(labels[0].centreRect().y(), 2.39 - 1.67 / 2, 1e-12);
  writeText(tmp / "000001.txt", "Car 0.00 0 1.85 387.63\n");
  EXPECT_THAT(errorOf([&] { io::kitti::readLabels(tmp / "000001.txt"); }),
              HasSubstr("000001.txt:1: expected 15 fields"));
}

// ------------------------------------------------------------------------------ auto-detection

TEST(KeyframeSource, DetectsEveryFormatAndExplainsWhenItCannot) {
  TumFixture tum;
  RedwoodFixture redwood;
  ReplicaFixture replica;
  KittiFixture kitti;
  EXPECT_EQ(io::detectKeyframeSourceFormat(tum.dir), "tum");
  EXPECT_EQ(io::detectKeyframeSourceFormat(redwood.dir), "redwood");
  EXPECT_EQ(io::detectKeyframeSourceFormat(replica.dir), "replica");
  EXPECT_EQ(io::detectKeyframeSourceFormat(kitti.dir), "kitti");
  TempDir empty;
  const std::string e = errorOf([&] { io::openKeyframeSource(empty.path()); });
  EXPECT_THAT(e, HasSubstr("cannot tell the format"));
  EXPECT_THAT(e, HasSubstr("--format"));
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(tum.dir, "bag"); }),
              HasSubstr("unknown format 'bag'"));
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(empty.path() / "nope"); }),
              HasSubstr("not found"));
  // An explicit format that does not match the files names what is missing.
  EXPECT_THAT(errorOf([&] { io::openKeyframeSource(tum.dir, "redwood"); }), HasSubstr("color"));
}

TEST(KeyframeSource, PrecomputedPsgBesideADataset) {
  RedwoodFixture fx;
  auto src = io::openKeyframeSource(fx.dir);
  EXPECT_FALSE(src->psg(0).has_value());
}

}  // namespace
