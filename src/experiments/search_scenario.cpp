#include "g2n/experiments/search_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "g2n/planning/heuristic_planner.hpp"
#include "g2n/sim/simulate.hpp"
#include "g2n/sim/world_builder.hpp"

namespace g2n::experiments {

namespace {

sim::ChildSpec child(std::string cls, std::string rel, int count = 1, double p = 1.0) {
  sim::ChildSpec c;
  c.class_name = std::move(cls);
  c.relation = std::move(rel);
  c.count = count;
  c.probability = p;
  return c;
}

sim::GroupSpec group(std::string cls, int count, std::string placement,
                     std::vector<sim::ChildSpec> children = {},
                     std::optional<Vec3> size = std::nullopt, double clearance = 0.4) {
  sim::GroupSpec g;
  g.class_name = std::move(cls);
  g.count = count;
  g.placement = std::move(placement);
  g.children = std::move(children);
  g.size = size;
  g.clearance_m = clearance;
  return g;
}

sim::RegionSpec room(std::string name, Vec2 min, Vec2 max, std::string ground,
                     std::vector<sim::GroupSpec> groups) {
  sim::RegionSpec r;
  r.name = std::move(name);
  r.min = min;
  r.max = max;
  r.ground = std::move(ground);
  r.groups = std::move(groups);
  return r;
}

// Tables with two chairs in front and desk clutter (no bottles or backpacks: those are targets).
sim::GroupSpec tablesWithChairs(int count, Vec3 size) {
  return group(
      "dining table", count, "center",
      {child("chair", "in front of", 2), child("laptop", "on", 1, 0.6), child("cup", "on", 1, 0.6),
       child("book", "on", 2, 0.5), child("keyboard", "on", 1, 0.5), child("mouse", "on", 1, 0.4)},
      size, 0.9);
}

sim::WorldSpec searchLab() {
  sim::WorldSpec w;
  w.name = "search_lab";
  w.regions = {room(
      "lab", {0, 0}, {12, 9}, "floor-other-merged",
      {tablesWithChairs(3, Vec3(0.8, 1.6, 0.75)),
       group("shelf", 2, "wall", {child("book", "in", 3, 0.7)}), group("refrigerator", 1, "wall"),
       group("couch", 1, "wall", {child("pillow", "on", 1, 0.7)})})};
  return w;
}

// Four rooms in a row of doors (kitchen – living room – bedroom – bathroom), 13 large objects:
// from most starts the target's room is out of sight, so the search has to choose where to go.
sim::WorldSpec searchApartment() {
  sim::WorldSpec w;
  w.name = "search_apartment";
  auto table = [](Vec3 size, double clearance, std::vector<sim::ChildSpec> clutter) {
    std::vector<sim::ChildSpec> children;
    children.reserve(clutter.size() + 1);
    children.push_back(child("chair", "in front of", 2));
    for (auto& c : clutter) children.push_back(std::move(c));
    return group("dining table", 1, "center", std::move(children), size, clearance);
  };
  w.regions = {
      room("living room", {0, 0}, {7, 6}, "floor-wood",
           {group("couch", 1, "wall",
                  {child("pillow", "on", 2, 0.8), child("remote", "on", 1, 0.5)}),
            table(Vec3(0.8, 1.4, 0.75), 0.8,
                  {child("book", "on", 2, 0.6), child("laptop", "on", 1, 0.5),
                   child("remote", "on", 1, 0.4)})}),
      room("kitchen", {7, 0}, {12, 6}, "wall-tile",
           {group("counter", 1, "wall",
                  {child("bowl", "on", 1, 0.7), child("cup", "on", 1, 0.6),
                   child("microwave", "on", 1, 0.6)}),
            group("refrigerator", 1, "wall"),
            table(Vec3(0.8, 1.2, 0.75), 0.5,
                  {child("cup", "on", 1, 0.6), child("bowl", "on", 1, 0.5)})}),
      room("bedroom", {0, 6}, {7, 10}, "floor-wood",
           {group("bed", 1, "wall", {child("pillow", "on", 2)}),
            group("shelf", 1, "wall", {child("book", "in", 3, 0.8)})}),
      room("bathroom", {7, 6}, {10.5, 10}, "wall-tile",
           {group("toilet", 1, "wall", {}, std::nullopt, 0.2),
            group("sink", 1, "wall", {}, Vec3(0.5, 0.7, 0.85), 0.2)}),
  };
  auto door = [](std::string a, std::string b, double width, double offset) {
    sim::DoorSpec d;
    d.region_a = std::move(a);
    d.region_b = std::move(b);
    d.width_m = width;
    d.offset = offset;
    return d;
  };
  w.doors = {door("living room", "kitchen", 1.0, 0.5), door("living room", "bedroom", 1.0, 0.3),
             door("bedroom", "bathroom", 0.9, 0.5)};
  return w;
}

// The relational context of a large object in the world's ground truth, by the planner's rule
// (HeuristicPlanner::contextClassesOf): small things related to it or to a large object of its
// relation group (chair – table – chair).
std::vector<std::string> contextClasses(const sim::World& world, const sim::WorldObject& anchor) {
  const auto& labels = LabelSpace::psg();
  static const std::vector<std::string> kGroupPredicates =
      planning::HeuristicPlannerConfig{}.coverage_predicates;
  auto large = [&](std::uint64_t i) {
    const auto* o = world.find(i);
    return o && o->gt.is_large && labels.isThing(o->gt.class_id) && !o->is_ground &&
           !o->is_overhead;
  };
  std::vector<std::uint64_t> group{anchor.gt.instance};
  for (std::size_t k = 0; k < group.size(); ++k) {
    for (const auto& r : world.relations) {
      if (r.subject != group[k] && r.object != group[k]) continue;
      if (std::find(kGroupPredicates.begin(), kGroupPredicates.end(), r.predicate_name) ==
          kGroupPredicates.end())
        continue;
      const std::uint64_t other = r.subject == group[k] ? r.object : r.subject;
      if (large(other) && std::find(group.begin(), group.end(), other) == group.end())
        group.push_back(other);
    }
  }
  std::vector<std::string> out;
  for (const auto& r : world.relations) {
    for (const std::uint64_t member : group) {
      if (r.subject != member && r.object != member) continue;
      const auto* o = world.find(r.subject == member ? r.object : r.subject);
      if (o && !o->gt.is_large && labels.isThing(o->gt.class_id)) out.push_back(o->gt.class_name);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

const std::vector<std::string>& searchWorldNames() {
  static const std::vector<std::string> names = {"lab", "apartment"};
  return names;
}

sim::WorldSpec searchWorldSpec(const std::string& name_or_path) {
  if (name_or_path == "lab") return searchLab();
  if (name_or_path == "apartment") return searchApartment();
  return sim::resolveWorldSpec(name_or_path);
}

SearchScenario makeSearchScenario(const ScenarioOptions& o, const planning::PriorTable& priors) {
  const auto& labels = LabelSpace::psg();
  SearchScenario s;
  s.world_name = o.world;
  s.seed = o.seed;
  s.target_class =
      o.target_class.empty() ? (o.seed % 2 == 0 ? "backpack" : "bottle") : o.target_class;
  if (!labels.classId(s.target_class)) {
    throw std::invalid_argument("search target: unknown PSG class '" + s.target_class + "'");
  }
  if (!priors.hasTarget(labels.className(*labels.classId(s.target_class)))) {
    throw std::invalid_argument("search target '" + s.target_class +
                                "' has no entry in the prior table (config/planning/priors.yaml)");
  }
  s.target_class = labels.className(*labels.classId(s.target_class));
  // A random layout may not fit (the builder refuses overlaps): retry with derived layout seeds.
  const sim::WorldSpec spec = searchWorldSpec(o.world);
  std::shared_ptr<sim::World> world;
  for (std::uint64_t k = 0; !world; ++k) {
    try {
      world = std::make_shared<sim::World>(sim::buildWorld(spec, o.seed + k * 1000003ull, labels));
    } catch (const std::invalid_argument&) {
      if (k >= 20) throw;
    }
  }
  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ull + 17);

  // Anchor drawn with the prior weights over the large objects present.
  std::vector<std::uint64_t> anchors;
  std::vector<double> weights, class_weights;
  for (const auto& obj : world->objects) {
    if (!obj.gt.is_large || obj.is_ground || obj.is_overhead) continue;
    const double w = priors.weight(s.target_class, obj.gt.class_name);
    bool listed = false;
    for (const auto& e : priors.entries(s.target_class))
      listed = listed || e.anchor_class == obj.gt.class_name;
    if (!listed || w <= 0) continue;  // only anchors the table names
    anchors.push_back(obj.gt.instance);
    class_weights.push_back(w);
    weights.push_back(w * priors.contextFactor(s.target_class, contextClasses(*world, obj)));
  }
  if (anchors.empty()) {
    throw std::runtime_error("world '" + o.world +
                             "' has no large object the prior table lists for " + s.target_class);
  }
  const double class_sum = std::accumulate(class_weights.begin(), class_weights.end(), 0.0);
  const double context_sum = std::accumulate(weights.begin(), weights.end(), 0.0);
  bool placed = false;
  for (int attempt = 0; attempt < 20 && !placed; ++attempt) {
    std::discrete_distribution<std::size_t> pick(weights.begin(), weights.end());
    const std::size_t k = pick(rng);
    // Copied: placeObject grows world->objects, which would leave a pointer into it dangling.
    const std::string anchor_class = world->find(anchors[k])->gt.class_name;
    std::vector<std::string> context = contextClasses(*world, *world->find(anchors[k]));
    std::string place = "beside";
    for (const auto& e : priors.entries(s.target_class)) {
      if (e.anchor_class == anchor_class) place = e.place;
    }
    try {
      s.target_instance =
          sim::placeObject(*world, s.target_class, place, anchors[k], rng(), labels);
      s.anchor_instance = anchors[k];
      s.anchor_class = anchor_class;
      s.placement = place;
      s.anchor_context = std::move(context);
      s.anchor_prior_p = class_weights[k] / class_sum;
      s.anchor_context_p = weights[k] / context_sum;
      placed = true;
    } catch (const std::runtime_error&) {
      weights[k] = 0.0;  // no room there: try another anchor
      if (std::all_of(weights.begin(), weights.end(), [](double v) { return v <= 0; })) break;
    }
  }
  if (!placed)
    throw std::runtime_error("cannot place the " + s.target_class + " in world '" + o.world + "'");

  for (const auto& obj : world->objects) {
    if (obj.is_ground || obj.is_overhead || obj.gt.class_name == "door-stuff") continue;
    if (obj.gt.is_large) {
      ++s.large_objects;
    } else if (labels.isThing(obj.gt.class_id)) {
      ++s.small_objects;
    }
  }
  sim::OccupancyOptions occ;
  occ.robot_radius_m = o.robot_radius_m;
  auto grid = std::make_shared<sim::OccupancyGrid>(sim::buildOccupancyGrid(*world, occ));
  // Start: a free cell far enough from the target, seeded.
  const Vec2 target_xy = world->find(s.target_instance)->gt.centroid.head<2>();
  // Prefer starts from which the target is hidden (every sight line to its box blocked) or beyond
  // the camera's useful range: the first look-around must not find it, the search needs a plan.
  sim::Renderer probe(*world);
  const Aabb target_box = world->find(s.target_instance)->gt.aabb;
  std::vector<Vec3> target_points = {target_box.center()};
  for (const double fx : {0.2, 0.8})
    for (const double fy : {0.2, 0.8})
      target_points.push_back(Vec3(target_box.min.x() + fx * target_box.size().x(),
                                   target_box.min.y() + fy * target_box.size().y(),
                                   target_box.max.z() - 0.05 * target_box.size().z()));
  std::vector<Vec2> starts, hidden_starts;
  for (int y = 0; y < grid->height(); y += 3) {
    for (int x = 0; x < grid->width(); x += 3) {
      const sim::GridCell c{x, y};
      if (grid->blocked(c)) continue;
      const Vec2 p = grid->centerOf(c);
      const double d = (p - target_xy).norm();
      if (d < o.min_start_distance_m) continue;
      starts.push_back(p);
      const Vec3 eye(p.x(), p.y(), 1.0);
      bool hidden = true;
      for (const Vec3& q : target_points) {
        const auto hit = probe.castRay(eye, q - eye, (q - eye).norm() + 0.5);
        hidden = hidden && hit && hit->instance != s.target_instance;
      }
      if (d >= o.hidden_distance_m || hidden) hidden_starts.push_back(p);
    }
  }
  if (starts.empty()) throw std::runtime_error("world '" + o.world + "': no free start pose");
  if (!hidden_starts.empty()) starts = std::move(hidden_starts);
  std::shuffle(starts.begin(), starts.end(), rng);
  // Sight lines to a few points of the box miss partial views: render the first look-around at
  // low resolution and take the first start from which no pixel of the target shows (else the
  // first candidate).
  sim::RgbdSensorSpec eye_spec;
  eye_spec.noise = false;
  {
    PinholeIntrinsics& k = eye_spec.intrinsics;
    const double f = 160.0 / k.width;
    k.fx *= f, k.fy *= f;
    k.cx = (k.cx + 0.5) * f - 0.5, k.cy = (k.cy + 0.5) * f - 0.5;
    k.width = 160, k.height = 120;
  }
  const Isometry3 T_base_camera = sim::baseToCamera(1.0, 15.0);
  auto targetShows = [&](const Vec2& p) {
    for (int v = 0; v < 12; ++v) {
      const Isometry3 T_world_camera =
          makePoseXYYaw(p.x(), p.y(), 0.0, v * M_PI / 6.0) * T_base_camera;
      const auto frame = probe.renderRgbd(eye_spec, T_world_camera, 0, 0);
      for (int y = 0; y < frame.instance_ids.height(); ++y)
        for (int x = 0; x < frame.instance_ids.width(); ++x)
          if (frame.instance_ids(x, y) == s.target_instance) return true;
    }
    return false;
  };
  s.start_xy = starts.front();
  for (std::size_t i = 0; i < starts.size() && i < o.max_start_probes; ++i) {
    if (!targetShows(starts[i])) {
      s.start_xy = starts[i];
      break;
    }
  }
  std::uniform_real_distribution<double> pick_yaw(-M_PI, M_PI);
  s.start_yaw = pick_yaw(rng);
  s.renderer = std::make_shared<sim::Renderer>(*world);
  s.occupancy = std::move(grid);
  s.world = std::move(world);
  return s;
}

}  // namespace g2n::experiments
