#pragma once
// An allocator for the big flat voxel tables: arrays of 4 MiB or more are aligned to 2 MiB and
// marked for transparent huge pages (Linux madvise), so a lookup into a table of millions of
// voxels costs one cache miss instead of a cache miss plus a page walk. Smaller arrays, and
// systems without MADV_HUGEPAGE, use plain operator new. Stateless: all instances are equal.

#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <algorithm>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace g2n {

#if defined(__linux__)
// madvise(advice) on the whole 4 KiB pages inside [p, p + bytes), if any.
inline void adviseWholePages(void* p, std::size_t bytes, int advice) noexcept {
  constexpr std::uintptr_t kPage = 4096;
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  const auto begin = (at + kPage - 1) & ~(kPage - 1);
  const auto end = (at + bytes) & ~(kPage - 1);
  // The page start as an offset from p (no integer-to-pointer cast).
  if (end > begin) (void)::madvise(static_cast<char*>(p) + (begin - at), end - begin, advice);
}
#endif

// Asks the kernel to map the whole pages inside [p, p + bytes) for writing in one call. A buffer
// that is new memory and written in full right away would otherwise take one page fault per
// 4 KiB page, and in a virtual machine each fault costs several microseconds. Advice only:
// nothing changes where MADV_POPULATE_WRITE (Linux 5.14) is missing or the call fails.
inline void prefaultForWrite(void* p, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  adviseWholePages(p, bytes, MADV_POPULATE_WRITE);
#else
  (void)p;
  (void)bytes;
#endif
}

// Which pages a buffer is advised to use. New memory is costly to map on this project's VMs, and
// which page size costs less to map differs between them, by up to 10x either way
// (docs/BENCHMARKS.md, sessions 6 and 15): some map a fresh 4 KiB page in ~10 us and a 2 MiB
// huge page in ~0.2 ms; others map 4 KiB pages in ~1.4 us but a fresh huge page in ~6 ms.
enum class PageSize : std::uint8_t { kSmall, kHuge };

// madvise MADV_HUGEPAGE / MADV_NOHUGEPAGE on the whole pages inside [p, p + bytes). Advice only.
inline void advisePageSize(void* p, std::size_t bytes, PageSize pages) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE) && defined(MADV_NOHUGEPAGE)
  adviseWholePages(p, bytes, pages == PageSize::kHuge ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
#else
  (void)p;
  (void)bytes;
  (void)pages;
#endif
}

// Marks the whole pages inside [p, p + bytes) for transparent huge pages and maps them for
// writing now: for a large std::vector buffer that is refilled from scratch now and then (its
// aligned 2 MiB extents then cost one fault each instead of 512). Advice only.
inline void adviseHugeAndPrefault(void* p, std::size_t bytes) noexcept {
  advisePageSize(p, bytes, PageSize::kHuge);
  prefaultForWrite(p, bytes);
}

template <typename T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;
  static constexpr std::size_t kThreshold = std::size_t{4} << 20;

  HugePageAllocator() noexcept = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}  // NOLINT: rebind conversion

  static std::size_t roundedBytes(std::size_t n) {
    return (n * sizeof(T) + kHugePage - 1) / kHugePage * kHugePage;
  }

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    if (n * sizeof(T) < kThreshold) return static_cast<T*>(::operator new(n * sizeof(T)));
    void* p = std::aligned_alloc(kHugePage, roundedBytes(n));
    if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    // Advice only: without huge pages the table still works, just with more TLB misses.
    (void)::madvise(p, roundedBytes(n), MADV_HUGEPAGE);
#endif
    return static_cast<T*>(p);
  }

  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kThreshold) {
      ::operator delete(p);
    } else {
      std::free(p);
    }
  }

  template <typename U>
  friend bool operator==(const HugePageAllocator&, const HugePageAllocator<U>&) noexcept {
    return true;
  }
};

// Bump-allocated buffers that are written once in full and then kept (the voxel map's keyframe
// point logs, about a megabyte each, one per keyframe), carved out of 2 MiB-aligned chunks advised
// for the page size given. A range is mapped when it is handed out (prefaultForWrite), not when
// the chunk is reserved, so no single call pays for a whole chunk; in huge pages the keyframe
// whose buffer starts a new 2 MiB extent pays for all of it. Freed bytes are reclaimed when their
// chunk holds no live buffer any more (logs are freed rarely: a keyframe removed, or the map
// destroyed). Not thread-safe (one map, one thread).
class PageArena {
 public:
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;
  static constexpr std::size_t kAlign = 64;

  static constexpr std::size_t kDefaultChunkBytes = std::size_t{32} << 20;

