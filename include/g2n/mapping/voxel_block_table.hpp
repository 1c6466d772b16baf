#pragma once
// The voxel map's storage: a spatially blocked table. Voxels are grouped in blocks of 4x4x4; a
// flat hash table (FlatKeyMap) maps a block's key to its header (a 64-bit occupancy mask and the
// offset of its run in one pool), and the block's occupied voxels lie contiguously in the pool in
// the order of their bit in the mask (rank = popcount of the lower bits). A frame touches a few
// thousand blocks instead of tens of thousands of scattered slots, and the voxels of one block
// share cache lines and pages, so integration cost stays flat as the map grows to millions of
// voxels. Compact runs (power-of-two capacities, 1..64, recycled through free lists) keep the
// footprint per occupied voxel close to sizeof(V); memoryBytes() counts everything, including the
// slack of runs, free runs and the pool's unused capacity.
//
// Same interface as FlatKeyMap where the map and the extractor use it: find / findOrInsert / erase
// by packed voxel key, forEach(packed key, value), size. As with FlatKeyMap, an insertion or
// erasure may move values: pointers from find() stay valid only until the next change.

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "g2n/mapping/flat_key_map.hpp"
#include "g2n/mapping/huge_page_allocator.hpp"

namespace g2n {

// kChunkBytes: the pool's chunk size (below); the default suits maps of millions of voxels, tests
// use small chunks to exercise chunk boundaries.
template <typename V, std::size_t kChunkBytes = (std::size_t{8} << 20)>
class VoxelBlockTable {
  static_assert(std::is_trivially_copyable_v<V>, "values are moved with memmove");

 public:
  // Low 2 bits of each packed axis field: the voxel's place inside its 4x4x4 block.
  static constexpr std::uint64_t kLocalMask = (3ULL << 42) | (3ULL << 21) | 3ULL;
  static constexpr int kVoxelsPerBlock = 64;

  static std::uint64_t blockOf(std::uint64_t packed) { return packed & ~kLocalMask; }
  static unsigned localOf(std::uint64_t packed) {
    return static_cast<unsigned>((((packed >> 42) & 3) << 4) | (((packed >> 21) & 3) << 2) |
                                 (packed & 3));
  }
  static std::uint64_t voxelOf(std::uint64_t block, unsigned local) {
    return block | (static_cast<std::uint64_t>(local >> 4) << 42) |
           (static_cast<std::uint64_t>((local >> 2) & 3) << 21) |
           static_cast<std::uint64_t>(local & 3);
  }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::size_t numBlocks() const { return blocks_.size(); }

  // Block table + pool capacity + free-run lists.
  std::size_t memoryBytes() const {
    std::size_t bytes = blocks_.memoryBytes();
    for (const auto& c : chunks_) bytes += c.capacity() * sizeof(V);
    for (const auto& f : free_) bytes += f.capacity() * sizeof(std::uint32_t);
    return bytes;
  }

  void clear() {
    blocks_.clear();
    chunks_.clear();
    chunks_.shrink_to_fit();
    current_ = 0;
    for (auto& f : free_) {
      f.clear();
      f.shrink_to_fit();
    }
    size_ = 0;
  }

  // Gives the pool room for `voxels` voxels (at most one chunk), mapped in now: a map that will
  // grow large skips chunk 0's copy-and-fault growth steps. More than half a chunk reserves the
  // whole chunk: growing the rest of the way would copy it all into new memory once more. Changes
  // no contents or order.
  void reservePool(std::size_t voxels) {
    if (chunks_.empty()) chunks_.emplace_back();
    Chunk& first = chunks_.front();
    const std::size_t n = voxels > kChunk / 2 ? std::size_t{kChunk} : voxels;
    if (n <= first.capacity()) return;
    first.reserve(n);
    prefaultForWrite(first.data(), first.capacity() * sizeof(V));
  }

