#include "g2n/experiments/search_episode.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <set>
#include <stdexcept>

#include "g2n/sim/psg_emulator.hpp"
#include "g2n/sim/simulate.hpp"

namespace g2n::experiments {

void SearchEpisodeConfig::validate() const {
  auto bad = [](const std::string& f, const std::string& why) {
    throw std::invalid_argument("SearchEpisodeConfig." + f + ": " + why);
  };
  motion.validate();
  if (image_width < 32 || image_height < 24) bad("image_width/height", "must be at least 32 × 24");
  if (!(camera_height_m > 0)) bad("camera_height_m", "must be > 0");
  if (!(keyframe_distance_m > 0)) bad("keyframe_distance_m", "must be > 0");
  if (!(keyframe_angle_deg > 0 && keyframe_angle_deg <= 180))
    bad("keyframe_angle_deg", "must be in (0, 180]");
  if (!(standoff_m > 0)) bad("standoff_m", "must be > 0");
  if (!(inspect_range_m > 0)) bad("inspect_range_m", "must be > 0");
  if (!(group_inspect_range_m >= 0) || !std::isfinite(group_inspect_range_m))
    bad("group_inspect_range_m", "must be >= 0");
  if (!(planning_time_s >= 0)) bad("planning_time_s", "must be >= 0");
  if (!(max_time_s > 0)) bad("max_time_s", "must be > 0");
  if (!(found_range_m >= 0) || !std::isfinite(found_range_m)) bad("found_range_m", "must be >= 0");
  if (!(view_range_m > 0)) bad("view_range_m", "must be > 0");
  if (!(voxel_size_m > 0)) bad("voxel_size_m", "must be > 0");
  if (pixel_stride < 1) bad("pixel_stride", "must be >= 1");
  if (min_voxels < 1) bad("min_voxels", "must be >= 1");
  if (small_evidence_min_support < 1) bad("small_evidence_min_support", "must be >= 1");
  heuristic.validate();
}

bool textNamesObject(const std::string& text, const std::string& name) {
  if (name.empty()) return false;
  auto word = [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '_';
  };
  for (std::size_t at = text.find(name); at != std::string::npos; at = text.find(name, at + 1)) {
    const std::size_t end = at + name.size();
    if ((at == 0 || !word(text[at - 1])) && (end >= text.size() || !word(text[end]))) return true;
  }
  return false;
}

namespace {

using planning::PlanAction;
using Clock = std::chrono::steady_clock;

thread_local char buf[256];  // log line formatting

std::string fmtXY(const Vec2& p) {
  char b[64];
  std::snprintf(b, sizeof b, "(%.2f, %.2f)", p.x(), p.y());
  return b;
}

PinholeIntrinsics scaledIntrinsics(int w, int h) {
  const sim::RgbdSensorSpec d455;
  PinholeIntrinsics k = d455.intrinsics;
  const double sx = static_cast<double>(w) / k.width, sy = static_cast<double>(h) / k.height;
  k.fx *= sx;
  k.fy *= sy;
  k.cx = (k.cx + 0.5) * sx - 0.5;
  k.cy = (k.cy + 0.5) * sy - 0.5;
  k.width = w;
  k.height = h;
  return k;
}

sim::NoiseProfile scaledProfile(const std::string& name, int w, int h) {
  sim::NoiseProfile p = sim::NoiseProfile::named(name);
  const double a = static_cast<double>(w) * h / (640.0 * 480.0);
  p.visible_min_pixels = std::max(1, static_cast<int>(std::lround(p.visible_min_pixels * a)));
  p.min_segment_pixels = std::max(1, static_cast<int>(std::lround(p.min_segment_pixels * a)));
  p.detect_area_half_px *= a;
  p.false_positive_min_area_px *= a;
  p.false_positive_max_area_px *= a;
  p.spurious_max_gap_px *= std::sqrt(a);
  return p;
}

class Episode {
 public:
  Episode(const SearchScenario& s, const SearchEpisodeConfig& c, planning::SearchPlanner* planner)
      : s_(s),
        c_(c),
        intrinsics_(scaledIntrinsics(c.image_width, c.image_height)),
        rig_(makeRig(intrinsics_)),
        g2n_(makePipelineConfig(c), rig_),
        profile_(scaledProfile(c.noise, c.image_width, c.image_height)),
        emulator_(profile_, LabelSpace::psg(), s.seed * 7919 + 3),
        gt_(s.world->groundTruth()),
        T_base_camera_(sim::baseToCamera(c.camera_height_m, c.camera_pitch_deg)),
        target_class_id_(LabelSpace::psg().requireClass(s.target_class)),
        planner_(planner),
        context_(contextPlanner(c)),
        truth_context_(contextPlanner(c, true)) {
    const auto& occ = *s.occupancy;
    nav_ = planning::NavGrid(occ.origin(), occ.resolution(), occ.width(), occ.height());
    obstacle_.assign(static_cast<std::size_t>(occ.width()) * occ.height(), 0);
    seen_.assign(obstacle_.size(), 0);
    for (int y = 0; y < occ.height(); ++y) {
      for (int x = 0; x < occ.width(); ++x) {
        nav_.setBlocked(x, y, occ.blocked({x, y}));
        obstacle_[idx(x, y)] = occ.obstacle({x, y}) ? 1 : 0;
      }
    }
    sight_ = planning::NavGrid(occ.origin(), occ.resolution(), occ.width(), occ.height());
    for (int y = 0; y < occ.height(); ++y)
      for (int x = 0; x < occ.width(); ++x) sight_.setBlocked(x, y, obstacle_[idx(x, y)] != 0);
    view_.standoff_m = c.standoff_m;
    view_.max_view_m = c.inspect_range_m;
    view_.member_view_m = c.group_inspect_range_m;
    view_.weigh_coverage = c.weigh_viewpoints;
    view_.member_whole_footprint = c.member_whole_footprint;
    view_.speed_mps = c.motion.speed_mps;
    view_.look_time_s = c.heuristic.look_time_s;
    view_.group_look_fraction = c.heuristic.group_look_fraction;
    if (!planner_) {
      planning::HeuristicPlannerConfig hc = c.heuristic;
      hc.use_relations = c.use_relations;
      hc.speed_mps = c.motion.speed_mps;
      own_planner_ = std::make_unique<planning::HeuristicSearchPlanner>(
          planning::HeuristicPlanner(hc, planning::PriorTable::defaults()));
      planner_ = own_planner_.get();
    }
    xy_ = s.start_xy;
    yaw_ = s.start_yaw;
    if (const auto* t = s.world->find(s.target_instance)) target_xy_ = t->gt.centroid.head<2>();
  }

