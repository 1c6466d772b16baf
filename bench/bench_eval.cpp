// Evaluation cost: object matching (Hungarian) and the whole evaluate() on a synthetic scene.
#include <benchmark/benchmark.h>

#include <random>

#include "g2n/eval/assignment.hpp"
#include "g2n/eval/evaluation.hpp"

namespace {

using namespace g2n;

// n ground-truth objects on a grid, n estimates jittered around them, relations between
// neighbours, and 200 keyframes of observations and of 2D graphs (on true instances).
struct Scene {
  io::GroundTruth gt;
  SceneGraph graph;
  std::vector<eval::KeyframeObservations> observations;
  std::vector<eval::KeyframeRelations2D> keyframes_2d;
};

Scene makeScene(int n) {
  const auto& labels = LabelSpace::psg();
  const std::vector<std::string> classes = {"chair", "dining table", "couch", "tv", "bench"};
  std::mt19937 rng(7);
  std::normal_distribution<double> jitter(0.0, 0.15);
  Scene s;
  std::vector<RelationEdge> edges;
  for (int i = 0; i < n; ++i) {
    const std::string& cls = classes[static_cast<std::size_t>(i) % classes.size()];
    const Vec3 c(1.5 * (i % 20), 1.5 * (i / 20), 0.5);
    io::GtObject o;
    o.instance = static_cast<std::uint64_t>(i + 1);
    o.class_id = labels.requireClass(cls);
    o.class_name = cls;
    o.centroid = c;
    o.is_large = true;
    s.gt.objects.push_back(o);
    ObjectNode e;
    e.id = static_cast<ObjectId>(1000 + i);
    e.class_id = o.class_id;
    e.class_name = cls;
    e.centroid = c + Vec3(jitter(rng), jitter(rng), jitter(rng));
    e.is_large = true;
    s.graph.upsertObject(e);
    if (i > 0) {
      s.gt.relations.push_back(
          {o.instance - 1, labels.requirePredicate("beside"), "beside", o.instance});
      RelationEdge r;
      r.subject = e.id - 1;
      r.object = e.id;
      r.predicate = labels.requirePredicate("beside");
      r.predicate_name = "beside";
      r.confidence = 0.7;
      edges.push_back(r);
    }
  }
  s.graph.setRelations(edges);
  for (int k = 0; k < 200; ++k) {
    eval::KeyframeObservations kf;
    kf.keyframe = static_cast<KeyframeId>(k);
    for (int j = 0; j < 10; ++j) {
      const int i = (k * 3 + j) % n;
      const auto& o = s.gt.objects[static_cast<std::size_t>(i)];
      kf.segments.push_back({static_cast<std::uint32_t>(j + 1), o.class_id, o.class_id,
                             static_cast<ObjectId>(1000 + i),
                             o.centroid + Vec3(jitter(rng), jitter(rng), 0.0), 100});
    }
    s.observations.push_back(std::move(kf));
    eval::KeyframeRelations2D k2;
    k2.frame = static_cast<KeyframeId>(k);
    for (int j = 0; j < 10; ++j) {
      const auto instance = static_cast<std::uint64_t>((k * 3 + j) % n + 1);
      k2.visible.insert(instance);
      if (j > 0)
        k2.relations.push_back(
            {instance - 1, instance, labels.requirePredicate("beside"), 0.6 + 0.03 * j});
    }
    s.keyframes_2d.push_back(std::move(k2));
  }
  return s;
}

void BM_AssignMinCost(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  eval::CostMatrix cost(n, std::vector<std::optional<double>>(n));
  for (auto& row : cost) {
    for (auto& c : row) {
      if (u(rng) < 0.05) c = u(rng);  // gated: few allowed pairs, like real matching
    }
  }
  for (auto _ : state) benchmark::DoNotOptimize(eval::assignMinCost(cost));
  state.SetComplexityN(static_cast<int64_t>(n));
}
BENCHMARK(BM_AssignMinCost)->Arg(50)->Arg(200)->Arg(500)->Unit(benchmark::kMillisecond);

void BM_EvaluateScene(benchmark::State& state) {
  const Scene s = makeScene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(eval::evaluate(s.gt, s.graph, s.observations, std::nullopt, {},
                                            LabelSpace::psg(), s.keyframes_2d));
  }
}
BENCHMARK(BM_EvaluateScene)->Arg(100)->Arg(400)->Unit(benchmark::kMillisecond);

}  // namespace