  // Lazy: chunks after the first are not mapped in when they are added but page by page as runs
  // are cut from them (huge pages: one 2 MiB fault per ~87k voxels of growth), so no single
  // insertion pays for a whole 8 MiB chunk - a per-keyframe latency spike of several ms on VMs
  // where new memory costs ~1-2 ms a MB. Off by default (the chunk is mapped in one call).
  void setLazyChunks(bool lazy) { lazy_chunks_ = lazy; }

  // Makes room for about n more voxels in m more blocks without growing step by step.
  void reserveBlocks(std::size_t more_blocks) { blocks_.reserve(blocks_.size() + more_blocks); }

  // Empties the table but keeps its storage (a table rebuilt in full on every call).
  void clearKeepCapacity() {
    blocks_.clearKeepCapacity();
    for (auto& c : chunks_) c.clear();
    current_ = 0;
    for (auto& f : free_) f.clear();
    size_ = 0;
  }

  // f(block key, occupancy mask, const V* run) for every block, in table order; run[i] is the
  // voxel of the i-th set bit of the mask.
  template <typename F>
  void forEachBlock(F&& f) const {
    blocks_.forEach([&](std::uint64_t block_key, const Block& b) {
      f(block_key, b.mask, static_cast<const V*>(runAt(b.offset)));
    });
  }
  // A block's run and occupancy mask; nullptr (mask 0) when no voxel of the block is present.
  const V* findBlock(std::uint64_t block_key, std::uint64_t& mask) const {
    const Block* b = blocks_.find(block_key);
    if (b == nullptr) {
      mask = 0;
      return nullptr;
    }
    mask = b->mask;
    return runAt(b->offset);
  }
  // Inserts a block none of whose voxels is present yet with all the voxels of `mask` (!= 0),
  // value-initialised, and returns its run in mask-bit order (valid until the next change): one
  // allocation instead of popcount(mask) insertions.
  V* insertBlock(std::uint64_t block_key, std::uint64_t mask) {
    if (mask == 0) throw std::invalid_argument("voxel table: insertBlock with an empty mask");
    if (blocks_.find(block_key) != nullptr) {
      throw std::logic_error("voxel table: insertBlock of a block already present");
    }
    const unsigned count = popcount64(mask);
    const std::uint8_t capacity_class = static_cast<std::uint8_t>(std::bit_width(count - 1));
    const std::uint32_t offset = allocateRun(capacity_class);  // may throw: nothing changed yet
    Block* b = blocks_.findOrInsert(block_key).first;
    b->mask = mask;
    b->offset = offset;
    b->capacity_class = capacity_class;
    size_ += count;
    V* run = runAt(offset);
    std::fill_n(run, count, V{});
    return run;
  }

  V* find(std::uint64_t packed) {
    const Block* b = blocks_.find(blockOf(packed));
    if (b == nullptr) return nullptr;
    const unsigned local = localOf(packed);
    if (((b->mask >> local) & 1) == 0) return nullptr;
    return runAt(b->offset) + rankBelow(b->mask, local);
  }
  const V* find(std::uint64_t packed) const {
    return const_cast<VoxelBlockTable*>(this)->find(packed);
  }

  // Prefetches the block header of a voxel (the first miss of a lookup).
  void prefetch(std::uint64_t packed) const { blocks_.prefetch(blockOf(packed)); }
  // Prefetches the voxel's value (its run's start when the voxel is absent); worthwhile once the
  // header is cached (prefetch() some iterations earlier). A run spans up to 24 cache lines, so
  // the run's start alone would rarely be the voxel's line.
  void prefetchRun(std::uint64_t packed) const {
    if (const Block* b = blocks_.find(blockOf(packed))) {
      const unsigned local = localOf(packed);
      const unsigned rank = ((b->mask >> local) & 1) ? rankBelow(b->mask, local) : 0;
      __builtin_prefetch(runAt(b->offset) + rank);
    }
  }

