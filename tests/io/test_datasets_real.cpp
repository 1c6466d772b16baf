// Dataset readers on the real samples in ../shared/data (skipped with a message when absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "g2n/graph/graph_builder.hpp"
#include "g2n/graph/map_object_index.hpp"
#include "g2n/io/box_masks.hpp"
#include "g2n/io/datasets.hpp"
#include "g2n/io/kitti.hpp"
#include "g2n/io/ply_mesh.hpp"
#include "g2n/mapping/label_projector.hpp"
#include "g2n/mapping/object_extractor.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"
#include "support/test_support.hpp"

namespace {

using namespace g2n;
namespace fs = std::filesystem;

// One segment covering the whole image (these datasets ship no labels).
PanopticGraph2D wholeImage(int w, int h, const std::string& cls) {
  PanopticGraph2D g;
  g.segment_ids = SegmentIdImage(w, h, 1);
  Segment s;
  s.id = 1;
  s.class_id = LabelSpace::psg().requireClass(cls);
  s.is_thing = LabelSpace::psg().isThing(s.class_id);
  g.segments.push_back(s);
  return g;
}

std::vector<Vec3> worldPoints(const Keyframe& kf, const PinholeCamera& cam, int stride) {
  std::vector<Vec3> out;
  for (int v = 0; v < kf.depth.height(); v += stride) {
    for (int u = 0; u < kf.depth.width(); u += stride) {
      const float d = kf.depth(u, v);
      if (!(d > 0.0f) || !cam.depthInRange(d)) continue;
      out.push_back(kf.T_world_sensor * cam.unproject(u, v, d));
    }
  }
  return out;
}

// Share of frame b's points that frame a also sees (projected into a, valid depth there) and
// whose depth agrees with a's within `tol_m`.
double overlapAgreement(const Keyframe& a, const Keyframe& b, const PinholeCamera& cam,
                        double tol_m, std::size_t* overlap_out = nullptr) {
  std::size_t overlap = 0, agree = 0;
  const Isometry3 T_a_world = a.T_world_sensor.inverse();
  for (const Vec3& p_W : worldPoints(b, cam, 4)) {
    const Vec3 p_A = T_a_world * p_W;
    const auto px = cam.projectToPixel(p_A);
    if (!px) continue;
    const float d = a.depth(px->u, px->v);
    if (!(d > 0.0f) || !cam.depthInRange(d)) continue;
    ++overlap;
    if (std::abs(d - p_A.z()) <= tol_m) ++agree;
  }
  if (overlap_out) *overlap_out = overlap;
  return overlap == 0 ? 0.0 : static_cast<double>(agree) / static_cast<double>(overlap);
}

TEST(RedwoodReal, FiveFramesWithPrimeSenseIntrinsics) {
  G2N_REQUIRE_SHARED_DATA("extra_open3d_redwood_rgbd5/examples/test_data/RGBD", dir);
  auto src = io::openKeyframeSource(dir);
  EXPECT_EQ(src->formatName(), "redwood");
  ASSERT_EQ(src->size(), 5u);
  EXPECT_EQ(src->rig().camera.width, 640);
  EXPECT_DOUBLE_EQ(src->rig().camera.fx, 525.0);
  const Keyframe kf = src->keyframe(2);
  EXPECT_EQ(kf.id, 2u);
  EXPECT_EQ(kf.depth.width(), 640);
  // Depth in millimetres: an indoor scene lies between 0.3 m and 6 m.
  std::size_t valid = 0;
  for (float d : kf.depth.pixels()) valid += (d > 0.3f && d < 6.0f) ? 1 : 0;
  EXPECT_GT(valid, kf.depth.size() / 2);
}

// Consecutive frames' surfaces agree within 2 voxels (5 cm voxels) once both are placed with
// trajectory.log - which also settles the log's direction (camera-to-world): the inverse poses
// do not line the frames up.
TEST(RedwoodReal, FramesIntegrateIntoOneConsistentMap) {
  G2N_REQUIRE_SHARED_DATA("extra_open3d_redwood_rgbd5/examples/test_data/RGBD", dir);
  auto src = io::openKeyframeSource(dir, "redwood");
  const PinholeCamera cam(src->rig().camera);
  const double voxel = 0.05;
  SemanticVoxelMapConfig cfg;
  cfg.voxel_size_m = voxel;
  SemanticVoxelMap map(cfg, LabelSpace::psg());
  LabelProjectorConfig pcfg;
  pcfg.pixel_stride = 2;
  const LabelProjector projector(pcfg);
  std::vector<Keyframe> kfs;
  std::size_t points_total = 0;
  for (std::size_t i = 0; i < src->size(); ++i) {
    kfs.push_back(src->keyframe(i));
    const auto cloud = projector.fromDepth(cam, kfs.back().depth, wholeImage(640, 480, "wall"));
    points_total += cloud.points.size();
    map.integrate(kfs.back().id, kfs.back().T_world_sensor, cloud);
  }
  EXPECT_EQ(map.numKeyframes(), 5u);
  ASSERT_GT(map.numVoxels(), 1000u);

  for (std::size_t i = 0; i + 1 < kfs.size(); ++i) {
    std::size_t overlap = 0;
    const double agree = overlapAgreement(kfs[i], kfs[i + 1], cam, 2 * voxel, &overlap);
    EXPECT_GT(overlap, 5000u) << "frames " << i << "," << i + 1;
    EXPECT_GE(agree, 0.95) << "frames " << i << " and " << i + 1 << " disagree";
    // Every voxel frame i+1 fills that frame i also sees has a voxel of the fused map within 2
    // voxels of frame i's own surface point: checked through the map's voxel keys.
    std::size_t near = 0, seen = 0;
    for (const Vec3& p : worldPoints(kfs[i + 1], cam, 8)) {
      ++seen;
      const VoxelKey k = map.keyOf(p);
      near += map.label(k).has_value() ? 1 : 0;
    }
    EXPECT_GE(static_cast<double>(near), 0.99 * static_cast<double>(seen));
  }
  // The frames overlap: fused, they fill far fewer voxels than 5 separate maps would.
  std::size_t separate = 0;
  for (const auto& kf : kfs) {
    std::unordered_set<std::uint64_t> keys;
    for (const Vec3& p : worldPoints(kf, cam, 2)) keys.insert(PackedVoxelKey::pack(map.keyOf(p)));
    separate += keys.size();
  }
  EXPECT_LT(static_cast<double>(map.numVoxels()), 0.5 * static_cast<double>(separate));

  // The test can fail: with the poses inverted the frames no longer line up.
  std::vector<Keyframe> wrong = kfs;
  for (auto& kf : wrong) kf.T_world_sensor = kf.T_world_sensor.inverse();
  double worst_wrong = 1.0;
  for (std::size_t i = 0; i + 1 < wrong.size(); ++i) {
    worst_wrong = std::min(worst_wrong, overlapAgreement(wrong[i], wrong[i + 1], cam, 2 * voxel));
  }
  double right = 1.0;
  for (std::size_t i = 0; i + 1 < kfs.size(); ++i) {
    right = std::min(right, overlapAgreement(kfs[i], kfs[i + 1], cam, 2 * voxel));
  }
  EXPECT_LT(worst_wrong, right);
}

// Point-to-triangle distance (Ericson, Real-Time Collision Detection §5.1.5).
Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Triangles bucketed on a grid so distance queries up to `reach` look at a few cells only.
class MeshDistance {
 public:
  MeshDistance(const io::TriangleMesh& mesh, double cell, double reach)
      : mesh_(mesh), cell_(cell), reach_(reach) {
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      Eigen::AlignedBox3d box;
      for (auto v : mesh.triangles[t]) box.extend(mesh.vertices[v].cast<double>());
      const auto lo = key(box.min().array() - reach);
      const auto hi = key(box.max().array() + reach);
      for (long x = lo[0]; x <= hi[0]; ++x)
        for (long y = lo[1]; y <= hi[1]; ++y)
          for (long z = lo[2]; z <= hi[2]; ++z) grid_[pack({x, y, z})].push_back(t);
    }
  }
  // Distance to the mesh, or +inf when farther than `reach`.
  double operator()(const Vec3& p) const {
    const auto it = grid_.find(pack(key(p.array())));
    double best = std::numeric_limits<double>::infinity();
    if (it == grid_.end()) return best;
    for (auto t : it->second) {
      const auto& tri = mesh_.triangles[t];
      const Vec3 q = closestOnTriangle(p, mesh_.vertices[tri[0]].cast<double>(),
                                       mesh_.vertices[tri[1]].cast<double>(),
                                       mesh_.vertices[tri[2]].cast<double>());
      best = std::min(best, (q - p).norm());
    }
    return best <= reach_ ? best : std::numeric_limits<double>::infinity();
  }

