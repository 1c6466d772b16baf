#include "g2n/graph/graph_builder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

namespace g2n {

void GraphBuilderConfig::validate() const {
  auto fail = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("GraphBuilderConfig." + field + " " + what);
  };
  if (max_samples_per_segment == 0) fail("max_samples_per_segment", "must be > 0");
  if (min_overlap_points == 0) fail("min_overlap_points", "must be > 0");
  if (!(min_overlap_fraction >= 0.0 && min_overlap_fraction <= 1.0)) {
    fail("min_overlap_fraction", "must be in [0, 1]");
  }
  if (!(label_check_min_confidence >= 0.0 && label_check_min_confidence <= 1.0)) {
    fail("label_check_min_confidence", "must be in [0, 1]");
  }
  if (min_support == 0) fail("min_support", "must be >= 1");
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    fail("min_confidence", "must be in [0, 1]");
  if (!(tie_margin >= 0.0 && tie_margin <= 1.0)) fail("tie_margin", "must be in [0, 1]");
  if (!(large_min_extent_m > 0.0)) fail("large_min_extent_m", "must be positive");
  if (!(box_trim_fraction >= 0.0 && box_trim_fraction <= 0.25)) {
    fail("box_trim_fraction", "must be in [0, 0.25]");
  }
  if (!(front_min_concentration >= 0.0 && front_min_concentration <= 1.0)) {
    fail("front_min_concentration", "must be in [0, 1]");
  }
  if (small_evidence_min_support == 0) fail("small_evidence_min_support", "must be >= 1");
  geometry.validate();
  regions.validate();
  amodal.validate();
}

namespace {
double boxVolume(const Aabb& a) {
  const Vec3 s = a.size().cwiseMax(0.0);
  return s.x() * s.y() * s.z();
}
void appendUnique(std::set<ObjectId>& out, const std::vector<ObjectId>& ids) {
  out.insert(ids.begin(), ids.end());
}
}  // namespace

GraphBuilder::GraphBuilder(const GraphBuilderConfig& config, const LabelSpace& labels)
    : config_(config),
      labels_(labels),
      geometry_(config.geometry, labels),
      regions_(config.regions, labels),
      // Cells of a few furniture footprints each: a query looks at a handful of cells.
      footprints_(4.0, geometry_.nearReach()) {
  config_.validate();
  for (const auto& name : config_.geometry_only_predicates) {
    geometry_only_.insert(labels_.requirePredicate(name));
  }
  for (const char* name : {"in", "on", "over", "in front of", "beside"}) {
    if (const auto p = labels_.predicateId(name)) geometric_priority_.push_back(*p);
  }
  geometry_only_needs_overlap_ =
      std::all_of(geometry_only_.begin(), geometry_only_.end(), [&](PredicateId p) {
        return p == labels_.predicateId("on") || p == labels_.predicateId("in");
      });
  if (config_.amodal_centroids) {
    const ClassSizeTable& table =
        config_.class_sizes ? *config_.class_sizes : ClassSizeTable::defaults();
    table.requireKnownClasses(labels_, "GraphBuilderConfig.class_sizes");
    for (const auto& [name, prior] : table.entries()) {
      size_priors_[labels_.requireClass(name)] = prior;
    }
  }
}

KeyframeRecord GraphBuilder::makeRecord(KeyframeId id, double stamp,
                                        const Isometry3& T_world_sensor, const LabeledCloud& cloud,
                                        const PanopticGraph2D& psg) const {
  KeyframeRecord r;
  r.id = id;
  r.stamp = stamp;
  r.T_world_sensor = T_world_sensor;
  r.segments.resize(psg.segments.size());
  std::unordered_map<SegmentId, std::size_t> index;
  for (std::size_t i = 0; i < psg.segments.size(); ++i) {
    const auto& s = psg.segments[i];
    auto& rec = r.segments[i];
    rec.segment = s.id;
    rec.class_2d = rec.class_id = s.class_id;
    rec.score = s.score;
    rec.is_thing = s.is_thing;
    index.emplace(s.id, i);
  }
  for (const auto& rel : psg.relations) {
    if (rel.subject >= psg.segments.size() || rel.object >= psg.segments.size()) {
      throw std::invalid_argument("GraphBuilder: keyframe " + std::to_string(id) +
                                  ": relation index out of range (" + std::to_string(rel.subject) +
                                  ", " + std::to_string(rel.object) + ") with " +
                                  std::to_string(psg.segments.size()) + " segments");
    }
  }
  r.relations = psg.relations;
  // Two passes: count points per segment, then take every k-th point so the samples spread over
  // the whole segment (deterministic). Points come in raster / scan order, so a segment's points
  // come in long runs: the first pass looks the segment up once per run and keeps the runs, the
  // second visits only the sampled points of each run (no per-point table, no second full pass).
  struct Run {
    std::size_t begin, end, segment;
  };
  std::vector<Run> runs;
  std::vector<std::uint32_t> counts(psg.segments.size(), 0);
  std::vector<Vec3> sums(psg.segments.size(), Vec3::Zero());
  const auto& points = cloud.points;
  for (std::size_t k = 0; k < points.size();) {
    const SegmentId seg = points[k].segment;
    const auto it = index.find(seg);
    if (it == index.end()) {
      throw std::invalid_argument("GraphBuilder: keyframe " + std::to_string(id) +
                                  ": labeled point on segment " + std::to_string(seg) +
                                  " that the 2D graph does not list");
    }
    const std::size_t i = it->second;
    Vec3& sum = sums[i];  // summed in point order, as one pass over all points would
    const std::size_t begin = k;
    for (; k < points.size() && points[k].segment == seg; ++k) sum += points[k].p_S.cast<double>();
    counts[i] += static_cast<std::uint32_t>(k - begin);
    runs.push_back(Run{begin, k, i});
  }
  std::vector<std::uint32_t> stride(counts.size(), 1), seen(counts.size(), 0);
  for (std::size_t i = 0; i < counts.size(); ++i) {
    r.segments[i].points = counts[i];
    if (counts[i]) r.segments[i].centroid_S = sums[i] / static_cast<double>(counts[i]);
    const auto cap = static_cast<std::uint32_t>(config_.max_samples_per_segment);
    stride[i] = std::max<std::uint32_t>(1, (counts[i] + cap - 1) / cap);
    r.segments[i].samples_S.reserve(std::min(counts[i], cap));
  }
  // The n-th point of a segment (over the whole cloud) is a sample when n % stride == 0.
  for (const Run& run : runs) {
    const std::uint32_t st = stride[run.segment];
    const std::uint32_t n0 = seen[run.segment];
    auto& samples = r.segments[run.segment].samples_S;
    for (std::size_t k = run.begin + (st - n0 % st) % st; k < run.end; k += st) {
      samples.push_back(points[k].p_S);
    }
    seen[run.segment] = n0 + static_cast<std::uint32_t>(run.end - run.begin);
  }
  return r;
}