  SearchEpisodeResult run() {
    log("start at " + fmtXY(xy_) + ", target " + s_.target_class + " " +
        (c_.use_relations ? "with" : "without") + " relations, planner " + planner_->name());
    // Ground truth, for reading the log only (nothing below decides on it).
    if (const auto* t = s_.world->find(s_.target_instance)) {
      const auto* a = s_.world->find(s_.anchor_instance);
      log("(truth) target at " + fmtXY(t->gt.centroid.head<2>()) + ", " + s_.placement + " " +
          s_.anchor_class + (a ? " at " + fmtXY(a->gt.centroid.head<2>()) : std::string()));
    }
    point("start");
    keyframe("start");
    if (!found_) lookAround("look around");
    int passes = 0, idle_plans = 0;
    while (!found_ && !outOfTime()) {
      const std::size_t progress_before = inspected_.size() + r_.stops + r_.explorations;
      const planning::Plan plan = makePlan();
      if (found_ || outOfTime()) break;
      if (plan.empty()) {
        if (explore()) continue;
        if (passes++ == 0 && !inspected_.empty()) {
          log("everything inspected and explored: searching the known objects again");
          inspected_.clear();
          inspected_xy_.clear();
          continue;
        }
        log("nothing left to search");
        break;
      }
      execute(plan);
      const std::size_t progress_after = inspected_.size() + r_.stops + r_.explorations;
      idle_plans = progress_after == progress_before ? idle_plans + 1 : 0;
      if (idle_plans >= 2 && !found_) {
        log("plans make no progress: exploring");
        if (!explore()) break;
        idle_plans = 0;
      }
    }
    r_.success = found_;
    r_.time_s = now();
    r_.large_objects_in_graph = 0;
    for (const auto& [id, o] : g2n_.graph().objects())
      r_.large_objects_in_graph += o.is_large ? 1 : 0;
    r_.relations_in_graph = g2n_.graph().relations().size();
    countContextObjects();
    point(found_ ? "found" : "end");
    std::snprintf(buf, sizeof buf,
                  "%s after %.1f s (motion %.1f, look %.1f, planning %.1f), %zu keyframes",
                  found_ ? "found" : "not found", r_.time_s, r_.motion_s, r_.look_s, r_.planning_s,
                  r_.keyframes);
    log(buf);
    return std::move(r_);
  }

 private:
  static planning::HeuristicPlanner contextPlanner(const SearchEpisodeConfig& c,
                                                   bool relations = false) {
    planning::HeuristicPlannerConfig hc = c.heuristic;
    hc.use_relations = relations || c.use_relations;
    return planning::HeuristicPlanner(hc, planning::PriorTable::defaults());
  }
  static SensorRig makeRig(const PinholeIntrinsics& k) {
    SensorRig rig;
    rig.kind = SensorKind::kRgbd;
    rig.camera = k;
    return rig;
  }
  static PipelineConfig makePipelineConfig(const SearchEpisodeConfig& c) {
    PipelineConfig p;
    p.map.voxel_size_m = c.voxel_size_m;
    p.projector.pixel_stride = c.pixel_stride;
    p.graph.min_observations = c.min_observations;
    p.objects.min_voxels = c.min_voxels;
    if (c.context_min_voxels > 0) {
      const auto& priors = planning::PriorTable::defaults();
      for (const auto& target : priors.targets())
        for (const auto& [cls, boost] : priors.context(target))
          p.objects.min_voxels_by_class[cls] = c.context_min_voxels;
    }
    p.graph.small_object_evidence = c.small_object_evidence;
    p.graph.small_evidence_min_support = c.small_evidence_min_support;
    p.region_interval = c.region_interval;
    p.graph.geometry_only_predicates = c.geometry_only_predicates;
    return p;
  }
  std::size_t idx(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(nav_.width()) +
           static_cast<std::size_t>(x);
  }
  double now() const { return r_.motion_s + r_.look_s + r_.planning_s; }
  bool outOfTime() const { return now() >= c_.max_time_s; }
  void log(const std::string& line) {
    std::snprintf(buf, sizeof buf, "[%7.1f s] ", now());
    r_.log.push_back(buf + line);
  }
  void point(const std::string& event) { r_.trajectory.push_back({now(), xy_, yaw_, event}); }