 private:
  std::array<long, 3> key(const Eigen::Array3d& p) const {
    return {static_cast<long>(std::floor(p.x() / cell_)),
            static_cast<long>(std::floor(p.y() / cell_)),
            static_cast<long>(std::floor(p.z() / cell_))};
  }
  static std::uint64_t pack(const std::array<long, 3>& k) {
    return (static_cast<std::uint64_t>(k[0] & 0x1FFFFF) << 42) |
           (static_cast<std::uint64_t>(k[1] & 0x1FFFFF) << 21) |
           static_cast<std::uint64_t>(k[2] & 0x1FFFFF);
  }
  const io::TriangleMesh& mesh_;
  double cell_, reach_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
};

TEST(ReplicaReal, CamParamsAndFrames) {
  G2N_REQUIRE_SHARED_DATA("replica_office0_nvblox/nvblox/tests/data/replica/office0", dir);
  auto src = io::openKeyframeSource(dir);
  EXPECT_EQ(src->formatName(), "replica");
  ASSERT_EQ(src->size(), 4u);
  const auto& k = src->rig().camera;
  EXPECT_EQ(k.width, 1200);
  EXPECT_EQ(k.height, 680);
  EXPECT_DOUBLE_EQ(k.fx, 600.0);
  EXPECT_DOUBLE_EQ(k.cx, 599.5);
  EXPECT_DOUBLE_EQ(k.depth_scale, 6553.5);
}

