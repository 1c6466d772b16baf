// The LLM path end to end against the local test server on 127.0.0.1 (fake_llm_server.hpp).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>

#include "g2n/planning/llm_client.hpp"
#include "planning/fake_llm_server.hpp"
#include "support/test_support.hpp"

namespace {

using namespace g2n::planning;
using g2n::test::FakeLlmServer;

LlmConfig localConfig(const FakeLlmServer& server) {
  LlmConfig c;
  c.base_url = server.baseUrl();
  c.model = "fake-model";
  c.api_key = "sk-test";
  c.timeout_s = 0.5;
  c.connect_timeout_s = 0.5;
  c.max_retries = 1;
  c.backoff_initial_s = 0.01;
  return c;
}

ChatRequest hello() {
  ChatRequest r;
  r.messages = {{"system", "You plan."}, {"user", "Goal: Find a bottle"}};
  return r;
}

TEST(LlmClient, CompletesAgainstLocalServer) {
  FakeLlmServer server;
  server.pushFixture("good_saynav");
  auto client = makeOpenAiClient(localConfig(server));
  const ChatResponse r = client->complete(hello());
  EXPECT_NE(r.content.find("- navigate; (3.00, 2.00)"), std::string::npos);
  EXPECT_EQ(r.attempts, 1);
  EXPECT_GT(r.prompt_tokens, 0);
  EXPECT_GT(r.completion_tokens, 0);
  EXPECT_GT(r.latency_s, 0.0);
  ASSERT_EQ(server.requestCount(), 1u);
  const auto body = server.requests()[0];
  EXPECT_EQ(body["model"], "fake-model");
  EXPECT_EQ(body["messages"][1]["content"], "Goal: Find a bottle");
  EXPECT_DOUBLE_EQ(body["temperature"].get<double>(), 0.25);
  EXPECT_EQ(server.authHeaders()[0], "Bearer sk-test");
  const auto u = client->usage();
  EXPECT_EQ(u.calls, 1u);
  EXPECT_EQ(u.prompt_tokens, r.prompt_tokens);
  EXPECT_DOUBLE_EQ(u.total_latency_s, r.latency_s);
}

TEST(LlmClient, RetriesAfterServerErrorWithBackoff) {
  FakeLlmServer server;
  server.pushFixture("http_500");
  server.pushFixture("good_json");
  auto client = makeOpenAiClient(localConfig(server));
  const ChatResponse r = client->complete(hello());
  EXPECT_EQ(r.attempts, 2);
  EXPECT_NE(r.content.find("refrigerator_4"), std::string::npos);
  EXPECT_EQ(server.requestCount(), 2u);
}

TEST(LlmClient, TimeoutIsRetriedThenReported) {
  FakeLlmServer server;
  server.pushFixture("timeout");
  server.pushFixture("timeout");
  auto cfg = localConfig(server);
  auto client = makeOpenAiClient(cfg);
  try {
    client->complete(hello());
    FAIL() << "expected a timeout";
  } catch (const LlmError& e) {
    EXPECT_EQ(e.kind(), LlmErrorKind::kTimeout);
    EXPECT_NE(std::string(e.what()).find("2 attempts"), std::string::npos);
  }
  EXPECT_EQ(client->usage().failures, 1u);
}

TEST(LlmClient, ClientErrorsAreNotRetried) {
  FakeLlmServer server;
  server.pushFixture("bad_request");
  auto client = makeOpenAiClient(localConfig(server));
  try {
    client->complete(hello());
    FAIL();
  } catch (const LlmError& e) {
    EXPECT_EQ(e.kind(), LlmErrorKind::kHttp);
    EXPECT_EQ(e.httpStatus(), 400);
    EXPECT_NE(std::string(e.what()).find("bad model"), std::string::npos);
  }
  EXPECT_EQ(server.requestCount(), 1u);
}

TEST(LlmClient, BadResponseBodies) {
  FakeLlmServer server;
  server.pushFixture("not_json");
  server.pushFixture("no_choices");
  auto client = makeOpenAiClient(localConfig(server));
  for (int i = 0; i < 2; ++i) {
    try {
      client->complete(hello());
      FAIL();
    } catch (const LlmError& e) {
      EXPECT_EQ(e.kind(), LlmErrorKind::kBadResponse);
    }
  }
}

TEST(LlmClient, UnreachableServerIsANetworkError) {
  int port = 0;
  {
    FakeLlmServer s;  // learn a free port, then close it
    port = std::stoi(s.baseUrl().substr(std::string("http://127.0.0.1:").size()));
  }
  LlmConfig c;
  c.base_url = "http://127.0.0.1:" + std::to_string(port) + "/v1";
  c.model = "m";
  c.max_retries = 0;
  c.connect_timeout_s = 0.5;
  auto client = makeOpenAiClient(c);
  try {
    client->complete(hello());
    FAIL();
  } catch (const LlmError& e) {
    EXPECT_EQ(e.kind(), LlmErrorKind::kNetwork);
  }
}

TEST(LlmConfig, ValidationAndEnvironment) {
  LlmConfig c;
  EXPECT_FALSE(c.configured());
  EXPECT_THROW(makeOpenAiClient(c), LlmError);
  c.base_url = "ftp://x";
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.base_url = "http://x";
  c.timeout_s = 0;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("LlmConfig.timeout_s"), std::string::npos);
  }
  ::setenv("G2N_LLM_BASE_URL", "http://127.0.0.1:9/v1", 1);
  ::setenv("OPENAI_MODEL", "env-model", 1);
  ::unsetenv("G2N_LLM_MODEL");
  const LlmConfig e = LlmConfig::fromEnvironment();
  EXPECT_EQ(e.base_url, "http://127.0.0.1:9/v1");
  EXPECT_EQ(e.model, "env-model");
  LlmConfig keep;
  keep.base_url = "http://given";
  EXPECT_EQ(LlmConfig::fromEnvironment(keep).base_url, "http://given");  // config wins
  ::unsetenv("G2N_LLM_BASE_URL");
  ::unsetenv("OPENAI_MODEL");
}

