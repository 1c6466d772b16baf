#pragma once

#include <gtest/gtest.h>

#include <exception>
#include <filesystem>
#include <optional>
#include <string>

namespace g2n::test {

// ../shared/data next to the repository, or $G2N_SHARED_DATA; nullopt when absent.
std::optional<std::filesystem::path> sharedDataDir();

// A fresh directory under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string stdout_text;
  std::string stderr_text;
};

// Runs the built `graph2nav` binary with `args` (shell-quoted by the caller), capturing output.
CommandResult runCli(const std::string& args);
// A path in single quotes, for runCli() arguments (test paths hold no quote).
std::string quoted(const std::filesystem::path& p);

void writeText(const std::filesystem::path& path, const std::string& text);

// The message of the exception `f` throws, or "(no error)" when it throws none.
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

// Expects a default Config, changed by `edit`, to fail validate() with a message naming `field`.
template <typename Config, typename Edit>
void expectInvalidField(Edit&& edit, const std::string& field) {
  Config c;
  edit(c);
  const std::string what = errorOf([&] { c.validate(); });
  EXPECT_NE(what.find(field), std::string::npos) << "bad " << field << ": " << what;
}

}  // namespace g2n::test

// Skips the current test with a clear message when ../shared/data (or a folder in it) is absent.
#define G2N_REQUIRE_SHARED_DATA(subdir, var)                                                  \
  const auto var##_root = ::g2n::test::sharedDataDir();                                       \
  if (!var##_root || !std::filesystem::exists(*var##_root / (subdir))) {                      \
    GTEST_SKIP() << "shared sample data '" << (subdir)                                        \
                 << "' not found (expected ../shared/data next to the repository); skipping"; \
  }                                                                                           \
  const std::filesystem::path var = *var##_root / (subdir)
