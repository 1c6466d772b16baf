#pragma once
// Packed voxel keys and flat open-addressing hash maps keyed by them: the storage under the voxel
// map and the extractor's voxel -> object index (FlatKeyMap, one packed key), and the voxel map's
// split-evidence edges (FlatPairMap, a pair of packed keys). One core (OpenAddressTable) serves
// both: linear probing over one array of {key, value} slots (one cache miss per lookup), bucket by
// multiply-shift so the capacity need not be a power of two (grows by 1.5x, max load 0.8: the
// load stays in [0.53, 0.8]), deletion by backward shift (no tombstones).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "g2n/mapping/huge_page_allocator.hpp"
#include "g2n/mapping/voxel_key.hpp"

namespace g2n {

// 21 bits per axis, so a packed key fits 63 bits and its integer order is the (x, y, z)
// lexicographic order of VoxelKey.
struct PackedVoxelKey {
  static constexpr std::int32_t kMin = -(1 << 20);
  static constexpr std::int32_t kMax = (1 << 20) - 1;
  static constexpr std::uint64_t kEmpty = ~0ULL;

  static bool representable(const VoxelKey& k) {
    return k.x >= kMin && k.x <= kMax && k.y >= kMin && k.y <= kMax && k.z >= kMin && k.z <= kMax;
  }
  static std::uint64_t pack(const VoxelKey& k) {
    return (static_cast<std::uint64_t>(k.x - kMin) << 42) |
           (static_cast<std::uint64_t>(k.y - kMin) << 21) | static_cast<std::uint64_t>(k.z - kMin);
  }
  static std::uint64_t pack(std::int32_t x, std::int32_t y, std::int32_t z) {
    return pack(VoxelKey{x, y, z});
  }
  static VoxelKey unpack(std::uint64_t p) {
    constexpr std::uint64_t m = (1ULL << 21) - 1;
    return VoxelKey{static_cast<std::int32_t>((p >> 42) & m) + kMin,
                    static_cast<std::int32_t>((p >> 21) & m) + kMin,
                    static_cast<std::int32_t>(p & m) + kMin};
  }
  static std::uint64_t hash(std::uint64_t p) {
    // splitmix64 finaliser: neighbouring keys land far apart.
    p ^= p >> 30;
    p *= 0xbf58476d1ce4e5b9ULL;
    p ^= p >> 27;
    p *= 0x94d049bb133111ebULL;
    p ^= p >> 31;
    return p;
  }
};

// Key types of the core: Key (trivially copyable, with ==), kEmpty (the key of a free slot; no
// entry may have it), isEmpty (a test that may look at part of the key only) and hash.
struct PackedKeyTraits {
  using Key = std::uint64_t;
  static constexpr Key kEmpty = PackedVoxelKey::kEmpty;
  static bool isEmpty(Key k) { return k == kEmpty; }
  static std::uint64_t hash(Key k) { return PackedVoxelKey::hash(k); }
};

struct PackedKeyPair {
  std::uint64_t a, b;
  friend bool operator==(const PackedKeyPair&, const PackedKeyPair&) = default;
};
struct PackedKeyPairTraits {
  using Key = PackedKeyPair;
  static constexpr Key kEmpty{PackedVoxelKey::kEmpty, 0};
  static bool isEmpty(Key k) { return k.a == PackedVoxelKey::kEmpty; }  // a is never kEmpty
  static std::uint64_t hash(Key k) {
    return PackedVoxelKey::hash(k.a ^ (k.b * 0x9E3779B97F4A7C15ULL));
  }
};

// The open-addressing core. Insertion or erasure may move values: pointers from find() stay
// valid only until the next change.
template <typename KeyTraits, typename V>
class OpenAddressTable {
 public:
  using Key = typename KeyTraits::Key;
  struct Slot {
    Key key = KeyTraits::kEmpty;
    V value{};
  };

  OpenAddressTable() = default;
  // max_load in (0, 0.9]: a sparser table (a per-frame scratch index) probes fewer slots per
  // lookup, at more memory per entry. Throws std::invalid_argument outside that range.
  explicit OpenAddressTable(double max_load) : max_load_(max_load) {
    if (!(max_load > 0.0 && max_load <= 0.9)) {
      throw std::invalid_argument("flat key map: max_load must be in (0, 0.9]");
    }
  }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::size_t capacity() const { return slots_.size(); }
  std::size_t memoryBytes() const { return slots_.capacity() * sizeof(Slot); }

  void clear() {
    slots_.clear();
    slots_.shrink_to_fit();
    size_ = 0;
  }

  // Empties the map but keeps its storage (scratch tables reused per call).
  void clearKeepCapacity() {
    if (size_ == 0) return;
    for (Slot& s : slots_) s.key = KeyTraits::kEmpty;
    size_ = 0;
  }

  void reserve(std::size_t n) {
    const std::size_t want = static_cast<std::size_t>(static_cast<double>(n) / max_load_) + 16;
    // Geometric growth: a map reserved a little more before every insert batch must not rehash
    // every time (that made growing the voxel map quadratic in its size).
    if (want > slots_.size()) rehash(std::max(want, slots_.size() + slots_.size() / 2));
  }

  std::size_t bucketOf(Key key) const {
    // Multiply-shift on the top 32 hash bits (capacities stay below 2^32).
    return static_cast<std::size_t>(((KeyTraits::hash(key) >> 32) * slots_.size()) >> 32);
  }
  void prefetch(Key key) const {
    // No emptiness test: GCC 12 drops a prefetch under a branch. An empty table gives
    // data() + 0, and a prefetch never faults.
    __builtin_prefetch(slots_.data() + bucketOf(key));
  }