TEST(Cassette, RecordsThenReplaysWithoutTheServer) {
  g2n::test::TempDir dir;
  const auto path = dir.path() / "cassette.jsonl";
  {
    FakeLlmServer server;
    server.pushFixture("good_saynav");
    CassetteClient rec(path, CassetteClient::Mode::kRecord, makeOpenAiClient(localConfig(server)));
    const auto r = rec.complete(hello());
    EXPECT_FALSE(r.from_cassette);
    EXPECT_EQ(rec.size(), 1u);
  }  // server gone
  CassetteClient replay(path, CassetteClient::Mode::kReplay, nullptr, "fake-model");
  const auto r = replay.complete(hello());
  EXPECT_TRUE(r.from_cassette);
  EXPECT_NE(r.content.find("dining_table_1"), std::string::npos);
  EXPECT_GT(r.prompt_tokens, 0);
  EXPECT_EQ(replay.usage().cassette_hits, 1u);
  // A different request misses.
  ChatRequest other = hello();
  other.messages[1].content = "Goal: Find a backpack";
  try {
    replay.complete(other);
    FAIL();
  } catch (const LlmError& e) {
    EXPECT_EQ(e.kind(), LlmErrorKind::kCassetteMiss);
  }
}

TEST(Cassette, AutoModeRecordsOnlyMisses) {
  g2n::test::TempDir dir;
  const auto path = dir.path() / "c.jsonl";
  FakeLlmServer server;
  server.pushFixture("good_saynav");
  CassetteClient c(path, CassetteClient::Mode::kReplayOrRecord,
                   makeOpenAiClient(localConfig(server)));
  c.complete(hello());
  c.complete(hello());  // replayed
  EXPECT_EQ(server.requestCount(), 1u);
  EXPECT_EQ(c.usage().cassette_hits, 1u);
}

TEST(Cassette, KeysAreStableAndSensitive) {
  const auto a = requestKey("m", hello());
  EXPECT_EQ(a.size(), 16u);
  EXPECT_EQ(a, requestKey("m", hello()));
  EXPECT_NE(a, requestKey("n", hello()));
  ChatRequest t = hello();
  t.temperature = 0.0;
  EXPECT_NE(a, requestKey("m", t));
}

TEST(Cassette, BadFilesNameFileAndLine) {
  g2n::test::TempDir dir;
  const auto path = dir.path() / "bad.jsonl";
  g2n::test::writeText(path, "{\"key\": \"a\", \"response\": {\"content\": \"x\"}}\nnot json\n");
  try {
    CassetteClient c(path, CassetteClient::Mode::kReplay, nullptr, "m");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl:2"), std::string::npos);
  }
  g2n::test::writeText(path, "{\"key\": \"a\"}\n");
  EXPECT_THROW(CassetteClient(path, CassetteClient::Mode::kReplay, nullptr, "m"),
               std::invalid_argument);
  EXPECT_THROW(CassetteClient(dir.path() / "missing.jsonl", CassetteClient::Mode::kReplay, nullptr),
               LlmError);
  EXPECT_THROW(CassetteClient(path, CassetteClient::Mode::kRecord, nullptr), LlmError);
  EXPECT_THROW(cassetteModeFromString("play"), std::invalid_argument);
}

}  // namespace
