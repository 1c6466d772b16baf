#include "g2n/sim/world_builder.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "object_templates.hpp"
#include "random.hpp"

namespace g2n::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kWallThickness = 0.1;
constexpr double kDoorHeight = 2.1;
constexpr double kRobotHeight = 1.5;

struct Rect {
  Vec2 min = Vec2::Zero();
  Vec2 max = Vec2::Zero();
  bool overlaps(const Rect& o, double eps = 1e-6) const {
    return min.x() < o.max.x() - eps && o.min.x() < max.x() - eps && min.y() < o.max.y() - eps &&
           o.min.y() < max.y() - eps;
  }
  bool inside(const Rect& outer) const {
    return min.x() >= outer.min.x() - 1e-9 && min.y() >= outer.min.y() - 1e-9 &&
           max.x() <= outer.max.x() + 1e-9 && max.y() <= outer.max.y() + 1e-9;
  }
  Rect expanded(double d) const { return {min - Vec2::Constant(d), max + Vec2::Constant(d)}; }
};

Rect rectOf(const Aabb& b) { return {b.min.head<2>(), b.max.head<2>()}; }

// Axis-aligned xy bounds of the local rectangle [x0,x1]x[y0,y1] under (position, yaw).
Rect placedRect(const Vec2& pos, double yaw, double x0, double x1, double y0, double y1) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Rect r{Vec2::Constant(1e18), Vec2::Constant(-1e18)};
  for (double x : {x0, x1}) {
    for (double y : {y0, y1}) {
      const Vec2 p = pos + Vec2(c * x - s * y, s * x + c * y);
      r.min = r.min.cwiseMin(p);
      r.max = r.max.cwiseMax(p);
    }
  }
  return r;
}

Isometry3 objectPose(const Vec2& pos, double z, double yaw) {
  return makePoseXYYaw(pos.x(), pos.y(), z, yaw);
}

bool isFloorRelation(const std::string& r) {
  return r == "beside" || r == "in front of" || r == "leaning on";
}

// One wall line segment of a room side (for wall placements and door openings).
struct Side {
  int axis = 0;    // 0: wall runs along x (line y = c), 1: along y (line x = c)
  double c = 0.0;  // line coordinate
  double a = 0.0;  // interval along the line
  double b = 0.0;
  double inward = 1.0;  // +1 when the room lies at larger coordinates across the line
};

std::array<Side, 4> sidesOf(const RegionSpec& r) {
  return {Side{0, r.min.y(), r.min.x(), r.max.x(), 1.0},
          Side{1, r.max.x(), r.min.y(), r.max.y(), -1.0},
          Side{0, r.max.y(), r.min.x(), r.max.x(), -1.0},
          Side{1, r.min.x(), r.min.y(), r.max.y(), 1.0}};
}

// Yaw whose +x points into the room from this side.
double inwardYaw(const Side& s) {
  if (s.axis == 0) return s.inward > 0 ? 0.5 * kPi : -0.5 * kPi;
  return s.inward > 0 ? 0.0 : kPi;
}

Vec2 sidePoint(const Side& s, double along, double across) {
  return s.axis == 0 ? Vec2(along, s.c + s.inward * across) : Vec2(s.c + s.inward * across, along);
}

std::vector<std::pair<double, double>> subtract(const std::vector<std::pair<double, double>>& in,
                                                double lo, double hi) {
  std::vector<std::pair<double, double>> out;
  for (const auto& [a, b] : in) {
    if (hi <= a || lo >= b) {
      out.emplace_back(a, b);
      continue;
    }
    if (lo > a) out.emplace_back(a, lo);
    if (hi < b) out.emplace_back(hi, b);
  }
  return out;
}

struct Opening {
  int axis;
  double c;
  double lo;
  double hi;
};

class Layout {
 public:
  Layout(World& world, const LabelSpace& labels, std::uint64_t seed)
      : world_(world), labels_(labels), rng_(seed) {}

  // Occupied footprints on the floor (with clearance where the builder reserved it).
  std::vector<Rect> floor_rects;
  std::vector<Rect> reserved;  // door / connection clear zones
  std::vector<Rect> region_rects;
  std::vector<std::uint64_t> ground_of_region;   // per region index
  std::vector<std::uint64_t> ceiling_of_region;  // 0 when none
  bool indoor = true;
  double wall_height = 2.6;

  World& world() { return world_; }
  detail::Rng& rng() { return rng_; }

  Vec3 sizeFor(const std::string& cls, const std::optional<Vec3>& given, const std::string& field) {
    if (given) return *given;
    const auto info = detail::templateInfo(cls);
    if (!info) {
      throw std::invalid_argument(field + ".size: class '" + cls +
                                  "' has no geometry template; give a size [x, y, z]");
    }
    Vec3 s;
    for (int i = 0; i < 3; ++i) s[i] = rng_.uniform(info->min_size[i], info->max_size[i]);
    return s;
  }

