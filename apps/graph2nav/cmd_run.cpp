// `graph2nav run SEQ_DIR --out DIR`: the whole pipeline over a sequence, then the exports.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "g2n/graph/scene_graph_text.hpp"
#include "g2n/io/atomic_file.hpp"
#include "g2n/io/datasets.hpp"
#include "g2n/io/graph_json.hpp"
#include "g2n/io/keyframe_source.hpp"
#include "g2n/io/progress.hpp"
#include "g2n/io/run_output.hpp"
#include "g2n/io/spark_dsg.hpp"
#include "g2n/perception/precomputed_psg_model.hpp"
#include "g2n/perception/torchscript_psg_model.hpp"
#include "g2n/pipeline/pipeline_config.hpp"
#include "live_view_cli.hpp"
#include "run_command.hpp"

namespace g2n::cli {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// voxel_size_auto: map.voxel_size_m is left to the sensor (no --config, key absent or "auto").
PipelineConfig loadConfig(const RunOptions& opt, bool& voxel_size_auto) {
  PipelineConfig config;
  voxel_size_auto = true;
  if (opt.config_file) {
    config = parsePipelineConfigYaml(io::readFile(*opt.config_file), opt.config_file->string(), {},
                                     &voxel_size_auto);
  }
  if (opt.relations) {
    const auto r = relationSourceFromString(*opt.relations);
    if (!r) {
      throw std::invalid_argument("--relations: expected 2d, 3d or fused, got '" + *opt.relations +
                                  "'");
    }
    config.graph.relations = *r;
  }
  if (opt.no_fusion) config.graph.no_fusion = true;
  if (opt.amodal_centroids) config.graph.amodal_centroids = *opt.amodal_centroids;
  config.validate();
  return config;
}

PanopticGraph2D precomputedPsg(const io::KeyframeSource& source, std::size_t i,
                               const Keyframe& kf) {
  auto psg = source.psg(i);
  if (!psg) {
    throw std::runtime_error(
        fmt::format("keyframe {} (id {}): the {} source has no 2D scene graph (psg/ frame) for it",
                    i, kf.id, source.formatName()));
  }
  return std::move(*psg);
}

json latencyJson(const LatencyStats& stats) {
  json out = json::object();
  for (const auto& stage : stats.stages()) {
    const auto s = stats.summary(stage);
    out[stage] = {{"count", s.count},
                  {"mean", s.mean_ms},
                  {"p50", s.p50_ms},
                  {"p95", s.p95_ms},
                  {"max", s.max_ms}};
  }
  return out;
}

// Per keyframe, in processing order (output only): what run.json's percentiles summarise, to see
// which keyframes are slow and whether latency grows with the map.
struct KeyframeTrace {
  KeyframeId id = 0;
  bool regions = false;  // a region update ran inside this keyframe's graph stage
  std::size_t voxels = 0;
  std::size_t map_memory_bytes = 0;  // at the end of each latency window only, else 0
};

constexpr std::size_t kLatencyWindow = 100;  // keyframes per run.json latency window

const char* const kTracedStages[] = {"projection", "fusion", "extraction", "graph", "total"};

// latency.csv: one row per keyframe, every stage on the wall clock and the thread-CPU clock.
std::string latencyCsv(const std::vector<KeyframeTrace>& trace, const Graph2Nav& pipeline) {
  std::string out = "index,keyframe_id";
  for (const char* clock : {"", "cpu_"}) {
    for (const char* stage : kTracedStages) out += fmt::format(",{}{}_ms", clock, stage);
  }
  out += ",region_update,voxels,map_memory_bytes\n";
  for (std::size_t i = 0; i < trace.size(); ++i) {
    out += fmt::format("{},{}", i, trace[i].id);
    for (const LatencyStats* stats : {&pipeline.latency(), &pipeline.cpuLatency()}) {
      for (const char* stage : kTracedStages) {
        const auto& v = stats->samples(stage);
        out += fmt::format(",{:.3f}", i < v.size() ? v[i] : 0.0);
      }
    }
    out += fmt::format(",{},{},{}\n", trace[i].regions ? 1 : 0, trace[i].voxels,
                       trace[i].map_memory_bytes);
  }
  return out;
}

// run.json "latency_windows": the per-keyframe total in consecutive windows of 100 keyframes
// (p50 / p95 / max, wall and CPU), the map size at each window's end, and, from 250 keyframes on,
// growth = median of the last 100 keyframes / median of keyframes [50, 150) (issue 4: <= 1.3).
json latencyWindowsJson(const std::vector<KeyframeTrace>& trace, const Graph2Nav& pipeline) {
  const auto& wall = pipeline.latency().samples("total");
  const auto& cpu = pipeline.cpuLatency().samples("total");
  json windows = json::array();
  for (std::size_t begin = 0; begin < wall.size(); begin += kLatencyWindow) {
    const std::size_t end = std::min(wall.size(), begin + kLatencyWindow);
    const auto span = [&](const std::vector<double>& v) {
      return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(begin),
                                 v.begin() + static_cast<std::ptrdiff_t>(end));
    };
    const auto w = span(wall), c = span(cpu);
    windows.push_back(
        {{"first", begin},
         {"last", end - 1},
         {"p50", percentile(w, 0.5)},
         {"p95", percentile(w, 0.95)},
         {"max", *std::max_element(w.begin(), w.end())},
         {"cpu_p50", percentile(c, 0.5)},
         {"cpu_p95", percentile(c, 0.95)},
         {"voxels", end - 1 < trace.size() ? trace[end - 1].voxels : 0},
         {"map_memory_bytes", end - 1 < trace.size() ? trace[end - 1].map_memory_bytes : 0}});
  }
  json out = {{"window", kLatencyWindow}, {"windows", windows}};
  const auto growth = [](const std::vector<double>& v) {
    const auto g = latencyGrowth(v);
    return g ? json(*g) : json(nullptr);
  };
  out["growth"] = growth(wall);
  out["cpu_growth"] = growth(cpu);
  return out;
}

