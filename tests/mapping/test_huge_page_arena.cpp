// PageArena / ArenaAllocator: buffers are usable, disjoint and aligned in either page size, chunks
// carry the page-size advice given, freed chunks are given back, and a vector on the arena behaves
// like a plain one.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "g2n/mapping/huge_page_allocator.hpp"

namespace g2n {
namespace {

constexpr std::size_t kKiB = 1024;
constexpr std::size_t kMiB = std::size_t{1} << 20;

// The kernel's VmFlags of the mapping holding p (/proc/self/smaps), or "" when not found.
std::string vmFlagsAt(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= at && at < hi;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      std::string flags(" ");  // padded, so " hg " finds whole flags
      flags.append(line, 8, std::string::npos).push_back(' ');
      return flags;
    }
  }
  return "";
}

TEST(PageArena, BuffersAreAlignedDisjointAndWritable) {
  for (const PageSize pages : {PageSize::kHuge, PageSize::kSmall}) {
    PageArena arena(4 * kMiB, pages);
    EXPECT_EQ(arena.pageSize(), pages);
    std::vector<std::pair<char*, std::size_t>> bufs;
    for (std::size_t i = 0; i < 10; ++i) {
      const std::size_t bytes = (i + 1) * 300 * kKiB + 7;
      auto* p = static_cast<char*>(arena.allocate(bytes));
      ASSERT_EQ(reinterpret_cast<std::uintptr_t>(p) % PageArena::kAlign, 0u);
      std::memset(p, static_cast<int>(i + 1), bytes);
      bufs.emplace_back(p, bytes);
    }
    // Nothing overlapped: every buffer still holds its own byte.
    for (std::size_t i = 0; i < bufs.size(); ++i) {
      const auto [p, bytes] = bufs[i];
      EXPECT_EQ(p[0], static_cast<char>(i + 1));
      EXPECT_EQ(p[bytes - 1], static_cast<char>(i + 1));
    }
    std::size_t want = 0;
    for (const auto& [p, bytes] : bufs) want += (bytes + 63) / 64 * 64;
    EXPECT_EQ(arena.liveBytes(), want);
    EXPECT_GE(arena.reservedBytes(), want);
    EXPECT_EQ(arena.reservedBytes() % PageArena::kHugePage, 0u);
  }
}

TEST(PageArena, ChunksCarryThePageSizeAdvice) {
  if (vmFlagsAt(&kMiB).empty()) GTEST_SKIP() << "no /proc/self/smaps VmFlags here";
  // Without transparent huge pages in the kernel, madvise refuses both advices.
  if (!std::ifstream("/sys/kernel/mm/transparent_hugepage/enabled")) {
    GTEST_SKIP() << "no transparent huge pages in this kernel";
  }
  // "hg" = MADV_HUGEPAGE, "nh" = MADV_NOHUGEPAGE (proc(5)).
  for (const auto& [pages, want, not_want] : {std::tuple{PageSize::kHuge, " hg ", " nh "},
                                              std::tuple{PageSize::kSmall, " nh ", " hg "}}) {
    PageArena arena(4 * kMiB, pages);
    void* p = arena.allocate(3 * kMiB);
    std::memset(p, 1, 3 * kMiB);
    const std::string flags = vmFlagsAt(p);
    EXPECT_NE(flags.find(want), std::string::npos) << flags;
    EXPECT_EQ(flags.find(not_want), std::string::npos) << flags;
    arena.deallocate(p, 3 * kMiB);
  }
}

TEST(PageArena, ChunksAreGivenBackWhenTheirBuffersAreFreed) {
  PageArena arena(2 * kMiB);
  void* a = arena.allocate(1500 * kKiB);  // chunk 1
  void* b = arena.allocate(1500 * kKiB);  // does not fit: chunk 2
  EXPECT_EQ(arena.reservedBytes(), 4 * kMiB);
  arena.deallocate(a, 1500 * kKiB);  // chunk 1 holds nothing live: freed
  EXPECT_EQ(arena.reservedBytes(), 2 * kMiB);
  EXPECT_EQ(arena.liveBytes(), 1500 * kKiB);
  arena.deallocate(b, 1500 * kKiB);  // the chunk being filled starts over
  EXPECT_EQ(arena.liveBytes(), 0u);
  void* c = arena.allocate(1500 * kKiB);
  EXPECT_EQ(c, b);
  EXPECT_EQ(arena.reservedBytes(), 2 * kMiB);
  arena.deallocate(c, 1500 * kKiB);
}

TEST(PageArena, ABufferLargerThanAChunkGetsItsOwn) {
  PageArena arena(2 * kMiB);
  void* small = arena.allocate(512 * kKiB);
  void* big = arena.allocate(5 * kMiB);
  void* small2 = arena.allocate(512 * kKiB);  // still cut from the first chunk
  EXPECT_EQ(static_cast<char*>(small2) - static_cast<char*>(small), 512 * kKiB);
  EXPECT_EQ(arena.reservedBytes(), 2 * kMiB + 6 * kMiB);
  std::memset(big, 1, 5 * kMiB);
  arena.deallocate(big, 5 * kMiB);
  EXPECT_EQ(arena.reservedBytes(), 2 * kMiB);
  arena.deallocate(small, 512 * kKiB);
  arena.deallocate(small2, 512 * kKiB);
}

TEST(ArenaAllocator, VectorOnTheArenaMatchesAPlainVector) {
  auto arena = std::make_shared<PageArena>(2 * kMiB);
  using ArenaVec = std::vector<std::uint64_t, ArenaAllocator<std::uint64_t>>;
  std::mt19937 rng(7);
  ArenaVec a{ArenaAllocator<std::uint64_t>(arena)};
  std::vector<std::uint64_t> plain;
  for (int step = 0; step < 200; ++step) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(0, 120000)(rng);
    a.resize(n);
    plain.resize(n);
    for (std::size_t i = 0; i < n; i += 97) a[i] = plain[i] = rng();
    ASSERT_EQ(a.size(), plain.size());
    for (std::size_t i = 0; i < n; i += 97) ASSERT_EQ(a[i], plain[i]);
  }
  // Swap and move keep each buffer with the arena it came from.
  ArenaVec b{ArenaAllocator<std::uint64_t>(arena)};
  b.assign(70000, 5);
  a.swap(b);
  EXPECT_EQ(a.size(), 70000u);
  EXPECT_EQ(a[69999], 5u);
  ArenaVec moved = std::move(a);
  EXPECT_EQ(moved.size(), 70000u);
  EXPECT_TRUE(moved.get_allocator() == b.get_allocator());
  moved.clear();
  moved.shrink_to_fit();
  b.clear();
  b.shrink_to_fit();
  EXPECT_EQ(arena->liveBytes(), 0u);
}

TEST(ArenaAllocator, SmallBuffersAndNoArenaUseTheHeap) {
  auto arena = std::make_shared<PageArena>(2 * kMiB);
  std::vector<int, ArenaAllocator<int>> small{ArenaAllocator<int>(arena)};
  small.assign(1000, 3);  // 4 KB: below kMinArenaBytes
  EXPECT_EQ(arena->liveBytes(), 0u);
  std::vector<int, ArenaAllocator<int>> none;  // no arena
  none.assign(200000, 4);
  EXPECT_EQ(std::accumulate(none.begin(), none.end(), 0L), 800000L);
  EXPECT_EQ(arena->reservedBytes(), 0u);
}

}  // namespace
}  // namespace g2n