  explicit PageArena(std::size_t chunk_bytes = kDefaultChunkBytes, PageSize pages = PageSize::kHuge)
      : chunk_bytes_(roundUp(std::max(chunk_bytes, kHugePage), kHugePage)), pages_(pages) {}
  ~PageArena() {
    for (const Chunk& c : chunks_) std::free(c.base);
  }
  PageArena(const PageArena&) = delete;
  PageArena& operator=(const PageArena&) = delete;

  PageSize pageSize() const { return pages_; }

  void* allocate(std::size_t bytes) {
    bytes = roundUp(std::max<std::size_t>(bytes, 1), kAlign);
    Chunk* c = chunks_.empty() ? nullptr : &chunks_.back();
    if (c == nullptr || c->size - c->used < bytes) c = addChunk(std::max(bytes, chunk_bytes_));
    char* p = c->base + c->used;
    c->used += bytes;
    c->live += bytes;
    prefaultForWrite(p, bytes);
    return p;
  }
  void deallocate(void* p, std::size_t bytes) noexcept {
    bytes = roundUp(std::max<std::size_t>(bytes, 1), kAlign);
    const auto* q = static_cast<const char*>(p);
    for (std::size_t i = chunks_.size(); i-- > 0;) {
      Chunk& c = chunks_[i];
      if (q < c.base || q >= c.base + c.size) continue;
      c.live -= bytes;
      if (c.live == 0) {
        if (i + 1 == chunks_.size()) {
          c.used = 0;  // the chunk being filled: start it over (its pages stay mapped)
        } else {
          std::free(c.base);
          chunks_.erase(chunks_.begin() + static_cast<std::ptrdiff_t>(i));
        }
      }
      return;
    }
  }
  // Address space held (chunks), and the bytes of live buffers in it.
  std::size_t reservedBytes() const {
    std::size_t n = 0;
    for (const Chunk& c : chunks_) n += c.size;
    return n;
  }
  std::size_t liveBytes() const {
    std::size_t n = 0;
    for (const Chunk& c : chunks_) n += c.live;
    return n;
  }

 private:
  struct Chunk {
    char* base;
    std::size_t size, used, live;
  };
  static std::size_t roundUp(std::size_t n, std::size_t to) { return (n + to - 1) / to * to; }

  Chunk* addChunk(std::size_t bytes) {
    bytes = roundUp(bytes, kHugePage);
    void* p = std::aligned_alloc(kHugePage, bytes);
    if (p == nullptr) throw std::bad_alloc();
    advisePageSize(p, bytes, pages_);
    // The chunk being filled stays last; a chunk for one large buffer goes before it.
    const Chunk c{static_cast<char*>(p), bytes, 0, 0};
    if (bytes > chunk_bytes_ && !chunks_.empty()) {
      chunks_.insert(chunks_.end() - 1, c);
      return &chunks_[chunks_.size() - 2];
    }
    chunks_.push_back(c);
    return &chunks_.back();
  }

  std::size_t chunk_bytes_;
  PageSize pages_;
  std::vector<Chunk> chunks_;
};

// Allocator for buffers in a shared PageArena (buffers of kMinArenaBytes or more; smaller
// ones, and all of them when default-constructed without an arena, come from operator new).
// Leaves elements default-initialised on resize: the buffers are written once, in full.
template <typename T>
struct ArenaAllocator {
  using value_type = T;
  using propagate_on_container_copy_assignment = std::true_type;
  using propagate_on_container_move_assignment = std::true_type;
  using propagate_on_container_swap = std::true_type;
  static constexpr std::size_t kMinArenaBytes = std::size_t{256} << 10;

  std::shared_ptr<PageArena> arena;

  ArenaAllocator() noexcept = default;
  explicit ArenaAllocator(std::shared_ptr<PageArena> a) noexcept : arena(std::move(a)) {}
  template <typename U>
  ArenaAllocator(const ArenaAllocator<U>& o) noexcept : arena(o.arena) {}  // NOLINT: rebind

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (arena != nullptr && bytes >= kMinArenaBytes) {
      return static_cast<T*>(arena->allocate(bytes));
    }
    T* p = static_cast<T*>(::operator new(bytes));
    if (bytes >= kMinArenaBytes) prefaultForWrite(p, bytes);
    return p;
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (arena != nullptr && n * sizeof(T) >= kMinArenaBytes) {
      arena->deallocate(p, n * sizeof(T));
    } else {
      ::operator delete(p);
    }
  }
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
  template <typename U>
  friend bool operator==(const ArenaAllocator& a, const ArenaAllocator<U>& b) noexcept {
    return a.arena == b.arena;
  }
};

}  // namespace g2n