  std::uint64_t add(const std::string& cls, const Vec3& size, const Isometry3& T, bool ground,
                    bool overhead) {
    WorldObject o;
    o.gt.class_id = labels_.requireClass(cls);
    auto shape = detail::buildShape(cls, size, T);
    o.primitives = std::move(shape.primitives);
    o.supports = std::move(shape.supports);
    o.yaw = yawOf(T);
    o.is_ground = ground;
    o.is_overhead = overhead;
    return world_.addObject(std::move(o), labels_);
  }

  void relate(std::uint64_t s, const std::string& p, std::uint64_t o) {
    world_.addRelation(s, p, o, labels_);
  }

  bool floorFree(const Rect& r, const Rect* ignore = nullptr) const {
    for (const auto& f : floor_rects) {
      if (ignore && &f == ignore) continue;
      if (f.overlaps(r)) return false;
    }
    for (const auto& f : reserved) {
      if (f.overlaps(r)) return false;
    }
    return true;
  }

  // The wall object behind a point on a side (for "attached to"), 0 when none.
  std::uint64_t wallAt(const Side& s, double along, double z) const {
    const Vec2 p = sidePoint(s, along, -0.5 * kWallThickness + 0.01);
    for (const auto& o : world_.objects) {
      if (o.gt.class_name.rfind("wall", 0) != 0) continue;
      const Aabb& b = o.gt.aabb;
      if (p.x() >= b.min.x() && p.x() <= b.max.x() && p.y() >= b.min.y() && p.y() <= b.max.y() &&
          z >= b.min.z() && z <= b.max.z()) {
        return o.gt.instance;
      }
    }
    return 0;
  }

  // Places a child next to / on `parent`. Returns 0 when no spot was found.
  // `gap`: "beside" only, the [min, max] free gap to the parent (default 0.1-0.35 m).
  std::uint64_t placeChild(std::uint64_t parent_inst, const std::string& cls,
                           const std::string& relation, const Vec3& size, int slot, int slots,
                           std::uint64_t region_index, const std::vector<Rect>& siblings,
                           const std::optional<Vec2>& gap = std::nullopt);

 private:
  World& world_;
  const LabelSpace& labels_;
  detail::Rng rng_;
};

Rect coreRect(const WorldObject& o) { return rectOf(o.gt.aabb); }