  // Value for the key, value-initialised and inserted when missing; second = inserted.
  std::pair<V*, bool> findOrInsert(std::uint64_t packed) {
    auto [b, new_block] = blocks_.findOrInsert(blockOf(packed));
    const unsigned local = localOf(packed);
    if (new_block) {
      b->mask = 0;
      b->offset = allocateRun(0);
      b->capacity_class = 0;
    } else if ((b->mask >> local) & 1) {
      return {runAt(b->offset) + rankBelow(b->mask, local), false};
    }
    const unsigned count = popcount64(b->mask);
    const unsigned rank = rankBelow(b->mask, local);
    if (count == (1u << b->capacity_class)) {
      // Full run: move to one twice the size, leaving a gap at rank.
      const std::uint32_t grown = allocateRun(b->capacity_class + 1);  // may move chunk 0
      V* src = runAt(b->offset);
      V* dst = runAt(grown);
      std::memcpy(static_cast<void*>(dst), src, rank * sizeof(V));
      std::memcpy(static_cast<void*>(dst + rank + 1), src + rank, (count - rank) * sizeof(V));
      freeRun(b->offset, b->capacity_class);
      b->offset = grown;
      ++b->capacity_class;
    } else {
      V* run = runAt(b->offset);
      std::memmove(static_cast<void*>(run + rank + 1), run + rank, (count - rank) * sizeof(V));
    }
    b->mask |= 1ULL << local;
    ++size_;
    V* v = runAt(b->offset) + rank;
    *v = V{};
    return {v, true};
  }

  bool erase(std::uint64_t packed) {
    const std::uint64_t block_key = blockOf(packed);
    Block* b = blocks_.find(block_key);
    if (b == nullptr) return false;
    const unsigned local = localOf(packed);
    if (((b->mask >> local) & 1) == 0) return false;
    const unsigned count = popcount64(b->mask);
    const unsigned rank = rankBelow(b->mask, local);
    --size_;
    b->mask &= ~(1ULL << local);
    if (count == 1) {
      freeRun(b->offset, b->capacity_class);
      blocks_.erase(block_key);
      if (size_ == 0) clear();  // an emptied map gives its memory back
      return true;
    }
    V* run = runAt(b->offset);
    std::memmove(static_cast<void*>(run + rank), run + rank + 1, (count - rank - 1) * sizeof(V));
    // Shrink a run that is at most a quarter full (hysteresis: no thrashing at a boundary).
    const unsigned left = count - 1;
    if (b->capacity_class >= 2 && left <= (1u << (b->capacity_class - 2))) {
      const std::uint8_t smaller = static_cast<std::uint8_t>(b->capacity_class - 1);
      const std::uint32_t moved = allocateRun(smaller);
      std::memcpy(static_cast<void*>(runAt(moved)), runAt(b->offset), left * sizeof(V));
      freeRun(b->offset, b->capacity_class);
      b->offset = moved;
      b->capacity_class = smaller;
    }
    return true;
  }

  // f(packed key, V&) / f(packed key, const V&) for every voxel, block by block.
  template <typename F>
  void forEach(F&& f) {
    blocks_.forEach([&](std::uint64_t block_key, const Block& b) {
      V* run = runAt(b.offset);
      for (std::uint64_t m = b.mask; m != 0; m &= m - 1) {
        f(voxelOf(block_key, static_cast<unsigned>(std::countr_zero(m))), *run++);
      }
    });
  }
  template <typename F>
  void forEach(F&& f) const {
    blocks_.forEach([&](std::uint64_t block_key, const Block& b) {
      const V* run = runAt(b.offset);
      for (std::uint64_t m = b.mask; m != 0; m &= m - 1) {
        f(voxelOf(block_key, static_cast<unsigned>(std::countr_zero(m))), *run++);
      }
    });
  }

 private:
  struct Block {
    std::uint64_t mask = 0;           // occupied voxels, bit = localOf(key)
    std::uint32_t offset = 0;         // run start in the pool
    std::uint8_t capacity_class = 0;  // run capacity = 1 << capacity_class
  };
  static constexpr int kClasses = 7;  // capacities 1, 2, ..., 64

