#pragma once
// A small HTTP server on the loopback interface that shows a scene graph in the web viewer and
// pushes updates to it: GET / is the built viewer page, GET /graph.json the latest published
// graph2nav/1 JSON (header X-G2N-Version), GET /events a server-sent event stream that announces
// each new version ("event: graph", data = version number). The page fetches the new graph when
// told, so a burst of updates costs one fetch per page, not one per update.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace g2n::io {

struct LiveViewConfig {
  std::string host = "127.0.0.1";              // loopback only: validate() refuses anything else
  int port = 8765;                             // 0 picks a free port (see LiveViewServer::port())
  std::filesystem::path viewer_dir;            // holds the built index.html (viewer/dist)
  std::chrono::milliseconds keepalive{10000};  // comment line sent on idle event streams

  // Throws std::invalid_argument naming the field.
  void validate() const;
};

class LiveViewServer {
 public:
  // Reads viewer_dir/index.html; throws std::runtime_error naming the file when it is missing.
  explicit LiveViewServer(LiveViewConfig config);
  ~LiveViewServer();
  LiveViewServer(const LiveViewServer&) = delete;
  LiveViewServer& operator=(const LiveViewServer&) = delete;

  // Binds and starts serving on a background thread. Throws std::runtime_error naming host and
  // port when the port cannot be bound (in use, no permission).
  void start();
  // Ends open event streams and stops serving; also done by the destructor.
  void stop();
  bool running() const;

  int port() const;         // the bound port (after start())
  std::string url() const;  // http://127.0.0.1:PORT/

  // Makes `graph_json` the graph served at /graph.json and tells connected pages. The text is
  // served as given (callers check it). Returns the new version (1, 2, ...). Thread-safe.
  std::uint64_t publish(std::string graph_json);
  std::uint64_t version() const;
  // Event streams open now, and ever opened (pages connected).
  std::size_t openStreams() const;
  std::size_t streamsOpened() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace g2n::io
