#include "planning/fake_llm_server.hpp"

#include <httplib.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace g2n::test {

FakeReply fixtureReply(const std::string& name) {
  const std::string path =
      std::string(G2N_SOURCE_DIR) + "/tests/planning/fixtures/llm_replies.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  const auto j = nlohmann::json::parse(in);
  if (!j.contains(name)) throw std::runtime_error(path + ": no reply named " + name);
  const auto& r = j[name];
  FakeReply out;
  out.content = r.value("content", std::string());
  out.status = r.value("status", 200);
  out.delay_s = r.value("delay_s", 0.0);
  out.raw_body = r.value("raw_body", std::string());
  return out;
}

FakeLlmServer::FakeLlmServer() : server_(std::make_unique<httplib::Server>()) {
  server_->Post(
      "/v1/chat/completions", [this](const httplib::Request& req, httplib::Response& res) {
        FakeReply reply;
        {
          std::lock_guard lock(mutex_);
          requests_.push_back(nlohmann::json::parse(req.body, nullptr, false));
          auth_.push_back(req.get_header_value("Authorization"));
          if (replies_.empty()) {
            reply.status = 500;
            reply.raw_body = R"({"error": "fake server: no reply queued"})";
          } else {
            reply = replies_.front();
            replies_.pop_front();
          }
        }
        if (reply.delay_s > 0) {
          std::this_thread::sleep_for(std::chrono::duration<double>(reply.delay_s));
        }
        res.status = reply.status;
        if (!reply.raw_body.empty()) {
          res.set_content(reply.raw_body, "application/json");
          return;
        }
        nlohmann::json body = {
            {"id", "chatcmpl-fake"},
            {"object", "chat.completion"},
            {"model", "fake-model"},
            {"choices",
             {{{"index", 0},
               {"message", {{"role", "assistant"}, {"content", reply.content}}},
               {"finish_reason", "stop"}}}},
            {"usage",
             {{"prompt_tokens", static_cast<int>(req.body.size() / 4)},
              {"completion_tokens", static_cast<int>(reply.content.size() / 4)},
              {"total_tokens", static_cast<int>((req.body.size() + reply.content.size()) / 4)}}}};
        res.set_content(body.dump(), "application/json");
      });
  port_ = server_->bind_to_any_port("127.0.0.1");
  if (port_ <= 0) throw std::runtime_error("fake LLM server: cannot bind 127.0.0.1");
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  for (int i = 0; i < 500 && !server_->is_running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

FakeLlmServer::~FakeLlmServer() {
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string FakeLlmServer::baseUrl() const {
  return "http://127.0.0.1:" + std::to_string(port_) + "/v1";
}

void FakeLlmServer::push(FakeReply reply) {
  std::lock_guard lock(mutex_);
  replies_.push_back(std::move(reply));
}

void FakeLlmServer::pushFixture(const std::string& name) { push(fixtureReply(name)); }

std::size_t FakeLlmServer::requestCount() const {
  std::lock_guard lock(mutex_);
  return requests_.size();
}

std::vector<nlohmann::json> FakeLlmServer::requests() const {
  std::lock_guard lock(mutex_);
  return requests_;
}

std::vector<std::string> FakeLlmServer::authHeaders() const {
  std::lock_guard lock(mutex_);
  return auth_;
}

}  // namespace g2n::test