  // ---- sensing ----
  void keyframe(const std::string& event) {
    const Isometry3 T_world_camera = makePoseXYYaw(xy_.x(), xy_.y(), 0.0, yaw_) * T_base_camera_;
    const KeyframeId id = next_id_++;
    const auto t0 = Clock::now();
    sim::RgbdSensorSpec spec;
    spec.intrinsics = intrinsics_;
    const sim::RgbdFrame frame = s_.renderer->renderRgbd(spec, T_world_camera, id, s_.seed);
    const sim::TrueFrame truth = sim::makeTrueFrame(frame, intrinsics_, T_world_camera, id);
    const sim::EmulationResult em = emulator_.emulateWithStats(truth, gt_);
    const auto t1 = Clock::now();
    r_.sim_wall_s += std::chrono::duration<double>(t1 - t0).count();
    ++r_.keyframes;
    since_dist_ = since_angle_ = 0.0;
    std::size_t target_px = 0;  // ground truth, for the log only
    for (int y = 0; y < frame.instance_ids.height(); ++y)
      for (int x = 0; x < frame.instance_ids.width(); ++x)
        target_px += frame.instance_ids(x, y) == s_.target_instance ? 1 : 0;
    // Found: the 2D graph names the target from close enough (found_range_m) to confirm it.
    const double target_dist = (target_xy_ - xy_).norm();
    bool far_detection = false;
    for (std::size_t i = 0; i < em.graph.segments.size(); ++i) {
      if (em.graph.segments[i].class_id == target_class_id_ && i < em.sources.size() &&
          em.sources[i].instance == s_.target_instance) {
        if (c_.found_range_m > 0 && target_dist > c_.found_range_m) {
          far_detection = true;
          continue;
        }
        found_ = true;
        r_.found_by = event;
      }
    }
    Keyframe kf;
    kf.id = id;
    kf.stamp = now();
    kf.T_world_sensor = T_world_camera;
    kf.rgb = frame.rgb;
    kf.depth = frame.depth_m;
    try {
      g2n_.addKeyframe(kf, em.graph);
    } catch (const std::invalid_argument& e) {
      log(std::string("keyframe rejected by the pipeline: ") + e.what());
    }
    r_.pipeline_wall_s += std::chrono::duration<double>(Clock::now() - t1).count();
    markSeen(T_world_camera);
    noteSightings();
    point(found_ ? "found" : event);
    if (found_) {
      std::snprintf(buf, sizeof buf, "target detected in keyframe %zu (%s), %.1f m away",
                    static_cast<std::size_t>(id), event.c_str(), target_dist);
      log(buf);
    } else if (far_detection) {
      std::snprintf(buf, sizeof buf,
                    "(truth) target detected in keyframe %zu (%s) from %.1f m: beyond the %.1f m "
                    "found range, not counted",
                    static_cast<std::size_t>(id), event.c_str(), target_dist, c_.found_range_m);
      log(buf);
    } else if (target_px > 0) {
      log("(truth) target shows " + std::to_string(target_px) + " px in keyframe " +
          std::to_string(id) + " (" + event + ") from " + fmtXY(xy_) + ", not detected");
    }
  }

  // 2D visibility sweep over the horizontal field of view, stopped by obstacles.
  void markSeen(const Isometry3& T_world_camera) {
    const Vec3 fwd = T_world_camera.linear() * Vec3::UnitZ();
    const double heading = std::atan2(fwd.y(), fwd.x());
    const double half_fov = std::atan2(0.5 * intrinsics_.width, intrinsics_.fx);
    const Vec2 o = T_world_camera.translation().head<2>();
    const double step = 0.5 * nav_.resolution();
    for (double a = -half_fov; a <= half_fov + 1e-9; a += 2.0 * M_PI / 180.0) {
      const Vec2 d(std::cos(heading + a), std::sin(heading + a));
      for (double t = 0; t <= c_.view_range_m; t += step) {
        const auto [x, y] = nav_.cellOf(o + t * d);
        if (!nav_.inside(x, y)) break;
        seen_[idx(x, y)] = 1;
        if (obstacle_[idx(x, y)]) break;
      }
    }
  }

  // Objects of the target class that the graph gained: a robot that has mapped its target goes to
  // it (the planner ranks sightings first).
  void noteSightings() {
    for (const auto& [id, o] : g2n_.graph().objects()) {
      if (o.class_name != s_.target_class || !sighted_.insert(id).second) continue;
      if (inspectedNow().count(id)) continue;
      new_sighting_ = true;
      if (r_.first_sighting_s < 0) r_.first_sighting_s = now();
      std::snprintf(buf, sizeof buf, "%s mapped at %s, %.1f m away", o.name.c_str(),
                    fmtXY(o.centroid.head<2>()).c_str(), (o.centroid.head<2>() - xy_).norm());
      log(buf);
    }
  }

