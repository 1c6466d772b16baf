// The only network code of graph2nav's planner: OpenAI-compatible /chat/completions over libcurl.
#include <curl/curl.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <thread>

#include "g2n/planning/llm_client.hpp"

namespace g2n::planning {

namespace {

struct CurlGlobal {
  CurlGlobal() { curl_global_init(CURL_GLOBAL_DEFAULT); }
  ~CurlGlobal() { curl_global_cleanup(); }
};

std::size_t appendBody(char* data, std::size_t size, std::size_t n, void* user) {
  static_cast<std::string*>(user)->append(data, size * n);
  return size * n;
}

class OpenAiClient final : public LlmClient {
 public:
  explicit OpenAiClient(LlmConfig config) : config_(std::move(config)) {
    static CurlGlobal global;
    try {
      config_.validate();
    } catch (const std::invalid_argument& e) {
      throw LlmError(LlmErrorKind::kConfig, e.what());
    }
    if (!config_.configured()) {
      throw LlmError(LlmErrorKind::kConfig,
                     "no LLM server configured: set a base URL and model (G2N_LLM_BASE_URL, "
                     "G2N_LLM_MODEL, G2N_LLM_API_KEY or OPENAI_*)");
    }
    url_ = config_.base_url;
    while (!url_.empty() && url_.back() == '/') url_.pop_back();
    url_ += "/chat/completions";
  }

  std::string model() const override { return config_.model; }

 protected:
  ChatResponse doComplete(const ChatRequest& request) override {
    const std::string body = chatRequestJson(config_.model, request);
    const auto t0 = std::chrono::steady_clock::now();
    double backoff = config_.backoff_initial_s;
    for (int attempt = 1;; ++attempt) {
      try {
        ChatResponse r = attemptOnce(body);
        r.attempts = attempt;
        r.latency_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return r;
      } catch (const LlmError& e) {
        const bool retryable =
            e.kind() == LlmErrorKind::kNetwork || e.kind() == LlmErrorKind::kTimeout ||
            (e.kind() == LlmErrorKind::kHttp && (e.httpStatus() == 429 || e.httpStatus() >= 500));
        if (!retryable || attempt > config_.max_retries) {
          throw LlmError(e.kind(),
                         std::string(e.what()) + " (after " + std::to_string(attempt) +
                             (attempt == 1 ? " attempt)" : " attempts)"),
                         e.httpStatus());
        }
        std::this_thread::sleep_for(
            std::chrono::duration<double>(std::min(backoff, config_.backoff_max_s)));
        backoff *= config_.backoff_factor;
      }
    }
  }

 private:
  ChatResponse attemptOnce(const std::string& body) {
    CURL* curl = curl_easy_init();
    if (!curl) throw LlmError(LlmErrorKind::kNetwork, "LLM: curl_easy_init failed");
    std::string response;
    curl_slist* headers = nullptr;
    headers = curl_slist_append(headers, "Content-Type: application/json");
    std::string auth;
    if (!config_.api_key.empty()) {
      auth = "Authorization: Bearer " + config_.api_key;
      headers = curl_slist_append(headers, auth.c_str());
    }
    curl_easy_setopt(curl, CURLOPT_URL, url_.c_str());
    curl_easy_setopt(curl, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body.c_str());
    curl_easy_setopt(curl, CURLOPT_POSTFIELDSIZE, static_cast<long>(body.size()));
    curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, appendBody);
    curl_easy_setopt(curl, CURLOPT_WRITEDATA, &response);
    curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS,
                     static_cast<long>(std::ceil(config_.timeout_s * 1000)));
    curl_easy_setopt(curl, CURLOPT_CONNECTTIMEOUT_MS,
                     static_cast<long>(std::ceil(config_.connect_timeout_s * 1000)));
    curl_easy_setopt(curl, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(curl, CURLOPT_PROXY, "");  // never route a local server through a proxy env
    const CURLcode rc = curl_easy_perform(curl);
    long status = 0;
    curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &status);
    curl_slist_free_all(headers);
    curl_easy_cleanup(curl);
    const std::string where = "LLM " + url_ + ": ";
    if (rc == CURLE_OPERATION_TIMEDOUT) {
      throw LlmError(LlmErrorKind::kTimeout,
                     where + "timed out after " + std::to_string(config_.timeout_s) + " s");
    }
    if (rc != CURLE_OK) throw LlmError(LlmErrorKind::kNetwork, where + curl_easy_strerror(rc));
    if (status < 200 || status >= 300) {
      std::string detail = response.substr(0, 200);
      throw LlmError(LlmErrorKind::kHttp, where + "HTTP " + std::to_string(status) + ": " + detail,
                     static_cast<int>(status));
    }
    const auto j = nlohmann::json::parse(response, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      throw LlmError(LlmErrorKind::kBadResponse, where + "response is not JSON");
    }
    if (!j.contains("choices") || !j["choices"].is_array() || j["choices"].empty() ||
        !j["choices"][0].is_object() || !j["choices"][0].contains("message") ||
        !j["choices"][0]["message"].is_object() ||
        !j["choices"][0]["message"].contains("content")) {
      throw LlmError(LlmErrorKind::kBadResponse,
                     where + "response has no choices[0].message.content");
    }
    ChatResponse r;
    const auto& content = j["choices"][0]["message"]["content"];
    r.content = content.is_string() ? content.get<std::string>() : std::string();
    r.model = j.value("model", config_.model);
    if (j.contains("usage") && j["usage"].is_object()) {
      const auto& u = j["usage"];
      if (u.contains("prompt_tokens") && u["prompt_tokens"].is_number_integer())
        r.prompt_tokens = u["prompt_tokens"];
      if (u.contains("completion_tokens") && u["completion_tokens"].is_number_integer()) {
        r.completion_tokens = u["completion_tokens"];
      }
    }
    return r;
  }

  LlmConfig config_;
  std::string url_;
};

}  // namespace

std::unique_ptr<LlmClient> makeOpenAiClient(const LlmConfig& config) {
  return std::make_unique<OpenAiClient>(config);
}

}  // namespace g2n::planning
