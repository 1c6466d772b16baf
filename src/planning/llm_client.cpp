// LlmClient accounting, configuration, request keys and the record/replay cassette (no network).
#include "g2n/planning/llm_client.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace g2n::planning {

std::string_view toString(LlmErrorKind k) {
  switch (k) {
    case LlmErrorKind::kConfig:
      return "config";
    case LlmErrorKind::kNetwork:
      return "network";
    case LlmErrorKind::kTimeout:
      return "timeout";
    case LlmErrorKind::kHttp:
      return "http";
    case LlmErrorKind::kBadResponse:
      return "bad_response";
    case LlmErrorKind::kCassetteMiss:
      return "cassette_miss";
  }
  return "unknown";
}

void LlmConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("LlmConfig." + field + ": " + why);
  };
  if (!base_url.empty() && base_url.rfind("http://", 0) != 0 &&
      base_url.rfind("https://", 0) != 0) {
    bad("base_url", "must start with http:// or https://, got '" + base_url + "'");
  }
  if (!(timeout_s > 0) || !std::isfinite(timeout_s)) bad("timeout_s", "must be > 0");
  if (!(connect_timeout_s > 0) || !std::isfinite(connect_timeout_s))
    bad("connect_timeout_s", "must be > 0");
  if (max_retries < 0 || max_retries > 20) bad("max_retries", "must be in [0, 20]");
  if (!(backoff_initial_s >= 0) || !std::isfinite(backoff_initial_s))
    bad("backoff_initial_s", "must be >= 0");
  if (!(backoff_factor >= 1) || !std::isfinite(backoff_factor))
    bad("backoff_factor", "must be >= 1");
  if (!(backoff_max_s >= 0) || !std::isfinite(backoff_max_s)) bad("backoff_max_s", "must be >= 0");
  if (!(temperature >= 0 && temperature <= 2)) bad("temperature", "must be in [0, 2]");
  if (max_tokens <= 0) bad("max_tokens", "must be > 0");
}

LlmConfig LlmConfig::fromEnvironment(LlmConfig base) {
  auto fill = [](std::string& field, const char* a, const char* b) {
    if (!field.empty()) return;
    for (const char* name : {a, b}) {
      const char* v = std::getenv(name);
      if (v && *v) {
        field = v;
        return;
      }
    }
  };
  fill(base.base_url, "G2N_LLM_BASE_URL", "OPENAI_BASE_URL");
  fill(base.model, "G2N_LLM_MODEL", "OPENAI_MODEL");
  fill(base.api_key, "G2N_LLM_API_KEY", "OPENAI_API_KEY");
  return base;
}

ChatResponse LlmClient::complete(const ChatRequest& request) {
  try {
    ChatResponse r = doComplete(request);
    std::lock_guard lock(usage_mutex_);
    ++usage_.calls;
    if (r.from_cassette) ++usage_.cassette_hits;
    usage_.prompt_tokens += r.prompt_tokens;
    usage_.completion_tokens += r.completion_tokens;
    usage_.total_latency_s += r.latency_s;
    usage_.max_latency_s = std::max(usage_.max_latency_s, r.latency_s);
    return r;
  } catch (...) {
    std::lock_guard lock(usage_mutex_);
    ++usage_.failures;
    throw;
  }
}

LlmUsage LlmClient::usage() const {
  std::lock_guard lock(usage_mutex_);
  return usage_;
}

std::string chatRequestJson(const std::string& model, const ChatRequest& request) {
  nlohmann::ordered_json j;
  j["model"] = model;
  j["messages"] = nlohmann::ordered_json::array();
  for (const auto& m : request.messages) {
    j["messages"].push_back({{"role", m.role}, {"content", m.content}});
  }
  j["temperature"] = request.temperature;
  j["max_tokens"] = request.max_tokens;
  return j.dump();
}

std::string requestKey(const std::string& model, const ChatRequest& request) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : chatRequestJson(model, request)) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