namespace {
void addVote(std::vector<std::pair<ObjectId, std::size_t>>& votes, ObjectId id, std::size_t n = 1) {
  auto it = std::find_if(votes.begin(), votes.end(), [&](const auto& v) { return v.first == id; });
  if (it == votes.end()) {
    votes.emplace_back(id, n);
  } else {
    it->second += n;
  }
}
void removeVotes(std::vector<std::pair<ObjectId, std::size_t>>& votes, ObjectId id, std::size_t n) {
  auto it = std::find_if(votes.begin(), votes.end(), [&](const auto& v) { return v.first == id; });
  if (it == votes.end() || it->second < n) {
    throw std::logic_error("GraphBuilder: vote cache lost count of object " + std::to_string(id));
  }
  it->second -= n;
  if (it->second == 0) votes.erase(it);
}
}  // namespace

void GraphBuilder::syncVoxelChanges(const ObjectIndex& index) {
  const auto changes = index.voxelChanges();
  if (!changes) {
    if (tracking_) invalidateAllVotes();
    tracking_ = false;
    return;
  }
  tracking_ = true;
  if (seen_serial_ && *seen_serial_ == changes->serial) return;  // no step since the last sync
  if (!seen_serial_ || changes->serial != *seen_serial_ + 1 || changes->all ||
      changes->voxels == nullptr) {
    invalidateAllVotes();  // a missed step or a full re-clustering: anything may have changed
  } else {
    for (const std::uint64_t v : *changes->voxels) {
      const auto it = voxel_keyframes_.find(v);
      if (it == voxel_keyframes_.end()) continue;
      for (const KeyframeId k : it->second) {
        VoteCache& c = vote_cache_.at(k);
        c.valid = false;
        if (!c.recount) c.pending.push_back(v);
      }
    }
  }
  seen_serial_ = changes->serial;
}

void GraphBuilder::invalidateAllVotes() {
  for (auto& [id, c] : vote_cache_) {
    c.valid = false;
    c.recount = true;
    c.pending.clear();
  }
}

const std::vector<GraphBuilder::SegmentVotes>& GraphBuilder::votesOf(const KeyframeRecord& r,
                                                                     const ObjectIndex& index) {
  if (!tracking_) {
    scratch_votes_.resize(r.segments.size());
    for (std::size_t i = 0; i < r.segments.size(); ++i) {
      auto& votes = scratch_votes_[i];
      votes.clear();
      for (const auto& q : r.segments[i].samples_S) {
        if (const auto id = index.objectAt(r.T_world_sensor * q.cast<double>()))
          addVote(votes, *id);
      }
    }
    return scratch_votes_;
  }
  VoteCache& c = vote_cache_[r.id];
  const bool moved = !c.registered || c.T_world_sensor.matrix() != r.T_world_sensor.matrix();
  if (c.valid && !moved) {
    ++stats_.associations_from_cache;
    return c.votes;
  }
  if (moved || c.recount) {
    countVotes(r, index, c, moved);
    return c.votes;
  }
  // Only the logged voxels changed object: move their samples' votes.
  std::sort(c.pending.begin(), c.pending.end());
  c.pending.erase(std::unique(c.pending.begin(), c.pending.end()), c.pending.end());
  for (const std::uint64_t v : c.pending) {
    const auto at = std::lower_bound(c.voxels.begin(), c.voxels.end(), v);
    if (at == c.voxels.end() || *at != v) {
      throw std::logic_error("GraphBuilder: vote cache lists a voxel the keyframe lacks");
    }
    const auto i = static_cast<std::size_t>(at - c.voxels.begin());
    const ObjectId now = index.objectOfVoxel(v).value_or(kNoOwner);
    if (now == c.owner[i]) continue;
    for (std::uint32_t e = c.seg_start[i]; e < c.seg_start[i + 1]; ++e) {
      const auto [segment, n] = c.seg_samples[e];
      if (c.owner[i] != kNoOwner) removeVotes(c.votes[segment], c.owner[i], n);
      if (now != kNoOwner) addVote(c.votes[segment], now, n);
    }
    c.owner[i] = now;
  }
  c.pending.clear();
  c.valid = true;
  return c.votes;
}

