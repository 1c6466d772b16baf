#include "object_templates.hpp"

#include <cmath>
#include <map>

namespace g2n::sim::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;

class ShapeBuilder {
 public:
  explicit ShapeBuilder(const Isometry3& T_world_object) : T_(T_world_object) {}

  // Box with centre c and full size s in the local frame, optionally rotated locally.
  void box(const Vec3& c, const Vec3& s, const Mat3& R = Mat3::Identity()) {
    add(PrimitiveKind::kBox, c, 0.5 * s, R);
  }
  // Vertical cylinder standing at local point (x, y, z0) with radius r and height h.
  void cylinder(const Vec3& base, double r, double h) {
    add(PrimitiveKind::kCylinder, base + Vec3(0, 0, 0.5 * h), Vec3(r, r, 0.5 * h),
        Mat3::Identity());
  }
  // Cylinder whose axis is local `axis` (unit), centred at c.
  void cylinderAxis(const Vec3& c, double r, double h, const Vec3& axis) {
    const Mat3 R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis).toRotationMatrix();
    add(PrimitiveKind::kCylinder, c, Vec3(r, r, 0.5 * h), R);
  }
  void ellipsoid(const Vec3& c, const Vec3& semi) {
    add(PrimitiveKind::kEllipsoid, c, semi, Mat3::Identity());
  }
  // Horizontal support rectangle at local height z over local [x0,x1] x [y0,y1].
  void support(double z, double x0, double x1, double y0, double y1, bool inside = false) {
    SupportSurface s;
    Vec2 lo = Vec2::Constant(1e18), hi = Vec2::Constant(-1e18);
    for (double x : {x0, x1}) {
      for (double y : {y0, y1}) {
        const Vec3 p = T_ * Vec3(x, y, z);
        lo = lo.cwiseMin(p.head<2>());
        hi = hi.cwiseMax(p.head<2>());
      }
    }
    s.z = (T_ * Vec3(0, 0, z)).z();
    s.min = lo;
    s.max = hi;
    s.inside = inside;
    out.supports.push_back(s);
  }

  BuiltShape out;

 private:
  void add(PrimitiveKind kind, const Vec3& c, const Vec3& half, const Mat3& R) {
    Primitive p;
    p.kind = kind;
    Isometry3 T_obj_prim = Isometry3::Identity();
    T_obj_prim.linear() = R;
    T_obj_prim.translation() = c;
    p.T_world_primitive = T_ * T_obj_prim;
    p.half_extents = half;
    out.primitives.push_back(p);
  }
  Isometry3 T_;
};

using V = Vec3;