  V* find(Key key) {
    if (size_ == 0) return nullptr;
    std::size_t i = bucketOf(key);
    while (true) {
      Slot& s = slots_[i];
      if (s.key == key) return &s.value;
      if (KeyTraits::isEmpty(s.key)) return nullptr;
      if (++i == slots_.size()) i = 0;
    }
  }
  const V* find(Key key) const { return const_cast<OpenAddressTable*>(this)->find(key); }

  // Value for key, value-initialised and inserted when missing; second = inserted. The key must
  // not be empty (KeyTraits::isEmpty).
  std::pair<V*, bool> findOrInsert(Key key) {
    if (static_cast<double>(size_ + 1) > max_load_ * static_cast<double>(slots_.size())) {
      rehash(slots_.empty() ? 64 : slots_.size() + slots_.size() / 2);
    }
    std::size_t i = bucketOf(key);
    while (true) {
      Slot& s = slots_[i];
      if (s.key == key) return {&s.value, false};
      if (KeyTraits::isEmpty(s.key)) {
        s.key = key;
        s.value = V{};
        ++size_;
        return {&s.value, true};
      }
      if (++i == slots_.size()) i = 0;
    }
  }

  bool erase(Key key) {
    if (size_ == 0) return false;
    const std::size_t n = slots_.size();
    std::size_t i = bucketOf(key);
    while (!(slots_[i].key == key)) {
      if (KeyTraits::isEmpty(slots_[i].key)) return false;
      if (++i == n) i = 0;
    }
    // Backward-shift: pull later entries of the probe run into the hole when their home allows.
    std::size_t hole = i;
    std::size_t j = i;
    while (true) {
      if (++j == n) j = 0;
      Slot& s = slots_[j];
      if (KeyTraits::isEmpty(s.key)) break;
      const std::size_t home = bucketOf(s.key);
      const std::size_t dist_home_j = (j + n - home) % n;
      const std::size_t dist_hole_j = (j + n - hole) % n;
      if (dist_home_j >= dist_hole_j) {
        slots_[hole] = std::move(s);
        hole = j;
      }
    }
    slots_[hole].key = KeyTraits::kEmpty;
    slots_[hole].value = V{};
    --size_;
    return true;
  }

  // f(key, V&) / f(key, const V&) for every entry, in table order.
  template <typename F>
  void forEach(F&& f) {
    for (Slot& s : slots_) {
      if (!KeyTraits::isEmpty(s.key)) f(s.key, s.value);
    }
  }
  template <typename F>
  void forEach(F&& f) const {
    for (const Slot& s : slots_) {
      if (!KeyTraits::isEmpty(s.key)) f(s.key, s.value);
    }
  }

 private:
  double max_load_ = 0.8;

  void rehash(std::size_t new_capacity) {
    std::vector<Slot, HugePageAllocator<Slot>> old;
    old.swap(slots_);
    slots_.assign(new_capacity, Slot{});
    for (Slot& s : old) {
      if (KeyTraits::isEmpty(s.key)) continue;
      std::size_t i = bucketOf(s.key);
      while (!KeyTraits::isEmpty(slots_[i].key)) {
        if (++i == slots_.size()) i = 0;
      }
      slots_[i] = std::move(s);  // values may own memory (the voxel map's overflow lists)
    }
  }

  std::vector<Slot, HugePageAllocator<Slot>> slots_;
  std::size_t size_ = 0;
};

// Packed voxel key -> V: the core as it is.
template <typename V>
class FlatKeyMap : public OpenAddressTable<PackedKeyTraits, V> {
 public:
  using OpenAddressTable<PackedKeyTraits, V>::OpenAddressTable;
};

// Pairs of packed voxel keys -> V: the voxel map's split-evidence edges. A lookup is one probe of
// a flat array; std::unordered_map took a bucket and a node, two cache misses in a table that
// grows along a tour. `a` must not be PackedVoxelKey::kEmpty.
template <typename V>
class FlatPairMap {
 public:
  std::size_t size() const { return table_.size(); }
  bool empty() const { return table_.empty(); }
  std::size_t capacity() const { return table_.capacity(); }
  std::size_t memoryBytes() const { return table_.memoryBytes(); }
  void clear() { table_.clear(); }
  // The slot where the probe for (a, b) starts (tests build colliding keys with it).
  std::size_t bucketOf(std::uint64_t a, std::uint64_t b) const { return table_.bucketOf({a, b}); }

  V* find(std::uint64_t a, std::uint64_t b) { return table_.find({a, b}); }
  const V* find(std::uint64_t a, std::uint64_t b) const { return table_.find({a, b}); }
  std::pair<V*, bool> findOrInsert(std::uint64_t a, std::uint64_t b) {
    return table_.findOrInsert({a, b});
  }
  bool erase(std::uint64_t a, std::uint64_t b) { return table_.erase({a, b}); }

  // f(a, b, const V&) for every entry, in table order.
  template <typename F>
  void forEach(F&& f) const {
    table_.forEach([&](const PackedKeyPair& k, const V& v) { f(k.a, k.b, v); });
  }

 private:
  OpenAddressTable<PackedKeyPairTraits, V> table_;
};

}  // namespace g2n
