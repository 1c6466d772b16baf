#include "g2n/pipeline/graph2nav.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "g2n/graph/map_object_index.hpp"
#include "g2n/mapping/huge_page_allocator.hpp"

namespace g2n {

namespace {
using Clock = std::chrono::steady_clock;

// A point in time on both clocks: wall (steady) and this thread's CPU time.
struct Stamp {
  Clock::time_point wall;
  double cpu_ms;
};
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}
Stamp now() { return Stamp{Clock::now(), threadCpuMs()}; }
// Elapsed since t0 on each clock, in ms.
struct Elapsed {
  double wall_ms;
  double cpu_ms;
};
Elapsed since(const Stamp& t0) {
  const Stamp t = now();
  return Elapsed{std::chrono::duration<double, std::milli>(t.wall - t0.wall).count(),
                 t.cpu_ms - t0.cpu_ms};
}

int bitsFor(std::uint64_t span) {
  int b = 0;
  while (b < 64 && (span >> b) != 0) ++b;
  return b;
}

// Sorts by key, (x, y, z) lexicographic - the order std::sort with VoxelKey's operator< gives
// (keys are unique, so any correct sort gives the same sequence). LSD radix sort on the key packed
// relative to the voxels' min corner: a few linear passes instead of a comparison sort, which took
// most of a region update at 5M voxels. Falls back to std::sort when the packed key would not fit
// 63 bits (a map over 2^21 voxels along every axis).
void sortByKey(std::vector<RegionVoxel>& voxels, std::vector<RegionVoxel>& tmp) {
  if (voxels.size() < 2) return;
  VoxelKey lo = voxels.front().key, hi = lo;
  for (const auto& v : voxels) {
    lo.x = std::min(lo.x, v.key.x), hi.x = std::max(hi.x, v.key.x);
    lo.y = std::min(lo.y, v.key.y), hi.y = std::max(hi.y, v.key.y);
    lo.z = std::min(lo.z, v.key.z), hi.z = std::max(hi.z, v.key.z);
  }
  auto span = [](std::int32_t a, std::int32_t b) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(b) - a);
  };
  const int bz = bitsFor(span(lo.z, hi.z)), by = bitsFor(span(lo.y, hi.y));
  const int bits = bitsFor(span(lo.x, hi.x)) + by + bz;
  if (bits > 63) {
    std::sort(voxels.begin(), voxels.end(),
              [](const RegionVoxel& a, const RegionVoxel& b) { return a.key < b.key; });
    return;
  }
  auto packed = [&](const VoxelKey& k) {
    return (span(lo.x, k.x) << (by + bz)) | (span(lo.y, k.y) << bz) | span(lo.z, k.z);
  };
  constexpr int kDigitBits = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigitBits;
  tmp.resize(voxels.size());
  std::vector<std::size_t> offset(kBuckets);
  for (int shift = 0; shift < bits; shift += kDigitBits) {
    std::fill(offset.begin(), offset.end(), 0);
    for (const auto& v : voxels) ++offset[(packed(v.key) >> shift) & (kBuckets - 1)];
    std::size_t sum = 0;
    for (auto& o : offset) sum += std::exchange(o, sum);
    for (const auto& v : voxels) tmp[offset[(packed(v.key) >> shift) & (kBuckets - 1)]++] = v;
    voxels.swap(tmp);
  }
}
}  // namespace

void PipelineConfig::validate() const {
  projector.validate();
  map.validate();
  objects.validate();
  graph.validate();
}

namespace {
const std::vector<GraphBuilderConfig>& validVariants(const std::vector<GraphBuilderConfig>& v) {
  if (v.empty()) throw std::invalid_argument("Graph2Nav: graph_variants must not be empty");
  for (std::size_t i = 0; i < v.size(); ++i) {
    try {
      v[i].validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("Graph2Nav: graph_variants[" + std::to_string(i) +
                                  "]: " + e.what());
    }
  }
  return v;
}
}  // namespace

Graph2Nav::Graph2Nav(const PipelineConfig& config, const SensorRig& rig, const LabelSpace& labels)
    : Graph2Nav(config, rig, std::vector<GraphBuilderConfig>{config.graph}, labels) {}

