#pragma once
// A small analytic test world for the pipeline and CLI tests: two rooms of axis-aligned boxes
// (floor, walls with a 1 m door opening, furniture), rendered exactly into depth + panoptic images
// by ray casting, with ground-truth 2D scene graphs (segments and relations among visible ones).
//
//   room A "kitchen"  x 0..6:  dining table, chair beside it, cup on the table, refrigerator
//   room B "bedroom"  x 6..10: bed, potted plant beside the bed
//   wall at x = 6 with an opening at y 2..3 (the door)

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/core/pinhole_camera.hpp"
#include "g2n/core/transform.hpp"

namespace g2n::test {

struct SceneBox {
  std::string class_name;
  Vec3 min, max;
  bool large = false;
  Vec3 center() const { return 0.5 * (min + max); }
};

struct SceneRelation {
  std::size_t subject, object;  // indices into boxes
  std::string predicate;
};

struct SyntheticScene {
  std::vector<SceneBox> boxes;
  std::vector<SceneRelation> relations;
  PinholeIntrinsics intrinsics;
  std::vector<Isometry3> poses;  // T_world_camera per keyframe

  std::size_t index(const std::string& cls) const {
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      if (boxes[i].class_name == cls) return i;
    }
    return boxes.size();
  }
};

// Camera at `position` looking along yaw (radians, about +z) pitched down by `pitch`.
inline Isometry3 lookPose(const Vec3& position, double yaw, double pitch) {
  const Vec3 forward(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch),
                     -std::sin(pitch));
  const Vec3 right(std::sin(yaw), -std::cos(yaw), 0.0);
  const Vec3 down = forward.cross(right);
  Mat3 R;
  R.col(0) = right;
  R.col(1) = down;
  R.col(2) = forward;
  Isometry3 T = Isometry3::Identity();
  T.linear() = R;
  T.translation() = position;
  return T;
}

inline SyntheticScene makeTwoRoomScene(int width = 160, int height = 120) {
  SyntheticScene s;
  auto add = [&](const char* cls, Vec3 lo, Vec3 hi, bool large) {
    s.boxes.push_back({cls, lo, hi, large});
    return s.boxes.size() - 1;
  };
  add("floor-wood", {0, 0, -0.05}, {10, 5, 0}, false);
  const double t = 0.05;
  add("wall-other-merged", {-t, -t, 0}, {10 + t, t, 2.5}, false);
  add("wall-other-merged", {-t, 5 - t, 0}, {10 + t, 5 + t, 2.5}, false);
  add("wall-other-merged", {-t, 0, 0}, {t, 5, 2.5}, false);
  add("wall-other-merged", {10 - t, 0, 0}, {10 + t, 5, 2.5}, false);
  add("wall-other-merged", {6 - t, 0, 0}, {6 + t, 2, 2.5}, false);
  add("wall-other-merged", {6 - t, 3, 0}, {6 + t, 5, 2.5}, false);
  const auto table = add("dining table", {2.0, 2.0, 0.0}, {3.2, 2.8, 0.75}, true);
  const auto chair = add("chair", {2.3, 1.3, 0.0}, {2.8, 1.8, 0.9}, true);
  const auto cup = add("cup", {2.5, 2.3, 0.75}, {2.62, 2.42, 0.87}, false);
  add("refrigerator", {0.2, 4.1, 0.0}, {1.0, 4.8, 1.8}, true);
  const auto bed = add("bed", {8.0, 0.3, 0.0}, {9.8, 2.3, 0.55}, true);
  const auto plant = add("potted plant", {8.3, 2.55, 0.0}, {8.7, 2.95, 0.8}, false);
  s.relations = {{cup, table, "on"}, {chair, table, "beside"}, {plant, bed, "beside"}};
  // The two walls at x = 0 and x = 10 are separate boxes of one class: the same segment id per
  // class would merge them in 2D; we give every box its own instance (segment) id.

  s.intrinsics.width = width;
  s.intrinsics.height = height;
  s.intrinsics.fx = s.intrinsics.fy = 0.5 * width;  // ~90° horizontal field of view
  s.intrinsics.cx = 0.5 * width - 0.5;
  s.intrinsics.cy = 0.5 * height - 0.5;
  s.intrinsics.max_depth_m = 12.0;
  const double pi = 3.14159265358979323846;
  const double pitch = 25.0 * pi / 180.0;
  for (int k = 0; k < 16; ++k) s.poses.push_back(lookPose({3.2, 3.3, 1.3}, 2 * pi * k / 16, pitch));
  for (int k = 0; k < 6; ++k) s.poses.push_back(lookPose({4.0 + 0.7 * k, 2.5, 1.3}, 0.0, pitch));
  for (int k = 0; k < 16; ++k) s.poses.push_back(lookPose({7.8, 3.6, 1.3}, 2 * pi * k / 16, pitch));
  return s;
}

