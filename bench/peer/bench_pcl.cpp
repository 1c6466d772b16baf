// PCL peers for the mapping benchmarks (built with -DG2N_PEER_BENCH=ON): the same VGA cloud
// through pcl::VoxelGrid, and the same box-field voxel centres through
// pcl::EuclideanClusterExtraction, whose partition is checked against ObjectExtractor's.
#include <benchmark/benchmark.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "g2n/mapping/object_extractor.hpp"
#include "g2n/mapping/semantic_voxel_map.hpp"
#include "peer/mapping_world.hpp"

namespace {

using namespace g2n;

// pcl::VoxelGrid at 5 cm on the VGA cloud BM_IntegrateDepthFrame integrates (camera frame).
void BM_PclVoxelGrid(benchmark::State& state) {
  const LabeledCloud labeled = benchworld::corridorDepthCloud(3.15);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(labeled.points.size());
  for (const auto& p : labeled.points)
    cloud->push_back(pcl::PointXYZ(p.p_S.x(), p.p_S.y(), p.p_S.z()));
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(0.05f, 0.05f, 0.05f);
  pcl::PointCloud<pcl::PointXYZ> out;
  for (auto _ : state) {
    grid.filter(out);
    benchmark::DoNotOptimize(out.size());
  }
  state.counters["points"] = static_cast<double>(cloud->size());
  state.counters["voxels"] = static_cast<double>(out.size());
}
BENCHMARK(BM_PclVoxelGrid)->Unit(benchmark::kMillisecond);

// Object-class voxel centres of the box-field map, one cloud per class (Euclidean clustering
// knows no classes), and the voxel key of every point.
struct ClassClouds {
  std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> clouds;
  std::vector<std::vector<VoxelKey>> keys;
};

ClassClouds classClouds(const SemanticVoxelMap& map, const ObjectExtractor& ex) {
  std::map<ClassId, std::size_t> index;
  ClassClouds cc;
  map.forEachVoxel([&](const VoxelKey& k, const VoxelLabel& l) {
    if (!ex.isObjectClass(l.class_id)) return;
    auto [it, inserted] = index.emplace(l.class_id, cc.clouds.size());
    if (inserted) {
      cc.clouds.emplace_back(new pcl::PointCloud<pcl::PointXYZ>);
      cc.keys.emplace_back();
    }
    const Vec3 c = map.centerOf(k);
    cc.clouds[it->second]->push_back(pcl::PointXYZ(c.x(), c.y(), c.z()));
    cc.keys[it->second].push_back(k);
  });
  return cc;
}

void BM_PclEuclideanCluster(benchmark::State& state) {
  const benchworld::BoxField field = benchworld::makeBoxField(29, 0.05);
  SemanticVoxelMap map(SemanticVoxelMapConfig{}, LabelSpace::psg());
  benchworld::integrateField(map, field);
  ObjectExtractorConfig cfg;
  cfg.split_instances = false;  // plain same-class 26-connectivity, as Euclidean clustering
  ObjectExtractor ex(cfg, LabelSpace::psg());
  ex.rebuild(map);
  const ClassClouds cc = classClouds(map, ex);
  // 26-neighbour centres are at most sqrt(3) s apart, the next ones 2 s: tolerance in between.
  const double tolerance = 1.9 * map.voxelSize() * cfg.tolerance_voxels;
  std::vector<std::vector<pcl::PointIndices>> clusters(cc.clouds.size());
  std::size_t points = 0;
  for (auto _ : state) {
    for (std::size_t c = 0; c < cc.clouds.size(); ++c) {
      pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
      pcl::EuclideanClusterExtraction<pcl::PointXYZ> ece;
      ece.setClusterTolerance(tolerance);
      ece.setMinClusterSize(static_cast<int>(cfg.min_voxels));
      ece.setMaxClusterSize(std::numeric_limits<int>::max());
      ece.setSearchMethod(tree);
      ece.setInputCloud(cc.clouds[c]);
      clusters[c].clear();
      ece.extract(clusters[c]);
    }
  }
  // Same partition as ObjectExtractor (split off)?
  std::set<std::vector<VoxelKey>> pcl_sets, ours;
  for (std::size_t c = 0; c < cc.clouds.size(); ++c) {
    points += cc.clouds[c]->size();
    for (const auto& ci : clusters[c]) {
      std::vector<VoxelKey> v;
      for (const int i : ci.indices) v.push_back(cc.keys[c][static_cast<std::size_t>(i)]);
      std::sort(v.begin(), v.end());
      pcl_sets.insert(std::move(v));
    }
  }
  for (const auto& [id, o] : ex.objects()) ours.insert(o.voxels);
  state.counters["points"] = static_cast<double>(points);
  state.counters["clusters"] = static_cast<double>(pcl_sets.size());
  state.counters["identical_partition"] = pcl_sets == ours ? 1.0 : 0.0;
  if (pcl_sets != ours) state.SkipWithError("PCL partition differs from ObjectExtractor's");
}
BENCHMARK(BM_PclEuclideanCluster)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