void GraphBuilder::countVotes(const KeyframeRecord& r, const ObjectIndex& index, VoteCache& c,
                              bool moved) {
  // Every sample's voxel (the same lookups objectAt() makes), grouped by voxel and segment.
  std::vector<std::pair<std::uint64_t, std::uint32_t>>& hits = scratch_hits_;
  hits.clear();
  for (std::size_t i = 0; i < r.segments.size(); ++i) {
    for (const auto& q : r.segments[i].samples_S) {
      const auto voxel = index.voxelAt(r.T_world_sensor * q.cast<double>());
      if (!voxel) continue;  // can never hold an object
      hits.emplace_back(*voxel, static_cast<std::uint32_t>(i));
    }
  }
  std::sort(hits.begin(), hits.end());
  if (moved) {
    // The samples sit in other voxels now: list the keyframe under those.
    for (const std::uint64_t v : c.voxels) {
      auto& ks = voxel_keyframes_.at(v);
      ks.erase(std::find(ks.begin(), ks.end(), r.id));
      if (ks.empty()) voxel_keyframes_.erase(v);
    }
  }
  c.voxels.clear();
  c.owner.clear();
  c.seg_start.assign(1, 0);
  c.seg_samples.clear();
  c.votes.assign(r.segments.size(), {});
  for (std::size_t h0 = 0; h0 < hits.size();) {
    const std::uint64_t v = hits[h0].first;
    const ObjectId owner = index.objectOfVoxel(v).value_or(kNoOwner);
    std::size_t h1 = h0;
    while (h1 < hits.size() && hits[h1].first == v) {
      const std::uint32_t segment = hits[h1].second;
      std::size_t h2 = h1;
      while (h2 < hits.size() && hits[h2] == hits[h1]) ++h2;
      const auto n = static_cast<std::uint32_t>(h2 - h1);
      c.seg_samples.emplace_back(segment, n);
      if (owner != kNoOwner) addVote(c.votes[segment], owner, n);
      h1 = h2;
    }
    c.voxels.push_back(v);
    c.owner.push_back(owner);
    c.seg_start.push_back(static_cast<std::uint32_t>(c.seg_samples.size()));
    h0 = h1;
  }
  if (moved) {
    for (const std::uint64_t v : c.voxels) voxel_keyframes_[v].push_back(r.id);
    c.T_world_sensor = r.T_world_sensor;
    c.registered = true;
  }
  c.pending.clear();
  c.recount = false;
  c.valid = true;
}

void GraphBuilder::associate(KeyframeRecord& r, const ObjectIndex& index) {
  syncVoxelChanges(index);  // cheap when the index made no step since the last call
  const auto& objects = index.objects();
  r.visible.clear();
  const std::vector<SegmentVotes>& segment_votes = votesOf(r, index);
  for (std::size_t si = 0; si < r.segments.size(); ++si) {
    auto& s = r.segments[si];
    const SegmentVotes& votes = segment_votes[si];
    s.object.reset();
    s.class_id = s.class_2d;
    s.corrected = false;
    const auto enough = [&](std::size_t n) {
      return n >= config_.min_overlap_points &&
             static_cast<double>(n) >=
                 config_.min_overlap_fraction * static_cast<double>(s.samples_S.size());
    };
    // The majority object, unless an object of the segment's own class also holds enough of its
    // samples: a small object (a book in a shelf, a cup on a table) whose mask covers more of its
    // support's voxels than its own then still gets its segment.
    std::optional<std::pair<ObjectId, std::size_t>> best, best_same;
    for (const auto& v : votes) {
      if (!best || v.second > best->second || (v.second == best->second && v.first < best->first)) {
        best = v;
      }
      const auto o = objects.find(v.first);
      if (o == objects.end() || o->second.class_id != s.class_2d) continue;
      if (!best_same || v.second > best_same->second ||
          (v.second == best_same->second && v.first < best_same->first)) {
        best_same = v;
      }
    }
    if (best_same && enough(best_same->second)) best = best_same;
    if (!best || !enough(best->second)) continue;
    const auto obj = objects.find(best->first);
    if (obj == objects.end()) continue;
    s.object = best->first;
    r.visible.push_back(best->first);
    const Object3D& o = obj->second;
    if (config_.label_check && !config_.no_fusion && o.class_id != s.class_2d &&
        o.confidence >= config_.label_check_min_confidence &&
        o.observation_count >= config_.label_check_min_observations) {
      s.class_id = o.class_id;
      s.corrected = true;
    }
  }
  std::sort(r.visible.begin(), r.visible.end());
  r.visible.erase(std::unique(r.visible.begin(), r.visible.end()), r.visible.end());
}

bool GraphBuilder::ObjectViews::insert(KeyframeId k, const Vec2& camera) {
  const auto at = std::lower_bound(keyframes.begin(), keyframes.end(), k);
  if (at != keyframes.end() && *at == k) return false;
  const auto pos = at - keyframes.begin();
  keyframes.insert(at, k);
  camera_xy.insert(camera_xy.begin() + pos, camera);
  front_known = false;
  return true;
}

bool GraphBuilder::ObjectViews::erase(KeyframeId k) {
  const auto at = std::lower_bound(keyframes.begin(), keyframes.end(), k);
  if (at == keyframes.end() || *at != k) return false;
  const auto pos = at - keyframes.begin();
  keyframes.erase(at);
  camera_xy.erase(camera_xy.begin() + pos);
  front_known = false;
  return true;
}

void GraphBuilder::contribute(const KeyframeRecord& r, int sign) {
  const Vec2 camera_xy = r.T_world_sensor.translation().head<2>();
  for (std::size_t i = 0; i < r.visible.size(); ++i) {
    if (sign > 0) {
      views_[r.visible[i]].insert(r.id, camera_xy);
    } else if (const auto it = views_.find(r.visible[i]); it != views_.end()) {
      it->second.erase(r.id);
      if (it->second.keyframes.empty()) views_.erase(it);
    }
    for (std::size_t j = i + 1; j < r.visible.size(); ++j) {
      const std::pair<ObjectId, ObjectId> key{r.visible[i], r.visible[j]};
      if (sign > 0) {
        auto& ks = covis_[key];
        if (ks.empty())
          partners_[key.first].insert(key.second), partners_[key.second].insert(key.first);
        ks.insert(r.id);
      } else if (auto it = covis_.find(key); it != covis_.end()) {
        it->second.erase(r.id);
        if (it->second.empty()) {
          covis_.erase(it);
          partners_[key.first].erase(key.second);
          partners_[key.second].erase(key.first);
        }
      }
    }
  }
  // Max score per triplet within the keyframe.
  std::map<Triplet, float> best;
  for (const auto& rel : r.relations) {
    const auto& s = r.segments[rel.subject];
    const auto& o = r.segments[rel.object];
    if (!s.object || !o.object || *s.object == *o.object) continue;
    auto& b = best[Triplet{*s.object, *o.object, rel.predicate}];
    b = std::max(b, rel.score);
  }
  for (const auto& [t, score] : best) {
    if (sign > 0) {
      votes_[t].set(r.id, score);
    } else if (auto it = votes_.find(t); it != votes_.end()) {
      it->second.erase(r.id);
      if (it->second.scores.empty()) votes_.erase(it);
    }
  }
  if (config_.small_object_evidence) contributeSmallObjects(r, sign);
}

