#pragma once
// Helpers shared by the voxel map and extractor tests: a room of boxes, rendered keyframes, and
// exact snapshots of map state.

#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>
#include <vector>

#include "g2n/mapping/label_projector.hpp"
#include "g2n/mapping/object_extractor.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"
#include "mapping/same_objects.hpp"
#include "mapping/synthetic_scene.hpp"

namespace g2n::test {

struct SceneFrame {
  KeyframeId id;
  Isometry3 T_world_camera;
  LabeledCloud cloud;
};

// Floor, a wall, two separated chairs, a table and a couch.
inline std::vector<SceneBox> roomBoxes(const LabelSpace& labels) {
  const ClassId chair = labels.requireClass("chair");
  return {
      {Vec3(-3, -3, -0.1), Vec3(3, 3, 0.0), labels.requireClass("floor-other-merged"), 0.9f, 0},
      {Vec3(-3, 2.9, 0.0), Vec3(3, 3.0, 2.0), labels.requireClass("wall-other-merged"), 0.9f, 0},
      {Vec3(-1.2, -0.3, 0.0), Vec3(-0.8, 0.1, 0.6), chair, 0.8f, 0},
      {Vec3(0.8, -0.3, 0.0), Vec3(1.2, 0.1, 0.6), chair, 0.7f, 0},
      {Vec3(-0.4, 0.8, 0.0), Vec3(0.4, 1.4, 0.7), labels.requireClass("dining table"), 0.95f, 0},
      {Vec3(-0.5, -1.6, 0.0), Vec3(0.7, -1.0, 0.5), labels.requireClass("couch"), 0.6f, 0},
  };
}

inline std::vector<SceneFrame> renderFrames(const std::vector<SceneBox>& boxes,
                                            const std::vector<Isometry3>& poses,
                                            const LabelSpace& labels, int width = 160,
                                            int height = 120, KeyframeId first_id = 1) {
  const PinholeCamera cam(smallIntrinsics(width, height));
  const LabelProjector projector;
  std::vector<SceneFrame> frames;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const RenderedFrame r = render(cam, poses[i], boxes, labels);
    frames.push_back(
        SceneFrame{first_id + i, poses[i], projector.fromDepth(cam, r.depth, r.psg, labels)});
  }
  return frames;
}

inline std::vector<Isometry3> roomPoses(int n) {
  return orbit(Vec3(0, 0, 0.3), 3.2, 1.2, n, 0.1, 2.0 * M_PI);
}

// Everything the map's state consists of, in a canonical order.
struct MapSnapshot {
  std::vector<std::tuple<VoxelKey, std::vector<ClassWeight>, std::uint32_t>> voxels;
  std::vector<std::tuple<VoxelKey, VoxelKey, std::uint32_t>> split_edges;
  friend bool operator==(const MapSnapshot&, const MapSnapshot&) = default;
};

inline MapSnapshot snapshot(const SemanticVoxelMap& map) {
  MapSnapshot s;
  map.forEachVoxel([&](const VoxelKey& k, const VoxelLabel& l) {
    s.voxels.emplace_back(k, map.classWeights(k), l.observations);
  });
  std::sort(s.voxels.begin(), s.voxels.end(),
            [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
  map.forEachSplitEdge([&](const VoxelKey& a, const VoxelKey& b, std::uint32_t n) {
    s.split_edges.emplace_back(a, b, n);
  });
  std::sort(s.split_edges.begin(), s.split_edges.end());
  return s;
}

// Integrates `frames` at drifted poses (drift step * i, seed offset + i), updating `ex` after
// each; returns the true poses as the loop closure's corrections.
inline std::map<KeyframeId, Isometry3> integrateDrifted(SemanticVoxelMap& map, ObjectExtractor& ex,
                                                        const std::vector<SceneFrame>& frames,
                                                        double drift_step, int seed_offset) {
  std::map<KeyframeId, Isometry3> corrections;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    map.integrate(frames[i].id,
                  drifted(frames[i].T_world_camera, drift_step * static_cast<double>(i),
                          static_cast<int>(i) + seed_offset),
                  frames[i].cloud);
    ex.update(map);
    corrections[frames[i].id] = frames[i].T_world_camera;
  }
  return corrections;
}

// `frames` integrated at their true poses in one go and extracted once: what a map that got there
// through pose updates must equal.
struct FreshBuild {
  FreshBuild(const std::vector<SceneFrame>& frames, const LabelSpace& labels)
      : map(SemanticVoxelMapConfig{}, labels), extractor(ObjectExtractorConfig{}, labels) {
    for (const auto& f : frames) map.integrate(f.id, f.T_world_camera, f.cloud);
    extractor.update(map);
  }
  SemanticVoxelMap map;
  ObjectExtractor extractor;
};

// Fed keyframe by keyframe with an update after each, the extractor must end with the objects
// of one full pass (`full`).
inline void expectIncrementalEqualsFull(const std::vector<SceneFrame>& frames,
                                        const ObjectExtractorConfig& config,
                                        const std::map<ObjectId, Object3D>& full) {
  const LabelSpace& labels = LabelSpace::psg();
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, labels);
  ObjectExtractor inc(config, labels);
  for (const auto& f : frames) {
    map.integrate(f.id, f.T_world_camera, f.cloud);
    inc.update(map);
  }
  expectSameObjects(inc.objects(), full);
}

}  // namespace g2n::test
