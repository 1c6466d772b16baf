#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/progress.hpp"
#include "support/test_support.hpp"

namespace g2n::io {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFile, WritesAndReplacesWithoutLeftovers) {
  test::TempDir tmp;
  const fs::path f = tmp / "a/b/out.json";
  writeFileAtomic(f, "first");
  writeFileAtomic(f, "second");
  EXPECT_EQ(readFile(f), "second");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(f.parent_path())) ++entries;
  EXPECT_EQ(entries, 1u);  // no temporary left behind
}

TEST(AtomicFile, FailedWriterLeavesTargetUntouched) {
  test::TempDir tmp;
  const fs::path f = tmp / "keep.txt";
  writeFileAtomic(f, "old");
  EXPECT_THROW(writeViaTempFile(f,
                                [](const fs::path& t) {
                                  writeFileAtomic(t, "half");
                                  throw std::runtime_error("killed");
                                }),
               std::runtime_error);
  EXPECT_EQ(readFile(f), "old");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(tmp.path())) ++entries;
  EXPECT_EQ(entries, 1u);
}

TEST(AtomicFile, ReadMissingNamesThePath) {
  try {
    readFile("/nonexistent/g2n/file.txt");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/g2n/file.txt"), std::string::npos);
  }
}

TEST(ProgressBar, PlainLinesWhenNotATerminal) {
  test::TempDir tmp;
  const fs::path log = tmp / "progress.txt";
  std::FILE* out = std::fopen(log.c_str(), "w");
  ASSERT_NE(out, nullptr);
  {
    ProgressBar bar("frames", 100, out);
    EXPECT_FALSE(bar.isTerminal());
    for (int i = 0; i < 100; ++i) bar.tick(1, "ok");
    bar.finish("done");
  }
  std::fclose(out);
  const std::string text = readFile(log);
  EXPECT_NE(text.find("frames: 0/100"), std::string::npos) << text;
  EXPECT_NE(text.find("frames: 100/100 (100%)"), std::string::npos) << text;
  EXPECT_EQ(text.find('\r'), std::string::npos);  // no terminal redraws in a log
  std::size_t lines = 0;
  for (char c : text) lines += c == '\n' ? 1 : 0;
  EXPECT_LE(lines, 13u);  // at most one line per 10 % plus start and end
}

}  // namespace
}  // namespace g2n::io