Graph2Nav::Graph2Nav(const PipelineConfig& config, const SensorRig& rig,
                     const std::vector<GraphBuilderConfig>& graph_variants,
                     const LabelSpace& labels)
    : config_(config),
      rig_(rig),
      labels_(labels),
      projector_((config.validate(), validVariants(graph_variants), config.projector)),
      map_(config.map, labels),
      extractor_(config.objects, labels),
      index_(std::make_unique<MapObjectIndex>(map_, extractor_)) {
  extractor_.watch(map_);  // the map is empty: even the first update reads only object voxels
  for (const auto& g : graph_variants)
    builders_.push_back(std::make_unique<GraphBuilder>(g, labels));
  config_.graph = graph_variants.front();
  makeRegionGrids();
  rig_.camera.validate();
  // Size the per-frame buffers for the rig's frames now rather than in the first keyframes.
  if (rig_.kind == SensorKind::kRgbd) {
    const auto stride = static_cast<std::size_t>(config_.projector.pixel_stride);
    const auto w = static_cast<std::size_t>(rig_.camera.width);
    const auto h = static_cast<std::size_t>(rig_.camera.height);
    const std::size_t points = ((w + stride - 1) / stride) * ((h + stride - 1) / stride);
    cloud_.points.reserve(points);
    prefaultForWrite(cloud_.points.data(), cloud_.points.capacity() * sizeof(LabeledPoint));
    map_.reserveFrame(points);
    // The first keyframes insert every voxel they see: start with the pool's first chunk mapped.
    map_.reserveVoxels(points);
  }
}

Graph2Nav::~Graph2Nav() = default;

KeyframeResult Graph2Nav::addKeyframe(const Keyframe& keyframe, const PanopticGraph2D& psg) {
  requireValidPose(keyframe.T_world_sensor, "keyframe " + std::to_string(keyframe.id) + " pose");
  if (map_.contains(keyframe.id)) {
    throw std::invalid_argument("Graph2Nav: keyframe " + std::to_string(keyframe.id) +
                                " added twice");
  }
  psg.validate(labels_, /*check_pixels=*/false);  // pixels are checked while projecting
  KeyframeResult result;
  result.id = keyframe.id;
  const Stamp t0 = now();

  Stamp t = t0;
  LabeledCloud& cloud = cloud_;
  if (rig_.kind == SensorKind::kRgbd) {
    projector_.fromDepth(PinholeCamera(rig_.camera), keyframe.depth, psg, labels_, cloud);
  } else {
    const LidarCamera lidar(PinholeCamera(rig_.camera), rig_.T_camera_lidar, rig_.lidar_min_range_m,
                            rig_.lidar_max_range_m);
    projector_.fromLidar(lidar, keyframe.points_L, psg, labels_, cloud);
  }
  std::vector<KeyframeRecord> records;
  records.reserve(builders_.size());
  for (const auto& b : builders_) {
    records.push_back(
        b->makeRecord(keyframe.id, keyframe.stamp, keyframe.T_world_sensor, cloud, psg));
  }
  const Elapsed projection = since(t);
  result.projection = cloud.stats;

  t = now();
  map_.integrate(keyframe.id, keyframe.T_world_sensor, cloud);
  const Elapsed fusion = since(t);

  t = now();
  result.objects = extractor_.update(map_);
  const Elapsed extraction = since(t);

  t = now();
  result.segments = records.front().segments.size();
  for (std::size_t v = 0; v < builders_.size(); ++v) {
    builders_[v]->addKeyframe(std::move(records[v]), *index_, result.objects.added,
                              result.objects.updated, result.objects.removed);
  }
  for (const auto& s : builders_.front()->keyframes().at(keyframe.id).segments) {
    if (s.object) ++result.segments_associated;
  }
  if (config_.region_interval > 0 && ++since_regions_ >= config_.region_interval) {
    const Stamp tr = now();
    updateRegions();
    const Elapsed e = since(tr);
    addLatency("regions", e.wall_ms, e.cpu_ms);
  }
  const Elapsed graph = since(t);

  const Elapsed total = since(t0);
  result.total_ms = total.wall_ms;
  result.total_cpu_ms = total.cpu_ms;
  addLatency("projection", projection.wall_ms, projection.cpu_ms);
  addLatency("fusion", fusion.wall_ms, fusion.cpu_ms);
  addLatency("extraction", extraction.wall_ms, extraction.cpu_ms);
  addLatency("graph", graph.wall_ms, graph.cpu_ms);
  addLatency("total", total.wall_ms, total.cpu_ms);
  return result;
}