const std::map<std::string, TemplateInfo>& templates() {
  static const std::map<std::string, TemplateInfo> t = {
      // furniture
      {"dining table", {V(0.75, 1.2, 0.72), V(0.95, 1.8, 0.76)}},
      {"table-merged", {V(1.5, 2.7, 0.76), V(1.53, 2.74, 0.76)}},  // table-tennis size
      {"chair", {V(0.46, 0.44, 0.85), V(0.54, 0.5, 0.95)}},
      {"couch", {V(0.85, 1.8, 0.8), V(0.95, 2.3, 0.9)}},
      {"bed", {V(1.95, 1.4, 0.55), V(2.1, 1.8, 0.6)}},
      {"shelf", {V(0.32, 0.8, 1.7), V(0.4, 1.2, 1.95)}},
      {"cabinet-merged", {V(0.45, 0.8, 0.75), V(0.6, 1.4, 0.9)}},
      {"counter", {V(0.6, 1.8, 0.88), V(0.65, 3.0, 0.92)}},
      {"refrigerator", {V(0.65, 0.6, 1.7), V(0.75, 0.8, 1.9)}},
      {"oven", {V(0.6, 0.6, 0.88), V(0.62, 0.62, 0.9)}},
      {"microwave", {V(0.35, 0.45, 0.26), V(0.4, 0.55, 0.32)}},
      {"sink", {V(0.45, 0.5, 0.82), V(0.55, 0.65, 0.88)}},
      {"toilet", {V(0.65, 0.38, 0.75), V(0.72, 0.42, 0.8)}},
      {"tv", {V(0.08, 0.9, 0.55), V(0.1, 1.3, 0.8), 1.1}},
      {"potted plant", {V(0.45, 0.45, 0.7), V(0.7, 0.7, 1.3)}},
      {"bench", {V(0.5, 1.4, 0.8), V(0.6, 1.9, 0.85)}},
      // small things
      {"laptop", {V(0.22, 0.3, 0.2), V(0.25, 0.36, 0.23)}},
      {"keyboard", {V(0.13, 0.42, 0.025), V(0.16, 0.46, 0.035)}},
      {"mouse", {V(0.1, 0.055, 0.035), V(0.12, 0.065, 0.04)}},
      {"book", {V(0.17, 0.12, 0.025), V(0.24, 0.17, 0.05)}},
      {"bottle", {V(0.065, 0.065, 0.22), V(0.08, 0.08, 0.32)}},
      {"cup", {V(0.07, 0.07, 0.09), V(0.09, 0.09, 0.12)}},
      {"wine glass", {V(0.07, 0.07, 0.18), V(0.08, 0.08, 0.22)}},
      {"bowl", {V(0.14, 0.14, 0.05), V(0.2, 0.2, 0.08)}},
      {"vase", {V(0.1, 0.1, 0.2), V(0.15, 0.15, 0.35)}},
      {"backpack", {V(0.18, 0.3, 0.42), V(0.24, 0.34, 0.5)}},
      {"handbag", {V(0.12, 0.3, 0.22), V(0.15, 0.36, 0.28)}},
      {"remote", {V(0.15, 0.045, 0.02), V(0.19, 0.05, 0.025)}},
      {"cell phone", {V(0.14, 0.07, 0.01), V(0.16, 0.078, 0.012)}},
      {"teddy bear", {V(0.2, 0.25, 0.3), V(0.25, 0.3, 0.4)}},
      {"clock", {V(0.05, 0.3, 0.3), V(0.06, 0.36, 0.36), 1.9}},
      {"toaster", {V(0.17, 0.28, 0.19), V(0.2, 0.32, 0.22)}},
      {"scissors", {V(0.08, 0.2, 0.012), V(0.09, 0.22, 0.015)}},
      {"toothbrush", {V(0.02, 0.18, 0.02), V(0.025, 0.2, 0.025)}},
      {"hair drier", {V(0.1, 0.25, 0.2), V(0.12, 0.28, 0.24)}},
      {"sports ball", {V(0.2, 0.2, 0.2), V(0.24, 0.24, 0.24)}},
      {"umbrella", {V(1.8, 1.8, 2.2), V(2.2, 2.2, 2.4)}},
      // stuff with geometry
      {"pillow", {V(0.35, 0.5, 0.1), V(0.45, 0.65, 0.15)}},
      {"blanket", {V(1.2, 1.3, 0.03), V(1.4, 1.5, 0.05)}},
      {"towel", {V(0.03, 0.4, 0.6), V(0.04, 0.5, 0.8), 0.9}},
      {"mirror-stuff", {V(0.02, 0.5, 0.7), V(0.03, 0.7, 0.9), 1.1}},
      {"curtain", {V(0.05, 1.2, 2.0), V(0.08, 1.6, 2.2), 0.3}},
      {"light", {V(0.35, 0.35, 0.6), V(0.5, 0.5, 0.7)}},
      {"net", {V(0.02, 1.83, 0.15), V(0.02, 1.83, 0.15)}},
      {"rug-merged", {V(1.5, 2.0, 0.015), V(2.0, 3.0, 0.02)}},
      {"tree-merged", {V(3.0, 3.0, 5.0), V(5.0, 5.0, 8.0)}},
      {"fence-merged", {V(0.06, 10.0, 1.2), V(0.06, 10.0, 1.5)}},
      {"building-other-merged", {V(10.0, 15.0, 6.0), V(18.0, 30.0, 15.0)}},
      {"house", {V(8.0, 10.0, 5.0), V(10.0, 14.0, 7.0)}},
      // outdoor things
      {"car", {V(4.2, 1.75, 1.45), V(4.8, 1.9, 1.6)}},
      {"truck", {V(6.0, 2.2, 2.6), V(7.5, 2.5, 3.2)}},
      {"bus", {V(11.0, 2.5, 3.0), V(12.0, 2.55, 3.2)}},
      {"bicycle", {V(1.7, 0.08, 1.0), V(1.8, 0.1, 1.1)}},
      {"motorcycle", {V(2.0, 0.7, 1.1), V(2.2, 0.8, 1.2)}},
      {"fire hydrant", {V(0.3, 0.3, 0.7), V(0.35, 0.35, 0.8)}},
      {"stop sign", {V(0.1, 0.75, 2.2), V(0.1, 0.75, 2.5)}},
      {"traffic light", {V(0.35, 0.35, 3.0), V(0.4, 0.4, 3.5)}},
      {"parking meter", {V(0.2, 0.25, 1.3), V(0.25, 0.3, 1.4)}},
  };
  return t;
}

