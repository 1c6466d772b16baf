#pragma once
// Synthetic scenes for the mapping tests: axis-aligned boxes (each a panoptic instance of some
// class) seen by a pinhole camera, rendered by exact ray casting into depth + panoptic images.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/core/pinhole_camera.hpp"
#include "g2n/core/transform.hpp"

namespace g2n::test {

struct SceneBox {
  Vec3 min, max;
  ClassId class_id;
  float score = 1.0f;
  SegmentId instance = 0;  // 2D segment id when rendered (0 = use index + 1)
};

struct RenderedFrame {
  DepthImage depth;
  PanopticGraph2D psg;
};

inline PinholeIntrinsics smallIntrinsics(int w = 160, int h = 120) {
  PinholeIntrinsics k;
  k.width = w;
  k.height = h;
  k.fx = k.fy = 0.8 * w;
  k.cx = (w - 1) / 2.0;
  k.cy = (h - 1) / 2.0;
  k.min_depth_m = 0.1;
  k.max_depth_m = 20.0;
  return k;
}

// Camera at `eye` looking at `target`, world z up (camera x right, y down, z forward).
inline Isometry3 lookAt(const Vec3& eye, const Vec3& target) {
  const Vec3 z = (target - eye).normalized();
  const Vec3 up(0, 0, 1);
  Vec3 x = (-up).cross(z);
  if (x.norm() < 1e-9) x = Vec3(1, 0, 0);
  x.normalize();
  const Vec3 y = z.cross(x);
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

inline bool rayBox(const Vec3& o, const Vec3& d, const SceneBox& b, double& t_hit) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < b.min[a] || o[a] > b.max[a]) return false;
      continue;
    }
    double ta = (b.min[a] - o[a]) / d[a], tb = (b.max[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  t_hit = t0;
  return t0 > 1e-9;
}

inline RenderedFrame render(const PinholeCamera& cam, const Isometry3& T_world_camera,
                            const std::vector<SceneBox>& boxes, const LabelSpace& labels) {
  const auto& k = cam.intrinsics();
  RenderedFrame f;
  f.depth = DepthImage(k.width, k.height, 0.0f);
  f.psg.segment_ids = SegmentIdImage(k.width, k.height, 0);
  std::vector<bool> seen(boxes.size(), false);
  const Vec3 o = T_world_camera.translation();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Vec3 d_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Vec3 d_W = T_world_camera.linear() * d_C;
      double best = std::numeric_limits<double>::infinity();
      int hit = -1;
      for (std::size_t i = 0; i < boxes.size(); ++i) {
        double t;
        if (rayBox(o, d_W, boxes[i], t) && t < best) {
          best = t;
          hit = static_cast<int>(i);
        }
      }
      if (hit < 0 || !cam.depthInRange(best)) continue;
      const SceneBox& b = boxes[static_cast<std::size_t>(hit)];
      f.depth(u, v) = static_cast<float>(best);
      f.psg.segment_ids(u, v) = b.instance != 0 ? b.instance : static_cast<SegmentId>(hit + 1);
      seen[static_cast<std::size_t>(hit)] = true;
    }
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!seen[i]) continue;
    const SegmentId id = boxes[i].instance != 0 ? boxes[i].instance : static_cast<SegmentId>(i + 1);
    if (f.psg.segmentIndex(id)) continue;
    f.psg.segments.push_back(
        Segment{id, boxes[i].class_id, boxes[i].score, labels.isThing(boxes[i].class_id)});
  }
  return f;
}

// Camera poses on a circle around `center`, looking at it.
inline std::vector<Isometry3> orbit(const Vec3& center, double radius, double height, int n,
                                    double start_rad = 0.0, double span_rad = 2.0 * M_PI) {
  std::vector<Isometry3> poses;
  for (int i = 0; i < n; ++i) {
    const double a = start_rad + span_rad * i / n;
    const Vec3 eye = center + Vec3(radius * std::cos(a), radius * std::sin(a), height);
    poses.push_back(lookAt(eye, center));
  }
  return poses;
}

// A small deterministic perturbation of a pose (SLAM drift).
inline Isometry3 drifted(const Isometry3& T, double amount, int seed) {
  const double s1 = std::sin(seed * 12.9898) * amount, s2 = std::cos(seed * 78.233) * amount;
  Isometry3 D = Isometry3::Identity();
  D.linear() =
      (Eigen::AngleAxisd(s1 * 0.5, Vec3::UnitZ()) * Eigen::AngleAxisd(s2 * 0.3, Vec3::UnitX()))
          .toRotationMatrix();
  D.translation() = Vec3(s1, s2, 0.5 * s1);
  return D * T;
}

}  // namespace g2n::test