std::uint64_t Layout::placeChild(std::uint64_t parent_inst, const std::string& cls,
                                 const std::string& relation, const Vec3& size, int slot, int slots,
                                 std::uint64_t region_index, const std::vector<Rect>& siblings,
                                 const std::optional<Vec2>& gap_range) {
  const WorldObject parent = *world_.find(parent_inst);  // copy: world_.objects may grow
  const double pyaw = parent.yaw;
  const Vec2 ppos = parent.primitives.empty() ? parent.gt.centroid.head<2>()
                                              : Vec2(parent.gt.aabb.center().head<2>());
  const Rect parent_rect = coreRect(parent);
  constexpr int kTries = 80;

  if (relation == "on" || relation == "in") {
    const bool inside = relation == "in";
    std::vector<const SupportSurface*> surfaces;
    for (const auto& s : parent.supports) {
      if (s.inside == inside) surfaces.push_back(&s);
    }
    if (surfaces.empty()) return 0;
    const bool keep_facing = cls == "tv" || cls == "laptop" || cls == "keyboard";
    for (int t = 0; t < kTries; ++t) {
      const SupportSurface& s = *surfaces[static_cast<std::size_t>(
          rng_.uniformInt(0, static_cast<int>(surfaces.size()) - 1))];
      // Headroom under the next board above (shelves).
      double ceiling_z = 1e9;
      for (const auto& other : parent.supports) {
        if (other.z > s.z + 1e-6) ceiling_z = std::min(ceiling_z, other.z - 0.03);
      }
      if (s.z + size.z() > ceiling_z) continue;
      const double yaw = pyaw + (keep_facing ? 0.0 : rng_.uniform(-0.4, 0.4));
      const Rect local = placedRect(Vec2::Zero(), yaw, -0.5 * size.x(), 0.5 * size.x(),
                                    -0.5 * size.y(), 0.5 * size.y());
      const Vec2 lo = s.min - local.min, hi = s.max - local.max;
      if (lo.x() > hi.x() || lo.y() > hi.y()) continue;
      const Vec2 pos(rng_.uniform(lo.x(), hi.x()), rng_.uniform(lo.y(), hi.y()));
      const Rect r{pos + local.min, pos + local.max};
      bool ok = true;
      for (const auto& o : world_.objects) {
        if (o.gt.instance == parent_inst || o.is_ground || o.is_overhead) continue;
        if (o.gt.aabb.max.z() <= s.z + 1e-3 || o.gt.aabb.min.z() >= s.z + size.z()) continue;
        if (rectOf(o.gt.aabb).overlaps(r.expanded(0.01))) {
          ok = false;
          break;
        }
      }
      if (!ok) continue;
      const auto inst = add(cls, size, objectPose(pos, s.z, yaw), false, false);
      relate(inst, relation, parent_inst);
      return inst;
    }
    return 0;
  }

  if (relation == "over") {
    const double top = parent.gt.aabb.max.z();
    double bottom = top + 1.2;
    Vec3 s = size;
    bool overhead = false;
    if (indoor) {
      bottom = std::max(top + 0.4, std::min(wall_height - 0.7, top + 1.2));
      s.z() = wall_height - bottom;
      overhead = bottom > kRobotHeight;
    }
    const auto inst = add(cls, s, objectPose(ppos, bottom, pyaw), false, overhead);
    relate(inst, "over", parent_inst);
    if (indoor && ceiling_of_region[region_index] != 0) {
      relate(inst, "hanging from", ceiling_of_region[region_index]);
    }
    return inst;
  }

  // Floor relations: beside, in front of, leaning on.
  const Vec3 psize = parent.gt.aabb.size();
  // Parent extents in its own frame (yaw multiples of 90° keep these exact).
  const bool swapped = std::abs(std::sin(pyaw)) > 0.7;
  const double pdepth = swapped ? psize.y() : psize.x();
  const double pwidth = swapped ? psize.x() : psize.y();
  const double c = std::cos(pyaw), sn = std::sin(pyaw);
  const auto toWorld = [&](double lx, double ly) {
    return Vec2(ppos.x() + c * lx - sn * ly, ppos.y() + sn * lx + c * ly);
  };
  for (int t = 0; t < kTries; ++t) {
    double lx = 0, ly = 0, yaw = pyaw;
    Mat3 tilt = Mat3::Identity();
    if (relation == "in front of") {
      const int front_slots =
          std::max(1, std::min(slots, static_cast<int>(pwidth / (size.y() + 0.15))));
      const bool front = slot < front_slots;
      const int n = front ? std::min(slots, front_slots) : slots - front_slots;
      const int k = front ? slot : slot - front_slots;
      const double gap = rng_.uniform(0.05, 0.2);
      lx = (front ? 1.0 : -1.0) * (0.5 * pdepth + gap + 0.5 * size.x());
      ly = (n <= 1 ? 0.0 : -0.5 * pwidth + pwidth * (k + 0.5) / n) + rng_.uniform(-0.05, 0.05);
      yaw = pyaw + (front ? kPi : 0.0);  // facing the parent
      if (t > kTries / 2) ly = rng_.uniform(-0.5 * pwidth, 0.5 * pwidth);
    } else {
      const double side = (rng_.uniform() < 0.5) ? -1.0 : 1.0;
      const double gap = relation == "leaning on" ? 0.02
                         : gap_range              ? rng_.uniform(gap_range->x(), gap_range->y())
                                                  : rng_.uniform(0.1, 0.35);
      ly = side * (0.5 * pwidth + gap + 0.5 * size.y());
      lx = rng_.uniform(-0.5 * std::max(0.0, pdepth - size.x()),
                        0.5 * std::max(0.0, pdepth - size.x()));
      if (relation == "leaning on") {
        // Top tips towards the parent.
        tilt = Eigen::AngleAxisd(side * 0.2, Vec3::UnitX()).toRotationMatrix();
      }
    }
    const Vec2 pos = toWorld(lx, ly);
    const Rect r =
        placedRect(pos, yaw, -0.5 * size.x(), 0.5 * size.x(), -0.5 * size.y(), 0.5 * size.y());
    if (!r.inside(region_rects[region_index].expanded(-0.5 * kWallThickness - 0.02))) continue;
    if (r.overlaps(parent_rect)) continue;
    bool ok = true;
    for (const auto& f : floor_rects) {
      // The parent's own reservation (with clearance) is where its children go.
      if (f.overlaps(r) &&
          !(f.min.x() <= parent_rect.min.x() + 1e-9 && f.max.x() >= parent_rect.max.x() - 1e-9 &&
            f.min.y() <= parent_rect.min.y() + 1e-9 && f.max.y() >= parent_rect.max.y() - 1e-9 &&
            f.overlaps(parent_rect))) {
        ok = false;
        break;
      }
    }
    for (const auto& f : reserved) ok = ok && !f.overlaps(r);
    for (const auto& f : siblings) ok = ok && !f.overlaps(r.expanded(0.02));
    if (!ok) continue;
    Isometry3 T = objectPose(pos, 0.0, yaw);
    T.linear() = T.linear() * tilt;
    auto shape = detail::buildShape(cls, size, T);
    double min_z = 1e9;
    for (const auto& p : shape.primitives) min_z = std::min(min_z, p.aabb().min.z());
    T.translation().z() -= min_z;  // rest on the floor
    const auto inst = add(cls, size, T, false, false);
    relate(inst, relation, parent_inst);
    return inst;
  }
  return 0;
}

struct DoorGeometry {
  Opening opening;
  std::size_t region_a;
  std::size_t region_b;
  double center;
  double width;
  Side side_a;  // side of region a the door is in
};

}  // namespace

bool hasTemplate(const std::string& class_name) {
  return detail::templateInfo(class_name).has_value();
}

