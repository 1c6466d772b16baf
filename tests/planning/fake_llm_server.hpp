#pragma once
// A local OpenAI-compatible chat-completions server for tests: listens on 127.0.0.1 (ephemeral
// port) and answers POST /v1/chat/completions from a queue of recorded replies
// (tests/planning/fixtures/llm_replies.json). Nothing leaves the machine.

#include <deque>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace httplib {
class Server;
}

namespace g2n::test {

struct FakeReply {
  std::string content;   // assistant message content
  int status = 200;      // HTTP status
  double delay_s = 0.0;  // sleep before answering (timeouts)
  std::string raw_body;  // when set, sent verbatim instead of a chat-completion JSON
};

class FakeLlmServer {
 public:
  FakeLlmServer();
  ~FakeLlmServer();
  FakeLlmServer(const FakeLlmServer&) = delete;
  FakeLlmServer& operator=(const FakeLlmServer&) = delete;

  std::string baseUrl() const;  // "http://127.0.0.1:PORT/v1"
  void push(FakeReply reply);
  // Replies recorded in the fixture file under this name.
  void pushFixture(const std::string& name);
  std::size_t requestCount() const;
  std::vector<nlohmann::json> requests() const;  // bodies received
  std::vector<std::string> authHeaders() const;

 private:
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
  mutable std::mutex mutex_;
  std::deque<FakeReply> replies_;
  std::vector<nlohmann::json> requests_;
  std::vector<std::string> auth_;
};

// A fixture reply by name (throws when missing).
FakeReply fixtureReply(const std::string& name);

}  // namespace g2n::test
