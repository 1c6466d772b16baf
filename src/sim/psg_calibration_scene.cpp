#include "g2n/sim/psg_calibration_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "g2n/sim/renderer.hpp"
#include "psg_rng.hpp"

namespace g2n::sim {

namespace {

Aabb box(double x0, double y0, double z0, double x1, double y1, double z1) {
  Aabb b;
  b.min = Vec3(x0, y0, z0);
  b.max = Vec3(x1, y1, z1);
  return b;
}

class SceneBuilder {
 public:
  explicit SceneBuilder(const LabelSpace& labels) : labels_(labels) {}

  std::uint64_t object(const std::string& class_name, const std::vector<Aabb>& parts) {
    io::GtObject o;
    o.instance = next_instance_++;
    o.class_id = labels_.requireClass(class_name);
    o.class_name = labels_.className(o.class_id);
    o.is_large = labels_.isLarge(o.class_id);
    double volume = 0.0;
    Vec3 weighted = Vec3::Zero();
    o.aabb.min = Vec3::Constant(std::numeric_limits<double>::max());
    o.aabb.max = Vec3::Constant(-std::numeric_limits<double>::max());
    for (const Aabb& p : parts) {
      const double v = std::max(1e-9, p.size().prod());
      volume += v;
      weighted += v * p.center();
      o.aabb.min = o.aabb.min.cwiseMin(p.min);
      o.aabb.max = o.aabb.max.cwiseMax(p.max);
      scene_.parts.push_back(CalibrationPart{o.instance, p});
    }
    o.centroid = weighted / volume;
    scene_.gt.objects.push_back(o);
    return o.instance;
  }

  void relation(std::uint64_t s, const std::string& predicate, std::uint64_t o) {
    io::GtRelation r;
    r.subject = s;
    r.predicate = labels_.requirePredicate(predicate);
    r.predicate_name = labels_.predicateName(r.predicate);
    r.object = o;
    scene_.gt.relations.push_back(r);
  }

  // A four-legged table with its top at height h.
  std::uint64_t table(const std::string& cls, double x0, double y0, double x1, double y1,
                      double h) {
    const double t = 0.04, l = 0.05;
    return object(cls,
                  {box(x0, y0, h - t, x1, y1, h), box(x0, y0, 0, x0 + l, y0 + l, h - t),
                   box(x1 - l, y0, 0, x1, y0 + l, h - t), box(x0, y1 - l, 0, x0 + l, y1, h - t),
                   box(x1 - l, y1 - l, 0, x1, y1, h - t)});
  }

  // A chair centred at (x, y); its back on the side `back_dir` (0:+x 1:-x 2:+y 3:-y).
  std::uint64_t chair(double x, double y, int back_dir) {
    const double s = 0.22, seat = 0.45, top = 0.9, l = 0.04, bt = 0.05;
    std::vector<Aabb> parts = {box(x - s, y - s, seat - 0.05, x + s, y + s, seat),
                               box(x - s, y - s, 0, x - s + l, y - s + l, seat - 0.05),
                               box(x + s - l, y - s, 0, x + s, y - s + l, seat - 0.05),
                               box(x - s, y + s - l, 0, x - s + l, y + s, seat - 0.05),
                               box(x + s - l, y + s - l, 0, x + s, y + s, seat - 0.05)};
    switch (back_dir) {
      case 0:
        parts.push_back(box(x + s - bt, y - s, seat, x + s, y + s, top));
        break;
      case 1:
        parts.push_back(box(x - s, y - s, seat, x - s + bt, y + s, top));
        break;
      case 2:
        parts.push_back(box(x - s, y + s - bt, seat, x + s, y + s, top));
        break;
      default:
        parts.push_back(box(x - s, y - s, seat, x + s, y - s + bt, top));
        break;
    }
    return object("chair", parts);
  }

  CalibrationScene& scene() { return scene_; }