void buildTable(ShapeBuilder& b, const Vec3& s) {
  const double top = 0.04;
  b.box(V(0, 0, s.z() - 0.5 * top), V(s.x(), s.y(), top));
  const double lx = 0.5 * s.x() - 0.06, ly = 0.5 * s.y() - 0.06;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) b.cylinder(V(sx * lx, sy * ly, 0), 0.03, s.z() - top);
  }
  b.support(s.z(), -0.5 * s.x() + 0.05, 0.5 * s.x() - 0.05, -0.5 * s.y() + 0.05,
            0.5 * s.y() - 0.05);
}

void buildChair(ShapeBuilder& b, const Vec3& s) {
  const double seat_h = 0.46, seat_t = 0.05;
  b.box(V(0, 0, seat_h - 0.5 * seat_t), V(s.x(), s.y(), seat_t));
  b.box(V(-0.5 * s.x() + 0.025, 0, 0.5 * (seat_h + s.z())), V(0.05, s.y(), s.z() - seat_h));
  const double lx = 0.5 * s.x() - 0.04, ly = 0.5 * s.y() - 0.04;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) b.cylinder(V(sx * lx, sy * ly, 0), 0.02, seat_h - seat_t);
  }
  b.support(seat_h, -0.5 * s.x() + 0.08, 0.5 * s.x() - 0.03, -0.5 * s.y() + 0.03,
            0.5 * s.y() - 0.03);
}

void buildCouch(ShapeBuilder& b, const Vec3& s) {
  const double seat_h = 0.44, back_d = 0.2, arm_w = 0.16;
  b.box(V(0.5 * back_d, 0, 0.5 * seat_h), V(s.x() - back_d, s.y() - 2 * arm_w, seat_h));
  b.box(V(-0.5 * s.x() + 0.5 * back_d, 0, 0.5 * s.z()), V(back_d, s.y(), s.z()));
  for (double sy : {-1.0, 1.0}) {
    b.box(V(0.5 * back_d, sy * (0.5 * s.y() - 0.5 * arm_w), 0.3), V(s.x() - back_d, arm_w, 0.6));
  }
  b.support(seat_h, -0.5 * s.x() + back_d + 0.05, 0.5 * s.x() - 0.05, -0.5 * s.y() + arm_w + 0.05,
            0.5 * s.y() - arm_w - 0.05);
}

void buildBed(ShapeBuilder& b, const Vec3& s) {
  const double frame_h = 0.3, head_d = 0.08;
  b.box(V(0.5 * head_d, 0, 0.5 * frame_h), V(s.x() - head_d, s.y(), frame_h));
  b.box(V(0.5 * head_d, 0, frame_h + 0.5 * (s.z() - frame_h)),
        V(s.x() - head_d - 0.04, s.y() - 0.04, s.z() - frame_h));
  b.box(V(-0.5 * s.x() + 0.5 * head_d, 0, 0.5), V(head_d, s.y(), 1.0));
  b.support(s.z(), -0.5 * s.x() + head_d + 0.05, 0.5 * s.x() - 0.05, -0.5 * s.y() + 0.05,
            0.5 * s.y() - 0.05);
}

