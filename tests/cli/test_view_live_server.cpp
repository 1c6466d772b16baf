// LiveViewServer over real loopback sockets: the page, the graph with its version, and the
// server-sent event stream announcing each publish().
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>

#include "g2n/io/live_view_server.hpp"
#include "support/test_support.hpp"

namespace g2n {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A minimal HTTP/1.1 client: enough to read responses and an event stream.
class Connection {
 public:
  explicit Connection(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      throw std::runtime_error("cannot connect to 127.0.0.1:" + std::to_string(port));
    }
  }
  ~Connection() {
    if (fd_ >= 0) ::close(fd_);
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  void get(const std::string& path) {
    const std::string request =
        "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
    ASSERT_EQ(::send(fd_, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  }

  // Reads until `part` has arrived (true) or the time is up / the peer closed (false).
  bool readUntil(const std::string& part, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (received_.find(part) == std::string::npos) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) <= 0) return false;
      char buf[4096];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) return received_.find(part) != std::string::npos;
      received_.append(buf, static_cast<std::size_t>(n));
    }
    return true;
  }
  std::string readAll(std::chrono::milliseconds timeout) {
    readUntil("\x01never\x01", timeout);
    return received_;
  }
  const std::string& received() const { return received_; }

 private:
  int fd_ = -1;
  std::string received_;
};

struct LiveServerFixture : ::testing::Test {
  test::TempDir tmp;
  io::LiveViewConfig config;
  void SetUp() override {
    test::writeText(tmp / "index.html", "<html>viewer page</html>");
    config.port = 0;
    config.viewer_dir = tmp.path();
  }
};

TEST_F(LiveServerFixture, ServesPageAndLatestGraphWithVersion) {
  io::LiveViewServer server(config);
  server.start();
  ASSERT_GT(server.port(), 0);
  EXPECT_EQ(server.url(), "http://127.0.0.1:" + std::to_string(server.port()) + "/");
  {
    Connection c(server.port());
    c.get("/");
    const auto page = c.readAll(std::chrono::seconds(5));
    EXPECT_NE(page.find("200 OK"), std::string::npos) << page;
    EXPECT_NE(page.find("<html>viewer page</html>"), std::string::npos) << page;
  }
  {
    Connection c(server.port());
    c.get("/graph.json");
    const auto before = c.readAll(std::chrono::seconds(5));
    EXPECT_NE(before.find("X-G2N-Version: 0"), std::string::npos) << before;
    EXPECT_NE(before.find(R"("format":"graph2nav/1")"), std::string::npos) << before;
  }
  EXPECT_EQ(server.publish(R"({"format":"graph2nav/1","objects":[],"marker":1})"), 1u);
  EXPECT_EQ(server.publish(R"({"format":"graph2nav/1","objects":[],"marker":2})"), 2u);
  Connection c(server.port());
  c.get("/graph.json?v=2");
  const auto after = c.readAll(std::chrono::seconds(5));
  EXPECT_NE(after.find("X-G2N-Version: 2"), std::string::npos) << after;
  EXPECT_NE(after.find(R"("marker":2)"), std::string::npos) << after;
  Connection missing(server.port());
  missing.get("/secret.txt");
  EXPECT_NE(missing.readAll(std::chrono::seconds(5)).find("404"), std::string::npos);
}

TEST_F(LiveServerFixture, EventStreamAnnouncesEachPublish) {
  io::LiveViewServer server(config);
  server.publish(R"({"format":"graph2nav/1","objects":[]})");
  server.start();
  Connection events(server.port());
  events.get("/events");
  ASSERT_TRUE(events.readUntil("data: 1\n\n", std::chrono::seconds(5))) << events.received();
  EXPECT_NE(events.received().find("text/event-stream"), std::string::npos);
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (server.openStreams() == 0 && Clock::now() < deadline) {
  }
  EXPECT_EQ(server.openStreams(), 1u);
  for (int i = 2; i <= 4; ++i) {
    server.publish(R"({"format":"graph2nav/1","objects":[]})");
    // Each publish is announced, or, when publishes outrun the stream, the latest version is.
    ASSERT_TRUE(events.readUntil("data: " + std::to_string(i) + "\n\n", std::chrono::seconds(5)))
        << events.received();
  }
  EXPECT_EQ(server.streamsOpened(), 1u);
}

TEST_F(LiveServerFixture, IdleStreamGetsKeepAlivesAndStopEndsItPromptly) {
  config.keepalive = std::chrono::milliseconds(100);
  io::LiveViewServer server(config);
  server.start();
  Connection events(server.port());
  events.get("/events");
  ASSERT_TRUE(events.readUntil(": keep-alive", std::chrono::seconds(5))) << events.received();
  const auto t0 = Clock::now();
  server.stop();
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(3));
  EXPECT_FALSE(server.running());
}

TEST_F(LiveServerFixture, BadConfigAndBusyPortAreClearErrors) {
  auto bad = config;
  bad.host = "0.0.0.0";
  EXPECT_THROW(io::LiveViewServer{bad}, std::invalid_argument);
  bad = config;
  bad.port = 70000;
  EXPECT_THROW(io::LiveViewServer{bad}, std::invalid_argument);
  bad = config;
  bad.viewer_dir = tmp / "missing";
  EXPECT_THROW(io::LiveViewServer{bad}, std::runtime_error);

  io::LiveViewServer first(config);
  first.start();
  auto same = config;
  same.port = first.port();
  io::LiveViewServer second(same);
  try {
    second.start();
    FAIL() << "binding a busy port must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(
        std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(first.port())),
        std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace g2n