 private:
  const LabelSpace& labels_;
  CalibrationScene scene_;
  std::uint64_t next_instance_ = 1;
};

bool rayBox(const Vec3& o, const Vec3& inv_d, const Aabb& b, double& t_hit) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::max();
  for (int a = 0; a < 3; ++a) {
    double ta = (b.min[a] - o[a]) * inv_d[a];
    double tb = (b.max[a] - o[a]) * inv_d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  t_hit = t0;
  return t0 > 1e-6;
}

// Views from free floor (no box within 0.35 m of the eye, slabs thinner than `slab_m` ignored),
// facing a target 1.0 m-high eye, pitched 10 deg down, with +-0.25 rad of yaw jitter.
void placeViews(CalibrationScene& scene, const std::vector<Vec3>& targets, std::uint64_t seed,
                std::size_t num_views, const Vec3& eye_min, const Vec3& eye_max, double min_dist,
                double max_dist, double slab_m, const char* who) {
  const double pitch = 10.0 * 3.141592653589793 / 180.0;
  for (std::uint64_t attempt = 0; scene.views.size() < num_views && attempt < 100000; ++attempt) {
    detail::PsgRng rng(seed, attempt, detail::RngPurpose::kDetect, 0xca11b);
    const Vec3 eye(rng.uniform(eye_min.x(), eye_max.x()), rng.uniform(eye_min.y(), eye_max.y()),
                   1.0);
    const Vec3 target = targets[rng.index(targets.size())];
    const double dist = (target - eye).head<2>().norm();
    if (dist < min_dist || dist > max_dist) continue;
    bool inside = false;
    for (const CalibrationPart& p : scene.parts) {
      const Vec3 lo = p.box.min - Vec3::Constant(0.35), hi = p.box.max + Vec3::Constant(0.35);
      const bool slab = p.box.size().minCoeff() <= slab_m + 1e-9;
      if (!slab && (eye.array() >= lo.array()).all() && (eye.array() <= hi.array()).all()) {
        inside = true;
      }
    }
    if (inside) continue;
    const double yaw =
        std::atan2(target.y() - eye.y(), target.x() - eye.x()) + rng.uniform(-0.25, 0.25);
    const Vec3 forward(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch),
                       -std::sin(pitch));
    const Vec3 right = forward.cross(Vec3::UnitZ()).normalized();
    const Vec3 down = forward.cross(right);
    Isometry3 T = Isometry3::Identity();
    T.linear().col(0) = right;
    T.linear().col(1) = down;
    T.linear().col(2) = forward;
    T.translation() = eye;
    scene.views.push_back(T);
  }
  if (scene.views.size() < num_views) {
    throw std::runtime_error(std::string(who) + ": could not place " + std::to_string(num_views) +
                             " views");
  }
}

}  // namespace