void buildShelf(ShapeBuilder& b, const Vec3& s) {
  const double t = 0.025;
  for (double sy : {-1.0, 1.0})
    b.box(V(0, sy * (0.5 * s.y() - 0.5 * t), 0.5 * s.z()), V(s.x(), t, s.z()));
  b.box(V(-0.5 * s.x() + 0.5 * t, 0, 0.5 * s.z()), V(t, s.y(), s.z()));
  const int boards = 5;
  for (int i = 0; i < boards; ++i) {
    const double z = 0.05 + (s.z() - 0.05 - t) * i / (boards - 1);
    b.box(V(0, 0, z + 0.5 * t), V(s.x(), s.y() - 2 * t, t));
    const bool top = i == boards - 1;
    b.support(z + t, -0.5 * s.x() + t + 0.02, 0.5 * s.x() - 0.02, -0.5 * s.y() + t + 0.02,
              0.5 * s.y() - t - 0.02, !top);
  }
}

void buildBlock(ShapeBuilder& b, const Vec3& s) {  // cabinet, counter, appliances
  b.box(V(0, 0, 0.5 * s.z()), s);
  b.support(s.z(), -0.5 * s.x() + 0.03, 0.5 * s.x() - 0.03, -0.5 * s.y() + 0.03,
            0.5 * s.y() - 0.03);
}

void buildSink(ShapeBuilder& b, const Vec3& s) {
  b.cylinder(V(-0.1 * s.x(), 0, 0), 0.1, s.z() - 0.18);
  b.box(V(0, 0, s.z() - 0.09), V(s.x(), s.y(), 0.18));
}

void buildToilet(ShapeBuilder& b, const Vec3& s) {
  b.cylinder(V(0.08, 0, 0), 0.5 * s.y(), 0.42);
  b.box(V(-0.5 * s.x() + 0.1, 0, 0.42 + 0.5 * (s.z() - 0.42)), V(0.2, s.y(), s.z() - 0.42));
  b.box(V(-0.5 * s.x() + 0.1, 0, 0.21), V(0.2, 0.6 * s.y(), 0.42));
  b.support(s.z(), -0.5 * s.x() + 0.02, -0.5 * s.x() + 0.18, -0.5 * s.y() + 0.02,
            0.5 * s.y() - 0.02);
}

void buildTv(ShapeBuilder& b, const Vec3& s, bool on_stand) {
  if (on_stand) {
    b.box(V(0, 0, 0.01), V(0.22, 0.35, 0.02));
    b.box(V(0, 0, 0.06), V(0.04, 0.06, 0.1));
    b.box(V(0, 0, 0.11 + 0.5 * s.z()), V(s.x(), s.y(), s.z()));
  } else {
    b.box(V(0, 0, 0.5 * s.z()), s);
  }
}

void buildLaptop(ShapeBuilder& b, const Vec3& s) {
  const double base_t = 0.02;
  b.box(V(0, 0, 0.5 * base_t), V(s.x(), s.y(), base_t));
  const double screen_h = s.z() - base_t;
  const double tilt = 15.0 * kPi / 180.0;  // leaning back past vertical
  const Mat3 R = Eigen::AngleAxisd(-tilt, Vec3::UnitY()).toRotationMatrix();
  const Vec3 hinge(-0.5 * s.x(), 0, base_t);
  b.box(hinge + R * V(0.005, 0, 0.5 * screen_h), V(0.01, s.y(), screen_h), R);
}

void buildBottle(ShapeBuilder& b, const Vec3& s) {
  const double r = 0.5 * std::min(s.x(), s.y());
  const double body = 0.72 * s.z();
  b.cylinder(V(0, 0, 0), r, body);
  b.cylinder(V(0, 0, body), 0.35 * r, s.z() - body);
}