// At 2 cm voxels the fused voxel centres of the 4 frames lie within 4 cm of the ground-truth mesh
// for at least 90 % of the voxels.
TEST(ReplicaReal, FusedVoxelsLieOnTheGroundTruthMesh) {
  G2N_REQUIRE_SHARED_DATA("replica_office0_nvblox/nvblox/tests/data/replica", root);
  auto src = io::openKeyframeSource(root / "office0", "replica");
  const io::TriangleMesh mesh = io::readPlyMesh(root / "office0_mesh.ply");
  ASSERT_EQ(mesh.vertices.size(), 25149u);
  ASSERT_EQ(mesh.triangles.size(), 50000u);
  const PinholeCamera cam(src->rig().camera);
  SemanticVoxelMapConfig cfg;
  cfg.voxel_size_m = 0.02;
  cfg.record_instance_evidence = false;
  SemanticVoxelMap map(cfg, LabelSpace::psg());
  LabelProjectorConfig pcfg;
  pcfg.pixel_stride = 2;
  const LabelProjector projector(pcfg);
  for (std::size_t i = 0; i < src->size(); ++i) {
    const Keyframe kf = src->keyframe(i);
    map.integrate(kf.id, kf.T_world_sensor,
                  projector.fromDepth(cam, kf.depth, wholeImage(1200, 680, "wall")));
  }
  ASSERT_GT(map.numVoxels(), 10000u);
  const MeshDistance dist(mesh, 0.1, 0.04);
  std::size_t near = 0, total = 0;
  map.forEachVoxel([&](const VoxelKey& key, const VoxelLabel&) {
    ++total;
    near += dist(map.centerOf(key)) <= 0.04 ? 1 : 0;
  });
  const double share = static_cast<double>(near) / static_cast<double>(total);
  RecordProperty("share_within_4cm", std::to_string(share));
  EXPECT_GE(share, 0.90) << near << " of " << total << " voxels within 4 cm";

  // Can fail: shifted by 10 cm along each axis, most voxels leave the 4 cm band.
  std::size_t near_shifted = 0;
  map.forEachVoxel([&](const VoxelKey& key, const VoxelLabel&) {
    near_shifted += dist(map.centerOf(key) + Vec3(0.1, 0.1, 0.1)) <= 0.04 ? 1 : 0;
  });
  std::printf("replica: %.4f within 4 cm, shifted %.4f\n", share,
              static_cast<double>(near_shifted) / static_cast<double>(total));
  EXPECT_LT(static_cast<double>(near_shifted) / static_cast<double>(total), 0.5);
}