namespace {
World buildWorldImpl(const WorldSpec& spec, std::uint64_t seed, const LabelSpace& labels);
}

World buildWorld(const WorldSpec& spec, std::uint64_t seed, const LabelSpace& labels) {
  try {
    return buildWorldImpl(spec, seed, labels);
  } catch (const std::invalid_argument& e) {
    if (spec.source.empty()) throw;
    const std::string what = e.what();
    if (what.rfind(spec.source, 0) == 0) throw;
    throw std::invalid_argument(spec.source + ": " + what);
  }
}

namespace {
World buildWorldImpl(const WorldSpec& spec, std::uint64_t seed, const LabelSpace& labels) {
  spec.validate();
  World world;
  world.name = spec.name;
  world.indoor = spec.indoor;
  world.wall_height_m = spec.wall_height_m;
  Layout L(world, labels, detail::mixSeed(seed, 0x574F524C44ULL));
  L.indoor = spec.indoor;
  L.wall_height = spec.wall_height_m;

  // Regions.
  for (std::size_t i = 0; i < spec.regions.size(); ++i) {
    const auto& r = spec.regions[i];
    io::GtRegion g;
    g.id = i + 1;
    g.kind = r.kind;
    g.name = r.name;
    g.polygon = {r.min, Vec2(r.max.x(), r.min.y()), r.max, Vec2(r.min.x(), r.max.y())};
    world.regions.push_back(g);
    L.region_rects.push_back(Rect{r.min, r.max});
  }

  // Floors / ground slabs and ceilings.
  const double under_walls = 0.0;  // slabs meet at region borders (overlaps would z-fight)
  for (const auto& r : spec.regions) {
    const Vec2 c = 0.5 * (r.min + r.max);
    const Vec3 size(r.max.x() - r.min.x() + 2 * under_walls,
                    r.max.y() - r.min.y() + 2 * under_walls, 0.1);
    L.ground_of_region.push_back(L.add(r.ground, size, objectPose(c, -0.1, 0.0), true, false));
    if (spec.indoor && spec.ceiling) {
      L.ceiling_of_region.push_back(
          L.add("ceiling-merged", size, objectPose(c, spec.wall_height_m, 0.0), false, true));
    } else {
      L.ceiling_of_region.push_back(0);
    }
  }

  // Doors (indoor) and area connections (outdoor).
  std::vector<DoorGeometry> door_geoms;
  const auto regionIndex = [&](const std::string& n) {
    for (std::size_t i = 0; i < spec.regions.size(); ++i) {
      if (spec.regions[i].name == n) return i;
    }
    return std::size_t{0};
  };
  const auto sharedSide = [&](std::size_t ia, std::size_t ib, Side* side, double* lo, double* hi) {
    const auto sa = sidesOf(spec.regions[ia]);
    const auto sb = sidesOf(spec.regions[ib]);
    for (const auto& a : sa) {
      for (const auto& b : sb) {
        if (a.axis != b.axis || std::abs(a.c - b.c) > 1e-6 || a.inward == b.inward) continue;
        const double l = std::max(a.a, b.a), h = std::min(a.b, b.b);
        if (h - l > 1e-6) {
          *side = a;
          *lo = l;
          *hi = h;
          return true;
        }
      }
    }
    return false;
  };
  if (spec.indoor) {
    for (const auto& d : spec.doors) {
      DoorGeometry g;
      g.region_a = regionIndex(d.region_a);
      g.region_b = regionIndex(d.region_b);
      double lo = 0, hi = 0;
      sharedSide(g.region_a, g.region_b, &g.side_a, &lo, &hi);
      const double margin = 0.15 + 0.5 * d.width_m + 0.5 * kWallThickness;
      g.center = lo + margin + d.offset * std::max(0.0, hi - lo - 2 * margin);
      g.width = d.width_m;
      g.opening = {g.side_a.axis, g.side_a.c, g.center - 0.5 * d.width_m - 0.5 * kWallThickness,
                   g.center + 0.5 * d.width_m + 0.5 * kWallThickness};
      door_geoms.push_back(g);
      // Keep a clear zone on both sides so furniture never blocks the passage.
      const Vec2 p0 = sidePoint(g.side_a, g.center - 0.5 * d.width_m - 0.25, -1.3);
      const Vec2 p1 = sidePoint(g.side_a, g.center + 0.5 * d.width_m + 0.25, 1.3);
      L.reserved.push_back(Rect{p0.cwiseMin(p1), p0.cwiseMax(p1)});
    }
  } else {
    for (std::size_t a = 0; a < spec.regions.size(); ++a) {
      for (std::size_t b = a + 1; b < spec.regions.size(); ++b) {
        Side side;
        double lo = 0, hi = 0;
        if (!sharedSide(a, b, &side, &lo, &hi) || hi - lo < 1.0) continue;
        io::GtDoor conn;
        conn.instance = 0;
        conn.region_a = a + 1;
        conn.region_b = b + 1;
        const Vec2 p = sidePoint(side, 0.5 * (lo + hi), 0.0);
        conn.position = Vec3(p.x(), p.y(), 0.0);
        world.doors.push_back(conn);
        const double half = std::min(1.5, 0.5 * (hi - lo));
        const Vec2 p0 = sidePoint(side, 0.5 * (lo + hi) - half, -1.5);
        const Vec2 p1 = sidePoint(side, 0.5 * (lo + hi) + half, 1.5);
        L.reserved.push_back(Rect{p0.cwiseMin(p1), p0.cwiseMax(p1)});
      }
    }
  }

  // Walls: every room side once (shared sides are built by the first room), minus openings.
  if (spec.indoor) {
    std::map<std::pair<int, long long>, std::vector<std::pair<double, double>>> built;
    for (std::size_t i = 0; i < spec.regions.size(); ++i) {
      const auto& r = spec.regions[i];
      for (const auto& s : sidesOf(r)) {
        const auto key = std::make_pair(s.axis, std::llround(s.c * 1000.0));
        std::vector<std::pair<double, double>> pieces = {
            {s.a - 0.5 * kWallThickness, s.b + 0.5 * kWallThickness}};
        for (const auto& done : built[key]) pieces = subtract(pieces, done.first, done.second);
        built[key].emplace_back(s.a - 0.5 * kWallThickness, s.b + 0.5 * kWallThickness);
        for (const auto& g : door_geoms) {
          if (g.opening.axis == s.axis && std::abs(g.opening.c - s.c) < 1e-6) {
            pieces = subtract(pieces, g.opening.lo + kWallThickness, g.opening.hi - kWallThickness);
          }
        }
        for (const auto& [a, b] : pieces) {
          if (b - a < 0.02) continue;
          const Vec2 mid = sidePoint(s, 0.5 * (a + b), 0.0);
          const Vec3 size = s.axis == 0 ? Vec3(b - a, kWallThickness, spec.wall_height_m)
                                        : Vec3(kWallThickness, b - a, spec.wall_height_m);
          L.add(r.wall, size, objectPose(mid, 0.0, 0.0), false, false);
        }
      }
    }
    // Door leaves (open 90° into region a) and the wall above each opening.
    for (const auto& g : door_geoms) {
      const auto& ra = spec.regions[g.region_a];
      const double lo = g.center - 0.5 * g.width, hi = g.center + 0.5 * g.width;
      const Vec2 mid = sidePoint(g.side_a, g.center, 0.0);
      const double lintel_h = spec.wall_height_m - kDoorHeight;
      const Vec3 lintel_size = g.side_a.axis == 0 ? Vec3(hi - lo, kWallThickness, lintel_h)
                                                  : Vec3(kWallThickness, hi - lo, lintel_h);
      const auto lintel = L.add(ra.wall, lintel_size, objectPose(mid, kDoorHeight, 0.0), false,
                                kDoorHeight > kRobotHeight);
      const double leaf_len = g.width - 0.06;
      const Vec2 leaf_mid = sidePoint(g.side_a, lo + 0.03, 0.5 * kWallThickness + 0.5 * leaf_len);
      const double yaw = inwardYaw(g.side_a);  // leaf's long side (local x) points into room a
      const auto leaf = L.add("door-stuff", Vec3(leaf_len, 0.04, 2.05),
                              objectPose(leaf_mid, 0.0, yaw), false, false);
      const std::uint64_t wall = L.wallAt(g.side_a, lo - 0.2, 1.0);
      L.relate(leaf, "attached to", wall != 0 ? wall : lintel);
      io::GtDoor door;
      door.instance = leaf;
      door.region_a = g.region_a + 1;
      door.region_b = g.region_b + 1;
      door.position = Vec3(mid.x(), mid.y(), 0.0);
      world.doors.push_back(door);
    }
  }

  // Furniture and objects.
  for (std::size_t ri = 0; ri < spec.regions.size(); ++ri) {
    const auto& region = spec.regions[ri];
    const Rect inner =
        L.region_rects[ri].expanded(-(spec.indoor ? 0.5 * kWallThickness + 0.02 : 0.1));
    for (std::size_t gi = 0; gi < region.groups.size(); ++gi) {
      const auto& group = region.groups[gi];
      const std::string field =
          "regions[" + std::to_string(ri) + "].groups[" + std::to_string(gi) + "]";
      // Outer edges (not shared with another region) for perimeter placement.
      std::vector<Side> outer_sides;
      for (const auto& s : sidesOf(region)) {
        bool shared = false;
        for (std::size_t o = 0; o < spec.regions.size() && !shared; ++o) {
          if (o == ri) continue;
          for (const auto& t : sidesOf(spec.regions[o])) {
            if (t.axis == s.axis && std::abs(t.c - s.c) < 1e-6 &&
                std::min(t.b, s.b) - std::max(t.a, s.a) > 0.5) {
              shared = true;
            }
          }
        }
        if (!shared) outer_sides.push_back(s);
      }
      std::vector<int> grid_cells;  // shuffled cell order for grid placement
      int grid_nx = 0, grid_ny = 0;
      Vec2 grid_cell = Vec2::Zero();
      std::size_t grid_next = 0;

      for (int k = 0; k < group.count; ++k) {
        Vec3 size = L.sizeFor(group.class_name, group.size, field);
        const auto info = detail::templateInfo(group.class_name);
        // Reserve room for floor children (chairs in front, things beside).
        double front = 0, back = 0, sides = 0;
        for (const auto& ch : group.children) {
          if (!isFloorRelation(ch.relation) || ch.count == 0) continue;
          const Vec3 cs = ch.size ? *ch.size
                                  : (detail::templateInfo(ch.class_name)
                                         ? detail::templateInfo(ch.class_name)->max_size
                                         : Vec3(0.5, 0.5, 0.5));
          if (ch.relation == "in front of") {
            front = std::max(front, cs.x() + 0.25);
            const int fit = std::max(1, static_cast<int>(size.y() / (cs.y() + 0.15)));
            if (ch.count > fit) back = std::max(back, cs.x() + 0.25);
          } else {
            const double gap_max = ch.gap_m ? ch.gap_m->y() : 0.35;
            sides = std::max(sides, cs.y() + (ch.relation == "leaning on" ? 0.05 : gap_max));
          }
        }
        // Trees reserve their trunk, not their crown (crowns may overlap, as in real parks).
        Vec2 foot(size.x(), size.y());
        if (group.class_name == "tree-merged" && size.z() >= 2.0) {
          foot = foot.cwiseMin(Vec2::Constant(1.2));
        }
        const double clr = group.clearance_m;
        const bool mounted = group.placement == "wall_mounted";
        const bool on_wall = group.placement == "wall" || mounted;
        double x0 = -0.5 * foot.x() - back - (on_wall ? 0.0 : clr);
        const double x1 = 0.5 * foot.x() + front + clr;
        const double y0 = -0.5 * foot.y() - sides - clr, y1 = 0.5 * foot.y() + sides + clr;
        if (mounted) x0 = -0.5 * foot.x();
        const bool fence = group.placement == "perimeter" && group.class_name == "fence-merged";

        bool placed = false;
        Vec2 pos = Vec2::Zero();
        double yaw = 0.0, z = 0.0;
        Rect footprint;
        std::optional<Side> wall_side;
        const double across_wall = (spec.indoor ? 0.5 * kWallThickness : 0.2) + 0.01 - x0;
        const auto fits = [&](const Vec2& p, double yw) {
          const Rect fp = placedRect(p, yw, x0, x1, y0, y1);
          const Rect check = mounted ? placedRect(p, yw, x0, x1 + 0.3, -0.5 * size.y() - 0.05,
                                                  0.5 * size.y() + 0.05)
                                     : fp;
          if (!check.inside(on_wall ? L.region_rects[ri] : inner)) return false;
          if (!L.floorFree(check)) return false;
          pos = p;
          yaw = yw;
          footprint = fp;
          return true;
        };
        if (mounted) z = info ? info->mount_height : 1.2;
        if (fence) {
          if (k < static_cast<int>(outer_sides.size())) {
            const Side& s = outer_sides[static_cast<std::size_t>(k)];
            size.y() = s.b - s.a - 1.0;
            pos = sidePoint(s, 0.5 * (s.a + s.b), 0.3);
            yaw = inwardYaw(s);
            footprint = placedRect(pos, yaw, -0.1, 0.1, -0.5 * size.y(), 0.5 * size.y());
            placed = true;
          }
        } else if (group.placement == "grid") {
          if (grid_cells.empty()) {
            grid_cell = Vec2(x1 - x0, y1 - y0);
            const Vec2 span = inner.max - inner.min;
            grid_nx = std::max(0, static_cast<int>(span.x() / grid_cell.x()));
            grid_ny = std::max(0, static_cast<int>(span.y() / grid_cell.y()));
            for (int c = 0; c < grid_nx * grid_ny; ++c) grid_cells.push_back(c);
            for (std::size_t c = grid_cells.size(); c > 1; --c) {
              std::swap(grid_cells[c - 1], grid_cells[static_cast<std::size_t>(
                                               L.rng().uniformInt(0, static_cast<int>(c) - 1))]);
            }
          }
          while (!placed && grid_next < grid_cells.size()) {
            const int cell = grid_cells[grid_next++];
            const int cx = cell % grid_nx, cy = cell / grid_nx;
            const Vec2 slack =
                (inner.max - inner.min) - Vec2(grid_cell.x() * grid_nx, grid_cell.y() * grid_ny);
            const Vec2 centre = inner.min + 0.5 * slack +
                                Vec2((cx + 0.5) * grid_cell.x(), (cy + 0.5) * grid_cell.y());
            const Vec2 m(0.5 * (x0 + x1), 0.5 * (y0 + y1));  // footprint centre offset
            const double yw = (cy % 2 == 0) ? 0.0 : kPi;
            placed = fits(yw == 0.0 ? Vec2(centre - m) : Vec2(centre + m), yw);
          }
        } else if (group.placement == "rows") {
          // Rows of bays along the region's longer side, shared by the region's "rows" groups:
          // as deep as its longest such object, an aisle apart, an aisle short of either end.
          const Vec2 span = inner.max - inner.min;
          const int a = span.x() >= span.y() ? 0 : 1;  // along the rows
          const int b = 1 - a;
          double depth = 0.0, aisle = 0.0;
          for (const auto& g : region.groups) {
            if (g.placement != "rows") continue;
            const auto g_info = detail::templateInfo(g.class_name);
            depth = std::max(depth, g.size ? g.size->x() : (g_info ? g_info->max_size.x() : 0.0));
            aisle = std::max(aisle, g.aisle_m);
          }
          depth = std::max(depth, size.x());
          const int n_rows =
              std::max(0, static_cast<int>(std::floor((span[b] + aisle) / (depth + aisle))));
          const double first =
              inner.min[b] + 0.5 * (span[b] - n_rows * depth - (n_rows - 1) * aisle);
          const double half_w = std::max(-y0, y1);
          const double lo_a = inner.min[a] + aisle + half_w, hi_a = inner.max[a] - aisle - half_w;
          // The object's front to the aisle on its row's facing side, flush with the row's edge.
          const auto placeAt = [&](int row, double along) {
            const bool up = row % 2 == 0;  // faces +b
            const double lo = first + row * (depth + aisle);
            Vec2 p;
            p[a] = along;
            p[b] = up ? lo + depth - 0.5 * size.x() : lo + 0.5 * size.x();
            const double yw = b == 1 ? (up ? 0.5 : -0.5) * kPi : (up ? 0.0 : kPi);
            return fits(p, yw);
          };
          for (int t = 0; t < 150 && !placed && n_rows > 0 && lo_a <= hi_a; ++t) {
            const int row = L.rng().uniformInt(0, n_rows - 1);
            placed = placeAt(row, L.rng().uniform(lo_a, hi_a));
          }
          for (int row = 0; row < n_rows && !placed; ++row) {
            for (double along = lo_a; along <= hi_a && !placed; along += 0.1) {
              placed = placeAt(row, along);
            }
          }
        } else if (on_wall || group.placement == "perimeter") {
          const auto sides4 = sidesOf(region);
          const auto candidates =
              on_wall ? std::vector<Side>(sides4.begin(), sides4.end()) : outer_sides;
          const double across = on_wall ? across_wall : 0.5 - x0;
          // Random tries first, then a systematic slide along every side (first fit).
          for (int t = 0; t < 150 && !placed && !candidates.empty(); ++t) {
            const Side& sd = candidates[static_cast<std::size_t>(
                L.rng().uniformInt(0, static_cast<int>(candidates.size()) - 1))];
            const double half_w = std::max(-y0, y1);
            const double lo = sd.a + half_w, hi = sd.b - half_w;
            if (lo > hi) continue;
            if (fits(sidePoint(sd, L.rng().uniform(lo, hi), across), inwardYaw(sd))) wall_side = sd;
            placed = wall_side.has_value();
          }
          const int first = candidates.empty()
                                ? 0
                                : L.rng().uniformInt(0, static_cast<int>(candidates.size()) - 1);
          for (std::size_t c = 0; c < candidates.size() && !placed; ++c) {
            const Side& sd = candidates[(static_cast<std::size_t>(first) + c) % candidates.size()];
            const double half_w = std::max(-y0, y1);
            for (double along = sd.a + half_w; along <= sd.b - half_w && !placed; along += 0.1) {
              if (fits(sidePoint(sd, along, across), inwardYaw(sd))) {
                wall_side = sd;
                placed = true;
              }
            }
          }
        } else {  // center, scatter
          const bool free_yaw = !spec.indoor && group.placement == "scatter";
          const auto randomYaw = [&] {
            return free_yaw ? L.rng().uniform(-kPi, kPi) : 0.5 * kPi * L.rng().uniformInt(0, 3);
          };
          for (int t = 0; t < 200 && !placed; ++t) {
            const double yw = randomYaw();
            const Rect local = placedRect(Vec2::Zero(), yw, x0, x1, y0, y1);
            const Vec2 lo = inner.min - local.min, hi = inner.max - local.max;
            if (lo.x() > hi.x() || lo.y() > hi.y()) continue;
            placed =
                fits(Vec2(L.rng().uniform(lo.x(), hi.x()), L.rng().uniform(lo.y(), hi.y())), yw);
          }
          const double step = spec.indoor ? 0.1 : 0.5;
          const double yaw0 = randomYaw();
          for (int q = 0; q < 4 && !placed; ++q) {
            const double yw = yaw0 + 0.5 * kPi * q;
            const Rect local = placedRect(Vec2::Zero(), yw, x0, x1, y0, y1);
            const Vec2 lo = inner.min - local.min, hi = inner.max - local.max;
            for (double y = lo.y(); y <= hi.y() && !placed; y += step) {
              for (double x = lo.x(); x <= hi.x() && !placed; x += step)
                placed = fits(Vec2(x, y), yw);
            }
          }
        }
        if (!placed) {
          throw std::invalid_argument(
              field + ": cannot place '" + group.class_name + "' #" + std::to_string(k + 1) +
              " of " + std::to_string(group.count) + " in region '" + region.name +
              "' without overlapping other objects (too many or too large)");
        }
        const bool overhead = z > kRobotHeight;
        const auto inst = L.add(group.class_name, size, objectPose(pos, z, yaw), false, overhead);
        L.floor_rects.push_back(
            mounted ? placedRect(pos, yaw, x0, x1, -0.5 * size.y(), 0.5 * size.y()) : footprint);
        if (mounted && wall_side && spec.indoor) {
          const double along = wall_side->axis == 0 ? pos.x() : pos.y();
          const auto wall = L.wallAt(*wall_side, along, z + 0.5 * size.z());
          if (wall != 0) L.relate(inst, "attached to", wall);
        }
        if (group.ground_relation) L.relate(inst, *group.ground_relation, L.ground_of_region[ri]);

        // Children.
        std::vector<Rect> siblings;
        for (std::size_t ci = 0; ci < group.children.size(); ++ci) {
          const auto& ch = group.children[ci];
          const std::string cfield = field + ".children[" + std::to_string(ci) + "]";
          for (int n = 0; n < ch.count; ++n) {
            if (ch.probability < 1.0 && !L.rng().bernoulli(ch.probability)) continue;
            const Vec3 csize = L.sizeFor(ch.class_name, ch.size, cfield);
            const auto child = L.placeChild(inst, ch.class_name, ch.relation, csize, n, ch.count,
                                            ri, siblings, ch.gap_m);
            // Children go where they fit (a crowded table gets fewer cups); the parent itself is
            // always placed or the spec is rejected above.
            if (child == 0) continue;
            if (ch.ground_relation) L.relate(child, *ch.ground_relation, L.ground_of_region[ri]);
            const auto& cobj = *world.find(child);
            if (isFloorRelation(ch.relation)) {
              siblings.push_back(rectOf(cobj.gt.aabb));
              L.floor_rects.push_back(rectOf(cobj.gt.aabb));
            }
          }
        }
      }
    }
  }
  return world;
}
}  // namespace