  // ---- motion ----
  void turnTo(double yaw_goal, double& bucket) {
    double remaining = planning::wrapAngle(yaw_goal - yaw_);
    const double max_step = c_.keyframe_angle_deg * M_PI / 180.0;
    while (std::abs(remaining) > 1e-6 && !found_) {
      const double step = std::clamp(remaining, -max_step, max_step);
      yaw_ = planning::wrapAngle(yaw_ + step);
      remaining -= step;
      bucket += c_.motion.turnTime(step);
      since_angle_ += std::abs(step);
      if (since_angle_ >= max_step - 1e-9) keyframe("turn");
    }
  }

  void moveAlong(const std::vector<Vec2>& waypoints) {
    // A new sighting of the target class stops the drive: the robot replans and goes there.
    for (std::size_t k = 1; k < waypoints.size() && !found_ && !new_sighting_ && !outOfTime();
         ++k) {
      const Vec2 d = waypoints[k] - xy_;
      const double len = d.norm();
      if (len < 1e-6) continue;
      turnTo(std::atan2(d.y(), d.x()), r_.motion_s);
      if (found_) return;
      const Vec2 dir = d / len;
      double left = len;
      while (left > 1e-9 && !found_ && !new_sighting_) {
        const double step = std::min(left, c_.keyframe_distance_m - since_dist_);
        xy_ += dir * step;
        left -= step;
        since_dist_ += step;
        r_.motion_s += step / c_.motion.speed_mps;
        r_.path_length_m += step;
        if (since_dist_ >= c_.keyframe_distance_m - 1e-9) keyframe("move");
      }
      xy_ = found_ || new_sighting_ ? xy_ : waypoints[k];
    }
  }

  void lookAround(const std::string& why) {
    const double step = c_.keyframe_angle_deg * M_PI / 180.0;
    const int n = static_cast<int>(std::ceil(2.0 * M_PI / step - 1e-9));
    for (int i = 0; i < n && !found_; ++i) {
      yaw_ = planning::wrapAngle(yaw_ + step);
      r_.look_s += c_.motion.turnTime(step);
      keyframe(why);
    }
  }