void buildPlant(ShapeBuilder& b, const Vec3& s) {
  const double pot_h = 0.35 * s.z(), pot_r = 0.28 * std::min(s.x(), s.y());
  b.cylinder(V(0, 0, 0), pot_r, pot_h);
  const double fol_h = s.z() - pot_h;
  b.ellipsoid(V(0, 0, pot_h + 0.5 * fol_h), V(0.5 * s.x(), 0.5 * s.y(), 0.5 * fol_h));
}

void buildBench(ShapeBuilder& b, const Vec3& s) {
  const double seat_h = 0.45;
  b.box(V(0.05, 0, seat_h - 0.03), V(s.x() - 0.1, s.y(), 0.06));
  b.box(V(-0.5 * s.x() + 0.03, 0, 0.5 * (seat_h + s.z())), V(0.05, s.y(), s.z() - seat_h));
  for (double sy : {-1.0, 1.0}) {
    b.box(V(0, sy * (0.5 * s.y() - 0.08), 0.5 * (seat_h - 0.06)),
          V(s.x() - 0.1, 0.06, seat_h - 0.06));
  }
  b.support(seat_h, -0.5 * s.x() + 0.1, 0.5 * s.x() - 0.05, -0.5 * s.y() + 0.05,
            0.5 * s.y() - 0.05);
}

void buildTree(ShapeBuilder& b, const Vec3& s) {
  const double w = std::min(s.x(), s.y());
  if (s.z() < 2.0) {  // a bush
    b.ellipsoid(V(0, 0, 0.5 * s.z()), V(0.5 * s.x(), 0.5 * s.y(), 0.5 * s.z()));
    return;
  }
  const double trunk_h = 0.45 * s.z();
  b.cylinder(V(0, 0, 0), std::max(0.08, 0.05 * w), trunk_h + 0.3);
  const double crown = s.z() - trunk_h;
  b.ellipsoid(V(0, 0, trunk_h + 0.5 * crown), V(0.5 * s.x(), 0.5 * s.y(), 0.5 * crown));
}

void buildCar(ShapeBuilder& b, const Vec3& s, bool truck) {
  const double wheel_r = truck ? 0.5 : 0.32;
  const double body_z0 = wheel_r * 0.8;
  const double body_h = truck ? 0.6 * s.z() : 0.45 * s.z();
  b.box(V(0, 0, body_z0 + 0.5 * body_h), V(s.x(), s.y(), body_h));
  const double cab_len = truck ? 0.3 * s.x() : 0.5 * s.x();
  const double cab_x = truck ? 0.5 * s.x() - 0.5 * cab_len : -0.05 * s.x();
  const double cab_h = s.z() - body_z0 - body_h;
  if (truck) {
    b.box(V(-0.5 * s.x() + 0.5 * (s.x() - cab_len - 0.1), 0, body_z0 + body_h + 0.5 * cab_h),
          V(s.x() - cab_len - 0.1, s.y(), cab_h));  // cargo box
    b.box(V(cab_x, 0, body_z0 + body_h + 0.25 * cab_h), V(cab_len, s.y() - 0.1, 0.5 * cab_h));
  } else {
    b.box(V(cab_x, 0, body_z0 + body_h + 0.5 * cab_h), V(cab_len, s.y() - 0.12, cab_h));
  }
  const double wx = 0.5 * s.x() - 1.4 * wheel_r;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      b.cylinderAxis(V(sx * wx, sy * (0.5 * s.y() - 0.12), wheel_r), wheel_r, 0.22, Vec3::UnitY());
    }
  }
}

void buildBicycle(ShapeBuilder& b, const Vec3& s) {
  const double r = 0.34;
  for (double sx : {-1.0, 1.0}) {
    b.cylinderAxis(V(sx * (0.5 * s.x() - r), 0, r), r, 0.04, Vec3::UnitY());
  }
  b.box(V(0, 0, 0.6), V(s.x() - 2 * r, 0.04, 0.05));
  b.box(V(-0.15, 0, 0.8), V(0.25, 0.1, 0.05));
  b.box(V(0.5 * s.x() - r, 0, 0.5 * (2 * r + s.z())), V(0.04, 0.5, s.z() - 2 * r));
}