void GraphBuilder::TripletVotes::set(KeyframeId k, float score) {
  if (scores.empty() || k > scores.rbegin()->first) {
    scores.emplace_hint(scores.end(), k, score);
    if (sum_known) score_sum += score;  // the fold's next step
  } else {
    scores[k] = score;
    sum_known = false;
  }
}

void GraphBuilder::TripletVotes::erase(KeyframeId k) {
  if (scores.erase(k) > 0) sum_known = false;
}

double GraphBuilder::TripletVotes::sum(bool kept) const {
  if (!sum_known || !kept) {
    score_sum = 0.0;
    for (const auto& [k, score] : scores) score_sum += score;
    sum_known = true;
  }
  return score_sum;
}

void GraphBuilder::contributeSmallObjects(const KeyframeRecord& r, int sign) {
  // Reads only what re-association restores before taking a record out (the segments' objects,
  // their 2D classes and the fixed relations), so -1 removes exactly what +1 added.
  auto small = [&](ClassId c) {
    return labels_.validClass(c) && labels_.isThing(c) && !labels_.isLarge(c);
  };
  std::map<SmallKey, float> best;
  for (const auto& rel : r.relations) {
    const auto& s = r.segments[rel.subject];
    const auto& o = r.segments[rel.object];
    // "cup on table": a small subject and a support that is not itself small (a cup beside a
    // laptop says nothing about the table the laptop's samples fell on).
    if (!small(s.class_2d) || !o.object || small(o.class_2d)) continue;
    auto& b = best[SmallKey{*o.object, s.class_2d, rel.predicate}];
    b = std::max(b, rel.score);
  }
  for (const auto& [key, score] : best) {
    if (sign > 0) {
      small_votes_[key][r.id] = score;
    } else if (auto it = small_votes_.find(key); it != small_votes_.end()) {
      it->second.erase(r.id);
      if (it->second.empty()) small_votes_.erase(it);
    }
  }
}

std::vector<SmallObjectEvidence> GraphBuilder::smallObjectsOf(ObjectId id) const {
  std::vector<SmallObjectEvidence> out;
  for (auto it = small_votes_.lower_bound(SmallKey{id, std::numeric_limits<ClassId>::min(),
                                                   std::numeric_limits<PredicateId>::min()});
       it != small_votes_.end() && it->first.object == id; ++it) {
    const auto support = static_cast<std::uint32_t>(it->second.size());
    if (support < config_.small_evidence_min_support) continue;
    SmallObjectEvidence e;
    e.class_id = it->first.small_class;
    e.class_name = labels_.className(e.class_id);
    e.predicate = it->first.predicate;
    e.predicate_name = labels_.predicateName(e.predicate);
    e.support = support;
    out.push_back(std::move(e));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return std::tie(a.class_name, a.predicate_name) < std::tie(b.class_name, b.predicate_name);
  });
  return out;
}

std::set<KeyframeId> GraphBuilder::keyframesOf(const std::vector<ObjectId>& objects) const {
  std::set<KeyframeId> out;
  for (const auto id : objects) {
    if (const auto it = views_.find(id); it != views_.end()) {
      out.insert(it->second.keyframes.begin(), it->second.keyframes.end());
    }
  }
  return out;
}

void GraphBuilder::reassociate(const std::set<KeyframeId>& ids, const ObjectIndex& index,
                               std::set<ObjectId>* touched) {
  std::vector<std::optional<ObjectId>> old_objects, new_objects;
  std::vector<ObjectId> old_visible;
  for (const auto id : ids) {
    auto it = records_.find(id);
    if (it == records_.end()) continue;
    KeyframeRecord& r = it->second;
    // The evidence a record contributes depends only on its segments' objects (and its fixed
    // relations): when re-association leaves them as they were, taking the evidence out and
    // putting it back is a no-op, so it is skipped (most re-associations of a long run). Nor are
    // its objects touched then: no evidence of theirs changed, and whatever else changed them
    // (their voxels, class, confidence) puts them among the step's updated objects anyway.
    old_objects.resize(r.segments.size());
    for (std::size_t i = 0; i < r.segments.size(); ++i) old_objects[i] = r.segments[i].object;
    old_visible = r.visible;
    associate(r, index);
    bool same = r.visible == old_visible;
    for (std::size_t i = 0; same && i < r.segments.size(); ++i) {
      same = r.segments[i].object == old_objects[i];
    }
    if (!same) {
      if (touched) {
        touched->insert(old_visible.begin(), old_visible.end());
        touched->insert(r.visible.begin(), r.visible.end());
      }
      new_objects.resize(r.segments.size());
      for (std::size_t i = 0; i < r.segments.size(); ++i) {
        new_objects[i] = r.segments[i].object;
        r.segments[i].object = old_objects[i];
      }
      r.visible.swap(old_visible);
      contribute(r, -1);
      for (std::size_t i = 0; i < r.segments.size(); ++i) r.segments[i].object = new_objects[i];
      r.visible.swap(old_visible);
      contribute(r, +1);
    }
    ++stats_.reassociated_keyframes;
  }
}

