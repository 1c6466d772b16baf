#include "g2n/experiments/paper_tables.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/graph_json.hpp"
#include "g2n/io/run_output.hpp"
#include "g2n/io/sequence.hpp"
#include "g2n/pipeline/pipeline_config.hpp"

namespace g2n::experiments {

namespace fs = std::filesystem;

const std::vector<PaperEnvironment>& paperEnvironments() {
  // Lengths follow §V-B: "roughly from a half kilometer to a kilometer ... except the second
  // indoor environment (around 250 meters)". Table I values are the paper's.
  static const std::vector<PaperEnvironment> envs = {
      {"Indoor1", "cafeteria", SensorKind::kRgbd, 500.0, 40.0, 0.5898, 0.3867},
      {"Indoor2", "lab", SensorKind::kRgbd, 250.0, 30.0, 0.2530, 0.2236},
      {"Outdoor1", "courtyard", SensorKind::kLidarCamera, 600.0, 80.0, 0.5755, 0.3619},
      {"Outdoor2", "parking", SensorKind::kLidarCamera, 800.0, 100.0, 1.0403, 0.8407},
  };
  return envs;
}

std::string environmentNoiseProfile(const PaperEnvironment& env, const std::string& noise) {
  if (noise == "psgformer" && env.sensor == SensorKind::kLidarCamera) return "psgformer-outdoor";
  return noise;
}

PaperRelationRow paperRelationRow(eval::Environment e) {
  // Table II: 2D graph 56.67 % (17/30) → 83.33 % (25/30) indoors, 64.71 % (11/17) → 94.12 %
  // (16/17) outdoors.
  if (e == eval::Environment::kIndoor) return {56.67, 17, 83.33, 25, 30};
  return {64.71, 11, 94.12, 16, 17};
}

void PaperTablesOptions::validate() const {
  if (out_dir.empty()) throw std::invalid_argument("PaperTablesOptions.out_dir: must be set");
  if (length_m && !(std::isfinite(*length_m) && *length_m > 0.0)) {
    throw std::invalid_argument("PaperTablesOptions.length_m: must be finite and > 0");
  }
  for (const auto& name : environments) {
    const auto& envs = paperEnvironments();
    const bool known = std::any_of(envs.begin(), envs.end(), [&](const PaperEnvironment& e) {
      return e.label == name || e.world == name;
    });
    if (!known) {
      throw std::invalid_argument("PaperTablesOptions.environments: unknown environment '" + name +
                                  "' (Indoor1|cafeteria, Indoor2|lab, Outdoor1|courtyard, "
                                  "Outdoor2|parking)");
    }
  }
  if (threads < 0) throw std::invalid_argument("PaperTablesOptions.threads: must be >= 0");
  pipeline.validate();
  eval.validate();
}

std::vector<SequenceRun> runPipelines(
    const fs::path& sequence_dir, const std::vector<PipelineConfig>& configs,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  const io::SequenceReader reader(sequence_dir);
  if (!reader.hasPsg()) {
    throw std::runtime_error(sequence_dir.string() + ": no psg/ frames (2D scene graphs)");
  }
  const std::size_t n = reader.size();
  std::vector<SequenceRun> runs(configs.size());
  // Configs that differ only in their graph section share one pipeline (one map, extractor and
  // object index, a graph builder per config): the mapping side never reads the graph config, so
  // each builder sees what a pipeline of its own would (tests/experiments check it).
  struct Group {
    PipelineConfig config;
    std::vector<GraphBuilderConfig> graphs;
    std::vector<std::size_t> members;  // indices into configs
  };
  std::vector<Group> groups;
  std::vector<std::string> group_keys;
  for (std::size_t c = 0; c < configs.size(); ++c) {
    PipelineConfig mapping = configs[c];
    mapping.graph = GraphBuilderConfig{};
    const std::string key = pipelineConfigToYaml(mapping);
    const auto g = static_cast<std::size_t>(std::find(group_keys.begin(), group_keys.end(), key) -
                                            group_keys.begin());
    if (g == groups.size()) {
      group_keys.push_back(key);
      groups.push_back(Group{configs[c], {}, {}});
    }
    groups[g].graphs.push_back(configs[c].graph);
    groups[g].members.push_back(c);
  }
  // One pass: each keyframe is read once and given to every pipeline. The pipelines share no
  // mutable state (each owns its map, extractor and builders), so one keyframe's calls run as
  // parallel tasks; a pipeline is only touched by one task at a time.
  std::vector<std::unique_ptr<Graph2Nav>> pipelines;
  std::vector<double> seconds(groups.size(), 0.0);
  for (const auto& g : groups)
    pipelines.push_back(std::make_unique<Graph2Nav>(g.config, reader.info().rig, g.graphs));
  std::multimap<KeyframeId, const io::PoseUpdateBatch*> pending;
  for (const auto& b : reader.poseUpdates()) pending.emplace(b.after_frame, &b);
  for (std::size_t i = 0; i < n; ++i) {
    const Keyframe kf = reader.keyframe(i);
    const PanopticGraph2D psg = reader.psg(i);
    std::vector<std::map<KeyframeId, Isometry3>> updates;
    while (!pending.empty() && pending.begin()->first <= kf.id) {
      std::map<KeyframeId, Isometry3> poses;
      for (const auto& p : pending.begin()->second->poses) poses[p.frame] = p.T_world_sensor;
      updates.push_back(std::move(poses));
      pending.erase(pending.begin());
    }
    tbb::parallel_for(std::size_t{0}, pipelines.size(), [&](std::size_t v) {
      const auto t0 = std::chrono::steady_clock::now();
      try {
        pipelines[v]->addKeyframe(kf, psg);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(sequence_dir.string() + ": keyframe " + std::to_string(kf.id) +
                                 ": " + e.what());
      }
      for (const auto& poses : updates) pipelines[v]->applyPoseUpdates(poses);
      seconds[v] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    });
    if (progress) progress(i + 1, n);
  }
  tbb::parallel_for(std::size_t{0}, pipelines.size(), [&](std::size_t v) {
    const auto t0 = std::chrono::steady_clock::now();
    pipelines[v]->finalize();
    const double s =
        seconds[v] + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (std::size_t b = 0; b < groups[v].members.size(); ++b) {
      SequenceRun& run = runs[groups[v].members[b]];
      run.graph = pipelines[v]->graph(b);
      run.observations =
          eval::parseObservations(io::observationsJsonl(pipelines[v]->builder(b)), "observations");
      run.keyframes = n;
      run.seconds = s;  // the shared pipeline's time, map and all builders
    }
    pipelines[v].reset();  // free the map as soon as its graphs are out
  });
  return runs;
}

PaperTablesResult runPaperTables(const PaperTablesOptions& options,
                                 const std::function<void(double, const std::string&)>& progress) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  PaperTablesResult result;
  result.options = options;
  std::vector<PaperEnvironment> envs;
  for (const auto& e : paperEnvironments()) {
    const bool wanted = options.environments.empty() ||
                        std::find_if(options.environments.begin(), options.environments.end(),
                                     [&](const auto& n) { return n == e.label || n == e.world; }) !=
                            options.environments.end();
    if (wanted) envs.push_back(e);
  }
  fs::create_directories(options.out_dir);
  std::optional<tbb::global_control> limit;
  if (options.threads > 0) {
    limit.emplace(tbb::global_control::max_allowed_parallelism,
                  static_cast<std::size_t>(options.threads));
  }
  // Each environment: simulation (weight 1) and the three pipeline runs (weight 1). The
  // environments run as parallel tasks; progress sums their fractions.
  const double steps = 2.0 * static_cast<double>(envs.size());
  std::vector<double> env_progress(envs.size(), 0.0);
  std::mutex progress_mutex;
  auto report = [&](std::size_t k, double step, const std::string& note) {
    std::lock_guard<std::mutex> lock(progress_mutex);
    env_progress[k] = step;
    double total = 0.0;
    for (const double p : env_progress) total += p;
    if (progress) progress(std::clamp(total / steps, 0.0, 1.0), note);
  };