// Keyframe indices [begin, end) of a source with `size` keyframes from --frames BEGIN:END.
struct FrameRange {
  std::size_t begin = 0, end = 0;
};

FrameRange parseFrameRange(const std::optional<std::string>& text, std::size_t size) {
  if (!text) return {0, size};
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("--frames: " + why + ", got '" + *text + "'");
  };
  const std::size_t colon = text->find(':');
  if (colon == std::string::npos) throw bad("expected BEGIN:END (keyframe indices, END optional)");
  const auto number = [&](const std::string& s, const char* what) {
    if (s.empty() || s.size() > 18 ||
        !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      throw bad(std::string(what) + " must be a non-negative integer");
    }
    return static_cast<std::size_t>(std::stoull(s));
  };
  FrameRange r;
  r.begin = number(text->substr(0, colon), "BEGIN");
  const std::string end = text->substr(colon + 1);
  r.end = end.empty() ? size : number(end, "END");
  if (r.begin >= r.end) throw bad("BEGIN must be below END");
  if (r.end > size) {
    throw bad("END is past the sequence's " + std::to_string(size) + " keyframes");
  }
  return r;
}

}  // namespace

RunSummary runSequence(const RunOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  if (opt.out_dir.empty()) throw std::invalid_argument("--out: an output directory is required");
  bool voxel_size_auto = true;
  PipelineConfig config = loadConfig(opt, voxel_size_auto);
  const LabelSpace& labels = LabelSpace::psg();
  auto source = io::openKeyframeSource(opt.sequence, opt.format, labels);
  if (voxel_size_auto && source->size() > 0) {
    try {
      config.map.voxel_size_m =
          sensorDefaultVoxelSize(source->rig().kind, source->rig().kind == SensorKind::kLidarCamera
                                                         ? source->keyframe(0).points_L
                                                         : std::vector<Vec3f>{});
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(opt.sequence.string() + ": " + e.what());
    }
  }
  if (const auto* ds = dynamic_cast<const io::DatasetSource*>(source.get()); ds && !opt.quiet) {
    for (const auto& note : ds->notes())
      std::fprintf(stderr, "graph2nav run: note: %s\n", note.c_str());
  }
  const auto psg_of = opt.psg_provider ? opt.psg_provider : precomputedPsg;
  const FrameRange frames = parseFrameRange(opt.frames, source->size());
  const bool sliced = frames.begin != 0 || frames.end != source->size();

  // Loop-closure batches, applied once their frame has been processed. In a slice, the batches
  // before its first keyframe belong to a past the run never saw, and poses of frames before the
  // slice are not in the map: both are dropped (a batch left empty too). Queued when the first
  // keyframe is read, which gives its id.
  std::multimap<KeyframeId, io::PoseUpdateBatch> pending;
  std::size_t batches_dropped = 0;
  const auto queueBatches = [&](KeyframeId first_id) {
    for (auto& b : source->poseUpdates()) {
      if (sliced) {
        std::erase_if(b.poses, [&](const io::StampedPose& p) { return p.frame < first_id; });
        if (b.after_frame < first_id || b.poses.empty()) {
          ++batches_dropped;
          continue;
        }
      }
      pending.emplace(b.after_frame, std::move(b));
    }
  };

  Graph2Nav pipeline(config, source->rig(), labels);
  const std::size_t count = frames.end - frames.begin;
  std::optional<io::ProgressBar> bar;
  if (!opt.quiet) bar.emplace("run", count);
  std::vector<Vec3> trajectory;
  std::vector<KeyframeTrace> trace;
  trace.reserve(count);
  std::size_t regions_before = 0;
  std::size_t batches = 0;
  for (std::size_t i = frames.begin; i < frames.end; ++i) {
    const Keyframe kf = source->keyframe(i);
    if (i == frames.begin) queueBatches(kf.id);
    const PanopticGraph2D psg = psg_of(*source, i, kf);
    KeyframeResult result;
    try {
      result = pipeline.addKeyframe(kf, psg);
    } catch (const std::invalid_argument& e) {
      // Name the 2D graph's file where the source has one (g2n-seq/1: psg/NNNNNN.json).
      const std::string where =
          source->formatName() == "g2n-seq"
              ? (opt.sequence / "psg" / io::frameFileName(kf.id, "json")).string()
              : opt.sequence.string();
      throw std::runtime_error(
          fmt::format("{}: keyframe {} (id {}): {}", where, i, kf.id, e.what()));
    }
    trajectory.emplace_back(kf.T_world_sensor.translation());
    // memoryBytes() walks every keyframe log: only at the end of each latency window.
    const bool window_end = (i + 1 - frames.begin) % kLatencyWindow == 0 || i + 1 == frames.end;
    trace.push_back(
        KeyframeTrace{kf.id, pipeline.latency().samples("regions").size() > regions_before,
                      pipeline.map().numVoxels(), window_end ? pipeline.map().memoryBytes() : 0});
    regions_before = pipeline.latency().samples("regions").size();
    for (const auto& cb : opt.on_keyframe) {
      cb(KeyframeEvent{i - frames.begin, count, &kf, &psg, &result, &pipeline});
    }
    // Batches whose frame is this one or an earlier one that the source skipped.
    while (!pending.empty() && pending.begin()->first <= kf.id) {
      const auto& batch = pending.begin()->second;
      std::map<KeyframeId, Isometry3> poses;
      for (const auto& p : batch.poses) {
        if (!pipeline.map().contains(p.frame)) {
          throw std::runtime_error(fmt::format(
              "{}: pose update after frame {} moves frame {}, which has not been processed",
              (opt.sequence / "pose_updates.jsonl").string(), batch.after_frame, p.frame));
        }
        poses[p.frame] = p.T_world_sensor;
      }
      pipeline.applyPoseUpdates(poses);
      pending.erase(pending.begin());
      ++batches;
    }
    if (!opt.quiet) {
      bar->tick(1, fmt::format("{} objects, {} relations", pipeline.graph().objects().size(),
                               pipeline.graph().relations().size()));
    }
  }
  pipeline.finalize();
  if (bar) bar->finish();
  // Trajectory with final poses.
  trajectory.clear();
  for (const auto& [id, r] : pipeline.builder().keyframes()) {
    trajectory.emplace_back(r.T_world_sensor.translation());
  }

  SceneGraph graph = pipeline.graph();
  graph.site().name = opt.sequence.filename().empty()
                          ? opt.sequence.parent_path().filename().string()
                          : opt.sequence.filename().string();
  fs::create_directories(opt.out_dir);
  RunSummary summary;
  summary.keyframes = count;
  summary.objects = graph.objects().size();
  for (const auto& [id, o] : graph.objects()) summary.large_objects += o.is_large ? 1 : 0;
  summary.relations = graph.relations().size();
  summary.regions = graph.regions().size();
  summary.connections = graph.connections().size();
  summary.pose_update_batches = batches;
  summary.total_latency = pipeline.latency().summary("total");

  const auto& stats = pipeline.builder().stats();
  const json counts = {{"keyframes", summary.keyframes},
                       {"objects", summary.objects},
                       {"large_objects", summary.large_objects},
                       {"relations", summary.relations},
                       {"regions", summary.regions},
                       {"connections", summary.connections},
                       {"voxels", pipeline.map().numVoxels()},
                       {"pose_update_batches", batches},
                       {"segments", stats.segments},
                       {"segments_associated", stats.segments_associated},
                       {"segments_unassociated", stats.segments_unassociated},
                       {"labels_corrected", stats.labels_corrected},
                       {"relations_2d", stats.relations_2d},
                       {"relations_2d_used", stats.relations_2d_used},
                       {"reassociated_keyframes", stats.reassociated_keyframes}};

  io::GraphJsonExtras extras;
  extras.trajectory = trajectory;
  io::VoxelCloud cloud;
  cloud.size = std::max(0.2, pipeline.map().voxelSize());
  const int stride =
      std::max(1, static_cast<int>(std::lround(cloud.size / pipeline.map().voxelSize())));
  for (const auto& v : pipeline.fusedVoxels(stride)) {
    cloud.points.emplace_back(pipeline.map().centerOf(v.key), v.class_id);
  }
  extras.voxels = std::move(cloud);
  extras.stats = counts;

  const fs::path graph_file = opt.out_dir / "graph.json";
  const fs::path spark_file = opt.out_dir / "graph.spark_dsg.json";
  const fs::path prompt_file = opt.out_dir / "prompt.txt";
  const fs::path obs_file = opt.out_dir / "observations.jsonl";
  const fs::path config_file = opt.out_dir / "config.yaml";
  const fs::path run_file = opt.out_dir / "run.json";
  const fs::path latency_file = opt.out_dir / "latency.csv";
  io::writeGraphJson(graph_file, graph, labels, extras);
  io::writeSparkDsgJson(spark_file, graph, labels);
  io::writeFileAtomic(prompt_file, describeSceneGraph(graph));
  io::writeObservationsJsonl(obs_file, pipeline.builder());
  io::writeFileAtomic(config_file, pipelineConfigToYaml(config));
  io::writeFileAtomic(latency_file, latencyCsv(trace, pipeline));
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const json run = {{"format", "graph2nav-run/1"},
                    {"sequence", fs::absolute(opt.sequence).string()},
                    {"source_format", source->formatName()},
                    {"config", pipelineConfigToYaml(config)},
                    {"config_file", config_file.filename().string()},
                    {"relations", std::string(toString(config.graph.relations))},
                    {"no_fusion", config.graph.no_fusion},
                    {"amodal_centroids", config.graph.amodal_centroids},
                    {"voxel_size_m", config.map.voxel_size_m},
                    {"voxel_size_from", voxel_size_auto ? "sensor" : "config"},
                    {"frames",
                     {{"begin", frames.begin},
                      {"end", frames.end},
                      {"of", source->size()},
                      {"pose_update_batches_dropped", batches_dropped}}},
                    {"counts", counts},
                    {"latency_ms", latencyJson(pipeline.latency())},
                    {"latency_cpu_ms", latencyJson(pipeline.cpuLatency())},
                    {"latency_windows", latencyWindowsJson(trace, pipeline)},
                    {"map_memory_bytes", pipeline.map().memoryBytes()},
                    {"wall_seconds", summary.seconds},
                    {"outputs",
                     {graph_file.filename().string(), spark_file.filename().string(),
                      prompt_file.filename().string(), obs_file.filename().string(),
                      config_file.filename().string(), latency_file.filename().string(),
                      run_file.filename().string()}}};
  io::writeFileAtomic(run_file, run.dump(1) + "\n");
  summary.outputs = {graph_file,  spark_file,   prompt_file, obs_file,
                     config_file, latency_file, run_file};
  return summary;
}