CalibrationScene makeCalibrationRoom(const LabelSpace& labels, std::uint64_t seed,
                                     std::size_t num_views, int width, int height) {
  SceneBuilder b(labels);
  const double X = 8.0, Y = 6.0, Z = 3.0, w = 0.1;
  const auto floor = b.object("floor-wood", {box(0, 0, -w, X, Y, 0)});
  b.object("wall-other-merged", {box(-w, -w, 0, 0, Y + w, Z), box(X, -w, 0, X + w, Y + w, Z),
                                 box(0, -w, 0, X, 0, Z), box(0, Y, 0, X, Y + w, Z)});
  b.object("ceiling-merged", {box(0, 0, Z, X, Y, Z + w)});

  const auto table = b.table("dining table", 3.0, 2.5, 4.6, 3.4, 0.76);
  const auto c1 = b.chair(3.4, 2.15, 3);
  const auto c2 = b.chair(4.2, 2.15, 3);
  const auto c3 = b.chair(3.4, 3.75, 2);
  const auto c4 = b.chair(4.2, 3.75, 2);
  const auto laptop = b.object(
      "laptop", {box(3.45, 2.75, 0.76, 3.8, 3.0, 0.78), box(3.45, 2.98, 0.78, 3.8, 3.0, 1.0)});
  const auto cup = b.object("cup", {box(4.15, 2.85, 0.76, 4.24, 2.94, 0.86)});
  const auto bottle = b.object("bottle", {box(4.35, 3.05, 0.76, 4.43, 3.13, 1.02)});
  const auto desk = b.table("dining table", 0.3, 0.3, 1.9, 1.0, 0.76);
  const auto desk_chair = b.chair(1.1, 1.35, 2);
  const auto book = b.object("book", {box(0.5, 0.5, 0.76, 0.75, 0.68, 0.8)});
  const auto keyboard = b.object("keyboard", {box(1.0, 0.45, 0.76, 1.45, 0.6, 0.79)});
  const auto backpack = b.object("backpack", {box(2.1, 0.4, 0.0, 2.45, 0.62, 0.45)});
  const auto couch = b.object(
      "couch", {box(0.4, 4.95, 0.0, 2.4, 5.85, 0.42), box(0.4, 5.65, 0.42, 2.4, 5.85, 0.85),
                box(0.4, 4.95, 0.42, 0.6, 5.65, 0.62), box(2.2, 4.95, 0.42, 2.4, 5.65, 0.62)});
  const auto plant = b.object(
      "potted plant", {box(2.65, 5.35, 0.0, 2.95, 5.65, 0.35), box(2.5, 5.2, 0.35, 3.1, 5.8, 1.2)});
  const auto cabinet = b.object("cabinet-merged", {box(5.4, 5.45, 0.0, 7.4, 5.95, 0.8)});
  const auto tv = b.object("tv", {box(5.9, 5.7, 0.8, 6.9, 5.8, 1.42)});

  for (const auto c : {c1, c2, c3, c4}) b.relation(c, "beside", table);
  b.relation(laptop, "on", table);
  b.relation(cup, "on", table);
  b.relation(bottle, "on", table);
  b.relation(bottle, "beside", cup);
  b.relation(table, "on", floor);
  b.relation(desk_chair, "in front of", desk);
  b.relation(book, "on", desk);
  b.relation(keyboard, "on", desk);
  b.relation(backpack, "beside", desk);
  b.relation(couch, "on", floor);
  b.relation(plant, "beside", couch);
  b.relation(tv, "on", cabinet);
  b.relation(backpack, "on", floor);

  CalibrationScene& scene = b.scene();
  PinholeIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 0.5 * width;  // 90 deg horizontal field of view, like a D455
  k.cx = 0.5 * width - 0.5;
  k.cy = 0.5 * height - 0.5;
  k.max_depth_m = 8.0;  // the simulated RGB-D camera's range (io::SensorRig of `graph2nav sim`)
  scene.camera = PinholeCamera(k);

  // Views like the simulated tours' (sim::SimulateOptions: camera 1.0 m above the floor, pitched
  // 10 deg down, depth up to 8 m): from free floor, facing a furniture object 1-8 m away. (Until
  // session 4 the views were 1.2 m high, 15 deg down, 2-6 m away: nearer and larger than what the
  // tours see, so the profile detected more there than along the tours.)
  std::vector<Vec3> targets;
  for (const io::GtObject& o : scene.gt.objects) {
    if (labels.isThing(o.class_id) && o.is_large) targets.push_back(o.centroid);
  }
  if (targets.empty()) {
    for (const io::GtObject& o : scene.gt.objects) {
      if (labels.isThing(o.class_id)) targets.push_back(o.centroid);
    }
  }
  placeViews(scene, targets, seed, num_views, Vec3(0.6, 0.6, 1.0), Vec3(X - 0.6, Y - 0.6, 1.0), 1.0,
             8.0, w, "makeCalibrationRoom");
  return std::move(scene);
}