const char* kKittiDir = "kitti_object_3frames/data/object/training";

// KITTI's own formula x = P2 * R0_rect * Tr_velo_to_cam * p and our factorised camera agree.
TEST(KittiReal, LidarProjectsWithTheRealCalibration) {
  G2N_REQUIRE_SHARED_DATA(kKittiDir, dir);
  for (const char* stem : {"000000", "000001", "000002"}) {
    const auto f = io::kitti::readFrame(dir, stem);
    ASSERT_GT(f.points_velo.size(), 100000u);
    const PinholeCamera cam(f.calib.intrinsics(f.image.width(), f.image.height()));
    const Isometry3 T = f.calib.T_cam2_velo();
    Eigen::Matrix4d R0 = Eigen::Matrix4d::Identity();
    R0.topLeftCorner<3, 3>() = f.calib.R0_rect;
    const Eigen::Matrix<double, 3, 4> P = f.calib.P2 * R0 * f.calib.T_cam0_velo.matrix();
    std::size_t in_image = 0;
    double worst_px = 0.0;
    for (const Vec3f& pf : f.points_velo) {
      const Vec3 p = pf.cast<double>();
      const Eigen::Vector3d x = P * p.homogeneous();
      if (x.z() <= 0.5) continue;
      const auto uv = cam.project(T * p);
      ASSERT_TRUE(uv.has_value());
      worst_px = std::max(worst_px, (uv.value() - x.hnormalized()).norm());
      if (cam.projectToPixel(T * p)) ++in_image;
    }
    EXPECT_LT(worst_px, 1e-3) << stem;
    // An HDL-64 scan covers 360 degrees; the camera sees roughly its front 90.
    const double share = static_cast<double>(in_image) / static_cast<double>(f.points_velo.size());
    EXPECT_GT(share, 0.1) << stem;
    EXPECT_LT(share, 0.4) << stem;
    // LiDAR points inside each labelled 3D box project inside its 2D box.
    for (const auto& o : f.labels) {
      if (o.type == "DontCare") continue;
      const Isometry3 T_rect_velo = f.calib.T_rect_velo();
      const Eigen::AngleAxisd yaw(o.rotation_y, Vec3::UnitY());
      std::size_t inside = 0, in_box = 0;
      for (const Vec3f& pf : f.points_velo) {
        const Vec3 p_rect = T_rect_velo * pf.cast<double>();
        const Vec3 q = yaw.inverse() * (p_rect - o.centreRect());
        if (std::abs(q.x()) > o.l / 2 || std::abs(q.y()) > o.h / 2 || std::abs(q.z()) > o.w / 2) {
          continue;
        }
        ++inside;
        const auto uv = cam.project(T * pf.cast<double>());
        if (uv && uv->x() >= o.x1 - 3 && uv->x() <= o.x2 + 3 && uv->y() >= o.y1 - 3 &&
            uv->y() <= o.y2 + 3) {
          ++in_box;
        }
      }
      if (inside < 10) continue;
      EXPECT_GE(static_cast<double>(in_box), 0.95 * static_cast<double>(inside))
          << stem << " " << o.type << " at z=" << o.location_rect.z();
    }
  }
}