// Slab intersection of a ray with a box; entry distance when it hits in front.
inline std::optional<double> rayBox(const Vec3& o, const Vec3& d, const SceneBox& b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < b.min[a] || o[a] > b.max[a]) return std::nullopt;
      continue;
    }
    double ta = (b.min[a] - o[a]) / d[a], tb = (b.max[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::nullopt;
  }
  return t0 > 1e-9 ? std::optional<double>(t0) : std::nullopt;
}

struct RenderedFrame {
  DepthImage depth;
  PanopticGraph2D psg;
};

// Renders keyframe `k`. Segment id of box i = i + 1. `label_override(box index)` may return a
// different class for the 2D graph (label noise); relations among visible boxes get score 0.9.
template <typename Override>
RenderedFrame renderFrame(const SyntheticScene& s, std::size_t k, const LabelSpace& labels,
                          Override&& label_override) {
  const auto& K = s.intrinsics;
  RenderedFrame f;
  f.depth = DepthImage(K.width, K.height, 0.0f);
  f.psg.segment_ids = SegmentIdImage(K.width, K.height, 0u);
  const Isometry3& T = s.poses[k];
  std::vector<std::size_t> pixels(s.boxes.size(), 0);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Vec3 d_C((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Vec3 d_W = T.linear() * d_C;
      double best = std::numeric_limits<double>::infinity();
      std::size_t hit = s.boxes.size();
      for (std::size_t i = 0; i < s.boxes.size(); ++i) {
        const auto t = rayBox(T.translation(), d_W, s.boxes[i]);
        if (t && *t < best) best = *t, hit = i;
      }
      if (hit == s.boxes.size() || best > K.max_depth_m) continue;
      f.depth(u, v) = static_cast<float>(best);  // z along the optical axis (d_C.z = 1)
      f.psg.segment_ids(u, v) = static_cast<std::uint32_t>(hit + 1);
      ++pixels[hit];
    }
  }
  std::vector<std::optional<std::size_t>> seg_index(s.boxes.size());
  for (std::size_t i = 0; i < s.boxes.size(); ++i) {
    if (pixels[i] < 4) {
      // Too small to list: clear its pixels so every pixel names a listed segment.
      if (pixels[i] > 0) {
        for (auto& id : f.psg.segment_ids.pixels()) {
          if (id == i + 1) id = 0;
        }
      }
      continue;
    }
    const std::string cls = label_override(i);
    Segment seg;
    seg.id = static_cast<SegmentId>(i + 1);
    seg.class_id = labels.requireClass(cls);
    seg.is_thing = labels.isThing(seg.class_id);
    seg.score = 0.95f;
    seg_index[i] = f.psg.segments.size();
    f.psg.segments.push_back(seg);
  }
  for (const auto& r : s.relations) {
    if (!seg_index[r.subject] || !seg_index[r.object]) continue;
    f.psg.relations.push_back(
        {*seg_index[r.subject], *seg_index[r.object], labels.requirePredicate(r.predicate), 0.9f});
  }
  return f;
}

inline RenderedFrame renderFrame(const SyntheticScene& s, std::size_t k, const LabelSpace& labels) {
  return renderFrame(s, k, labels, [&](std::size_t i) { return s.boxes[i].class_name; });
}

inline Keyframe makeKeyframe(const SyntheticScene& s, std::size_t k, const RenderedFrame& f,
                             const Isometry3& T_world_camera) {
  Keyframe kf;
  kf.id = k;
  kf.stamp = 0.5 * static_cast<double>(k);
  kf.T_world_sensor = T_world_camera;
  kf.depth = f.depth;
  (void)s;
  return kf;
}

}  // namespace g2n::test