  // Bit count without the POPCNT instruction (not in baseline x86-64, where std::popcount is a
  // libgcc call): inline SWAR, a dozen ALU operations on every lookup's rank.
  static unsigned popcount64(std::uint64_t x) {
#if defined(__POPCNT__)
    return static_cast<unsigned>(std::popcount(x));
#else
    x = x - ((x >> 1) & 0x5555555555555555ULL);
    x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
    x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0FULL;
    return static_cast<unsigned>((x * 0x0101010101010101ULL) >> 56);
#endif
  }
  static unsigned rankBelow(std::uint64_t mask, unsigned local) {
    return popcount64(mask & ((1ULL << local) - 1));
  }

  // The pool: runs addressed by a 32-bit offset, stored in chunks of kChunk voxels (8 MiB:
  // huge-page backed, see HugePageAllocator) that never move once full. Growing the map adds a
  // chunk, mapped in one call, instead of copying the whole pool into a 1.25x larger array (a pause
  // proportional to the map, plus page faults on all of the new copy). Only chunk 0 grows by
  // copying, up to kChunk, so small maps stay small.
  static constexpr std::uint32_t kChunk = static_cast<std::uint32_t>(kChunkBytes / sizeof(V));
  static_assert(kChunk >= 64, "a run must fit a chunk");
  using Chunk = std::vector<V, HugePageAllocator<V>>;

  V* runAt(std::uint32_t offset) { return chunks_[offset / kChunk].data() + offset % kChunk; }
  const V* runAt(std::uint32_t offset) const {
    return chunks_[offset / kChunk].data() + offset % kChunk;
  }

  std::uint32_t allocateRun(int capacity_class) {
    auto& free_list = free_[static_cast<std::size_t>(capacity_class)];
    if (!free_list.empty()) {
      const std::uint32_t off = free_list.back();
      free_list.pop_back();
      return off;
    }
    const std::size_t cap = std::size_t{1} << capacity_class;
    if (chunks_.empty()) chunks_.emplace_back();
    Chunk* chunk = &chunks_[current_];
    if (chunk->size() + cap > kChunk) {
      // A run never straddles chunks: this chunk's tail goes to the free lists.
      for (std::size_t left = kChunk - chunk->size(); left > 0;) {
        const std::size_t piece = std::bit_floor(left);
        const std::size_t off = current_ * kChunk + chunk->size();
        chunk->resize(chunk->size() + piece);
        free_[static_cast<std::size_t>(std::countr_zero(piece))].push_back(
            static_cast<std::uint32_t>(off));
        left -= piece;
      }
      if ((current_ + 2) * static_cast<std::size_t>(kChunk) > 0xFFFFFFFFull) {
        throw std::length_error("voxel table: pool beyond 2^32 voxels");
      }
      // The next chunk: kept from before a clearKeepCapacity(), or a new one mapped in one call.
      if (++current_ == chunks_.size()) {
        chunks_.emplace_back();
        chunks_.back().reserve(kChunk);
        if (!lazy_chunks_) prefaultForWrite(chunks_.back().data(), kChunk * sizeof(V));
      }
      chunk = &chunks_[current_];
    } else if (chunk->size() + cap > chunk->capacity()) {
      // Chunk 0 while the map is small: 1.25x growth (the unused capacity is part of the
      // per-voxel footprint), capped at a full chunk.
      const std::size_t grown =
          std::max(chunk->size() + cap, chunk->capacity() + chunk->capacity() / 4 + 256);
      chunk->reserve(std::min<std::size_t>(grown, kChunk));
    }
    const std::size_t off = current_ * kChunk + chunk->size();
    chunk->resize(chunk->size() + cap);
    return static_cast<std::uint32_t>(off);
  }
  void freeRun(std::uint32_t offset, int capacity_class) {
    free_[static_cast<std::size_t>(capacity_class)].push_back(offset);
  }

  FlatKeyMap<Block> blocks_;
  std::vector<Chunk> chunks_;
  std::size_t current_ = 0;  // the chunk new runs are cut from
  std::array<std::vector<std::uint32_t>, kClasses> free_;
  std::size_t size_ = 0;
  bool lazy_chunks_ = false;
};

}  // namespace g2n