void GraphBuilder::noteObjectChanges(const ObjectIndex& index, const std::vector<ObjectId>& added,
                                     const std::vector<ObjectId>& updated,
                                     const std::vector<ObjectId>& removed,
                                     std::set<KeyframeId>& redo) {
  // Removed objects (merged away) and shrunk ones (split) lose their evidence's anchor.
  std::vector<ObjectId> lost(removed.begin(), removed.end());
  const auto& objects = index.objects();
  for (const auto id : updated) {
    const auto it = objects.find(id);
    const auto last = last_voxel_count_.find(id);
    if (it != objects.end() && last != last_voxel_count_.end() &&
        it->second.voxels.size() < last->second) {
      lost.push_back(id);
    }
  }
  const auto ks = keyframesOf(lost);
  redo.insert(ks.begin(), ks.end());
  for (const auto id : removed) {
    last_voxel_count_.erase(id);
    boxes_.erase(id);
  }
  for (const auto* list : {&added, &updated}) {
    for (const auto id : *list) {
      if (const auto it = objects.find(id); it != objects.end()) {
        last_voxel_count_[id] = it->second.voxels.size();
      }
    }
  }
}

void GraphBuilder::addKeyframe(KeyframeRecord record, const ObjectIndex& index,
                               const std::vector<ObjectId>& added,
                               const std::vector<ObjectId>& updated,
                               const std::vector<ObjectId>& removed) {
  if (records_.count(record.id)) {
    throw std::invalid_argument("GraphBuilder: keyframe " + std::to_string(record.id) +
                                " added twice");
  }
  std::set<KeyframeId> redo;
  noteObjectChanges(index, added, updated, removed, redo);
  std::set<ObjectId> dirty;
  reassociate(redo, index, &dirty);

  associate(record, index);
  contribute(record, +1);
  ++stats_.keyframes;
  stats_.segments += record.segments.size();
  for (const auto& s : record.segments) {
    if (s.object) {
      ++stats_.segments_associated;
    } else {
      ++stats_.segments_unassociated;
    }
    if (s.corrected) ++stats_.labels_corrected;
  }
  stats_.relations_2d += record.relations.size();
  for (const auto& rel : record.relations) {
    const auto& s = record.segments[rel.subject].object;
    const auto& o = record.segments[rel.object].object;
    if (s && o && *s != *o) ++stats_.relations_2d_used;
  }
  dirty.insert(record.visible.begin(), record.visible.end());
  appendUnique(dirty, added);
  appendUnique(dirty, updated);
  appendUnique(dirty, removed);
  records_.emplace(record.id, std::move(record));
  refreshGraph(index, dirty, false);
}

void GraphBuilder::applyPoseUpdates(const std::map<KeyframeId, Isometry3>& T_world_sensor_new,
                                    const ObjectIndex& index, const std::vector<ObjectId>& added,
                                    const std::vector<ObjectId>& updated,
                                    const std::vector<ObjectId>& removed) {
  std::set<KeyframeId> redo;
  for (const auto& [id, T] : T_world_sensor_new) {
    auto it = records_.find(id);
    if (it == records_.end()) {
      throw std::invalid_argument("GraphBuilder: pose update for unknown keyframe " +
                                  std::to_string(id));
    }
    contribute(it->second, -1);  // the camera position is part of the evidence
    it->second.T_world_sensor = T;
    contribute(it->second, +1);
    redo.insert(id);
  }
  noteObjectChanges(index, added, updated, removed, redo);
  std::set<ObjectId> dirty;
  for (const auto k : redo) {
    const auto& v = records_.at(k).visible;
    dirty.insert(v.begin(), v.end());
  }
  reassociate(redo, index, &dirty);
  appendUnique(dirty, added);
  appendUnique(dirty, updated);
  appendUnique(dirty, removed);
  refreshGraph(index, dirty, false);
}

void GraphBuilder::finalize(const ObjectIndex& index) {
  // Everything from the map again: no vote is taken from a cache.
  syncVoxelChanges(index);
  invalidateAllVotes();
  votes_.clear();
  small_votes_.clear();
  covis_.clear();
  partners_.clear();
  views_.clear();
  pair_relations_.clear();
  stats_.segments_associated = stats_.segments_unassociated = stats_.labels_corrected = 0;
  stats_.relations_2d_used = 0;
  for (auto& [id, r] : records_) {
    associate(r, index);
    contribute(r, +1);
    for (const auto& s : r.segments) {
      if (s.object) {
        ++stats_.segments_associated;
      } else {
        ++stats_.segments_unassociated;
      }
      if (s.corrected) ++stats_.labels_corrected;
    }
    for (const auto& rel : r.relations) {
      const auto& s = r.segments[rel.subject].object;
      const auto& o = r.segments[rel.object].object;
      if (s && o && *s != *o) ++stats_.relations_2d_used;
    }
  }
  last_voxel_count_.clear();
  for (const auto& [id, o] : index.objects()) last_voxel_count_[id] = o.voxels.size();
  refreshGraph(index, {}, true);
}

std::uint32_t GraphBuilder::views(ObjectId id) const {
  const auto it = views_.find(id);
  return it == views_.end() ? 0 : static_cast<std::uint32_t>(it->second.keyframes.size());
}

std::uint32_t GraphBuilder::covisibility(ObjectId a, ObjectId b) const {
  const auto it = covis_.find({std::min(a, b), std::max(a, b)});
  return it == covis_.end() ? 0 : static_cast<std::uint32_t>(it->second.size());
}

std::uint32_t GraphBuilder::support(ObjectId subject, PredicateId p, ObjectId object) const {
  const auto it = votes_.find(Triplet{subject, object, p});
  return it == votes_.end() ? 0 : static_cast<std::uint32_t>(it->second.scores.size());
}

