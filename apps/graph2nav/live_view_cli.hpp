#pragma once
// `--view` for `graph2nav run`: serve the web viewer while the run goes, publish the growing graph
// after keyframes (at most every 200 ms), then the final graph.json, and keep serving until Ctrl-C.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>

#include "g2n/io/live_view_server.hpp"
#include "run_command.hpp"

namespace g2n::cli {

struct LiveViewOptions {
  bool view = false;
  int port = 8765;
  std::string viewer_dir;
  double exit_after_s = 0.0;  // after the run; 0 = until Ctrl-C
};

void addLiveViewFlags(CLI::App& sub, LiveViewOptions& opts);

// Starts the server and adds a per-keyframe publisher to `run`; null when --view is not given.
std::shared_ptr<io::LiveViewServer> startLiveView(const LiveViewOptions& opts, RunOptions& run);

// Publishes the written graph file and serves until Ctrl-C (or --view-exit-after).
void finishLiveView(const std::shared_ptr<io::LiveViewServer>& server, const LiveViewOptions& opts,
                    const std::filesystem::path& graph_file);

}  // namespace g2n::cli