World buildWorld(const std::string& name_or_path, std::uint64_t seed, const LabelSpace& labels) {
  return buildWorld(resolveWorldSpec(name_or_path), seed, labels);
}

std::uint64_t placeObject(World& world, const std::string& class_name, const std::string& relation,
                          std::uint64_t anchor_instance, std::uint64_t seed,
                          const LabelSpace& labels) {
  if (!labels.classId(class_name)) {
    throw std::invalid_argument("placeObject: unknown class '" + class_name + "'");
  }
  if (relation != "on" && relation != "in" && relation != "beside" && relation != "in front of" &&
      relation != "leaning on") {
    throw std::invalid_argument("placeObject: unsupported relation '" + relation + "'");
  }
  const WorldObject* anchor = world.find(anchor_instance);
  if (!anchor) {
    throw std::invalid_argument("placeObject: unknown anchor instance " +
                                std::to_string(anchor_instance));
  }
  Layout L(world, labels, detail::mixSeed(seed, anchor_instance, 0x504C414345ULL));
  L.indoor = world.indoor;
  L.wall_height = world.wall_height_m;
  for (const auto& r : world.regions) {
    Rect rr{Vec2::Constant(1e18), Vec2::Constant(-1e18)};
    for (const auto& p : r.polygon) {
      rr.min = rr.min.cwiseMin(p);
      rr.max = rr.max.cwiseMax(p);
    }
    L.region_rects.push_back(rr);
    L.ground_of_region.push_back(0);
    L.ceiling_of_region.push_back(0);
  }
  for (const auto& o : world.objects) {
    if (o.is_ground || o.is_overhead) continue;
    if (o.gt.aabb.min.z() > 0.05) continue;  // not standing on the floor
    L.floor_rects.push_back(rectOf(o.gt.aabb));
  }
  const auto region = anchor->gt.region.value_or(1);
  if (region == 0 || region > L.region_rects.size()) {
    throw std::runtime_error("placeObject: anchor lies outside every region");
  }
  const auto info = detail::templateInfo(class_name);
  if (!info) {
    throw std::invalid_argument("placeObject: class '" + class_name + "' has no geometry template");
  }
  Vec3 size;
  for (int i = 0; i < 3; ++i) size[i] = L.rng().uniform(info->min_size[i], info->max_size[i]);
  const auto inst = L.placeChild(anchor_instance, class_name, relation, size, 0, 1, region - 1, {});
  if (inst == 0) {
    throw std::runtime_error("placeObject: no free spot for '" + class_name + "' " + relation +
                             " instance " + std::to_string(anchor_instance) + " (" +
                             anchor->gt.class_name + ")");
  }
  return inst;
}

}  // namespace g2n::sim
