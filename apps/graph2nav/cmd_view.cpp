// `graph2nav view RUN_DIR|graph.json`: serves the web viewer and the graph on 127.0.0.1 and
// prints the URL; re-publishes the graph when the file changes (so a page follows a run that
// rewrites graph.json). Runs until Ctrl-C, or for --exit-after seconds.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "command.hpp"
#include "g2n/io/atomic_file.hpp"
#include "g2n/io/html_export.hpp"
#include "g2n/io/live_view_server.hpp"

namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_interrupted{false};

extern "C" void onInterrupt(int) { g_interrupted = true; }

struct ViewOptions {
  std::string input;
  int port = 8765;
  std::string viewer_dir;
  double exit_after_s = 0.0;
  bool watch = true;
};

struct FileStamp {
  fs::file_time_type mtime{};
  std::uintmax_t size = 0;
  bool operator==(const FileStamp&) const = default;
};

std::optional<FileStamp> stampOf(const fs::path& path) {
  std::error_code ec;
  FileStamp stamp;
  stamp.mtime = fs::last_write_time(path, ec);
  if (ec) return std::nullopt;
  stamp.size = fs::file_size(path, ec);
  if (ec) return std::nullopt;
  return stamp;
}

int runView(const ViewOptions& opts) {
  const fs::path graph_file = g2n::io::resolveGraphFile(opts.input);
  std::optional<fs::path> viewer_flag;
  if (!opts.viewer_dir.empty()) viewer_flag = fs::path(opts.viewer_dir);
  const fs::path viewer_dir =
      g2n::io::resolveViewerDir(viewer_flag, fs::path(G2N_SOURCE_DIR) / "viewer" / "dist");

  std::string text = g2n::io::readFile(graph_file);
  const auto summary = g2n::io::checkGraphJson(text, graph_file.string());
  auto stamp = stampOf(graph_file);

  g2n::io::LiveViewConfig config;
  config.port = opts.port;
  config.viewer_dir = viewer_dir;
  g2n::io::LiveViewServer server(config);
  server.publish(std::move(text));
  server.start();

  g_interrupted = false;
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  std::printf("graph2nav view: %s (%zu objects, %zu regions, %zu relations) at %s\n",
              graph_file.string().c_str(), summary.objects, summary.regions, summary.relations,
              server.url().c_str());
  std::printf("graph2nav view: open the URL in a browser; %sCtrl-C stops\n",
              opts.watch ? "changes to the file are pushed to the page; " : "");
  std::fflush(stdout);

  const auto started = std::chrono::steady_clock::now();
  const auto deadline = started + std::chrono::duration<double>(opts.exit_after_s);
  auto next_poll = started;
  while (!g_interrupted) {
    const auto now = std::chrono::steady_clock::now();
    if (opts.exit_after_s > 0 && now >= deadline) break;
    if (opts.watch && now >= next_poll) {
      next_poll = now + std::chrono::milliseconds(250);
      const auto current = stampOf(graph_file);
      if (current && current != stamp) {
        stamp = current;
        try {
          std::string updated = g2n::io::readFile(graph_file);
          const auto s = g2n::io::checkGraphJson(updated, graph_file.string());
          const auto v = server.publish(std::move(updated));
          std::printf("graph2nav view: %s changed: version %llu (%zu objects, %zu relations)\n",
                      graph_file.filename().string().c_str(), static_cast<unsigned long long>(v),
                      s.objects, s.relations);
        } catch (const std::exception& e) {
          // A writer may be mid-way (non-atomic writers); keep showing the last good graph.
          std::fprintf(stderr, "graph2nav view: warning: %s; still showing the previous version\n",
                       e.what());
        }
        std::fflush(stdout);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const double ran_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  server.stop();
  std::printf(
      "graph2nav view: stopped after %.1f s; %llu version(s) served, %zu page connection(s)\n",
      ran_s, static_cast<unsigned long long>(server.version()), server.streamsOpened());
  return g2n::cli::kExitOk;
}

const bool registered = g2n::cli::registerCommand(
    "view", "Show a scene graph in the web viewer (serves 127.0.0.1 only)", [](CLI::App& sub) {
      auto opts = std::make_shared<ViewOptions>();
      sub.add_option("input", opts->input, "Run directory (with graph.json) or a graph2nav/1 file")
          ->required();
      sub.add_option("--port", opts->port, "TCP port on 127.0.0.1 (0 = any free port)")
          ->check(CLI::Range(0, 65535))
          ->capture_default_str();
      sub.add_option("--viewer-dir", opts->viewer_dir,
                     "Built viewer folder (default: $G2N_VIEWER_DIR, else viewer/dist)");
      sub.add_option("--exit-after", opts->exit_after_s, "Stop after this many seconds (0 = never)")
          ->check(CLI::NonNegativeNumber);
      sub.add_flag("!--no-watch", opts->watch, "Do not re-publish the graph when the file changes");
      return [opts] { return runView(*opts); };
    });

}  // namespace
