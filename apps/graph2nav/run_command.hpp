#pragma once
// `graph2nav run` as a function, shared by `run` and `demo`.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/pipeline/graph2nav.hpp"

namespace g2n::io {
class KeyframeSource;
}

namespace g2n::cli {

// Called after the graph was updated with each keyframe (viewer live updates, logging).
struct KeyframeEvent {
  std::size_t index = 0;  // position in this run (a --frames slice counts from its BEGIN)
  std::size_t total = 0;  // keyframes this run processes
  const Keyframe* keyframe = nullptr;
  const PanopticGraph2D* psg = nullptr;
  const KeyframeResult* result = nullptr;
  const Graph2Nav* pipeline = nullptr;
};
using KeyframeCallback = std::function<void(const KeyframeEvent&)>;

struct RunOptions {
  std::filesystem::path sequence;
  std::filesystem::path out_dir;
  std::optional<std::filesystem::path> config_file;
  std::optional<std::string> relations;  // 2d | 3d | fused (overrides the config)
  bool no_fusion = false;
  std::optional<bool> amodal_centroids;  // --amodal-centroids on|off (overrides the config)
  std::string format = "auto";           // KeyframeSource format
  bool quiet = false;                    // no progress bar / summary (tests, demo's own output)
  // --frames BEGIN:END: only the source's keyframes [BEGIN, END) (END empty: to the last one), as
  // if the sequence started at BEGIN; pose updates for frames outside the slice are dropped.
  std::optional<std::string> frames;
  std::vector<KeyframeCallback> on_keyframe;
  // Where a keyframe's 2D graph comes from; default: the source's precomputed psg/ frame (an error
  // naming the keyframe when it has none). Other providers (a PSG model) replace this.
  std::function<PanopticGraph2D(const io::KeyframeSource&, std::size_t, const Keyframe&)>
      psg_provider;
};

struct RunSummary {
  std::size_t keyframes = 0;
  std::size_t objects = 0;
  std::size_t large_objects = 0;
  std::size_t relations = 0;
  std::size_t regions = 0;
  std::size_t connections = 0;
  std::size_t pose_update_batches = 0;
  LatencySummary total_latency;
  double seconds = 0.0;
  std::vector<std::filesystem::path> outputs;
};

// Runs the pipeline over the sequence and writes graph.json, graph.spark_dsg.json, prompt.txt,
// run.json, observations.jsonl and config.yaml into out_dir. Throws on bad input.
RunSummary runSequence(const RunOptions& options);
void printRunSummary(const RunSummary& summary, std::FILE* out);

}  // namespace g2n::cli
