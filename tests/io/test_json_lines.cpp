#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "g2n/io/json_lines.hpp"

namespace g2n::io {
namespace {

using ::testing::HasSubstr;

TEST(JsonLines, VisitsEachNonBlankLineWithItsNumber) {
  std::vector<std::pair<int, std::size_t>> seen;
  forEachJsonLine("{\"a\":1}\n\n   \r\n{\"a\":2}\r\n{\"a\":3}", "x.jsonl",
                  [&](const nlohmann::json& j, std::size_t line) {
                    seen.emplace_back(j.at("a").get<int>(), line);
                  });
  const std::vector<std::pair<int, std::size_t>> expected{{1, 1}, {2, 4}, {3, 5}};
  EXPECT_EQ(seen, expected);
}

TEST(JsonLines, EmptyTextVisitsNothing) {
  int calls = 0;
  forEachJsonLine("", "x.jsonl", [&](const nlohmann::json&, std::size_t) { ++calls; });
  forEachJsonLine("\n\n", "x.jsonl", [&](const nlohmann::json&, std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(JsonLines, MalformedLineNamesSourceAndLine) {
  int calls = 0;
  try {
    forEachJsonLine("{\"a\":1}\n{\"a\":", "obs.jsonl",
                    [&](const nlohmann::json&, std::size_t) { ++calls; });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("obs.jsonl:2: malformed JSON"));
  }
  EXPECT_EQ(calls, 1);
}

TEST(JsonLines, CallbackErrorsPassThrough) {
  EXPECT_THROW(forEachJsonLine("{}", "x.jsonl",
                               [](const nlohmann::json&, std::size_t) {
                                 throw std::invalid_argument("field: bad");
                               }),
               std::invalid_argument);
}

}  // namespace
}  // namespace g2n::io