std::uint32_t GraphBuilder::smallObjectSupport(ObjectId object, ClassId small_class,
                                               PredicateId p) const {
  const auto it = small_votes_.find(SmallKey{object, small_class, p});
  return it == small_votes_.end() ? 0 : static_cast<std::uint32_t>(it->second.size());
}

std::optional<Vec2> GraphBuilder::frontOf(const Object3D& o) const {
  const auto it = views_.find(o.id);
  if (it == views_.end() || it->second.keyframes.empty()) return std::nullopt;
  const ObjectViews& v = it->second;
  const Vec2 at = o.centroid.head<2>();
  if (!v.front_known || v.front_at != at) {
    v.front = computeFront(v.camera_xy, at);
    v.front_at = at;
    v.front_known = true;
  }
  return v.front;
}

bool GraphBuilder::viewsConsistent() const {
  std::vector<Vec2> record_cameras;
  for (const auto& [id, v] : views_) {
    if (v.keyframes.empty() || v.keyframes.size() != v.camera_xy.size()) return false;
    if (!std::is_sorted(v.keyframes.begin(), v.keyframes.end()) ||
        std::adjacent_find(v.keyframes.begin(), v.keyframes.end()) != v.keyframes.end())
      return false;
    record_cameras.clear();
    for (const KeyframeId k : v.keyframes) {
      const auto r = records_.find(k);
      if (r == records_.end()) return false;
      record_cameras.emplace_back(r->second.T_world_sensor.translation().head<2>());
    }
    if (record_cameras != v.camera_xy) return false;
    if (v.front_known && computeFront(record_cameras, v.front_at) != v.front) return false;
  }
  return true;
}

std::optional<Vec2> GraphBuilder::computeFront(const std::vector<Vec2>& cameras_xy,
                                               const Vec2& at) const {
  // Every keyframe listed in views_ has a record when this runs (refreshGraph() comes after the
  // new record is stored), at the pose contribute() saw: camera_xy is its position.
  Vec2 sum = Vec2::Zero();
  std::size_t n = 0;
  for (const Vec2& camera : cameras_xy) {
    const Vec2 d = camera - at;
    if (d.norm() < 0.1) continue;
    sum += d.normalized();
    ++n;
  }
  if (n == 0) return std::nullopt;
  const double concentration = sum.norm() / static_cast<double>(n);
  if (concentration < config_.front_min_concentration || sum.norm() < 1e-9) return std::nullopt;
  return Vec2(sum / sum.norm());
}

const Aabb& GraphBuilder::boxOf(const Object3D& o) const {
  CachedBox& c = boxes_[o.id];
  const bool same = c.voxels == o.voxels.size() && c.hull.min == o.aabb.min &&
                    c.hull.max == o.aabb.max && c.centroid == o.centroid;
  if (!same || c.voxels == 0) {
    c.voxels = o.voxels.size();
    c.hull = o.aabb;
    c.centroid = o.centroid;
    c.box = trimmedBox(o, config_.box_trim_fraction);
  }
  return c.box;
}

AmodalCentroid GraphBuilder::amodalCentroidOf(const Object3D& o,
                                              const Vec3& base_centroid_W) const {
  const auto prior = size_priors_.find(o.class_id);
  if (prior == size_priors_.end()) {
    return estimateAmodalCentroid(base_centroid_W, {}, {}, nullptr, config_.amodal);
  }
  std::vector<Vec3> sensors;
  if (const auto it = views_.find(o.id); it != views_.end()) {
    for (const KeyframeId k : it->second.keyframes) {
      if (const auto r = records_.find(k); r != records_.end()) {
        sensors.emplace_back(r->second.T_world_sensor.translation());
      }
    }
  }
  const std::vector<Vec3> points = voxelCentres(o);
  return estimateAmodalCentroid(base_centroid_W, points, sensors, &prior->second, config_.amodal);
}

ObjectNode GraphBuilder::makeNode(const Object3D& o) const {
  ObjectNode n;
  n.id = o.id;
  n.class_id = o.class_id;
  n.class_name = labels_.validClass(o.class_id) ? labels_.className(o.class_id) : "unknown";
  n.name = (labels_.validClass(o.class_id) ? labels_.shortName(o.class_id) : "object") + "_" +
           std::to_string(o.id);
  n.confidence = o.confidence;
  const Aabb& box = boxOf(o);
  n.centroid = config_.centroid_from_aabb ? box.center() : o.centroid;
  if (config_.amodal_centroids) n.centroid = amodalCentroidOf(o, n.centroid).centroid_W;
  n.aabb = box;
  n.voxel_count = o.voxels.size();
  n.observations = o.observation_count;
  n.first_seen = o.first_seen;
  n.last_seen = o.last_seen;
  if (const auto it = records_.find(o.first_seen); it != records_.end()) {
    n.first_seen_stamp = it->second.stamp;
  }
  if (const auto it = records_.find(o.last_seen); it != records_.end()) {
    n.last_seen_stamp = it->second.stamp;
  }
  n.is_thing = labels_.isThing(o.class_id);
  const Vec3 s = box.size();
  n.is_large = labels_.isLarge(o.class_id) ||
               (n.is_thing && std::max(s.x(), s.y()) >= config_.large_min_extent_m);
  if (config_.small_object_evidence && n.is_large) n.small_objects = smallObjectsOf(o.id);
  if (have_regions_) {
    if (const auto it = last_regions_.object_region.find(o.id);
        it != last_regions_.object_region.end()) {
      n.region = it->second;
    }
  }
  return n;
}

