#pragma once
// The Graph2Nav facade (DESIGN §1): keyframes + their 2D panoptic scene graphs in, the layered 3D
// scene graph out. Owns the label projector, the semantic voxel map, the object extractor and the
// graph builder; keeps per-stage latency (projection, fusion, extraction, graph, and their total
// per keyframe under "total"; "regions" inside "graph" every region_interval keyframes;
// "pose_update" with its parts "pose_update_fusion", "pose_update_extraction" and
// "pose_update_graph", "finalize") twice: wall clock (latency()) and this thread's CPU time
// (cpuLatency(), which on a shared machine leaves out the time other processes had the core).
// No I/O.
//
// Graph variants: a Graph2Nav may carry several graph builders (e.g. one per relation source,
// which paper-tables compares) over one projector, map, extractor and object index. The mapping
// side does not read the builder's config, so each builder sees exactly the objects a pipeline of
// its own would; builder(v) / graph(v) are variant v, builder() / graph() variant 0.
//
//   Graph2Nav g2n(PipelineConfig{}, rig);
//   for (...) g2n.addKeyframe(keyframe, psg);   // and g2n.applyPoseUpdates(batch) on loop closure
//   g2n.finalize();                              // exact re-derivation + regions
//   const SceneGraph& graph = g2n.graph();

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/graph/graph_builder.hpp"
#include "g2n/graph/region_grid.hpp"
#include "g2n/mapping/label_projector.hpp"
#include "g2n/mapping/object_extractor.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"
#include "g2n/pipeline/latency.hpp"

namespace g2n {

class MapObjectIndex;

struct PipelineConfig {
  LabelProjectorConfig projector;
  SemanticVoxelMapConfig map;
  ObjectExtractorConfig objects;
  GraphBuilderConfig graph;
  // Keyframes between region updates (each costs the blocks changed since the last one plus the
  // 2D grid); 0 = only in finalize().
  std::size_t region_interval = 50;
  void validate() const;  // throws std::invalid_argument naming the field
};

struct KeyframeResult {
  KeyframeId id = 0;
  ProjectionStats projection;
  ObjectUpdate objects;
  std::size_t segments = 0;
  std::size_t segments_associated = 0;
  double total_ms = 0.0;      // wall clock
  double total_cpu_ms = 0.0;  // this thread's CPU time
};

class Graph2Nav {
 public:
  Graph2Nav(const PipelineConfig& config, const SensorRig& rig,
            const LabelSpace& labels = LabelSpace::psg());
  // One builder per entry of `graph_variants` (config.graph is not used). Throws
  // std::invalid_argument when the list is empty or an entry is invalid (naming its index).
  Graph2Nav(const PipelineConfig& config, const SensorRig& rig,
            const std::vector<GraphBuilderConfig>& graph_variants,
            const LabelSpace& labels = LabelSpace::psg());
  ~Graph2Nav();
  Graph2Nav(const Graph2Nav&) = delete;
  Graph2Nav& operator=(const Graph2Nav&) = delete;

  // Throws std::invalid_argument (map and graph unchanged) when the 2D graph is invalid (unknown
  // class, relation index out of range, pixel id not listed), the depth / cloud does not match the
  // rig, the pose is invalid or the keyframe id repeats.
  KeyframeResult addKeyframe(const Keyframe& keyframe, const PanopticGraph2D& psg);
  // Loop closure: corrected poses of already added keyframes. Throws std::invalid_argument on an
  // unknown keyframe or an invalid pose (nothing changes).
  void applyPoseUpdates(const std::map<KeyframeId, Isometry3>& T_world_sensor_new);
  // Re-derives associations and evidence against the final objects and recomputes regions.
  void finalize();
  // Recomputes regions: the region grids take the voxels changed since the last call (from the
  // map's change feed), then each builder segments its grid. The same regions as segmenting
  // fusedVoxels() from scratch.
  void updateRegions();

  const SceneGraph& graph() const { return builders_.front()->graph(); }
  const GraphBuilder& builder() const { return *builders_.front(); }
  std::size_t numGraphs() const { return builders_.size(); }
  const SceneGraph& graph(std::size_t variant) const { return builders_.at(variant)->graph(); }
  const GraphBuilder& builder(std::size_t variant) const { return *builders_.at(variant); }
  const SemanticVoxelMap& map() const { return map_; }
  const ObjectExtractor& extractor() const { return extractor_; }
  const LatencyStats& latency() const { return latency_; }         // wall clock, ms
  const LatencyStats& cpuLatency() const { return cpu_latency_; }  // thread CPU time, ms
  const PipelineConfig& config() const { return config_; }
  const LabelSpace& labels() const { return labels_; }
  // The fused voxels (argmax class), for regions and exports; `stride` keeps every n-th voxel
  // along each axis (downsampling), 1 = all.
  std::vector<RegionVoxel> fusedVoxels(int stride = 1) const;

 private:
  PipelineConfig config_;
  SensorRig rig_;
  const LabelSpace& labels_;
  LabelProjector projector_;
  SemanticVoxelMap map_;
  ObjectExtractor extractor_;
  std::vector<std::unique_ptr<GraphBuilder>> builders_;  // at least one
  std::unique_ptr<MapObjectIndex> index_;
  LatencyStats latency_;
  LatencyStats cpu_latency_;
  std::size_t since_regions_ = 0;
  void addLatency(const std::string& stage, double wall_ms, double cpu_ms);
  void collectFusedVoxels(int stride, std::vector<RegionVoxel>& out,
                          std::vector<RegionVoxel>& scratch) const;

  // The per-frame buffer, kept so its pages are not faulted in (and zeroed by the kernel) again
  // for every keyframe: 7 MB of projected points a frame.
  LabeledCloud cloud_;

  // Regions (region_grid.hpp): the voxels' classes as the grids counted them, one grid per
  // distinct cell layout among the builders (variants usually share one), each builder's grid.
  FusedClassMirror region_mirror_;
  std::vector<RegionGrid> region_grids_;
  std::vector<std::size_t> builder_grid_;
  std::vector<VoxelClassChange> region_changes_;
  bool region_resync_ = false;  // an update failed midway: rebuild mirror and grids from the map
  void makeRegionGrids();
};

}  // namespace g2n