CassetteClient::Mode cassetteModeFromString(const std::string& s) {
  if (s == "replay") return CassetteClient::Mode::kReplay;
  if (s == "record") return CassetteClient::Mode::kRecord;
  if (s == "auto") return CassetteClient::Mode::kReplayOrRecord;
  throw std::invalid_argument("cassette mode must be replay | record | auto, got '" + s + "'");
}

CassetteClient::CassetteClient(std::filesystem::path path, Mode mode,
                               std::unique_ptr<LlmClient> inner, std::string model)
    : path_(std::move(path)), mode_(mode), inner_(std::move(inner)), model_(std::move(model)) {
  if (!inner_ && mode_ != Mode::kReplay) {
    throw LlmError(LlmErrorKind::kConfig,
                   "cassette " + path_.string() + ": recording needs a configured LLM server");
  }
  if (model_.empty() && inner_) model_ = inner_->model();
  std::ifstream in(path_);
  if (!in) {
    if (mode_ == Mode::kReplay) {
      throw LlmError(LlmErrorKind::kConfig,
                     "cassette " + path_.string() + ": cannot open for replay");
    }
    return;
  }
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path_.string() + ":" + std::to_string(line_no) + ": ";
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      throw std::invalid_argument(where + "not a JSON object");
    }
    if (!j.contains("key") || !j["key"].is_string())
      throw std::invalid_argument(where + "missing string field 'key'");
    if (!j.contains("response") || !j["response"].is_object() ||
        !j["response"].contains("content") || !j["response"]["content"].is_string()) {
      throw std::invalid_argument(where + "missing string field 'response.content'");
    }
    Entry e;
    const auto& r = j["response"];
    e.response.content = r["content"];
    e.response.model = j.value("model", std::string());
    e.response.prompt_tokens = r.value("prompt_tokens", 0);
    e.response.completion_tokens = r.value("completion_tokens", 0);
    e.response.latency_s = r.value("latency_s", 0.0);
    if (j.contains("request")) e.request_json = j["request"].dump();
    const std::string key = j["key"];
    if (!entries_.count(key)) order_.push_back(key);
    entries_[key] = std::move(e);
  }
}

std::string CassetteClient::model() const { return model_; }

ChatResponse CassetteClient::doComplete(const ChatRequest& request) {
  const std::string key = requestKey(model_, request);
  if (mode_ != Mode::kRecord) {
    const auto it = entries_.find(key);
    if (it != entries_.end()) {
      ChatResponse r = it->second.response;
      r.from_cassette = true;
      r.attempts = 0;
      // The recorded latency is kept in the file; a replay itself costs nothing.
      r.latency_s = 0.0;
      return r;
    }
    if (mode_ == Mode::kReplay) {
      throw LlmError(LlmErrorKind::kCassetteMiss,
                     "cassette " + path_.string() + ": no recorded answer for request " + key);
    }
  }
  ChatResponse r = inner_->complete(request);
  Entry e{chatRequestJson(model_, request), r};
  if (!entries_.count(key)) order_.push_back(key);
  entries_[key] = std::move(e);
  save();
  return r;
}

void CassetteClient::save() const {
  std::string out;
  for (const auto& key : order_) {
    const auto& e = entries_.at(key);
    nlohmann::ordered_json j;
    j["key"] = key;
    j["model"] = e.response.model.empty() ? model_ : e.response.model;
    if (!e.request_json.empty())
      j["request"] = nlohmann::json::parse(e.request_json, nullptr, false);
    j["response"] = {{"content", e.response.content},
                     {"prompt_tokens", e.response.prompt_tokens},
                     {"completion_tokens", e.response.completion_tokens},
                     {"latency_s", e.response.latency_s}};
    out += j.dump();
    out += '\n';
  }
  // Temp file + rename (planning may not use io's helpers): a killed run keeps the old cassette.
  if (path_.has_parent_path()) std::filesystem::create_directories(path_.parent_path());
  const auto tmp =
      path_.parent_path() / ("." + path_.filename().string() + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << out;
    if (!f)
      throw std::runtime_error("cassette " + path_.string() + ": cannot write " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path_, ec);
  if (ec)
    throw std::runtime_error("cassette " + path_.string() + ": cannot replace: " + ec.message());
}

}  // namespace g2n::planning