  result.environments.resize(envs.size());
  tbb::parallel_for(std::size_t{0}, envs.size(), [&](std::size_t k) {
    const auto& env = envs[k];
    EnvironmentResult& er = result.environments[k];
    er.environment = env;
    const fs::path env_dir = options.out_dir / env.world;
    er.sequence_dir = env_dir / "sequence";

    sim::SimulateOptions sim_options;
    sim_options.world = env.world;
    sim_options.seed = options.seed;
    sim_options.sensor = env.sensor;
    sim_options.noise = environmentNoiseProfile(env, options.noise);
    er.noise = sim_options.noise;
    sim_options.length_m =
        options.length_m.value_or(options.quick ? env.quick_length_m : env.length_m);
    sim_options.threads = 0;  // the job's limit above applies
    er.simulation = sim::simulate(sim_options, er.sequence_dir, [&](std::size_t d, std::size_t t) {
      report(k, t == 0 ? 0.0 : double(d) / double(t),
             env.world + ": simulating " + std::to_string(d) + "/" + std::to_string(t));
    });

    PipelineConfig base = options.pipeline;
    if (options.sensor_voxel_size) {
      const io::SequenceReader sequence(er.sequence_dir);
      base.map.voxel_size_m = sensorDefaultVoxelSize(
          sequence.info().rig.kind, sequence.size() > 0 && env.sensor == SensorKind::kLidarCamera
                                        ? sequence.keyframe(0).points_L
                                        : std::vector<Vec3f>{});
    }
    er.voxel_size_m = base.map.voxel_size_m;
    std::vector<PipelineConfig> configs;
    for (const auto v : relationVariants()) {
      PipelineConfig c = base;
      c.graph.relations = v;
      configs.push_back(c);
    }
    const auto runs = runPipelines(er.sequence_dir, configs, [&](std::size_t d, std::size_t t) {
      report(k, 1.0 + (t == 0 ? 0.0 : double(d) / double(t)),
             env.world + ": building graphs " + std::to_string(d) + "/" + std::to_string(t));
    });

    const io::SequenceReader reader(er.sequence_dir);
    const auto gt = reader.groundTruth();
    if (!gt) throw std::runtime_error(er.sequence_dir.string() + ": no gt/ directory");
    er.kind = eval::environmentOf(*gt);
    const auto keyframes_2d = eval::loadKeyframeRelations2D(er.sequence_dir);
    for (std::size_t v = 0; v < configs.size(); ++v) {
      const RelationSource source = relationVariants()[v];
      const fs::path run_dir = env_dir / ("run-" + std::string(toString(source)));
      fs::create_directories(run_dir);
      io::writeGraphJson(run_dir / "graph.json", runs[v].graph, LabelSpace::psg());
      io::writeFileAtomic(run_dir / "observations.jsonl",
                          eval::formatObservations(runs[v].observations));
      auto rep = eval::evaluate(*gt, runs[v].graph, runs[v].observations, reader.info().rig,
                                options.eval, LabelSpace::psg(), keyframes_2d);
      io::writeFileAtomic(run_dir / "eval.json", eval::toJson(rep).dump(1) + "\n");
      er.reports.emplace(source, std::move(rep));
      er.run_seconds[source] = runs[v].seconds;
    }
    report(k, 2.0, env.world + ": done");
  });

  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const fs::path plots_dir = options.out_dir / "plots";
  result.outputs = writePaperTablesPlots(result, plots_dir);
  const fs::path json_file = options.out_dir / "results.json";
  io::writeFileAtomic(json_file, paperTablesJson(result).dump(1) + "\n");
  const fs::path md_file = options.out_dir / "report.md";
  io::writeFileAtomic(md_file, paperTablesMarkdown(result));
  result.outputs.insert(result.outputs.begin(), {md_file, json_file});
  return result;
}

PooledRelations poolRelations(const std::vector<const eval::EvalReport*>& reports) {
  PooledRelations p;
  double baseline_sum = 0.0;
  for (const auto* r : reports) {
    p.relations += r->relations.gt_relations;
    p.correct += r->relations.correct;
    if (r->single_frame_2d) {
      for (const auto& [index, acc] : r->single_frame_2d->per_relation_accuracy) {
        ++p.coobserved;
        baseline_sum += acc;
        if (r->relations.outcomes.at(index).correct) ++p.correct_on_coobserved;
      }
    }
  }
  p.accuracy = p.relations == 0 ? 0.0 : double(p.correct) / double(p.relations);
  if (p.coobserved > 0) {
    p.baseline_2d_accuracy = baseline_sum / double(p.coobserved);
    p.accuracy_on_coobserved = double(p.correct_on_coobserved) / double(p.coobserved);
  }
  return p;
}

}  // namespace g2n::experiments