void printRunSummary(const RunSummary& s, std::FILE* out) {
  std::fprintf(out,
               "%zu keyframes -> %zu objects (%zu large), %zu relations, %zu regions, "
               "%zu connections; %zu loop-closure batches applied\n",
               s.keyframes, s.objects, s.large_objects, s.relations, s.regions, s.connections,
               s.pose_update_batches);
  std::fprintf(out, "latency per keyframe: p50 %.1f ms, p95 %.1f ms, max %.1f ms; %.1f s total\n",
               s.total_latency.p50_ms, s.total_latency.p95_ms, s.total_latency.max_ms, s.seconds);
  if (!s.outputs.empty()) {
    std::fprintf(out, "outputs in %s:", s.outputs.front().parent_path().string().c_str());
    for (const auto& p : s.outputs) std::fprintf(out, " %s", p.filename().string().c_str());
    std::fprintf(out, "\n");
  }
}

namespace {

// Where the 2D graphs come from instead of the source's psg/ frames (issue 6).
struct PsgInputOptions {
  std::optional<fs::path> model;  // --psg-model: TorchScript network
  std::optional<fs::path> files;  // --psg: precomputed files
  std::string kind = "auto";      // --psg-kind
};

void setPsgProvider(const PsgInputOptions& p, RunOptions& run) {
  std::shared_ptr<perception::PsgModel> model;
  if (p.model) {
    perception::TorchScriptPsgConfig cfg;
    cfg.model_path = *p.model;
    model = perception::makeTorchScriptPsgModel(cfg);
  } else if (p.files) {
    model = perception::openPsgFiles(*p.files, p.kind);
  } else {
    return;
  }
  run.psg_provider = [model](const io::KeyframeSource&, std::size_t, const Keyframe& kf) {
    return model->infer(kf);
  };
}

const bool registered = registerCommand(
    "run", "Build the 3D scene graph of a sequence and write graph.json and the other exports",
    [](CLI::App& sub) {
      auto opts = std::make_shared<RunOptions>();
      sub.add_option("sequence", opts->sequence, "Sequence directory (g2n-seq/1 or a dataset)")
          ->required();
      sub.add_option("--out,-o", opts->out_dir, "Output directory")->required();
      sub.add_option("--config", opts->config_file,
                     "Pipeline config YAML (defaults: config/graph2nav.yaml)");
      sub.add_option("--relations", opts->relations,
                     "Relation source: 2d (voted 2D predicates), 3d (geometry), fused (default)");
      sub.add_flag("--no-fusion", opts->no_fusion,
                   "Single-keyframe baseline: no label check; each pair's relation from the "
                   "latest keyframe that saw both");
      sub.add_option_function<std::string>(
             "--amodal-centroids",
             [opts](const std::string& v) { opts->amodal_centroids = v == "on"; },
             "on | off: complete the centroids of objects seen from one side with their class's "
             "typical size (config/graph/class_sizes.yaml; docs/amodal_centroids.md). Overrides "
             "the config's graph.amodal_centroids (default off)")
          ->check(CLI::IsMember({"on", "off"}));
      sub.add_option("--frames", opts->frames,
                     "BEGIN:END: run only keyframes [BEGIN, END) of the source (0-based; END "
                     "empty = to the last), as if the sequence started at BEGIN - e.g. to replay "
                     "the end of a long log into a fresh map. Pose updates for frames before "
                     "BEGIN are dropped")
          ->type_name("BEGIN:END");
      sub.add_flag("--quiet,-q", opts->quiet, "No progress bar or summary");
      sub.add_option("--format", opts->format,
                     "Input layout: auto (detect from the files), g2n-seq, tum, redwood, replica, "
                     "kitti (docs/datasets.md)")
          ->check(CLI::IsMember({"auto", "g2n-seq", "tum", "redwood", "replica", "kitti"}));
      auto psg = std::make_shared<PsgInputOptions>();
      auto* model_opt = sub.add_option(
          "--psg-model", psg->model,
          std::string("TorchScript PSG network run on every keyframe instead of reading psg/ "
                      "(docs/psg_torchscript.md)") +
              (perception::torchScriptBackendAvailable()
                   ? ""
                   : "; NOT AVAILABLE: this build has no LibTorch"));
      sub.add_option("--psg", psg->files,
                     "2D scene graph files instead of psg/: COCO panoptic JSON, PSG JSON, OpenPSG "
                     "folder (relation.json + panseg/) or a folder of per-frame boxes "
                     "(docs/datasets.md)")
          ->excludes(model_opt);
      sub.add_option("--psg-kind", psg->kind,
                     "Kind of the --psg files: auto, coco, psg, openpsg, boxes");
      auto view = std::make_shared<LiveViewOptions>();
      addLiveViewFlags(sub, *view);
      return [opts, psg, view] {
        setPsgProvider(*psg, *opts);
        const auto live = startLiveView(*view, *opts);
        const RunSummary s = runSequence(*opts);
        if (!opts->quiet) printRunSummary(s, stdout);
        finishLiveView(live, *view, opts->out_dir / "graph.json");
        return kExitOk;
      };
    });

}  // namespace
}  // namespace g2n::cli