void buildLight(ShapeBuilder& b, const Vec3& s) {
  // Lamp shade with its cord going up to the ceiling (height s.z() above the shade bottom).
  b.cylinder(V(0, 0, 0), 0.5 * s.x(), 0.18);
  b.cylinder(V(0, 0, 0.18), 0.008, s.z() - 0.18);
}

void buildPole(ShapeBuilder& b, const Vec3& s, double head_h, double head_r, bool disk) {
  b.cylinder(V(0, 0, 0), 0.04, s.z() - head_h);
  if (disk) {
    b.cylinderAxis(V(0, 0, s.z() - 0.5 * head_h), 0.5 * s.y(), 0.03, Vec3::UnitX());
  } else {
    b.box(V(0, 0, s.z() - 0.5 * head_h), V(2 * head_r, 2 * head_r, head_h));
  }
}

}  // namespace

std::optional<TemplateInfo> templateInfo(const std::string& class_name) {
  const auto& t = templates();
  const auto it = t.find(class_name);
  if (it == t.end()) return std::nullopt;
  return it->second;
}

BuiltShape buildShape(const std::string& c, const Vec3& s, const Isometry3& T_world_object) {
  ShapeBuilder b(T_world_object);
  if (c == "dining table" || c == "table-merged") {
    buildTable(b, s);
  } else if (c == "chair") {
    buildChair(b, s);
  } else if (c == "couch") {
    buildCouch(b, s);
  } else if (c == "bed") {
    buildBed(b, s);
  } else if (c == "shelf") {
    buildShelf(b, s);
  } else if (c == "sink") {
    buildSink(b, s);
  } else if (c == "toilet") {
    buildToilet(b, s);
  } else if (c == "tv") {
    buildTv(b, s, true);
  } else if (c == "laptop") {
    buildLaptop(b, s);
  } else if (c == "bottle" || c == "wine glass" || c == "vase") {
    buildBottle(b, s);
  } else if (c == "cup" || c == "bowl") {
    b.cylinder(V(0, 0, 0), 0.5 * std::min(s.x(), s.y()), s.z());
  } else if (c == "mouse" || c == "teddy bear" || c == "sports ball" || c == "pillow") {
    b.ellipsoid(V(0, 0, 0.5 * s.z()), 0.5 * s);
  } else if (c == "clock") {
    b.cylinderAxis(V(0, 0, 0.5 * s.z()), 0.5 * s.z(), s.x(), Vec3::UnitX());
  } else if (c == "potted plant") {
    buildPlant(b, s);
  } else if (c == "bench") {
    buildBench(b, s);
  } else if (c == "tree-merged") {
    buildTree(b, s);
  } else if (c == "car") {
    buildCar(b, s, false);
  } else if (c == "truck" || c == "bus") {
    buildCar(b, s, true);
  } else if (c == "bicycle" || c == "motorcycle") {
    buildBicycle(b, s);
  } else if (c == "light") {
    buildLight(b, s);
  } else if (c == "fire hydrant") {
    b.cylinder(V(0, 0, 0), 0.5 * s.x() * 0.6, s.z() - 0.1);
    b.ellipsoid(V(0, 0, s.z() - 0.12), V(0.5 * s.x() * 0.6, 0.5 * s.y() * 0.6, 0.12));
  } else if (c == "stop sign") {
    buildPole(b, s, 0.75, 0.0, true);
  } else if (c == "traffic light") {
    buildPole(b, s, 0.9, 0.5 * s.x(), false);
  } else if (c == "parking meter") {
    buildPole(b, s, 0.4, 0.5 * std::min(s.x(), s.y()), false);
  } else if (c == "umbrella") {
    b.cylinder(V(0, 0, 0), 0.025, s.z());
    b.ellipsoid(V(0, 0, s.z() - 0.2), V(0.5 * s.x(), 0.5 * s.y(), 0.25));
  } else {
    buildBlock(b, s);  // cabinets, counters, appliances, books, keyboards, buildings, ...
  }
  return std::move(b.out);
}

}  // namespace g2n::sim::detail
