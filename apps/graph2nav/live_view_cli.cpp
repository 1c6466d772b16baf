#include "live_view_cli.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>
#include <thread>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/graph_json.hpp"
#include "g2n/io/html_export.hpp"

namespace g2n::cli {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void onStopSignal(int) { g_stop = true; }
}  // namespace

void addLiveViewFlags(CLI::App& sub, LiveViewOptions& opts) {
  sub.add_flag("--view", opts.view,
               "Serve the web viewer on 127.0.0.1 and stream the graph as keyframes are processed");
  sub.add_option("--view-port", opts.port, "Viewer port with --view (0 = any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  sub.add_option("--viewer-dir", opts.viewer_dir,
                 "Built viewer folder (default: $G2N_VIEWER_DIR, else viewer/dist)");
  sub.add_option("--view-exit-after", opts.exit_after_s,
                 "With --view: stop serving this many seconds after the run (0 = at Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
}

std::shared_ptr<io::LiveViewServer> startLiveView(const LiveViewOptions& opts, RunOptions& run) {
  if (!opts.view) return nullptr;
  std::optional<std::filesystem::path> flag;
  if (!opts.viewer_dir.empty()) flag = std::filesystem::path(opts.viewer_dir);
  io::LiveViewConfig config;
  config.port = opts.port;
  config.viewer_dir =
      io::resolveViewerDir(flag, std::filesystem::path(G2N_SOURCE_DIR) / "viewer" / "dist");
  auto server = std::make_shared<io::LiveViewServer>(config);
  server->start();
  std::fprintf(stderr, "graph2nav run: live view at %s\n", server->url().c_str());
  std::fflush(stderr);
  // Serialising the graph every keyframe would cost more than the keyframe; 5 updates/s is
  // plenty for a person watching, and the last keyframe is always published.
  auto last = std::make_shared<std::chrono::steady_clock::time_point>();
  run.on_keyframe.push_back([server, last](const KeyframeEvent& ev) {
    const auto now = std::chrono::steady_clock::now();
    if (ev.index + 1 < ev.total && now - *last < std::chrono::milliseconds(200)) return;
    *last = now;
    server->publish(io::graphToJson(ev.pipeline->graph(), ev.pipeline->labels()).dump());
  });
  return server;
}

void finishLiveView(const std::shared_ptr<io::LiveViewServer>& server, const LiveViewOptions& opts,
                    const std::filesystem::path& graph_file) {
  if (!server) return;
  server->publish(io::readFile(graph_file));
  std::fprintf(stderr, "graph2nav run: run finished; the viewer stays at %s %s\n",
               server->url().c_str(),
               opts.exit_after_s > 0 ? "for --view-exit-after seconds" : "until Ctrl-C");
  std::fflush(stderr);
  g_stop = false;
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(opts.exit_after_s);
  while (!g_stop && (opts.exit_after_s <= 0 || std::chrono::steady_clock::now() < deadline)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  server->stop();
}

}  // namespace g2n::cli