std::vector<RelationEdge> GraphBuilder::pairRelations(const Object3D& s, const Object3D& o) const {
  std::vector<RelationEdge> out;
  const std::uint32_t cov = covisibility(s.id, o.id);
  struct Vote {
    PredicateId p;
    std::uint32_t support;
    double score_sum;
    double confidence;
  };
  std::vector<Vote> votes;
  const auto first =
      votes_.lower_bound(Triplet{s.id, o.id, std::numeric_limits<PredicateId>::min()});
  if (config_.no_fusion) {
    const auto c = covis_.find({std::min(s.id, o.id), std::max(s.id, o.id)});
    if (c != covis_.end() && !c->second.empty()) {
      const KeyframeId latest = *c->second.rbegin();
      for (auto it = first;
           it != votes_.end() && it->first.subject == s.id && it->first.object == o.id; ++it) {
        if (const auto v = it->second.scores.find(latest); v != it->second.scores.end()) {
          votes.push_back({it->first.predicate, 1, v->second, v->second});
        }
      }
    }
  } else {
    for (auto it = first;
         it != votes_.end() && it->first.subject == s.id && it->first.object == o.id; ++it) {
      const auto n = static_cast<std::uint32_t>(it->second.scores.size());
      const double conf = cov ? static_cast<double>(n) / cov : 0.0;
      if (n >= config_.min_support && conf >= config_.min_confidence) {
        votes.push_back({it->first.predicate, n, it->second.sum(shortcuts_), conf});
      }
    }
  }
  std::sort(votes.begin(), votes.end(), [](const Vote& a, const Vote& b) {
    if (a.confidence != b.confidence) return a.confidence > b.confidence;
    if (a.score_sum != b.score_sum) return a.score_sum > b.score_sum;
    return a.p < b.p;
  });

  auto edge = [&](PredicateId p, double conf, std::uint32_t support, RelationSource src) {
    RelationEdge e;
    e.subject = s.id;
    e.object = o.id;
    e.predicate = p;
    e.predicate_name = labels_.predicateName(p);
    e.confidence = std::clamp(conf, 0.0, 1.0);
    e.support = support;
    e.covisible = cov;
    e.source = src;
    return e;
  };

  if (config_.relations == RelationSource::k2d) {
    if (!votes.empty()) {
      out.push_back(edge(votes[0].p, votes[0].confidence, votes[0].support, RelationSource::k2d));
    }
    return out;
  }

  if (shortcuts_ && config_.relations == RelationSource::kFused && votes.empty() &&
      geometry_only_needs_overlap_) {
    // Without a 2D vote only on / in can come out, and both need the footprints to overlap
    // (evaluate(): on needs overlap_a >= min_support_overlap > 0, in a positive intersection).
    const Aabb& bs = boxOf(s);
    const Aabb& bo = boxOf(o);
    const double ox = std::min(bs.max.x(), bo.max.x()) - std::max(bs.min.x(), bo.min.x());
    const double oy = std::min(bs.max.y(), bo.max.y()) - std::max(bs.min.y(), bo.min.y());
    if (!(ox > 0.0 && oy > 0.0)) return out;
  }
  GeometricBox a{boxOf(s), s.centroid, frontOf(s), s.class_id};
  GeometricBox b{boxOf(o), o.centroid, frontOf(o), o.class_id};
  const GeometricVerdict verdict = geometry_.evaluate(a, b);
  // beside is symmetric: geometry states it once, with the smaller object as subject.
  const double vs = boxVolume(a.aabb), vo = boxVolume(b.aabb);
  const bool beside_subject = vs < vo || (vs == vo && s.id < o.id);
  auto geoScore = [&](PredicateId p) -> std::optional<double> {
    for (const auto& [q, score] : verdict.holds) {
      if (q == p) return score;
    }
    return std::nullopt;
  };
  auto topGeometric = [&](const std::set<PredicateId>* allowed) -> std::optional<PredicateId> {
    for (const auto p : geometric_priority_) {
      if (allowed && !allowed->count(p)) continue;
      if (!verdict.holdsPredicate(p)) continue;
      if (labels_.predicateName(p) == "beside" && !beside_subject) continue;
      return p;
    }
    return std::nullopt;
  };

  if (config_.relations == RelationSource::k3d) {
    if (const auto p = topGeometric(nullptr)) {
      out.push_back(edge(*p, *geoScore(*p), 0, RelationSource::k3d));
    }
    return out;
  }

  // fused
  std::vector<Vote> kept;
  for (const auto& v : votes) {
    if (geometry_.isSpatial(v.p) && verdict.rulesOut(v.p)) continue;
    kept.push_back(v);
  }
  if (!kept.empty()) {
    std::size_t pick = 0;
    for (std::size_t i = 1; i < kept.size(); ++i) {
      if (kept[0].confidence - kept[i].confidence > config_.tie_margin) break;
      if (!geoScore(kept[0].p) && geoScore(kept[i].p)) {
        pick = i;
        break;
      }
    }
    const Vote& v = kept[pick];
    if (const auto g = geoScore(v.p)) {
      out.push_back(
          edge(v.p, 1.0 - (1.0 - v.confidence) * (1.0 - *g), v.support, RelationSource::kFused));
    } else {
      out.push_back(edge(v.p, v.confidence, v.support, RelationSource::k2d));
    }
    return out;
  }
  if (const auto p = topGeometric(&geometry_only_)) {
    out.push_back(edge(*p, *geoScore(*p), 0, RelationSource::k3d));
  }
  return out;
}

