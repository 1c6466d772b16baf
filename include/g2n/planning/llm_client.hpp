#pragma once
// Chat-completion clients for the SayNav planner: any OpenAI-compatible server (a hosted API,
// vLLM, llama.cpp, Ollama) through makeOpenAiClient(), and a record/replay cassette so runs can be
// repeated without the server. The network code lives only in src/planning/openai_client.cpp;
// everything else talks to the LlmClient interface.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace g2n::planning {

struct ChatMessage {
  std::string role;  // "system" | "user" | "assistant"
  std::string content;
  friend bool operator==(const ChatMessage&, const ChatMessage&) = default;
};

struct ChatRequest {
  std::vector<ChatMessage> messages;
  double temperature = 0.25;  // SayNav's setting
  int max_tokens = 512;
};

struct ChatResponse {
  std::string content;
  std::string model;
  int prompt_tokens = 0;
  int completion_tokens = 0;
  double latency_s = 0.0;  // wall time of the call (all attempts); 0 for cassette replays
  int attempts = 1;
  bool from_cassette = false;
};

enum class LlmErrorKind { kConfig, kNetwork, kTimeout, kHttp, kBadResponse, kCassetteMiss };
std::string_view toString(LlmErrorKind k);

class LlmError : public std::runtime_error {
 public:
  LlmError(LlmErrorKind kind, const std::string& what, int http_status = 0)
      : std::runtime_error(what), kind_(kind), http_status_(http_status) {}
  LlmErrorKind kind() const { return kind_; }
  int httpStatus() const { return http_status_; }

 private:
  LlmErrorKind kind_;
  int http_status_;
};

struct LlmConfig {
  std::string base_url;  // ".../v1"; requests go to base_url + "/chat/completions"
  std::string model;
  std::string api_key;  // sent as "Authorization: Bearer …" when set
  double timeout_s = 60.0;
  double connect_timeout_s = 10.0;
  int max_retries = 2;             // extra attempts after network errors, timeouts, 429 and 5xx
  double backoff_initial_s = 1.0;  // sleep before the first retry, then × backoff_factor
  double backoff_factor = 2.0;
  double backoff_max_s = 20.0;
  double temperature = 0.25;
  int max_tokens = 512;

  bool configured() const { return !base_url.empty() && !model.empty(); }
  // Throws std::invalid_argument naming the field ("LlmConfig.timeout_s: must be > 0").
  void validate() const;
  // Fills empty base_url / model / api_key from G2N_LLM_BASE_URL, G2N_LLM_MODEL, G2N_LLM_API_KEY,
  // then OPENAI_BASE_URL, OPENAI_MODEL, OPENAI_API_KEY.
  static LlmConfig fromEnvironment(LlmConfig base);
  static LlmConfig fromEnvironment() { return fromEnvironment(LlmConfig()); }
};

// Accumulated over a client's calls.
struct LlmUsage {
  std::size_t calls = 0;     // successful completions
  std::size_t failures = 0;  // calls that threw
  std::size_t cassette_hits = 0;
  long prompt_tokens = 0;
  long completion_tokens = 0;
  double total_latency_s = 0.0;
  double max_latency_s = 0.0;
};

class LlmClient {
 public:
  virtual ~LlmClient() = default;
  // Throws LlmError. Records usage.
  ChatResponse complete(const ChatRequest& request);
  LlmUsage usage() const;
  virtual std::string model() const = 0;

 protected:
  virtual ChatResponse doComplete(const ChatRequest& request) = 0;

 private:
  mutable std::mutex usage_mutex_;
  LlmUsage usage_;
};

// OpenAI-compatible chat completions over HTTP(S) with libcurl. Throws LlmError(kConfig) when the
// config is not usable.
std::unique_ptr<LlmClient> makeOpenAiClient(const LlmConfig& config);

// The request body sent to /chat/completions (also what the cassette key hashes).
std::string chatRequestJson(const std::string& model, const ChatRequest& request);
// Cassette key: FNV-1a 64 of chatRequestJson, as 16 hex digits.
std::string requestKey(const std::string& model, const ChatRequest& request);

// Record/replay of chat completions in a JSONL file, one line per request:
//   {"key": "<16 hex>", "model": …, "request": {…}, "response": {"content": …, "prompt_tokens": …,
//    "completion_tokens": …, "latency_s": …}}
// kReplay answers only from the file (LlmError kCassetteMiss otherwise); kRecord always asks the
// inner client and stores the answer (rewriting the file atomically); kReplayOrRecord replays when
// it can and records otherwise.
class CassetteClient : public LlmClient {
 public:
  enum class Mode { kReplay, kRecord, kReplayOrRecord };
  // Loads the file when it exists (errors name the file and line). `inner` may be null for kReplay
  // only. `model` names the model in keys when there is no inner client.
  CassetteClient(std::filesystem::path path, Mode mode, std::unique_ptr<LlmClient> inner,
                 std::string model = {});
  std::string model() const override;
  std::size_t size() const { return entries_.size(); }

 protected:
  ChatResponse doComplete(const ChatRequest& request) override;

 private:
  struct Entry {
    std::string request_json;
    ChatResponse response;
  };
  void save() const;

  std::filesystem::path path_;
  Mode mode_;
  std::unique_ptr<LlmClient> inner_;
  std::string model_;
  std::map<std::string, Entry> entries_;
  std::vector<std::string> order_;  // keys in recording order (stable files)
};

CassetteClient::Mode cassetteModeFromString(const std::string& s);  // replay | record | auto

}  // namespace g2n::planning
