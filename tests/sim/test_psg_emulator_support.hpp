#pragma once
// Hand-painted true frames for the PSG emulator tests: fronto-parallel rectangles at known
// depths, with ground truth consistent with what the camera sees.

#include <cstdint>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/io/sequence.hpp"
#include "g2n/sim/psg_emulator.hpp"

namespace g2n::test {

struct PaintedRect {
  std::uint64_t instance = 0;
  std::string class_name;
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;  // inclusive pixel rectangle
  float depth_m = 3.0f;
};

// Camera at the world origin looking along +x (world z up); rectangles painted in order, later
// ones on top. Ground truth: each rectangle back-projected at its depth, 0.2 m thick.
class PaintedScene {
 public:
  explicit PaintedScene(int width = 160, int height = 120,
                        const LabelSpace& labels = LabelSpace::psg())
      : labels_(labels) {
    PinholeIntrinsics k;
    k.width = width;
    k.height = height;
    k.fx = k.fy = 0.5 * width;
    k.cx = 0.5 * width - 0.5;
    k.cy = 0.5 * height - 0.5;
    camera_ = PinholeCamera(k);
    T_world_camera_ = Isometry3::Identity();
    T_world_camera_.linear() << 0, 0, 1,  // camera x (right) = world -y, y (down) = world -z
        -1, 0, 0,                         // camera z (forward) = world +x
        0, -1, 0;
  }

  void add(const PaintedRect& r) {
    rects_.push_back(r);
    io::GtObject o;
    o.instance = r.instance;
    o.class_id = labels_.requireClass(r.class_name);
    o.class_name = labels_.className(o.class_id);
    o.is_large = labels_.isLarge(o.class_id);
    const Vec3 a_C = camera_.unproject(r.u0 - 0.5, r.v0 - 0.5, r.depth_m);
    const Vec3 b_C = camera_.unproject(r.u1 + 0.5, r.v1 + 0.5, r.depth_m + 0.2);
    const Vec3 a_W = T_world_camera_ * a_C, b_W = T_world_camera_ * b_C;
    o.aabb.min = a_W.cwiseMin(b_W);
    o.aabb.max = a_W.cwiseMax(b_W);
    // Both corners at their own depth; the box must also contain the near face's far corner.
    const Vec3 c_W = T_world_camera_ * camera_.unproject(r.u1 + 0.5, r.v1 + 0.5, r.depth_m);
    const Vec3 d_W = T_world_camera_ * camera_.unproject(r.u0 - 0.5, r.v0 - 0.5, r.depth_m + 0.2);
    o.aabb.min = o.aabb.min.cwiseMin(c_W).cwiseMin(d_W);
    o.aabb.max = o.aabb.max.cwiseMax(c_W).cwiseMax(d_W);
    o.centroid = o.aabb.center();
    gt_.objects.push_back(o);
  }

  void relate(std::uint64_t s, const std::string& predicate, std::uint64_t o) {
    io::GtRelation r;
    r.subject = s;
    r.predicate = labels_.requirePredicate(predicate);
    r.predicate_name = predicate;
    r.object = o;
    gt_.relations.push_back(r);
  }

  sim::TrueFrame frame(KeyframeId id) const {
    sim::TrueFrame f;
    f.frame = id;
    f.camera = camera_;
    f.T_world_camera = T_world_camera_;
    f.instance_ids = SegmentIdImage(camera_.width(), camera_.height(), 0);
    f.depth_m = DepthImage(camera_.width(), camera_.height(), 0.0f);
    for (const PaintedRect& r : rects_) {
      for (int v = std::max(0, r.v0); v <= std::min(camera_.height() - 1, r.v1); ++v) {
        for (int u = std::max(0, r.u0); u <= std::min(camera_.width() - 1, r.u1); ++u) {
          f.instance_ids(u, v) = static_cast<std::uint32_t>(r.instance);
          f.depth_m(u, v) = r.depth_m;
        }
      }
    }
    return f;
  }

  const io::GroundTruth& gt() const { return gt_; }
  io::GroundTruth& gt() { return gt_; }
  const PinholeCamera& camera() const { return camera_; }

 private:
  const LabelSpace& labels_;
  PinholeCamera camera_;
  Isometry3 T_world_camera_;
  std::vector<PaintedRect> rects_;
  io::GroundTruth gt_;
};

// A small office-like frame: wall and floor, a table with a laptop and cup on it, two chairs
// beside it, a tv on the wall side.
inline PaintedScene officeScene(int width = 160, int height = 120) {
  PaintedScene s(width, height);
  const int W = width, H = height;
  s.add({1, "wall-other-merged", 0, 0, W - 1, H / 2, 6.0f});
  s.add({2, "floor-wood", 0, H / 2 + 1, W - 1, H - 1, 4.0f});
  s.add({10, "dining table", W / 4, H / 2 - H / 12, 3 * W / 4, H / 2 + H / 6, 4.0f});
  s.add({11, "laptop", W / 3, H / 2 - H / 5, W / 3 + W / 10, H / 2 - H / 12 - 1, 3.9f});
  s.add({12, "cup", W / 2 + W / 10, H / 2 - H / 8, W / 2 + W / 10 + W / 32, H / 2 - H / 12 - 1,
         3.9f});
  s.add({13, "chair", W / 8, H / 2 - H / 10, W / 4 + W / 20, H / 2 + H / 4, 3.5f});
  s.add({14, "chair", 3 * W / 4 - W / 20, H / 2 - H / 10, 7 * W / 8, H / 2 + H / 4, 3.5f});
  s.add({15, "tv", W / 2 - W / 10, H / 10, W / 2 + W / 10, H / 4, 5.9f});
  s.relate(11, "on", 10);
  s.relate(12, "on", 10);
  s.relate(13, "beside", 10);
  s.relate(14, "beside", 10);
  s.relate(10, "on", 2);
  s.relate(15, "in front of", 1);
  return s;
}

}  // namespace g2n::test