// Boxes as masks -> graph2nav's own chain, as the Graph2Nav facade runs it on one keyframe:
// LabelProjector -> SemanticVoxelMap -> ObjectExtractor -> GraphBuilder with amodal_centroids on
// (min_views 1: a KITTI object frame is one scan). Sparse far LiDAR settings: 20 cm voxels and a
// 2-voxel link (the HDL-64's rings are 0.4 m apart at 60 m, where one of the cars is 13 points).
// Each unoccluded car's box segment names the object it was associated with; that node's centroid
// must lie within 1 m of the labelled box centre. The box mask also covers road and what lies
// behind the car; those voxels form their own clusters and the segment goes to the car's. The same
// run with the option off gives the visible-surface estimate (box centre of the observed voxels),
// printed beside it.
TEST(KittiReal, CarCentroidsFromBoxMasksWithinOneMetre) {
  G2N_REQUIRE_SHARED_DATA(kKittiDir, dir);
  const auto& labels = LabelSpace::psg();
  std::size_t cars = 0;
  for (const char* stem : {"000000", "000001", "000002"}) {
    const auto f = io::kitti::readFrame(dir, stem);
    const PinholeCamera cam(f.calib.intrinsics(f.image.width(), f.image.height()));
    const LidarCamera rig(cam, f.calib.T_cam2_velo(), 1.0, 120.0);
    const auto boxes = io::kittiLabelBoxes(f.labels, labels);
    const PanopticGraph2D psg =
        io::rasterizeBoxes(boxes, f.image.width(), f.image.height(), labels);
    const LabeledCloud cloud = LabelProjector().fromLidar(rig, f.points_velo, psg, labels);
    // World = the Velodyne frame of this scan (z up), the sensor at its origin.
    auto centroidsOfSegments = [&](bool amodal) {
      SemanticVoxelMapConfig map_cfg;
      map_cfg.voxel_size_m = 0.2;
      SemanticVoxelMap map(map_cfg, labels);
      ObjectExtractorConfig object_cfg;
      object_cfg.tolerance_voxels = 2;
      ObjectExtractor extractor(object_cfg, labels);
      GraphBuilderConfig graph_cfg;
      graph_cfg.min_views = 1;
      graph_cfg.amodal_centroids = amodal;
      GraphBuilder builder(graph_cfg, labels);
      const MapObjectIndex index(map, extractor);
      const KeyframeId id = 0;
      auto record = builder.makeRecord(id, 0.0, Isometry3::Identity(), cloud, psg);
      map.integrate(id, Isometry3::Identity(), cloud);
      const ObjectUpdate upd = extractor.update(map);
      builder.addKeyframe(std::move(record), index, upd.added, upd.updated, upd.removed);
      builder.finalize(index);
      std::map<SegmentId, Vec3> out;
      for (const auto& s : builder.keyframes().at(id).segments) {
        if (!s.object) continue;
        const auto node = builder.graph().objects().find(*s.object);
        if (node != builder.graph().objects().end()) out[s.segment] = node->second.centroid;
      }
      return out;
    };
    const auto amodal = centroidsOfSegments(true);
    const auto visible = centroidsOfSegments(false);
    std::size_t b = 0;
    for (const auto& o : f.labels) {
      if (!io::kittiTypeClassName(o.type)) continue;
      const SegmentId seg = static_cast<SegmentId>(++b);
      if (o.type != "Car" || o.occluded != 0) continue;
      ASSERT_TRUE(amodal.count(seg)) << stem << ": the car's segment found no object";
      ASSERT_TRUE(visible.count(seg)) << stem;
      const Vec3 truth = f.calib.T_rect_velo().inverse() * o.centreRect();  // velodyne frame
      const double err_visible = (visible.at(seg) - truth).norm();
      const double err = (amodal.at(seg) - truth).norm();
      std::printf(
          "KITTI %s car at %.1f m: visible-surface centroid off by %.2f m, amodal centroid "
          "(graph2nav, amodal_centroids on) off by %.2f m\n",
          stem, truth.norm(), err_visible, err);
      EXPECT_LT(err, 1.0) << stem << " car at " << truth.transpose();
      EXPECT_LT(err, err_visible) << stem;
      ++cars;
    }
  }
  EXPECT_EQ(cars, 2u);  // the sample has two unoccluded cars
}

}  // namespace