  // Faces the points view by view (nearest turn first) and dwells once per view: points within
  // the middle of the field of view of one heading share a look.
  void lookAt(std::vector<Vec2> points) {
    const double half_view = 0.7 * std::atan2(0.5 * intrinsics_.width, intrinsics_.fx);
    while (!points.empty() && !found_) {
      std::vector<double> bearing(points.size());
      std::size_t best = 0;
      double best_turn = 1e9;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const Vec2 d = points[i] - xy_;
        bearing[i] = std::atan2(d.y(), d.x());
        const double t = std::abs(planning::wrapAngle(bearing[i] - yaw_));
        if (t < best_turn) best_turn = t, best = i;
      }
      // Centre the view on the nearest point's side of the group it starts.
      double lo = 0.0, hi = 0.0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const double rel = planning::wrapAngle(bearing[i] - bearing[best]);
        if (std::abs(rel) <= 2.0 * half_view) lo = std::min(lo, rel), hi = std::max(hi, rel);
      }
      const double span = hi - lo;
      double center = bearing[best];
      if (span <= 2.0 * half_view) {
        center = planning::wrapAngle(bearing[best] + 0.5 * (lo + hi));
      } else {
        const double toward = planning::wrapAngle(center - yaw_) >= 0 ? 1.0 : -1.0;
        center = planning::wrapAngle(center + toward * half_view);
      }
      turnTo(center, r_.look_s);
      if (found_) return;
      std::vector<Vec2> rest;
      for (std::size_t i = 0; i < points.size(); ++i) {
        if (std::abs(planning::wrapAngle(bearing[i] - center)) > half_view + 1e-9)
          rest.push_back(points[i]);
      }
      if (rest.size() == points.size())
        rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(best));
      points = std::move(rest);
      r_.look_s += c_.motion.look_dwell_s;
      keyframe("look");
    }
  }

  bool goTo(const Vec2& goal, const std::string& what) {
    const auto path = planning::planGridPath(nav_, xy_, goal, 1.5);
    if (!path) {
      log("no path to " + what + " " + fmtXY(goal));
      return false;
    }
    moveAlong(path->waypoints);
    return true;
  }

  // The sight grid: obstacles block sight, except the footprints of mapped objects lower than
  // the camera (it looks over tables and beds).
  planning::NavGrid sightGrid() const {
    planning::NavGrid g = sight_;
    for (const auto& [id, o] : g2n_.graph().objects()) {
      if (!o.is_large || o.aabb.max.z() >= c_.camera_height_m) continue;
      const auto [x0, y0] = g.cellOf(o.aabb.min.head<2>());
      const auto [x1, y1] = g.cellOf(o.aabb.max.head<2>());
      for (int y = std::max(0, y0); y <= std::min(g.height() - 1, y1); ++y)
        for (int x = std::max(0, x0); x <= std::min(g.width() - 1, x1); ++x)
          g.setBlocked(x, y, false);
    }
    return g;
  }

  // Where to stand to look at `objects` (the first is the stop's anchor): a free, reachable spot
  // that sees the anchor and as many of the others as possible (planning::rankViewpoints), near
  // the robot.
  std::optional<Vec2> standoff(const std::vector<const ObjectNode*>& objects,
                               const Vec2& fallback) {
    if (objects.empty()) return nav_.nearestFree(fallback, 2.0);
    std::vector<planning::ViewTarget> targets;
    for (const ObjectNode* o : objects) targets.push_back(planning::ViewTarget::of(*o));
    if (c_.weigh_viewpoints || c_.member_whole_footprint) {
      for (std::size_t i = 1; i < objects.size(); ++i)
        targets[i].part_of_anchor = context_.sameObject(*objects[i], *objects.front());
    }
    if (c_.weigh_viewpoints) {
      // Prior mass per object: class weight × the context factor the planner reads (relations
      // mode only); fragments of one physical object share its weight.
      const auto& priors = planning::PriorTable::defaults();
      const auto factors = context_.contextFactors(g2n_.graph(), s_.target_class);
      for (std::size_t i = 0; i < objects.size(); ++i) {
        double w = objects[i]->class_name == s_.target_class
                       ? 1.0
                       : priors.weight(s_.target_class, objects[i]->class_name);
        if (const auto it = factors.find(objects[i]->id); it != factors.end()) w *= it->second;
        std::size_t parts = 0;
        for (const ObjectNode* o : objects) parts += context_.sameObject(*o, *objects[i]) ? 1 : 0;
        targets[i].weight = w / static_cast<double>(std::max<std::size_t>(parts, 1));
      }
    }
    auto ranked = planning::rankViewpoints(nav_, sightGrid(), targets, xy_, view_);
    // A second look at an anchor stands elsewhere: what the first missed was probably hidden
    // behind the anchor itself (a bottle beside a refrigerator, seen from the other side).
    const ObjectNode& anchor = *objects.front();
    std::vector<Vec2> before;
    for (const auto& [cls, p] : viewpoints_used_)
      if (cls.first == anchor.class_name && (cls.second - anchor.centroid.head<2>()).norm() < 1.0)
        before.push_back(p);
    if (!before.empty()) {
      // Farthest from the earlier standing points first (in 0.5 m steps, then the usual order).
      auto apart = [&](const planning::Viewpoint& v) {
        double d = 1e9;
        for (const Vec2& p : before) d = std::min(d, (v.xy - p).norm());
        return v.sees_anchor ? std::floor(d / 0.5) : -1.0;
      };
      std::stable_sort(ranked.begin(), ranked.end(),
                       [&](const planning::Viewpoint& a, const planning::Viewpoint& b) {
                         return apart(a) > apart(b);
                       });
    }
    for (std::size_t i = 0; i < ranked.size() && i < 8; ++i) {
      if (planning::planGridPath(nav_, xy_, ranked[i].xy, 0.2)) {
        viewpoints_used_.push_back({{anchor.class_name, anchor.centroid.head<2>()}, ranked[i].xy});
        std::snprintf(buf, sizeof buf, "viewpoint %s sees %zu of %zu", fmtXY(ranked[i].xy).c_str(),
                      ranked[i].sees.size(), targets.size());
        log(buf);
        return ranked[i].xy;
      }
    }
    const ObjectNode& a = *objects.front();
    return nav_.nearestFree(a.centroid.head<2>(),
                            0.5 * std::hypot(a.aabb.size().x(), a.aabb.size().y()) + 2.0);
  }

  // ---- planning ----
  std::set<ObjectId> inspectedNow() const {
    std::set<ObjectId> out;
    for (const auto& [id, o] : g2n_.graph().objects()) {
      if (!o.is_large && o.class_name != s_.target_class) continue;
      if (inspected_.count(id)) {
        out.insert(id);
        continue;
      }
      for (const auto& [cls, p] : inspected_xy_) {
        if (cls == o.class_name && (o.centroid.head<2>() - p).norm() < 1.0) {
          out.insert(id);
          break;
        }
      }
    }
    return out;
  }

  void markInspected(const ObjectNode& o) {
    inspected_.insert(o.id);
    inspected_xy_.push_back({o.class_name, o.centroid.head<2>()});
  }

  std::set<ObjectId> largeIds() const {
    std::set<ObjectId> out;
    for (const auto& [id, o] : g2n_.graph().objects())
      if (o.is_large) out.insert(id);
    return out;
  }

  planning::Plan makePlan() {
    new_sighting_ = false;
    planning::SearchState st{s_.target_class, xy_, yaw_, inspectedNow()};
    if (planner_->name() != "heuristic") g2n_.updateRegions();
    const auto t0 = Clock::now();
    planning::PlanOutcome out = planner_->plan(g2n_.graph(), st);
    r_.planner_cpu_s +=
        std::chrono::duration<double>(Clock::now() - t0).count() - out.llm_latency_s;
    ++r_.plans;
    r_.planning_s += c_.planning_time_s;
    r_.llm_latency_s += out.llm_latency_s;
    if (out.source == "fallback-heuristic") ++r_.llm_fallbacks;
    planned_large_ = largeIds();
    planned_context_ = context_.contextFactors(g2n_.graph(), s_.target_class);
    std::snprintf(buf, sizeof buf, "plan %zu (%s): %zu steps over %zu large objects, %zu inspected",
                  r_.plans, out.source.c_str(), out.plan.steps.size(), planned_large_.size(),
                  st.inspected.size());
    log(buf);
    for (const auto& n : out.notes) log("  planner: " + n);
    logGraph();
    noteContext(out.plan);
    return std::move(out.plan);
  }

  // Ground truth, diagnostics only: the final graph's small context objects and how many of them
  // have a true object of their class beside them.
  void countContextObjects() {
    const auto& priors = planning::PriorTable::defaults();
    std::set<std::string> classes;
    for (const auto& target : priors.targets())
      for (const auto& [cls, boost] : priors.context(target)) classes.insert(cls);
    for (const auto& [id, o] : g2n_.graph().objects()) {
      if (o.is_large || !classes.count(o.class_name)) continue;
      ++r_.context_objects;
      for (const auto& w : s_.world->objects) {
        if (w.gt.class_name == o.class_name && (w.gt.centroid - o.centroid).norm() <= 0.5) {
          ++r_.context_objects_true;
          break;
        }
      }
    }
  }

  // The graph object over the true anchor's footprint (nearest its centre), for diagnostics.
  const ObjectNode* anchorInGraph() const {
    const auto* a = s_.world->find(s_.anchor_instance);
    if (!a) return nullptr;
    const ObjectNode* best = nullptr;
    double best_d = 1e9;
    for (const auto& [id, o] : g2n_.graph().objects()) {
      if (!o.is_large || o.class_name != s_.anchor_class) continue;
      if (footprintDistance(a->gt.aabb, o.centroid.head<2>()) > 0.3) continue;
      const double d = (o.centroid.head<2>() - a->gt.centroid.head<2>()).norm();
      if (d < best_d) best_d = d, best = &o;
    }
    return best;
  }
  static double footprintDistance(const Aabb& box, const Vec2& p) {
    const double dx = std::max({box.min.x() - p.x(), 0.0, p.x() - box.max.x()});
    const double dy = std::max({box.min.y() - p.y(), 0.0, p.y() - box.max.y()});
    return std::hypot(dx, dy);
  }

  // Ground truth, for the log and the diagnostics only: does this plan know the true anchor and
  // its context, and does it go there first?
  void noteContext(const planning::Plan& plan) {
    std::size_t first_nav = 0;
    while (first_nav < plan.steps.size() &&
           (plan.steps[first_nav].action != PlanAction::kNavigate || !plan.steps[first_nav].target))
      ++first_nav;
    const auto first = first_nav < plan.steps.size() ? stopObjects(plan, first_nav)
                                                     : std::vector<const ObjectNode*>{};
    if (found_ || (!first.empty() && first.front()->class_name == s_.target_class)) return;
    const auto* truth = s_.world->find(s_.anchor_instance);
    if (!truth) return;
    auto boosts = [&](const std::string& cls) {
      return planning::PriorTable::defaults().contextBoost(s_.target_class, cls) > 0 &&
             std::binary_search(s_.anchor_context.begin(), s_.anchor_context.end(), cls);
    };
    auto& k = r_.context;
    ++k.plans;
    std::set<std::string> nearby, related;
    for (const auto& [id, o] : g2n_.graph().objects())
      if (!o.is_large && boosts(o.class_name) &&
          footprintDistance(truth->gt.aabb, o.centroid.head<2>()) <= 1.5)
        nearby.insert(o.class_name);
    const ObjectNode* anchor = anchorInGraph();
    bool is_first = false;
    if (anchor) {
      ++k.anchor_mapped;
      for (const auto& c : truth_context_.contextClassesOf(g2n_.graph(), anchor->id))
        if (boosts(c)) related.insert(c);
      for (const ObjectNode* o : first)
        is_first = is_first || o->id == anchor->id || truth_context_.sameObject(*o, *anchor);
    }
    k.context_nearby += nearby.empty() ? 0 : 1;
    k.context_related += related.empty() ? 0 : 1;
    k.anchor_first += is_first ? 1 : 0;
    auto list = [](const std::set<std::string>& v) {
      std::string out;
      for (const auto& c : v) out += (out.empty() ? "" : ", ") + c;
      return out.empty() ? std::string("none") : out;
    };
    log("  (truth) anchor " + (anchor ? anchor->name : std::string("not mapped")) +
        "; its context in the graph nearby: " + list(nearby) + "; related to it: " + list(related) +
        "; first stop " + (is_first ? "is" : "is not") + " the anchor");
  }

  // The graph the plan saw: small objects and relations (what the relations mode can use).
  void logGraph() {
    const SceneGraph& g = g2n_.graph();
    std::string small;
    for (const auto& [id, o] : g.objects())
      if (!o.is_large) small += (small.empty() ? "" : ", ") + o.name;
    log("  graph: small objects: " + (small.empty() ? std::string("none") : small));
    std::string rels;
    for (const RelationEdge& r : g.relations()) {
      const ObjectNode* a = g.findObject(r.subject);
      const ObjectNode* b = g.findObject(r.object);
      if (!a || !b) continue;
      rels += (rels.empty() ? "" : "; ") + a->name + " " + r.predicate_name + " " + b->name;
    }
    log("  graph: relations: " + (rels.empty() ? std::string("none") : rels));
    std::string evidence;
    for (const auto& [id, o] : g.objects())
      for (const auto& e : o.small_objects)
        evidence += (evidence.empty() ? "" : "; ") + e.class_name + " " + e.predicate_name + " " +
                    o.name + " (" + std::to_string(e.support) + ")";
    if (!evidence.empty()) log("  graph: 2D small objects: " + evidence);
  }

  const ObjectNode* byName(const std::string& name) const {
    for (const auto& [id, o] : g2n_.graph().objects())
      if (o.name == name) return &o;
    return nullptr;
  }

  // Objects a stop is about: graph objects named in the following look step (or its comment);
  // else the large object nearest to the goal.
  std::vector<const ObjectNode*> stopObjects(const planning::Plan& plan,
                                             std::size_t nav_index) const {
    std::vector<const ObjectNode*> out;
    const Vec2 goal = *plan.steps[nav_index].target;
    auto add = [&](const ObjectNode* o) {
      if (o && std::find(out.begin(), out.end(), o) == out.end()) out.push_back(o);
    };
    if (nav_index + 1 < plan.steps.size() &&
        plan.steps[nav_index + 1].action == PlanAction::kLook) {
      const auto& look = plan.steps[nav_index + 1];
      for (const auto& n : look.objects) add(byName(n));
      for (const auto& [id, o] : g2n_.graph().objects()) {
        if (o.is_large && textNamesObject(look.comment, o.name)) add(&o);
      }
    }
    // A stop at a sighting of the target is about the sighting (it is the anchor).
    if (!out.empty() && out.front()->class_name == s_.target_class) return out;
    // The anchor (nearest to the goal) first.
    const ObjectNode* nearest = nullptr;
    double best = 1.5;
    for (const auto& [id, o] : g2n_.graph().objects()) {
      if (!o.is_large) continue;
      const double d = (o.centroid.head<2>() - goal).norm();
      if (d < best) best = d, nearest = &o;
    }
    if (!nearest) return out;
    std::vector<const ObjectNode*> ordered{nearest};
    for (const ObjectNode* o : out)
      if (o != nearest) ordered.push_back(o);
    return ordered;
  }

  void execute(const planning::Plan& plan) {
    std::vector<const ObjectNode*> pending;  // objects of the last navigate
    // Object pointers stay valid only while the graph does not change: keep ids and re-find.
    std::vector<ObjectId> pending_ids;
    for (std::size_t i = 0; i < plan.steps.size() && !found_ && !outOfTime(); ++i) {
      const auto& step = plan.steps[i];
      if (step.action == PlanAction::kNavigate) {
        if (!step.target) continue;
        const auto objs = stopObjects(plan, i);
        pending_ids.clear();
        for (const auto* o : objs) pending_ids.push_back(o->id);
        const auto goal = standoff(objs, *step.target);
        std::string what = objs.empty() ? "point" : objs.front()->name;
        if (!goal || !goTo(*goal, what)) {
          for (const ObjectId id : pending_ids)
            if (const auto* o = g2n_.graph().findObject(id)) markInspected(*o);
          continue;
        }
        if (new_sighting_ && !found_) {
          log("a " + s_.target_class + " is in the map now: replanning");
          return;
        }
        ++r_.stops;
        point("stop");
        log("at " + what + " " + fmtXY(xy_));
        if (i + 1 >= plan.steps.size() || plan.steps[i + 1].action != PlanAction::kLook) {
          lookAtPending(pending_ids);
        }
      } else {
        lookAtPending(pending_ids, &step);
        pending_ids.clear();
        if (found_) return;
        // New large objects since this plan was made: replan with them.
        const auto now_large = largeIds();
        std::size_t fresh = 0;
        for (const ObjectId id : now_large) fresh += planned_large_.count(id) ? 0 : 1;
        if (fresh > 0) {
          log("graph grew by " + std::to_string(fresh) + " large objects: replanning");
          return;
        }
        if (contextChanged()) {
          log("relational context changed: replanning");
          return;
        }
      }
    }
  }

  // New or stronger co-occurrence evidence (a laptop now seen on a table) since the plan: only
  // in the relations mode, where the planner can read it.
  bool contextChanged() const {
    for (const auto& [id, f] : context_.contextFactors(g2n_.graph(), s_.target_class)) {
      const auto it = planned_context_.find(id);
      if ((it == planned_context_.end() || f > it->second + 1e-9) && !inspectedNow().count(id))
        return true;
    }
    return false;
  }

  void lookAtPending(const std::vector<ObjectId>& ids, const planning::PlanStep* look = nullptr) {
    std::vector<Vec2> points;
    std::vector<ObjectId> seen_ids;
    for (const ObjectId id : ids) {
      if (const auto* o = g2n_.graph().findObject(id)) {
        points.push_back(o->centroid.head<2>());
        seen_ids.push_back(id);
      }
    }
    if (look) {
      for (const auto& n : look->objects) {
        if (const auto* o = byName(n);
            o && std::find(seen_ids.begin(), seen_ids.end(), o->id) == seen_ids.end()) {
          points.push_back(o->centroid.head<2>());
          seen_ids.push_back(o->id);
        }
      }
    }
    if (points.empty()) {
      lookAround("look around");
    } else {
      lookAt(points);
    }
    // A look inspects the stop's anchor and those of the other objects the robot can see from
    // where it stands; the rest stay candidates (after two looks that missed one, it counts as
    // inspected so the plan cannot loop).
    std::string names, missed;
    const planning::NavGrid sight = sightGrid();
    for (std::size_t k = 0; k < seen_ids.size(); ++k) {
      const auto* o = g2n_.graph().findObject(seen_ids[k]);
      if (!o) continue;
      const std::string item = o->name + " " + fmtXY(o->centroid.head<2>());
      // A sighting of the target that a close look did not confirm gets a second look (from
      // elsewhere) before it counts as a false detection.
      const bool sighting = o->class_name == s_.target_class;
      planning::ViewTarget vt = planning::ViewTarget::of(*o);
      if (c_.weigh_viewpoints || c_.member_whole_footprint) {
        const auto* anchor = g2n_.graph().findObject(seen_ids.front());
        vt.part_of_anchor = k > 0 && anchor && context_.sameObject(*o, *anchor);
      }
      if ((k > 0 || sighting) && (sighting || !planning::inspects(sight, xy_, vt, false, view_)) &&
          ++missed_[o->id] < 2) {
        missed += (missed.empty() ? "" : ", ") + item;
        continue;
      }
      markInspected(*o);
      names += (names.empty() ? "" : ", ") + item;
    }
    log("inspected " + (names.empty() ? std::string("nothing") : names) +
        (missed.empty() ? std::string() : "; not in view: " + missed));
  }

  // Unseen free space worth a trip (a frontier with unseen area behind it), then a look around.
  // Among the reachable candidates the one with the most unseen free space within 1 m per metre
  // of travel wins, so small unseen pockets do not pull the robot away from an unseen room.
  bool explore() {
    std::vector<int> depth(seen_.size(), -1);
    std::deque<std::pair<int, int>> q;
    auto start = nav_.nearestFree(xy_, 1.0);
    if (!start) return false;
    const auto [fx, fy] = nav_.cellOf(*start);
    q.push_back({fx, fy});
    depth[idx(fx, fy)] = 0;
    auto unseenAround = [&](int x, int y, int r) {
      int n = 0;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
          if (nav_.inside(x + dx, y + dy) && !nav_.blocked(x + dx, y + dy) &&
              !seen_[idx(x + dx, y + dy)])
            ++n;
      return n;
    };
    const int r_cells = std::max(2, static_cast<int>(std::lround(1.0 / nav_.resolution())));
    double best_score = 0.0;
    std::optional<std::pair<int, int>> best;
    while (!q.empty()) {
      const auto [x, y] = q.front();
      q.pop_front();
      if (!seen_[idx(x, y)] && unseenAround(x, y, 2) >= 8) {
        const double dist_m = depth[idx(x, y)] * nav_.resolution();
        const double score = unseenAround(x, y, r_cells) / (dist_m + 2.0);
        if (score > best_score) best_score = score, best = std::make_pair(x, y);
      }
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if ((!dx && !dy) || nav_.blocked(nx, ny) || depth[idx(nx, ny)] >= 0) continue;
          depth[idx(nx, ny)] = depth[idx(x, y)] + 1;
          q.push_back({nx, ny});
        }
      }
    }
    if (!best) return false;
    const auto [x, y] = *best;
    const Vec2 goal = nav_.centerOf(x, y);
    ++r_.explorations;
    log("exploring unseen space at " + fmtXY(goal));
    if (!goTo(goal, "frontier")) {
      // Unreachable: mark it seen so it is not chosen again.
      seen_[idx(x, y)] = 1;
      return true;
    }
    if (!found_ && !new_sighting_) lookAround("explore");
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx)
        if (nav_.inside(x + dx, y + dy)) seen_[idx(x + dx, y + dy)] = 1;
    return true;
  }

  const SearchScenario& s_;
  SearchEpisodeConfig c_;
  PinholeIntrinsics intrinsics_;
  SensorRig rig_;
  Graph2Nav g2n_;
  sim::NoiseProfile profile_;
  sim::PsgEmulator emulator_;
  io::GroundTruth gt_;
  Isometry3 T_base_camera_;
  ClassId target_class_id_;
  planning::SearchPlanner* planner_;
  std::unique_ptr<planning::SearchPlanner> own_planner_;
  planning::NavGrid nav_, sight_;
  planning::ViewpointConfig view_;
  std::map<ObjectId, int> missed_;  // looks that did not see a covered object
  // Where the robot stood to look at an anchor (class, position): a second look stands elsewhere.
  std::vector<std::pair<std::pair<std::string, Vec2>, Vec2>> viewpoints_used_;
  std::vector<std::uint8_t> obstacle_, seen_;
  Vec2 xy_ = Vec2::Zero();
  double yaw_ = 0.0;
  Vec2 target_xy_ = Vec2::Zero();  // ground truth: only for the found check and the log
  double since_dist_ = 0.0, since_angle_ = 0.0;
  KeyframeId next_id_ = 1;
  bool found_ = false;
  std::set<ObjectId> sighted_;  // target-class graph objects already noted
  bool new_sighting_ = false;   // one since the last plan: stop driving and replan
  std::set<ObjectId> inspected_;
  std::vector<std::pair<std::string, Vec2>> inspected_xy_;
  std::set<ObjectId> planned_large_;
  planning::HeuristicPlanner context_;        // reads the relational context for the replan check
  planning::HeuristicPlanner truth_context_;  // relations on: the diagnostics' context reader
  std::map<ObjectId, double> planned_context_;
  SearchEpisodeResult r_;
};

}  // namespace

SearchEpisodeResult runSearchEpisode(const SearchScenario& scenario,
                                     const SearchEpisodeConfig& config,
                                     planning::SearchPlanner* planner) {
  config.validate();
  if (!scenario.world || !scenario.renderer || !scenario.occupancy) {
    throw std::invalid_argument("runSearchEpisode: scenario has no built world");
  }
  Episode e(scenario, config, planner);
  return e.run();
}

}  // namespace g2n::experiments