void GraphBuilder::refreshGraph(const ObjectIndex& index, const std::set<ObjectId>& dirty,
                                bool all) {
  const auto& objects = index.objects();
  auto inGraph = [&](const Object3D& o) {
    return o.observation_count >= config_.min_observations && views(o.id) >= config_.min_views;
  };
  // Nodes
  if (all) {
    std::vector<ObjectId> stale;
    for (const auto& [id, n] : graph_.objects()) {
      const auto it = objects.find(id);
      if (it == objects.end() || !inGraph(it->second)) stale.push_back(id);
    }
    for (const auto id : stale) graph_.removeObject(id);
    for (const auto& [id, o] : objects) {
      if (inGraph(o)) graph_.upsertObject(makeNode(o));
    }
  } else {
    for (const auto id : dirty) {
      const auto it = objects.find(id);
      if (it == objects.end() || !inGraph(it->second)) {
        graph_.removeObject(id);
      } else {
        graph_.upsertObject(makeNode(it->second));
      }
    }
  }
  // Relations of the pairs touching dirty objects (all pairs on a full refresh).
  bool changed = false;
  // A pair with a relation in either direction keeps both keys (one may hold none), so the pairs
  // of an object are one key range.
  auto recompute = [&](const Object3D& x, const Object3D& y) {
    auto rel_xy = pairRelations(x, y);
    auto rel_yx = pairRelations(y, x);
    const std::pair<ObjectId, ObjectId> key_xy{x.id, y.id}, key_yx{y.id, x.id};
    if (!rel_xy.empty() || !rel_yx.empty()) {
      pair_relations_[key_xy] = std::move(rel_xy);
      pair_relations_[key_yx] = std::move(rel_yx);
      changed = true;
      return;
    }
    for (const auto& key : {key_xy, key_yx}) {
      if (const auto it = pair_relations_.find(key); it != pair_relations_.end()) {
        changed = changed || !it->second.empty();
        pair_relations_.erase(it);
      }
    }
  };
  if (all) pair_relations_.clear(), changed = true;
  std::set<ObjectId> todo = dirty;
  if (all) {
    for (const auto& [id, o] : objects) todo.insert(id);
  }
  auto dropPair =
      [&](std::map<std::pair<ObjectId, ObjectId>, std::vector<RelationEdge>>::iterator it) {
        changed = changed || !it->second.empty();
        return pair_relations_.erase(it);
      };
  // Drop the relations of objects that left the graph. After every refresh both ends of each
  // pair are in the graph, and what decides that (the object, its views) changes only for dirty
  // objects: so only a dirty object now out of the graph has pairs to drop. Walking every pair
  // instead grew with the graph.
  if (shortcuts_) {
    for (const auto id : dirty) {
      const auto it = objects.find(id);
      if (it != objects.end() && inGraph(it->second)) continue;
      auto p = pair_relations_.lower_bound({id, 0});
      while (p != pair_relations_.end() && p->first.first == id) {
        const auto mirror = pair_relations_.find({p->first.second, id});
        if (mirror != pair_relations_.end()) dropPair(mirror);
        p = dropPair(p);
      }
    }
  } else {
    for (auto it = pair_relations_.begin(); it != pair_relations_.end();) {
      const auto s = objects.find(it->first.first), o = objects.find(it->first.second);
      if (s == objects.end() || o == objects.end() || !inGraph(s->second) || !inGraph(o->second)) {
        it = dropPair(it);
      } else {
        ++it;
      }
    }
  }
  std::set<std::pair<ObjectId, ObjectId>> done;
  // The footprint grid follows the index's objects. An object whose box can have changed is dirty
  // (added, updated or removed), so the dirty ids bring the grid up to date; a full refresh,
  // another index, or a refresh after one without shortcuts fills it again.
  const bool scan = config_.relations != RelationSource::k2d;
  if (scan && shortcuts_) {
    if (all || footprints_index_ != &index) {
      footprints_.clear();
      for (const auto& [oid, o] : objects) footprints_.set(oid, o.aabb);
      footprints_index_ = &index;
    } else {
      for (const auto id : dirty) {
        if (const auto it = objects.find(id); it != objects.end()) {
          footprints_.set(id, it->second.aabb);
        } else {
          footprints_.erase(id);
        }
      }
    }
  } else {
    footprints_index_ = nullptr;
  }
  std::vector<ObjectId>& partners = scratch_partners_;
  std::vector<ObjectId>& candidates = scratch_candidates_;
  for (const auto id : todo) {
    const auto it = objects.find(id);
    if (it == objects.end() || !inGraph(it->second)) continue;
    const Object3D& x = it->second;
    partners.clear();
    if (scan && shortcuts_) {
      candidates.clear();
      footprints_.candidates(x.aabb, candidates);
      for (const auto oid : candidates) {
        if (oid != id && geometry_.nearEnough(x.aabb, *footprints_.box(oid))) {
          partners.push_back(oid);
        }
      }
    } else if (scan) {
      for (const auto& [oid, o] : objects) {
        if (oid != id && geometry_.nearEnough(x.aabb, o.aabb)) partners.push_back(oid);
      }
    }
    if (const auto pit = partners_.find(id); pit != partners_.end()) {
      partners.insert(partners.end(), pit->second.begin(), pit->second.end());
    }
    std::sort(partners.begin(), partners.end());
    partners.erase(std::unique(partners.begin(), partners.end()), partners.end());
    for (const auto pid : partners) {
      const auto pair = std::pair{std::min(id, pid), std::max(id, pid)};
      if (!done.insert(pair).second) continue;
      const auto p = objects.find(pid);
      if (p == objects.end() || !inGraph(p->second)) continue;
      recompute(x, p->second);
    }
  }
  if (changed) {
    std::vector<RelationEdge> flat;
    for (const auto& [key, rel] : pair_relations_) flat.insert(flat.end(), rel.begin(), rel.end());
    graph_.setRelations(std::move(flat));
  }
}

void GraphBuilder::updateRegions(const std::vector<RegionVoxel>& voxels, double voxel_size) {
  updateRegions(regions_.rasterize(voxels, voxel_size));
}

void GraphBuilder::updateRegions(const RegionCellGrid& cells) {
  last_regions_ = regions_.segment(cells, graph_.objects());
  have_regions_ = true;
  graph_.setRegions(last_regions_.regions, last_regions_.connections);
  for (const auto& [id, n] : graph_.objects()) {
    std::optional<RegionId> region;
    if (const auto it = last_regions_.object_region.find(id);
        it != last_regions_.object_region.end()) {
      region = it->second;
    }
    if (n.region != region) {
      ObjectNode copy = n;
      copy.region = region;
      graph_.upsertObject(copy);
    }
  }
}

}  // namespace g2n
