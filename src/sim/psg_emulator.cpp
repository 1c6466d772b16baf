#include "g2n/sim/psg_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "psg_rng.hpp"

namespace g2n::sim {

using detail::hashKey;
using detail::PsgRng;
using detail::RngPurpose;

EmulationStats& EmulationStats::operator+=(const EmulationStats& o) {
  visible_things += o.visible_things;
  detected_things += o.detected_things;
  confused_things += o.confused_things;
  bled_things += o.bled_things;
  fragments += o.fragments;
  false_positives += o.false_positives;
  visible_stuff_classes += o.visible_stuff_classes;
  detected_stuff_classes += o.detected_stuff_classes;
  true_relations_visible += o.true_relations_visible;
  true_relations_emitted += o.true_relations_emitted;
  true_relations_correct += o.true_relations_correct;
  true_relations_appearing += o.true_relations_appearing;
  true_relations_appearing_correct += o.true_relations_appearing_correct;
  predicate_confusions += o.predicate_confusions;
  spurious_relations += o.spurious_relations;
  relations_emitted += o.relations_emitted;
  return *this;
}

PsgEmulator::PsgEmulator(const NoiseProfile& profile, const LabelSpace& labels, std::uint64_t seed)
    : profile_(profile), labels_(labels), seed_(seed) {
  profile_.validate();
  const std::string where = "PsgEmulator: noise profile '" + profile_.name + "'";
  resolved_.class_confusions.assign(labels_.numClasses(), {});
  for (std::size_t i = 0; i < profile_.class_confusions.size(); ++i) {
    const ClassConfusion& c = profile_.class_confusions[i];
    const auto a = labels_.classId(c.a);
    const auto b = labels_.classId(c.b);
    if (!a || !b) {
      throw std::invalid_argument(where + " class_confusions[" + std::to_string(i) + "]: class '" +
                                  (a ? c.b : c.a) + "' is not in the label space");
    }
    resolved_.class_confusions[static_cast<std::size_t>(*a)].emplace_back(*b, c.probability);
    resolved_.class_confusions[static_cast<std::size_t>(*b)].emplace_back(*a, c.probability);
  }
  for (std::size_t c = 0; c < resolved_.class_confusions.size(); ++c) {
    double total = profile_.random_class_probability;
    for (const auto& [other, p] : resolved_.class_confusions[c]) total += p;
    if (total > 1.0) {
      throw std::invalid_argument(where + " class_confusions: confusion probabilities of class '" +
                                  labels_.className(static_cast<ClassId>(c)) + "' sum to " +
                                  std::to_string(total) + " > 1");
    }
  }
  resolved_.predicate_confusions.assign(labels_.numPredicates(), {});
  for (std::size_t i = 0; i < profile_.predicate_confusions.size(); ++i) {
    const PredicateConfusion& c = profile_.predicate_confusions[i];
    const auto a = labels_.predicateId(c.a);
    const auto b = labels_.predicateId(c.b);
    if (!a || !b) {
      throw std::invalid_argument(where + " predicate_confusions[" + std::to_string(i) +
                                  "]: predicate '" + (a ? c.b : c.a) +
                                  "' is not in the label space");
    }
    resolved_.predicate_confusions[static_cast<std::size_t>(*a)].emplace_back(*b, c.probability);
    resolved_.predicate_confusions[static_cast<std::size_t>(*b)].emplace_back(*a, c.probability);
  }
  for (std::size_t p = 0; p < resolved_.predicate_confusions.size(); ++p) {
    double total = 0.0;
    for (const auto& [other, prob] : resolved_.predicate_confusions[p]) total += prob;
    // The viewpoint gain may scale these up to (1 + gain); the draw clamps the total at 1.
    if (total > 1.0) {
      throw std::invalid_argument(where + " predicate_confusions: probabilities of predicate '" +
                                  labels_.predicateName(static_cast<PredicateId>(p)) + "' sum to " +
                                  std::to_string(total) + " > 1");
    }
  }
  for (std::size_t i = 0; i < profile_.spurious_predicates.size(); ++i) {
    const auto p = labels_.predicateId(profile_.spurious_predicates[i]);
    if (!p) {
      throw std::invalid_argument(where + " spurious_predicates[" + std::to_string(i) +
                                  "]: predicate '" + profile_.spurious_predicates[i] +
                                  "' is not in the label space");
    }
    resolved_.spurious_predicates.push_back(*p);
  }
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::int32_t kNone = -1;

// One true object seen in the frame.
struct LocalObject {
  std::size_t gt = 0;  // index into gt.objects
  std::uint64_t instance = 0;
  ClassId true_class = kNoClass;
  bool thing = true;  // the true class is a thing
  int pixels = 0;
  int umin = std::numeric_limits<int>::max(), vmin = std::numeric_limits<int>::max();
  int umax = -1, vmax = -1;
  float median_depth = 0.0f;
  double distance_m = 0.0;
  double truncated = 0.0;   // share of the projected box outside the image
  double visibility = 1.0;  // occlusion measure for relations, in [0, 1]
  double f_area = 1.0;
  bool visible = false;
  // decisions
  bool detected = false;
  ClassId emitted = kNoClass;
  int shift_px = 0;
  bool bleed = false;
  double bleed_radius_px = 0.0;
  double bleed_dir_u = 1.0, bleed_dir_v = 0.0;
  bool fragment = false;
  std::int32_t segment = kNone;  // main working segment
};

struct WorkSegment {
  ClassId class_id = kNoClass;
  std::uint64_t instance = 0;  // 0 = false positive
  ClassId true_class = kNoClass;
  bool fragment = false;
  double f_area = 1.0;
  std::uint64_t score_key = 0;
  int pixels = 0;
  int umin = std::numeric_limits<int>::max(), vmin = std::numeric_limits<int>::max();
  int umax = -1, vmax = -1;
  std::int32_t out_index = kNone;
};

struct Roi {
  int u0 = 0, v0 = 0, u1 = -1, v1 = -1;  // inclusive
  int width() const { return u1 - u0 + 1; }
  int height() const { return v1 - v0 + 1; }
};

Roi expandedRoi(const LocalObject& o, int margin, int w, int h) {
  return Roi{std::max(0, o.umin - margin), std::max(0, o.vmin - margin),
             std::min(w - 1, o.umax + margin), std::min(h - 1, o.vmax + margin)};
}

// Chamfer (3-4) distance, in units of 1/3 pixel, from every ROI pixel to the nearest seed.
void chamferDistance(std::vector<std::int32_t>& dist, int w, int h) {
  const std::int32_t big = std::numeric_limits<std::int32_t>::max() / 4;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      std::int32_t& d = dist[static_cast<std::size_t>(v * w + u)];
      if (d == 0) continue;
      std::int32_t best = big;
      if (u > 0) best = std::min(best, dist[static_cast<std::size_t>(v * w + u - 1)] + 3);
      if (v > 0) {
        const std::size_t up = static_cast<std::size_t>((v - 1) * w + u);
        best = std::min(best, dist[up] + 3);
        if (u > 0) best = std::min(best, dist[up - 1] + 4);
        if (u + 1 < w) best = std::min(best, dist[up + 1] + 4);
      }
      d = std::min(d, best);
    }
  }
  for (int v = h - 1; v >= 0; --v) {
    for (int u = w - 1; u >= 0; --u) {
      std::int32_t& d = dist[static_cast<std::size_t>(v * w + u)];
      if (d == 0) continue;
      std::int32_t best = d;
      if (u + 1 < w) best = std::min(best, dist[static_cast<std::size_t>(v * w + u + 1)] + 3);
      if (v + 1 < h) {
        const std::size_t down = static_cast<std::size_t>((v + 1) * w + u);
        best = std::min(best, dist[down] + 3);
        if (u + 1 < w) best = std::min(best, dist[down + 1] + 4);
        if (u > 0) best = std::min(best, dist[down - 1] + 4);
      }
      d = best;
    }
  }
}

double clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }

std::uint64_t tripleKey(std::size_t s, std::size_t o, PredicateId p) {
  return (static_cast<std::uint64_t>(s) << 40) | (static_cast<std::uint64_t>(o) << 20) |
         static_cast<std::uint64_t>(p);
}

// Per-thread scratch images, reused between calls: allocating (and page-faulting) a few MB per
// frame cost more than the emulation itself.
struct Scratch {
  std::vector<std::int32_t> local_of;
  std::vector<std::int32_t> owner;
  std::vector<float> owner_depth;
  std::vector<std::int32_t> dist;
  std::vector<float> depth_samples;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// At most this many depth samples per object for its median.
constexpr int kDepthSamples = 256;

std::uint64_t pairKey(std::uint64_t a, std::uint64_t b) {
  return a < b ? hashKey(a, b) : hashKey(b, a);
}

}  // namespace

PanopticGraph2D PsgEmulator::emulate(const TrueFrame& frame, const io::GroundTruth& gt) const {
  return emulateWithStats(frame, gt).graph;
}

EmulationResult PsgEmulator::emulateWithStats(const TrueFrame& frame,
                                              const io::GroundTruth& gt) const {
  const NoiseProfile& P = profile_;
  const std::string where = "PsgEmulator: frame " + std::to_string(frame.frame);
  const int W = frame.camera.width();
  const int H = frame.camera.height();
  if (!frame.instance_ids.sameSize(W, H)) {
    throw std::invalid_argument(
        where + ": instance_ids is " + std::to_string(frame.instance_ids.width()) + "x" +
        std::to_string(frame.instance_ids.height()) + " but the camera is " + std::to_string(W) +
        "x" + std::to_string(H));
  }
  if (!frame.depth_m.sameSize(W, H)) {
    throw std::invalid_argument(where + ": depth_m is " + std::to_string(frame.depth_m.width()) +
                                "x" + std::to_string(frame.depth_m.height()) +
                                " but the camera is " + std::to_string(W) + "x" +
                                std::to_string(H));
  }
  requireValidPose(frame.T_world_camera, where + ": T_world_camera");

  std::unordered_map<std::uint64_t, std::size_t> gt_index;
  gt_index.reserve(gt.objects.size() * 2);
  for (std::size_t i = 0; i < gt.objects.size(); ++i) {
    if (!gt_index.emplace(gt.objects[i].instance, i).second) {
      throw std::invalid_argument(where + ": gt.objects[" + std::to_string(i) +
                                  "]: duplicate instance " +
                                  std::to_string(gt.objects[i].instance));
    }
    if (!labels_.validClass(gt.objects[i].class_id)) {
      throw std::invalid_argument(where + ": gt.objects[" + std::to_string(i) +
                                  "].class_id: unknown class " +
                                  std::to_string(gt.objects[i].class_id));
    }
  }
  for (std::size_t i = 0; i < gt.relations.size(); ++i) {
    const io::GtRelation& r = gt.relations[i];
    for (const std::uint64_t inst : {r.subject, r.object}) {
      if (!gt_index.count(inst)) {
        throw std::invalid_argument(where + ": gt.relations[" + std::to_string(i) +
                                    "] names instance " + std::to_string(inst) +
                                    " that gt.objects lacks");
      }
    }
    if (!labels_.validPredicate(r.predicate)) {
      throw std::invalid_argument(where + ": gt.relations[" + std::to_string(i) +
                                  "].predicate: unknown predicate " + std::to_string(r.predicate));
    }
  }

  // ---- scan the true images ----
  const std::size_t N = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  Scratch& scr = scratch();
  std::vector<std::int32_t>& local_of = scr.local_of;
  local_of.assign(N, kNone);
  std::vector<LocalObject> locals;
  std::unordered_map<std::uint32_t, std::int32_t> local_index;
  {
    const std::uint32_t* ids = frame.instance_ids.data();
    const float* depth = frame.depth_m.data();
    std::uint32_t last_id = 0;
    std::int32_t last_local = kNone;
    for (int v = 0; v < H; ++v) {
      const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
      // Runs of one id: one lookup and one bounding-box update per run.
      for (int u = 0; u < W;) {
        const std::uint32_t id = ids[row + static_cast<std::size_t>(u)];
        int end = u + 1;
        while (end < W && ids[row + static_cast<std::size_t>(end)] == id) ++end;
        if (id == 0) {
          u = end;
          continue;
        }
        if (id != last_id || last_local == kNone) {
          auto it = local_index.find(id);
          if (it == local_index.end()) {
            const auto g = gt_index.find(id);
            if (g == gt_index.end()) {
              throw std::invalid_argument(where + ": pixel (" + std::to_string(u) + ", " +
                                          std::to_string(v) + ") has instance id " +
                                          std::to_string(id) + " that gt.objects lacks");
            }
            LocalObject o;
            o.gt = g->second;
            o.instance = id;
            o.true_class = gt.objects[g->second].class_id;
            o.thing = labels_.isThing(o.true_class);
            it = local_index.emplace(id, static_cast<std::int32_t>(locals.size())).first;
            locals.push_back(std::move(o));
          }
          last_id = id;
          last_local = it->second;
        }
        LocalObject& o = locals[static_cast<std::size_t>(last_local)];
        std::fill(local_of.begin() + static_cast<std::ptrdiff_t>(row) + u,
                  local_of.begin() + static_cast<std::ptrdiff_t>(row) + end, last_local);
        o.pixels += end - u;
        o.umin = std::min(o.umin, u);
        o.umax = std::max(o.umax, end - 1);
        o.vmin = std::min(o.vmin, v);
        o.vmax = std::max(o.vmax, v);
        u = end;
      }
    }
    // Median depth from a strided sample of each object's pixels.
    std::vector<int> stride(locals.size()), offset(locals.size() + 1, 0),
        countdown(locals.size(), 0);
    for (std::size_t i = 0; i < locals.size(); ++i) {
      stride[i] = std::max(1, locals[i].pixels / kDepthSamples);
      offset[i + 1] = offset[i] + locals[i].pixels / stride[i] + 1;
    }
    std::vector<float>& samples = scr.depth_samples;
    samples.resize(static_cast<std::size_t>(offset.back()));
    std::vector<int> filled(locals.size(), 0);
    for (std::size_t p = 0; p < N; ++p) {
      const std::int32_t l = local_of[p];
      if (l == kNone) continue;
      const auto li = static_cast<std::size_t>(l);
      if (countdown[li]-- > 0) continue;
      countdown[li] = stride[li] - 1;
      const float d = depth[p];
      if (std::isfinite(d) && d > 0.0f && filled[li] < offset[li + 1] - offset[li]) {
        samples[static_cast<std::size_t>(offset[li] + filled[li]++)] = d;
      }
    }
    for (std::size_t i = 0; i < locals.size(); ++i) {
      if (filled[i] == 0) continue;
      const auto first = samples.begin() + offset[i];
      const auto mid = first + filled[i] / 2;
      std::nth_element(first, mid, first + filled[i]);
      locals[i].median_depth = *mid;
    }
  }
  // Process objects in instance order so that nothing depends on the pixel scan order.
  std::vector<std::size_t> by_instance(locals.size());
  for (std::size_t i = 0; i < locals.size(); ++i) by_instance[i] = i;
  std::sort(by_instance.begin(), by_instance.end(),
            [&](std::size_t a, std::size_t b) { return locals[a].instance < locals[b].instance; });

  const Isometry3 T_camera_world = frame.T_world_camera.inverse();
  const Vec3 camera_position_W = frame.T_world_camera.translation();
  const PinholeIntrinsics& K = frame.camera.intrinsics();

  EmulationResult result;
  EmulationStats& stats = result.stats;
  const std::uint64_t fid = frame.frame;

  // ---- per-object geometry and decisions ----
  std::map<ClassId, int> stuff_pixels_by_class;
  for (const std::size_t li : by_instance) {
    LocalObject& o = locals[li];
    const io::GtObject& g = gt.objects[o.gt];
    o.distance_m = (T_camera_world * g.centroid).norm();
    // Projected 3D box: truncation (share outside the image) and occlusion (share of the in-image
    // box the true pixels cover).
    double bu0 = std::numeric_limits<double>::max(), bv0 = bu0, bu1 = -bu0, bv1 = -bu0;
    for (int c = 0; c < 8; ++c) {
      const Vec3 corner_W((c & 1) ? g.aabb.max.x() : g.aabb.min.x(),
                          (c & 2) ? g.aabb.max.y() : g.aabb.min.y(),
                          (c & 4) ? g.aabb.max.z() : g.aabb.min.z());
      const Vec3 p_C = T_camera_world * corner_W;
      const double z = std::max(p_C.z(), 0.05);
      const double u = K.fx * p_C.x() / z + K.cx;
      const double v = K.fy * p_C.y() / z + K.cy;
      bu0 = std::min(bu0, u);
      bu1 = std::max(bu1, u);
      bv0 = std::min(bv0, v);
      bv1 = std::max(bv1, v);
    }
    const double box_area = std::max(1.0, (bu1 - bu0) * (bv1 - bv0));
    const double iu = std::max(0.0, std::min(bu1, W - 0.5) - std::max(bu0, -0.5));
    const double iv = std::max(0.0, std::min(bv1, H - 0.5) - std::max(bv0, -0.5));
    const double in_area = std::max(1.0, iu * iv);
    o.truncated = clamp01(1.0 - (iu * iv) / box_area);
    o.visibility = o.thing ? clamp01(o.pixels / (in_area * P.relation_full_visibility)) : 1.0;
    o.visible = o.pixels >= P.visible_min_pixels;
    if (!o.thing) stuff_pixels_by_class[o.true_class] += o.pixels;
    o.f_area = (P.detect_area_half_px <= 0.0)
                   ? 1.0
                   : 1.0 / (1.0 + std::pow(P.detect_area_half_px / std::max(1, o.pixels),
                                           P.detect_area_slope));
  }

  // Stuff detection is per class (PSG: one segment per stuff class per image).
  std::map<ClassId, bool> stuff_detected;
  for (const auto& [cls, pixels] : stuff_pixels_by_class) {
    const bool visible = pixels >= P.visible_min_pixels;
    PsgRng rng(seed_, fid, RngPurpose::kStuffDetect, static_cast<std::uint64_t>(cls));
    const bool detected = visible && rng.bernoulli(P.stuff_detect_p);
    stuff_detected[cls] = detected;
    if (visible) ++stats.visible_stuff_classes;
  }

  for (const std::size_t li : by_instance) {
    LocalObject& o = locals[li];
    if (o.thing) {
      if (o.visible) ++stats.visible_things;
      double p = 0.0;
      if (o.visible) {
        const double f_range = (P.detect_range_half_m <= 0.0)
                                   ? 1.0
                                   : 1.0 / (1.0 + std::pow(o.distance_m / P.detect_range_half_m,
                                                           P.detect_range_slope));
        const double f_trunc = 1.0 - P.detect_truncation_penalty * o.truncated;
        p = P.detect_p_max * o.f_area * f_range * f_trunc;
      }
      PsgRng rng(seed_, fid, RngPurpose::kDetect, o.instance);
      o.detected = rng.bernoulli(p);
    } else {
      o.detected = stuff_detected[o.true_class];
    }
    if (!o.detected) continue;

    // Label: pair confusions first, then a random other thing class.
    o.emitted = o.true_class;
    {
      PsgRng rng(seed_, fid, RngPurpose::kLabel, o.instance);
      double u = rng.uniform();
      bool done = false;
      for (const auto& [other, prob] :
           resolved_.class_confusions[static_cast<std::size_t>(o.true_class)]) {
        if (u < prob) {
          o.emitted = other;
          done = true;
          break;
        }
        u -= prob;
      }
      if (!done && o.thing && u < P.random_class_probability && labels_.numThingClasses() > 1) {
        const std::size_t k = rng.index(labels_.numThingClasses() - 1);
        ClassId c = static_cast<ClassId>(k);
        if (c >= o.true_class) ++c;  // any thing class but the true one
        o.emitted = c;
      }
    }
    if (!o.thing) continue;  // stuff keeps its true extent; thing boundaries cover its edges
    {
      PsgRng rng(seed_, fid, RngPurpose::kBoundary, o.instance);
      o.shift_px = static_cast<int>(
          std::lround(P.boundary_shift_mean_px + P.boundary_shift_sigma_px * rng.normal()));
    }
    {
      PsgRng rng(seed_, fid, RngPurpose::kBleed, o.instance);
      o.bleed = rng.bernoulli(P.bleed_probability);
      const double angle = rng.uniform(0.0, 6.283185307179586);
      o.bleed_dir_u = std::cos(angle);
      o.bleed_dir_v = std::sin(angle);
      o.bleed_radius_px = P.bleed_width_frac * std::sqrt(static_cast<double>(o.pixels));
      if (o.bleed_radius_px < 1.0) o.bleed = false;
    }
    {
      PsgRng rng(seed_, fid, RngPurpose::kFragment, o.instance);
      o.fragment = rng.bernoulli(P.fragment_probability);
    }
  }

  // ---- working segments ----
  std::vector<WorkSegment> segs;
  std::map<ClassId, std::int32_t> stuff_segment_of_class;
  for (const std::size_t li : by_instance) {
    LocalObject& o = locals[li];
    if (!o.detected) continue;
    if (labels_.isStuff(o.emitted)) {
      auto it = stuff_segment_of_class.find(o.emitted);
      if (it != stuff_segment_of_class.end()) {
        o.segment = it->second;
        continue;
      }
      stuff_segment_of_class[o.emitted] = static_cast<std::int32_t>(segs.size());
    }
    WorkSegment s;
    s.class_id = o.emitted;
    s.instance = o.instance;
    s.true_class = o.true_class;
    s.f_area = o.thing ? o.f_area : 1.0;
    s.score_key = o.instance;
    o.segment = static_cast<std::int32_t>(segs.size());
    segs.push_back(s);
  }

  // ---- paint: true pixels, then mask errors from far to near ----
  std::vector<std::int32_t>& owner = scr.owner;
  std::vector<float>& owner_depth = scr.owner_depth;
  owner.assign(N, kNone);
  owner_depth.assign(N, kInf);
  for (std::size_t p = 0; p < N; ++p) {
    const std::int32_t l = local_of[p];
    if (l == kNone) continue;
    const LocalObject& o = locals[static_cast<std::size_t>(l)];
    if (!o.detected) continue;
    owner[p] = o.segment;
    owner_depth[p] = o.thing ? o.median_depth : kInf;
  }

  std::vector<std::size_t> far_to_near;
  for (const std::size_t li : by_instance) {
    const LocalObject& o = locals[li];
    if (o.detected && o.thing && (o.shift_px != 0 || o.bleed)) far_to_near.push_back(li);
  }
  std::stable_sort(far_to_near.begin(), far_to_near.end(), [&](std::size_t a, std::size_t b) {
    return locals[a].median_depth > locals[b].median_depth;
  });

  const float* true_depth = frame.depth_m.data();
  std::vector<std::int32_t>& dist = scr.dist;
  std::vector<std::size_t> bled_objects;
  for (const std::size_t li : far_to_near) {
    const LocalObject& o = locals[li];
    const auto self = static_cast<std::int32_t>(li);
    if (o.shift_px < 0) {
      // Erosion: distance from the mask's pixels to the nearest non-mask pixel of the ROI.
      const Roi roi = expandedRoi(o, 1, W, H);
      dist.assign(static_cast<std::size_t>(roi.width()) * static_cast<std::size_t>(roi.height()),
                  std::numeric_limits<std::int32_t>::max() / 4);
      bool any_seed = false;
      for (int v = roi.v0; v <= roi.v1; ++v) {
        for (int u = roi.u0; u <= roi.u1; ++u) {
          if (local_of[static_cast<std::size_t>(v * W + u)] != self) {
            dist[static_cast<std::size_t>((v - roi.v0) * roi.width() + (u - roi.u0))] = 0;
            any_seed = true;
          }
        }
      }
      if (any_seed) {
        chamferDistance(dist, roi.width(), roi.height());
        const std::int32_t limit = 3 * (-o.shift_px);
        for (int v = roi.v0; v <= roi.v1; ++v) {
          for (int u = roi.u0; u <= roi.u1; ++u) {
            const std::size_t p = static_cast<std::size_t>(v * W + u);
            const std::int32_t d =
                dist[static_cast<std::size_t>((v - roi.v0) * roi.width() + (u - roi.u0))];
            if (d > 0 && d <= limit && owner[p] == o.segment && local_of[p] == self) {
              owner[p] = kNone;
              owner_depth[p] = kInf;
            }
          }
        }
      }
    }
    const int grow = std::max(o.shift_px, 0);
    const int bleed_r = o.bleed ? static_cast<int>(std::ceil(o.bleed_radius_px)) : 0;
    const int margin = std::max(grow, bleed_r);
    if (margin == 0) continue;
    const Roi roi = expandedRoi(o, margin, W, H);
    dist.assign(static_cast<std::size_t>(roi.width()) * static_cast<std::size_t>(roi.height()),
                std::numeric_limits<std::int32_t>::max() / 4);
    for (int v = roi.v0; v <= roi.v1; ++v) {
      for (int u = roi.u0; u <= roi.u1; ++u) {
        if (local_of[static_cast<std::size_t>(v * W + u)] == self) {
          dist[static_cast<std::size_t>((v - roi.v0) * roi.width() + (u - roi.u0))] = 0;
        }
      }
    }
    chamferDistance(dist, roi.width(), roi.height());
    const double cu = 0.5 * (o.umin + o.umax);
    const double cv = 0.5 * (o.vmin + o.vmax);
    const double cos_half = std::cos(0.5 * P.bleed_sector_deg * 3.141592653589793 / 180.0);
    const std::int32_t grow_limit = 3 * grow;
    const std::int32_t bleed_limit =
        static_cast<std::int32_t>(std::lround(3.0 * o.bleed_radius_px));
    const float bleed_depth = o.median_depth + static_cast<float>(P.bleed_depth_margin_m);
    bool bled = false;
    for (int v = roi.v0; v <= roi.v1; ++v) {
      for (int u = roi.u0; u <= roi.u1; ++u) {
        const std::int32_t d =
            dist[static_cast<std::size_t>((v - roi.v0) * roi.width() + (u - roi.u0))];
        if (d == 0) continue;
        const std::size_t p = static_cast<std::size_t>(v * W + u);
        if (!(owner_depth[p] > o.median_depth)) continue;  // a nearer thing keeps its pixels
        bool claim = d <= grow_limit;
        if (!claim && o.bleed && d <= bleed_limit) {
          const float z = true_depth[p];
          const bool behind = !(std::isfinite(z) && z > 0.0f) || z > bleed_depth;
          if (behind) {
            const double du = u - cu, dv = v - cv;
            const double len = std::sqrt(du * du + dv * dv);
            claim = len < 1e-9 || (du * o.bleed_dir_u + dv * o.bleed_dir_v) >= cos_half * len;
            bled = bled || claim;
          }
        }
        if (claim) {
          owner[p] = o.segment;
          owner_depth[p] = o.median_depth;
        }
      }
    }
    if (bled) bled_objects.push_back(li);
  }

  // ---- fragments: a straight cut splits part of a mask into a second segment ----
  std::vector<std::size_t> fragment_pixels;
  std::vector<double> projections;
  for (const std::size_t li : by_instance) {
    LocalObject& o = locals[li];
    if (!o.detected || !o.thing || !o.fragment) continue;
    const int margin = std::max({o.shift_px, 0, static_cast<int>(std::ceil(o.bleed_radius_px))});
    const Roi roi = expandedRoi(o, margin, W, H);
    fragment_pixels.clear();
    for (int v = roi.v0; v <= roi.v1; ++v) {
      for (int u = roi.u0; u <= roi.u1; ++u) {
        const std::size_t p = static_cast<std::size_t>(v * W + u);
        if (owner[p] == o.segment) fragment_pixels.push_back(p);
      }
    }
    if (fragment_pixels.size() < 2u * static_cast<std::size_t>(P.min_segment_pixels)) {
      o.fragment = false;
      continue;
    }
    PsgRng rng(seed_, fid, RngPurpose::kFragment, hashKey(o.instance, 1));
    const double angle = rng.uniform(0.0, 6.283185307179586);
    const double cu = std::cos(angle), cv = std::sin(angle);
    projections.resize(fragment_pixels.size());
    for (std::size_t i = 0; i < fragment_pixels.size(); ++i) {
      const auto p = fragment_pixels[i];
      projections[i] = cu * static_cast<double>(p % static_cast<std::size_t>(W)) +
                       cv * static_cast<double>(p / static_cast<std::size_t>(W));
    }
    std::vector<double> sorted = projections;
    const auto k = static_cast<std::size_t>(
        std::floor((1.0 - P.fragment_fraction) * static_cast<double>(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
    const double cut = sorted[k];
    WorkSegment s = segs[static_cast<std::size_t>(o.segment)];
    s.fragment = true;
    s.score_key = hashKey(o.instance, 2);
    const auto frag = static_cast<std::int32_t>(segs.size());
    segs.push_back(s);
    for (std::size_t i = 0; i < fragment_pixels.size(); ++i) {
      if (projections[i] >= cut) owner[fragment_pixels[i]] = frag;
    }
  }

  // ---- false positives: hallucinated blobs of plausible thing classes ----
  {
    PsgRng count_rng(seed_, fid, RngPurpose::kFalsePositive, 0);
    const int n_fp = count_rng.poisson(P.false_positives_per_frame);
    std::set<ClassId> plausible;
    for (const io::GtObject& g : gt.objects) {
      if (labels_.isThing(g.class_id)) plausible.insert(g.class_id);
    }
    const std::vector<ClassId> fp_classes(plausible.begin(), plausible.end());
    for (int k = 0; k < n_fp; ++k) {
      PsgRng rng(seed_, fid, RngPurpose::kFalsePositive, static_cast<std::uint64_t>(k) + 1);
      const double cu = rng.uniform(0.0, W), cv = rng.uniform(0.0, H);
      const double area = std::exp(rng.uniform(std::log(P.false_positive_min_area_px),
                                               std::log(P.false_positive_max_area_px)));
      const double aspect = std::exp(rng.uniform(std::log(0.5), std::log(2.0)));
      const double au = std::sqrt(area / 3.141592653589793 * aspect);
      const double av = std::sqrt(area / 3.141592653589793 / aspect);
      WorkSegment s;
      s.class_id = fp_classes.empty() ? static_cast<ClassId>(rng.index(labels_.numThingClasses()))
                                      : fp_classes[rng.index(fp_classes.size())];
      s.instance = 0;
      s.true_class = kNoClass;
      s.f_area = 1.0;
      s.score_key = hashKey(0xf9, static_cast<std::uint64_t>(k));
      const auto id = static_cast<std::int32_t>(segs.size());
      segs.push_back(s);
      const int u0 = std::max(0, static_cast<int>(std::floor(cu - au)));
      const int u1 = std::min(W - 1, static_cast<int>(std::ceil(cu + au)));
      const int v0 = std::max(0, static_cast<int>(std::floor(cv - av)));
      const int v1 = std::min(H - 1, static_cast<int>(std::ceil(cv + av)));
      for (int v = v0; v <= v1; ++v) {
        const double dv = (v - cv) / av;
        for (int u = u0; u <= u1; ++u) {
          const double du = (u - cu) / au;
          if (du * du + dv * dv <= 1.0) {
            const std::size_t p = static_cast<std::size_t>(v * W + u);
            owner[p] = id;
            owner_depth[p] = 0.0f;
          }
        }
      }
    }
  }

  // ---- final segments: drop the ones too small to report ----
  for (int v = 0; v < H; ++v) {
    const std::int32_t* row =
        owner.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
    for (int u = 0; u < W;) {
      const std::int32_t s = row[u];
      int end = u + 1;
      while (end < W && row[end] == s) ++end;
      if (s != kNone) {
        WorkSegment& ws = segs[static_cast<std::size_t>(s)];
        ws.pixels += end - u;
        ws.umin = std::min(ws.umin, u);
        ws.umax = std::max(ws.umax, end - 1);
        ws.vmin = std::min(ws.vmin, v);
        ws.vmax = std::max(ws.vmax, v);
      }
      u = end;
    }
  }
  PanopticGraph2D& graph = result.graph;
  std::vector<std::size_t> out_to_work;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    WorkSegment& ws = segs[i];
    if (ws.pixels < P.min_segment_pixels) continue;
    ws.out_index = static_cast<std::int32_t>(graph.segments.size());
    Segment s;
    s.id = static_cast<SegmentId>(graph.segments.size() + 1);
    s.class_id = ws.class_id;
    s.is_thing = labels_.isThing(ws.class_id);
    const bool correct = ws.instance != 0 && ws.class_id == ws.true_class;
    PsgRng rng(seed_, fid, RngPurpose::kSegmentScore, ws.score_key);
    const double mean = correct ? P.score_correct_mean : P.score_wrong_mean;
    const double score =
        mean + P.score_sigma * rng.normal() - P.score_small_penalty * (1.0 - ws.f_area);
    s.score = static_cast<float>(std::min(1.0, std::max(P.score_min, score)));
    graph.segments.push_back(s);
    result.sources.push_back(SegmentSource{ws.instance, ws.true_class, ws.fragment});
    out_to_work.push_back(i);
    if (ws.fragment) ++stats.fragments;
    if (ws.instance == 0) ++stats.false_positives;
  }
  graph.segment_ids = SegmentIdImage(W, H, kVoidSegment);
  {
    std::uint32_t* out = graph.segment_ids.data();
    for (std::size_t p = 0; p < N; ++p) {
      const std::int32_t s = owner[p];
      if (s == kNone) continue;
      const std::int32_t o = segs[static_cast<std::size_t>(s)].out_index;
      if (o != kNone) out[p] = static_cast<std::uint32_t>(o + 1);
    }
  }
  // Main output segment of each local object (kNone when it did not survive).
  auto mainSegment = [&](const LocalObject& o) -> std::int32_t {
    if (!o.detected || o.segment == kNone) return kNone;
    return segs[static_cast<std::size_t>(o.segment)].out_index;
  };
  for (const std::size_t li : by_instance) {
    const LocalObject& o = locals[li];
    if (o.thing && o.visible && mainSegment(o) != kNone) {
      ++stats.detected_things;
      if (o.emitted != o.true_class) ++stats.confused_things;
    }
  }
  for (const std::size_t li : bled_objects) {
    if (mainSegment(locals[li]) != kNone) ++stats.bled_things;
  }
  // True stuff classes with a surviving segment (confused or not).
  for (const auto& [cls, pixels] : stuff_pixels_by_class) {
    if (pixels < P.visible_min_pixels || !stuff_detected[cls]) continue;
    bool survived = false;
    for (const std::size_t li : by_instance) {
      const LocalObject& o = locals[li];
      if (!o.thing && o.true_class == cls && mainSegment(o) != kNone) survived = true;
    }
    if (survived) ++stats.detected_stuff_classes;
  }

  // ---- relations ----
  std::unordered_set<std::uint64_t> emitted;
  std::unordered_set<std::uint64_t> true_pairs;  // unordered pairs of instances
  auto addRelation = [&](std::size_t s, std::size_t o, PredicateId pred, double mean,
                         std::uint64_t score_key) -> bool {
    if (s == o || !emitted.insert(tripleKey(s, o, pred)).second) return false;
    PsgRng rng(seed_, fid, RngPurpose::kRelationScore, score_key);
    const double score = mean + P.score_sigma * rng.normal();
    graph.relations.push_back(
        Relation2D{s, o, pred, static_cast<float>(std::min(1.0, std::max(P.score_min, score)))});
    return true;
  };
  struct VisibleRelation {
    std::uint64_t subject = 0, object = 0;  // true instances
    PredicateId predicate = 0;
    bool appearing = false;  // both objects have >= kAppearMinPixels
  };
  std::vector<VisibleRelation> visible_relations;
  for (std::size_t ri = 0; ri < gt.relations.size(); ++ri) {
    const io::GtRelation& r = gt.relations[ri];
    true_pairs.insert(pairKey(r.subject, r.object));
    const auto ls = local_index.find(static_cast<std::uint32_t>(r.subject));
    const auto lo = local_index.find(static_cast<std::uint32_t>(r.object));
    if (ls == local_index.end() || lo == local_index.end() || r.subject > 0xffffffffULL ||
        r.object > 0xffffffffULL) {
      continue;
    }
    const LocalObject& a = locals[static_cast<std::size_t>(ls->second)];
    const LocalObject& b = locals[static_cast<std::size_t>(lo->second)];
    if (!a.visible || !b.visible) continue;
    ++stats.true_relations_visible;
    const std::int32_t sa = mainSegment(a), sb = mainSegment(b);
    const bool appearing = a.pixels >= kAppearMinPixels && b.pixels >= kAppearMinPixels;
    if (appearing) ++stats.true_relations_appearing;
    visible_relations.push_back(VisibleRelation{r.subject, r.object, r.predicate, appearing});
    if (sa == kNone || sb == kNone || sa == sb) continue;
    // Viewpoint: looking along the line joining the pair hides "beside" / "in front of".
    double cos_view = 0.0;
    if (a.thing && b.thing) {
      const Vec3& ca = gt.objects[a.gt].centroid;
      const Vec3& cb = gt.objects[b.gt].centroid;
      const Vec2 d = (cb - ca).head<2>();
      const Vec2 ray = (0.5 * (ca + cb) - camera_position_W).head<2>();
      if (d.norm() > 0.05 && ray.norm() > 1e-6) {
        cos_view = std::abs(d.dot(ray)) / (d.norm() * ray.norm());
      }
    }
    const double f_view = 1.0 - P.relation_viewpoint_penalty * cos_view;
    const double p_emit = P.relation_recall_max *
                          std::pow(a.visibility * b.visibility, P.relation_visibility_exponent) *
                          f_view;
    const std::uint64_t key = hashKey(r.subject, r.object, static_cast<std::uint64_t>(r.predicate));
    PsgRng rng(seed_, fid, RngPurpose::kRelation, key);
    if (!rng.bernoulli(p_emit)) continue;
    PredicateId pred = r.predicate;
    {
      PsgRng prng(seed_, fid, RngPurpose::kPredicate, key);
      double u = prng.uniform();
      const double scale = 1.0 + P.viewpoint_confusion_gain * cos_view;
      for (const auto& [other, prob] :
           resolved_.predicate_confusions[static_cast<std::size_t>(r.predicate)]) {
        const double q = prob * scale;
        if (u < q) {
          pred = other;
          break;
        }
        u -= q;
      }
    }
    const bool correct = pred == r.predicate;
    if (addRelation(static_cast<std::size_t>(sa), static_cast<std::size_t>(sb), pred,
                    correct ? P.score_correct_mean : P.score_wrong_mean, key)) {
      if (!correct) ++stats.predicate_confusions;
    }
  }

  // Spurious relations between nearby segments.
  {
    PsgRng count_rng(seed_, fid, RngPurpose::kSpurious, 0);
    const int n_spurious = count_rng.poisson(P.spurious_relations_per_frame);
    std::vector<std::pair<std::size_t, std::size_t>> candidates;
    if (n_spurious > 0) {
      const double gap = P.spurious_max_gap_px;
      for (std::size_t i = 0; i < graph.segments.size(); ++i) {
        const WorkSegment& a = segs[out_to_work[i]];
        for (std::size_t j = 0; j < graph.segments.size(); ++j) {
          if (i == j) continue;
          const WorkSegment& b = segs[out_to_work[j]];
          const double gu = std::max(
              {0.0, static_cast<double>(b.umin - a.umax), static_cast<double>(a.umin - b.umax)});
          const double gv = std::max(
              {0.0, static_cast<double>(b.vmin - a.vmax), static_cast<double>(a.vmin - b.vmax)});
          if (std::max(gu, gv) <= gap) candidates.emplace_back(i, j);
        }
      }
    }
    for (int k = 0; k < n_spurious && !candidates.empty(); ++k) {
      PsgRng rng(seed_, fid, RngPurpose::kSpurious, static_cast<std::uint64_t>(k) + 1);
      const auto [i, j] = candidates[rng.index(candidates.size())];
      const PredicateId pred =
          resolved_.spurious_predicates[rng.index(resolved_.spurious_predicates.size())];
      const std::uint64_t ia = result.sources[i].instance, ib = result.sources[j].instance;
      const bool truly_related = ia != 0 && ib != 0 && true_pairs.count(pairKey(ia, ib));
      if (addRelation(i, j, pred, P.score_wrong_mean,
                      hashKey(0x5b, static_cast<std::uint64_t>(k))) &&
          !truly_related) {
        ++stats.spurious_relations;
      }
    }
  }

  // Judged on the final output as eval's 2D-graph baseline judges a keyframe (any segment of
  // either object, top score, either direction): a spurious guess may hit a true triple, and a
  // confident spurious relation on a true pair makes it wrong.
  for (const VisibleRelation& vr : visible_relations) {
    const Relation2D* top = nullptr;
    bool forward_top = false;
    for (const Relation2D& rel : graph.relations) {
      const std::uint64_t is = result.sources[rel.subject].instance;
      const std::uint64_t io = result.sources[rel.object].instance;
      const bool forward = is == vr.subject && io == vr.object;
      const bool backward = is == vr.object && io == vr.subject;
      if (!forward && !backward) continue;
      if (!top || rel.score > top->score) {
        top = &rel;
        forward_top = forward;
      }
    }
    if (!top) continue;
    ++stats.true_relations_emitted;
    const bool symmetric = labels_.predicateName(vr.predicate) == "beside";
    if (top->predicate == vr.predicate && (forward_top || symmetric)) {
      ++stats.true_relations_correct;
      if (vr.appearing) ++stats.true_relations_appearing_correct;
    }
  }
  // by_instance is in ascending instance order and instances are unique within a frame.
  for (const std::size_t li : by_instance) {
    if (!locals[li].visible) continue;
    result.visible_instances.push_back(locals[li].instance);
    result.visible_pixels.push_back(locals[li].pixels);
  }
  stats.relations_emitted = graph.relations.size();
  return result;
}

std::string frameTruthJsonLine(KeyframeId frame, const EmulationResult& result) {
  std::string line = "{\"frame\": " + std::to_string(frame) + ", \"visible\": [";
  for (std::size_t i = 0; i < result.visible_instances.size(); ++i) {
    if (i) line += ", ";
    line += std::to_string(result.visible_instances[i]);
  }
  line += "], \"pixels\": [";
  for (std::size_t i = 0; i < result.visible_pixels.size(); ++i) {
    if (i) line += ", ";
    line += std::to_string(result.visible_pixels[i]);
  }
  line += "], \"segments\": [";
  for (std::size_t i = 0; i < result.sources.size(); ++i) {
    if (i) line += ", ";
    line += std::to_string(result.sources[i].instance);
  }
  line += "]}";
  return line;
}

}  // namespace g2n::sim