void Graph2Nav::addLatency(const std::string& stage, double wall_ms, double cpu_ms) {
  latency_.add(stage, wall_ms);
  cpu_latency_.add(stage, cpu_ms);
}

void Graph2Nav::applyPoseUpdates(const std::map<KeyframeId, Isometry3>& T_world_sensor_new) {
  if (T_world_sensor_new.empty()) return;
  const Stamp t0 = now();
  map_.applyPoseUpdates(T_world_sensor_new);  // validates everything first
  const Elapsed fusion = since(t0);
  Stamp t = now();
  const ObjectUpdate upd = extractor_.update(map_);
  const Elapsed extraction = since(t);
  t = now();
  for (const auto& b : builders_) {
    b->applyPoseUpdates(T_world_sensor_new, *index_, upd.added, upd.updated, upd.removed);
  }
  const Elapsed graph = since(t);
  const Elapsed e = since(t0);
  addLatency("pose_update", e.wall_ms, e.cpu_ms);
  // Where a batch goes: moving the keyframes in the map, re-extraction, the builders.
  addLatency("pose_update_fusion", fusion.wall_ms, fusion.cpu_ms);
  addLatency("pose_update_extraction", extraction.wall_ms, extraction.cpu_ms);
  addLatency("pose_update_graph", graph.wall_ms, graph.cpu_ms);
}

std::vector<RegionVoxel> Graph2Nav::fusedVoxels(int stride) const {
  std::vector<RegionVoxel> out, scratch;
  collectFusedVoxels(stride, out, scratch);
  return out;
}

void Graph2Nav::collectFusedVoxels(int stride, std::vector<RegionVoxel>& out,
                                   std::vector<RegionVoxel>& scratch) const {
  out.clear();
  // The map grows between region updates: grow these buffers in 1.5x steps, in huge pages mapped
  // in one call (millions of voxels; 4 KiB pages faulted one by one cost more than the sort).
  const std::size_t want = stride == 1 ? map_.numVoxels() : map_.numVoxels() / 8;
  for (std::vector<RegionVoxel>* v : {&out, &scratch}) {
    if (want <= v->capacity()) continue;
    v->reserve(std::max(want, v->capacity() + v->capacity() / 2));
    adviseHugeAndPrefault(v->data(), v->capacity() * sizeof(RegionVoxel));
  }
  auto keep = [stride](std::int32_t x) {
    return stride <= 1 || ((x % stride) + stride) % stride == 0;
  };
  map_.forEachVoxelClass([&](const VoxelKey& k, ClassId class_id) {
    if (class_id == kNoClass) return;
    if (!keep(k.x) || !keep(k.y) || !keep(k.z)) return;
    out.push_back(RegionVoxel{k, class_id});
  });
  // forEachVoxel's order is unspecified; sort so regions and exports are deterministic.
  sortByKey(out, scratch);
}

void Graph2Nav::makeRegionGrids() {
  region_grids_.clear();
  builder_grid_.clear();
  for (const auto& b : builders_) {
    const RegionSegmenter& seg = b->regionSegmenter();
    std::size_t g = 0;
    while (g < region_grids_.size() && !region_grids_[g].sameCells(seg, map_.voxelSize())) ++g;
    if (g == region_grids_.size()) region_grids_.emplace_back(seg, map_.voxelSize());
    builder_grid_.push_back(g);
  }
}

void Graph2Nav::updateRegions() {
  since_regions_ = 0;
  try {
    region_mirror_.sync(map_, region_changes_, region_resync_);
    map_.clearChangedBlocks();
    for (auto& g : region_grids_) g.update(region_changes_);
    region_resync_ = false;
  } catch (...) {
    // Mirror and grids may disagree with each other now: both start over from the whole map.
    region_mirror_.clear();
    makeRegionGrids();
    region_resync_ = true;
    throw;
  }
  std::vector<RegionCellGrid> cells;
  cells.reserve(region_grids_.size());
  for (auto& g : region_grids_) cells.push_back(g.cells());
  for (std::size_t v = 0; v < builders_.size(); ++v) {
    builders_[v]->updateRegions(cells[builder_grid_[v]]);
  }
}

void Graph2Nav::finalize() {
  const Stamp t0 = now();
  for (const auto& b : builders_) b->finalize(*index_);
  updateRegions();
  const Elapsed e = since(t0);
  addLatency("finalize", e.wall_ms, e.cpu_ms);
}

}  // namespace g2n
