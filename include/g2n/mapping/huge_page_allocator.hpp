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

#include <cstdint>

namespace g2n {

// Asks the kernel to map the whole pages inside [p, p + bytes) for writing in one call. A buffer
// that is new memory and written in full right away would otherwise take one page fault per
// 4 KiB page, and in a virtual machine each fault costs several microseconds. Advice only:
// nothing changes where MADV_POPULATE_WRITE (Linux 5.14) is missing or the call fails.
inline void prefaultForWrite(void* p, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  constexpr std::uintptr_t kPage = 4096;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + kPage - 1) & ~(kPage - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kPage - 1);
  if (end > begin) {
    (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
  }
#else
  (void)p;
  (void)bytes;
#endif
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

}  // namespace g2n
