#include "g2n/io/live_view_server.hpp"

#include <httplib.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "g2n/io/atomic_file.hpp"

namespace g2n::io {

namespace {

// Served until the first publish(), so a page opened early shows an empty graph, not an error.
constexpr const char* kEmptyGraph = R"({"format":"graph2nav/1","objects":[],"relations":[]})";

bool isLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace

void LiveViewConfig::validate() const {
  if (!isLoopback(host)) {
    throw std::invalid_argument("LiveViewConfig.host: '" + host +
                                "' is not a loopback address; the viewer serves 127.0.0.1 only");
  }
  if (port < 0 || port > 65535) {
    throw std::invalid_argument("LiveViewConfig.port: " + std::to_string(port) +
                                " is outside 0..65535");
  }
  if (keepalive.count() <= 0) {
    throw std::invalid_argument("LiveViewConfig.keepalive: must be positive");
  }
  if (viewer_dir.empty()) {
    throw std::invalid_argument("LiveViewConfig.viewer_dir: empty");
  }
}

struct LiveViewServer::Impl {
  LiveViewConfig config;
  std::string index_html;
  httplib::Server server;
  std::thread thread;
  int port = -1;

  mutable std::mutex mutex;
  std::condition_variable changed;
  std::shared_ptr<const std::string> graph = std::make_shared<const std::string>(kEmptyGraph);
  std::uint64_t version = 0;
  bool stopping = false;
  std::atomic<std::size_t> open_streams{0};
  std::atomic<std::size_t> streams_opened{0};

  void routes();
};

void LiveViewServer::Impl::routes() {
  server.Get("/", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(index_html, "text/html; charset=utf-8");
  });
  server.Get("/index.html", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(index_html, "text/html; charset=utf-8");
  });
  server.Get("/graph.json", [this](const httplib::Request&, httplib::Response& res) {
    std::shared_ptr<const std::string> current;
    std::uint64_t v = 0;
    {
      std::lock_guard lock(mutex);
      current = graph;
      v = version;
    }
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-G2N-Version", std::to_string(v));
    res.set_header("X-G2N-Live", "1");
    res.set_content(*current, "application/json");
  });
  server.Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    ++open_streams;
    ++streams_opened;
    // The provider runs on the connection's worker thread; it blocks until the next version,
    // a keep-alive tick or stop(), and returns false to end the stream.
    auto sent = std::make_shared<std::uint64_t>(0);
    auto first = std::make_shared<bool>(true);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, sent, first](std::size_t, httplib::DataSink& sink) {
          std::unique_lock lock(mutex);
          if (!*first) {
            changed.wait_for(lock, config.keepalive, [&] { return stopping || version != *sent; });
          }
          if (stopping) {
            return false;
          }
          std::string chunk;
          if (*first) {
            chunk += "retry: 1000\n\n";
          }
          if (*first || version != *sent) {
            *sent = version;
            chunk += "event: graph\ndata: " + std::to_string(version) + "\n\n";
          } else {
            chunk += ": keep-alive\n\n";
          }
          *first = false;
          lock.unlock();
          return sink.write(chunk.data(), chunk.size());
        },
        [this](bool) { --open_streams; });
  });
}

LiveViewServer::LiveViewServer(LiveViewConfig config) : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->config = std::move(config);
  impl_->index_html = readFile(impl_->config.viewer_dir / "index.html");
  impl_->server.set_keep_alive_timeout(1);
  // httplib's default also sets SO_REUSEPORT, which lets a second server share a busy port
  // silently; SO_REUSEADDR alone still allows a quick restart on the same port.
  impl_->server.set_socket_options([](int sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  impl_->routes();
}

LiveViewServer::~LiveViewServer() { stop(); }

void LiveViewServer::start() {
  if (impl_->thread.joinable()) {
    throw std::logic_error("LiveViewServer::start: already started");
  }
  const auto& host = impl_->config.host;
  if (impl_->config.port == 0) {
    impl_->port = impl_->server.bind_to_any_port(host);
  } else {
    impl_->port = impl_->server.bind_to_port(host, impl_->config.port) ? impl_->config.port : -1;
  }
  if (impl_->port <= 0) {
    throw std::runtime_error("cannot listen on " + host + ":" + std::to_string(impl_->config.port) +
                             " (port in use or not permitted); choose another with --port");
  }
  impl_->thread = std::thread([impl = impl_.get()] { impl->server.listen_after_bind(); });
  // httplib's stop() does nothing until the server loop runs, so a stop() right after start()
  // would leave the thread listening forever: wait for the loop here.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!impl_->server.is_running() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void LiveViewServer::stop() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->changed.notify_all();
  if (impl_->thread.joinable()) {
    impl_->server.stop();
    impl_->thread.join();
  }
}

bool LiveViewServer::running() const {
  return impl_->thread.joinable() && impl_->server.is_running();
}

int LiveViewServer::port() const { return impl_->port; }

std::string LiveViewServer::url() const {
  const auto& host = impl_->config.host;
  const std::string shown = host == "::1" ? "[::1]" : host;
  return "http://" + shown + ":" + std::to_string(impl_->port) + "/";
}

std::uint64_t LiveViewServer::publish(std::string graph_json) {
  auto text = std::make_shared<const std::string>(std::move(graph_json));
  std::uint64_t v = 0;
  {
    std::lock_guard lock(impl_->mutex);
    impl_->graph = std::move(text);
    v = ++impl_->version;
  }
  impl_->changed.notify_all();
  return v;
}

std::uint64_t LiveViewServer::version() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->version;
}

std::size_t LiveViewServer::openStreams() const { return impl_->open_streams.load(); }
std::size_t LiveViewServer::streamsOpened() const { return impl_->streams_opened.load(); }

}  // namespace g2n::io