CalibrationScene makeCalibrationLot(const LabelSpace& labels, std::uint64_t seed,
                                    std::size_t num_views, LotViews views) {
  SceneBuilder b(labels);
  b.object("pavement-merged", {box(-10, -10, -0.1, 85, 50, 0)});
  // A car: body and cabin; a truck: cab and cargo box. x along the row, the nose towards +y.
  auto car = [&](double x0, double y0, double width) {
    return b.object("car", {box(x0, y0, 0.25, x0 + width, y0 + 4.4, 1.0),
                            box(x0 + 0.1, y0 + 1.0, 1.0, x0 + width - 0.1, y0 + 3.4, 1.48)});
  };
  auto truck = [&](double x0, double y0, double width) {
    return b.object("truck", {box(x0, y0 + 4.6, 0.35, x0 + width, y0 + 6.6, 2.6),
                              box(x0, y0, 0.4, x0 + width, y0 + 4.5, 3.0)});
  };
  // Three rows an aisle (7 m) apart. Per bay: 'c' car, 't' truck, '.' empty. A bay is the
  // vehicle's width plus a margin cycling through 0.55-0.85 m, so neighbours stand 0.55-0.85 m
  // apart, like the parking world's 0.5-0.9 m.
  const std::vector<std::string> rows = {"cc.ccct.cc.cccc.cc", "c.ccc.cc.tcc.ccc.c",
                                         "ccc.cc.ccc.cc.ccc."};
  const double margin[] = {0.6, 0.7, 0.8, 0.55, 0.75, 0.85};
  const double car_w[] = {1.85, 1.8, 1.75, 1.85, 1.9, 1.78};
  std::size_t k = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const double y0 = 11.6 * static_cast<double>(r);
    double x = 0.0;
    std::uint64_t previous = 0;
    for (const char bay : rows[r]) {
      const double cw = bay == 't' ? 2.3 : car_w[k % 6];
      const double m = margin[k % 6];
      ++k;
      std::uint64_t here = 0;
      if (bay == 'c') here = car(x + 0.5 * m, y0, cw);
      if (bay == 't') here = truck(x + 0.5 * m, y0, cw);
      if (here != 0 && previous != 0) b.relation(here, "beside", previous);
      previous = here;
      x += cw + m;
    }
  }
  // Trees along the far edge; benches in the shade of three of them, 0.6-0.8 m from the trunk.
  const double tree_x[] = {4.0, 16.0, 29.0, 41.0, 53.0};
  for (int t = 0; t < 5; ++t) {
    const double tx = tree_x[t], ty = 40.0;
    const auto tree =
        b.object("tree-merged", {box(tx - 0.18, ty - 0.18, 0, tx + 0.18, ty + 0.18, 2.4),
                                 box(tx - 1.7, ty - 1.7, 2.4, tx + 1.7, ty + 1.7, 5.8)});
    if (t % 2 == 0) {
      const double bx = tx + 0.6 + 0.1 * t;
      const auto bench = b.object("bench", {box(bx, ty - 0.8, 0.4, bx + 0.5, ty + 0.8, 0.46),
                                            box(bx + 0.42, ty - 0.8, 0.46, bx + 0.5, ty + 0.8, 0.9),
                                            box(bx, ty - 0.8, 0.0, bx + 0.5, ty - 0.72, 0.4),
                                            box(bx, ty + 0.72, 0.0, bx + 0.5, ty + 0.8, 0.4)});
      b.relation(bench, "beside", tree);
    }
  }

  CalibrationScene& scene = b.scene();
  scene.camera = PinholeCamera(RgbdSensorSpec{}.intrinsics);
  // The tours drive along the lot's aisles looking ahead: an eye on an aisle (within 1 m of its
  // centre line), heading along it either way, +-0.35 rad of yaw (turns, lane changes).
  struct Aisle {
    Vec3 from, to;
  };
  const double x_end = 49.0;
  const std::vector<Aisle> aisles = {
      {Vec3(-4, -3.5, 1), Vec3(x_end, -3.5, 1)}, {Vec3(-4, 8.0, 1), Vec3(x_end, 8.0, 1)},
      {Vec3(-4, 19.6, 1), Vec3(x_end, 19.6, 1)}, {Vec3(-4, 33.5, 1), Vec3(x_end, 33.5, 1)},
      {Vec3(-4, -3.5, 1), Vec3(-4, 33.5, 1)},    {Vec3(x_end, -3.5, 1), Vec3(x_end, 33.5, 1)}};
  // kAcrossRows: the four aisles that run along the rows (the first four), heading across them.
  const bool across = views == LotViews::kAcrossRows;
  const std::size_t num_aisles = across ? 4 : aisles.size();
  const double pitch = 10.0 * 3.141592653589793 / 180.0;
  for (std::uint64_t attempt = 0; scene.views.size() < num_views && attempt < 100000; ++attempt) {
    detail::PsgRng rng(seed, attempt, detail::RngPurpose::kDetect, 0x107);
    const Aisle& a = aisles[rng.index(num_aisles)];
    const Vec3 along = (a.to - a.from).normalized();
    const Vec3 side(-along.y(), along.x(), 0.0);
    const Vec3 eye =
        a.from + rng.uniform(0.0, 1.0) * (a.to - a.from) + rng.uniform(-1.0, 1.0) * side;
    bool inside = false;
    for (const CalibrationPart& p : scene.parts) {
      const Vec3 lo = p.box.min - Vec3::Constant(0.35), hi = p.box.max + Vec3::Constant(0.35);
      if (p.box.size().minCoeff() > 0.1 && (eye.array() >= lo.array()).all() &&
          (eye.array() <= hi.array()).all()) {
        inside = true;
      }
    }
    if (inside) continue;
    double heading =
        std::atan2(along.y(), along.x()) + (rng.uniform(0.0, 1.0) < 0.5 ? 0.0 : 3.141592653589793);
    if (across) {
      // Along the cars' length (they point along y), into the lot from its outer aisles.
      const double half_pi = 0.5 * 3.141592653589793;
      heading = eye.y() < 0.0 ? half_pi : (eye.y() > 30.0 ? -half_pi : heading + half_pi);
    }
    const double yaw = heading + rng.uniform(-0.35, 0.35);
    const Vec3 forward(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch),
                       -std::sin(pitch));
    const Vec3 right = forward.cross(Vec3::UnitZ()).normalized();
    Isometry3 T = Isometry3::Identity();
    T.linear().col(0) = right;
    T.linear().col(1) = forward.cross(right);
    T.linear().col(2) = forward;
    T.translation() = eye;
    scene.views.push_back(T);
  }
  if (scene.views.size() < num_views) {
    throw std::runtime_error("makeCalibrationLot: could not place " + std::to_string(num_views) +
                             " views");
  }
  return std::move(scene);
}

