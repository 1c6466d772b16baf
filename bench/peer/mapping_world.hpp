#pragma once
// Procedural worlds for the mapping benchmarks (bench_mapping.cpp and the PCL peers), so every
// benchmark and its peer run on the same data.
//  - A corridor (floor, two walls, labelled boxes every 1.5 m) seen by a 640x480 RGB-D camera or
//    a 64-beam LiDAR moving along +x.
//  - A "box field" map of about one million voxels (objects on a floor) for object extraction.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/core/pinhole_camera.hpp"
#include "g2n/mapping/label_projector.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"

namespace g2n::benchworld {

struct Box {
  Vec3 min, max;
  ClassId class_id;
  SegmentId segment;
  float score;
};

inline const std::vector<ClassId>& objectClasses() {
  static const std::vector<ClassId> ids = [] {
    const LabelSpace& l = LabelSpace::psg();
    std::vector<ClassId> v;
    for (const char* n :
         {"chair", "couch", "dining table", "potted plant", "bed", "tv", "refrigerator", "shelf",
          "cabinet-merged", "door-stuff", "person", "bench"}) {
      v.push_back(l.requireClass(n));
    }
    return v;
  }();
  return ids;
}

// Corridor boxes near x in [x0, x1].
inline std::vector<Box> corridorBoxes(double x0, double x1) {
  std::vector<Box> boxes;
  const auto& classes = objectClasses();
  const long i0 = static_cast<long>(std::floor(x0 / 1.5)) - 1;
  const long i1 = static_cast<long>(std::ceil(x1 / 1.5)) + 1;
  for (long i = i0; i <= i1; ++i) {
    const double cx = 1.5 * static_cast<double>(i);
    const double side = (i % 2 == 0) ? 1.9 : -1.9;
    const double h = 0.5 + 0.1 * static_cast<double>((i * 7 % 6 + 6) % 6);
    const std::size_t c = static_cast<std::size_t>((i * 5 % 12 + 12) % 12);
    boxes.push_back(Box{Vec3(cx - 0.35, side - 0.35, 0.0), Vec3(cx + 0.35, side + 0.35, h),
                        classes[c], static_cast<SegmentId>(10 + ((i % 1000) + 1000) % 1000),
                        0.6f + 0.03f * static_cast<float>(c)});
  }
  return boxes;
}

constexpr SegmentId kFloorSegment = 1, kLeftWallSegment = 2, kRightWallSegment = 3;

// Nearest hit along o + t d in the corridor: floor z = 0, walls y = +-3 (up to z = 3), boxes.
inline bool castCorridor(const Vec3& o, const Vec3& d, const std::vector<Box>& boxes, double& t_hit,
                         SegmentId& seg) {
  t_hit = std::numeric_limits<double>::infinity();
  seg = 0;
  if (d.z() < -1e-12) {
    const double t = -o.z() / d.z();
    if (t > 0 && t < t_hit) t_hit = t, seg = kFloorSegment;
  }
  for (const double wy : {3.0, -3.0}) {
    if (std::abs(d.y()) < 1e-12) continue;
    const double t = (wy - o.y()) / d.y();
    if (t > 0 && t < t_hit && o.z() + t * d.z() <= 3.0 && o.z() + t * d.z() >= 0.0) {
      t_hit = t;
      seg = wy > 0 ? kLeftWallSegment : kRightWallSegment;
    }
  }
  for (const Box& b : boxes) {
    double t0 = 0.0, t1 = t_hit;
    bool ok = true;
    for (int a = 0; a < 3 && ok; ++a) {
      if (std::abs(d[a]) < 1e-15) {
        ok = o[a] >= b.min[a] && o[a] <= b.max[a];
        continue;
      }
      double ta = (b.min[a] - o[a]) / d[a], tb = (b.max[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      ok = t0 <= t1;
    }
    if (ok && t0 > 1e-9 && t0 < t_hit) t_hit = t0, seg = b.segment;
  }
  return seg != 0;
}

inline std::vector<Segment> corridorSegments(const std::vector<Box>& boxes) {
  const LabelSpace& l = LabelSpace::psg();
  std::vector<Segment> segs = {
      Segment{kFloorSegment, l.requireClass("floor-other-merged"), 0.9f, false},
      Segment{kLeftWallSegment, l.requireClass("wall-other-merged"), 0.85f, false},
      Segment{kRightWallSegment, l.requireClass("wall-other-merged"), 0.8f, false}};
  for (const Box& b : boxes)
    segs.push_back(Segment{b.segment, b.class_id, b.score, l.isThing(b.class_id)});
  return segs;
}

// Camera pose at corridor position x: 1.3 m high, looking along +x, pitched down.
inline Isometry3 corridorCameraPose(double x) {
  const Vec3 eye(x, 0.1 * std::sin(x), 1.3);
  const Vec3 z = Vec3(1.0, 0.0, -0.35).normalized();
  Vec3 xa = Vec3(0, 0, -1).cross(z).normalized();
  const Vec3 y = z.cross(xa);
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = xa;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

struct DepthFrame {
  PinholeCamera camera;
  DepthImage depth;
  PanopticGraph2D psg;
  Isometry3 T_world_camera;
};

inline PinholeIntrinsics vgaIntrinsics() {
  PinholeIntrinsics k;  // 640x480, fx = fy = 525 (Kinect-like)
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 525.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.min_depth_m = 0.2;
  k.max_depth_m = 8.0;
  return k;
}

inline DepthFrame renderCorridorFrame(double x, const PinholeIntrinsics& k = vgaIntrinsics()) {
  DepthFrame f{PinholeCamera(k), DepthImage(k.width, k.height, 0.0f), {}, corridorCameraPose(x)};
  f.psg.segment_ids = SegmentIdImage(k.width, k.height, 0);
  const auto boxes = corridorBoxes(x - 1.0, x + 9.0);
  f.psg.segments = corridorSegments(boxes);
  const Vec3 o = f.T_world_camera.translation();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Vec3 d = f.T_world_camera.linear() * Vec3((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      double t;
      SegmentId seg;
      if (!castCorridor(o, d, boxes, t, seg) || t > k.max_depth_m) continue;
      f.depth(u, v) = static_cast<float>(t);
      f.psg.segment_ids(u, v) = seg;
    }
  }
  return f;
}

inline LabeledCloud corridorDepthCloud(double x, int pixel_stride = 1) {
  const DepthFrame f = renderCorridorFrame(x);
  LabelProjectorConfig cfg;
  cfg.pixel_stride = pixel_stride;
  return LabelProjector(cfg).fromDepth(f.camera, f.depth, f.psg);
}

// A 64-beam LiDAR scan (1000 azimuth steps, -24..+4 deg) at corridor position x, in the LiDAR
// frame (x forward, z up; mounted 1.7 m high). Labels come straight from the hit surface.
inline LabeledCloud corridorLidarScan(double x) {
  const Vec3 o(x, 0.0, 1.7);
  const auto boxes = corridorBoxes(x - 40.0, x + 40.0);
  const auto segs = corridorSegments(boxes);
  LabeledCloud cloud;
  for (int b = 0; b < 64; ++b) {
    const double el = (-24.0 + 28.0 * b / 63.0) * M_PI / 180.0;
    for (int a = 0; a < 1000; ++a) {
      const double az = 2.0 * M_PI * a / 1000.0;
      const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double t;
      SegmentId seg;
      ++cloud.stats.input;
      if (!castCorridor(o, d, boxes, t, seg) || t > 100.0) continue;
      Segment s = segs.front();
      for (const Segment& c : segs) {
        if (c.id == seg) s = c;
      }
      cloud.points.push_back(LabeledPoint{(t * d).cast<float>(), seg, s.class_id, s.score});
    }
  }
  cloud.stats.kept = cloud.points.size();
  return cloud;
}

inline Isometry3 lidarPose(double x) {
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(x, 0.0, 1.7);
  return T;
}

// The box field: a grid of cells (1.2 m), each with a floor patch and one box of an object class;
// points at voxel centres, 20 % of them seen a second time with a confusing label. One keyframe
// per row of cells (pose = row centre, so the stored sensor-frame coordinates stay small).
struct BoxField {
  std::vector<KeyframeId> ids;
  std::vector<Isometry3> poses;
  std::vector<LabeledCloud> clouds;
};

inline BoxField makeBoxField(int cells_per_side, double voxel) {
  const LabelSpace& l = LabelSpace::psg();
  const ClassId floor = l.requireClass("floor-other-merged");
  const auto& classes = objectClasses();
  BoxField field;
  const double cell = 1.2;
  for (int row = 0; row < cells_per_side; ++row) {
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(cell * cells_per_side / 2.0, cell * row + cell / 2.0, 0.0);
    LabeledCloud cloud;
    auto add = [&](long ix, long iy, long iz, ClassId c, SegmentId seg, float score) {
      const Vec3 p_W((ix + 0.5) * voxel, (iy + 0.5) * voxel, (iz + 0.5) * voxel);
      cloud.points.push_back(LabeledPoint{(p_W - T.translation()).cast<float>(), seg, c, score});
    };
    for (int col = 0; col < cells_per_side; ++col) {
      const long cx0 = std::lround(col * cell / voxel), cy0 = std::lround(row * cell / voxel);
      const long n = std::lround(cell / voxel);
      for (long i = 0; i < n; ++i) {
        for (long j = 0; j < n; ++j) add(cx0 + i, cy0 + j, -1, floor, 1, 0.9f);
      }
      const std::size_t ci = static_cast<std::size_t>((row * 7 + col * 3) % 12);
      const long bx = 2 + (row + col) % 3, by = 2 + (row * col) % 3;
      const long sx = std::lround((0.35 + 0.05 * ((row + 2 * col) % 5)) / voxel);
      const long sy = std::lround((0.35 + 0.05 * ((2 * row + col) % 5)) / voxel);
      const long sz = std::lround((0.4 + 0.1 * ((row + col) % 4)) / voxel);
      const SegmentId seg = static_cast<SegmentId>(10 + col);
      long k = 0;
      for (long x = 0; x < sx; ++x) {
        for (long y = 0; y < sy; ++y) {
          for (long z = 0; z < sz; ++z) {
            const bool surface =
                x == 0 || y == 0 || z == 0 || x == sx - 1 || y == sy - 1 || z == sz - 1;
            if (!surface) continue;
            add(cx0 + bx + x, cy0 + by + y, z, classes[ci], seg, 0.8f);
            if (++k % 5 == 0) add(cx0 + bx + x, cy0 + by + y, z, classes[(ci + 1) % 12], 5, 0.3f);
          }
        }
      }
    }
    field.ids.push_back(static_cast<KeyframeId>(row + 1));
    field.poses.push_back(T);
    field.clouds.push_back(std::move(cloud));
  }
  return field;
}

inline void integrateField(SemanticVoxelMap& map, const BoxField& field) {
  for (std::size_t i = 0; i < field.ids.size(); ++i)
    map.integrate(field.ids[i], field.poses[i], field.clouds[i]);
}

// The ~1M-voxel box-field map at 5 cm, built once per benchmark binary and shared by the
// extraction benchmarks (the dirty ones re-integrate rows of it, which leaves its content as is).
struct BoxFieldMap {
  BoxField field = makeBoxField(29, 0.05);
  SemanticVoxelMap map{[] {
                         SemanticVoxelMapConfig c;
                         c.voxel_size_m = 0.05;
                         return c;
                       }(),
                       LabelSpace::psg()};
  BoxFieldMap() {
    integrateField(map, field);
    map.clearDirty();
  }
  // Re-integrates whole rows (from `row` on) until ~5 % of the voxels are dirty.
  void dirtyFivePercent(std::size_t& row) {
    map.clearDirty();
    while (map.dirtyVoxels().size() < map.numVoxels() / 20) {
      const std::size_t r = row++ % field.ids.size();
      map.deintegrate(field.ids[r]);
      map.integrate(field.ids[r], field.poses[r], field.clouds[r]);
    }
  }
};
inline BoxFieldMap& boxFieldMap() {
  static BoxFieldMap f;
  return f;
}

}  // namespace g2n::benchworld