TrueFrame renderCalibrationView(const CalibrationScene& scene, std::size_t view, KeyframeId frame) {
  if (view >= scene.views.size()) {
    throw std::out_of_range("renderCalibrationView: view " + std::to_string(view) +
                            " out of range (have " + std::to_string(scene.views.size()) + ")");
  }
  TrueFrame f;
  f.frame = frame;
  f.camera = scene.camera;
  f.T_world_camera = scene.views[view];
  const int W = f.camera.width(), H = f.camera.height();
  const PinholeIntrinsics& k = f.camera.intrinsics();
  f.instance_ids = SegmentIdImage(W, H, 0);
  f.depth_m = DepthImage(W, H, 0.0f);
  std::vector<double> best(static_cast<std::size_t>(W) * static_cast<std::size_t>(H),
                           std::numeric_limits<double>::max());
  const Mat3 R = f.T_world_camera.linear();
  const Vec3 eye = f.T_world_camera.translation();
  const Isometry3 T_camera_world = f.T_world_camera.inverse();
  for (const CalibrationPart& part : scene.parts) {
    // Screen rectangle of the box (the whole image when it reaches behind the camera).
    int u0 = 0, v0 = 0, u1 = W - 1, v1 = H - 1;
    bool behind = false;
    double bu0 = 1e18, bv0 = 1e18, bu1 = -1e18, bv1 = -1e18;
    for (int c = 0; c < 8; ++c) {
      const Vec3 corner((c & 1) ? part.box.max.x() : part.box.min.x(),
                        (c & 2) ? part.box.max.y() : part.box.min.y(),
                        (c & 4) ? part.box.max.z() : part.box.min.z());
      const Vec3 p = T_camera_world * corner;
      if (p.z() <= 1e-3) {
        behind = true;
        break;
      }
      const double u = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
      bu0 = std::min(bu0, u);
      bu1 = std::max(bu1, u);
      bv0 = std::min(bv0, v);
      bv1 = std::max(bv1, v);
    }
    if (!behind) {
      u0 = std::max(0, static_cast<int>(std::floor(bu0)));
      v0 = std::max(0, static_cast<int>(std::floor(bv0)));
      u1 = std::min(W - 1, static_cast<int>(std::ceil(bu1)));
      v1 = std::min(H - 1, static_cast<int>(std::ceil(bv1)));
    }
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const Vec3 d_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        const Vec3 d_W = R * d_C;
        const Vec3 inv(1.0 / d_W.x(), 1.0 / d_W.y(), 1.0 / d_W.z());
        double t = 0.0;
        if (!rayBox(eye, inv, part.box, t)) continue;
        const std::size_t p =
            static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
        if (t < best[p]) {
          best[p] = t;  // t along d_C (z = 1) is the depth along the optical axis
          f.instance_ids(u, v) = static_cast<std::uint32_t>(part.instance);
          f.depth_m(u, v) = static_cast<float>(t);
        }
      }
    }
  }
  return f;
}

}  // namespace g2n::sim
