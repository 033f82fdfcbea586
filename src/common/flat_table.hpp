#pragma once
// Hashing of integer cell keys: 63-bit packing and an open-addressing table, shared by the layers
// whose inner loops look cells up (region growing, the regions pipeline, navigable space).

#include <algorithm>
#include <bit>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace planemap::common {

/// Keys with |k| < 2^20 per axis, packed into 63 bits (hash keys).
inline constexpr int kKeyBits = 21;
inline constexpr int kKeyLimit = 1 << (kKeyBits - 1);
[[nodiscard]] inline std::uint64_t pack_key(const Eigen::Vector3i& k) noexcept {
  return (static_cast<std::uint64_t>(k.x() + kKeyLimit) << (2 * kKeyBits)) | (static_cast<std::uint64_t>(k.y() + kKeyLimit) << kKeyBits) |
         static_cast<std::uint64_t>(k.z() + kKeyLimit);
}

/// The key pack_key() packed.
[[nodiscard]] inline Eigen::Vector3i unpack_key(std::uint64_t packed) noexcept {
  constexpr std::uint64_t kField = (std::uint64_t{1} << kKeyBits) - 1U;
  return {static_cast<int>((packed >> (2 * kKeyBits)) & kField) - kKeyLimit, static_cast<int>((packed >> kKeyBits) & kField) - kKeyLimit,
          static_cast<int>(packed & kField) - kKeyLimit};
}

/// Bit i of @p v (i < 21) moved to bit 3 i: one axis of a Morton code.
[[nodiscard]] constexpr std::uint64_t spread_bits3(std::uint64_t v) noexcept {
  v &= 0x1FFFFFU;
  v = (v | v << 32U) & 0x1F00000000FFFFU;
  v = (v | v << 16U) & 0x1F0000FF0000FFU;
  v = (v | v << 8U) & 0x100F00F00F00F00FU;
  v = (v | v << 4U) & 0x10C30C30C30C30C3U;
  v = (v | v << 2U) & 0x1249249249249249U;
  return v;
}

/// Morton (Z-order) code of a key with |k| < 2^20 per axis, offset like pack_key(): the bits of x,
/// y and z interleaved, x the most significant of each level. Integer order is an octree's
/// depth-first order: the keys of every aligned cube of 2^k cells are consecutive, and the low 3 k
/// bits are the key's place in its cube.
[[nodiscard]] inline std::uint64_t morton_code(const Eigen::Vector3i& k) noexcept {
  return spread_bits3(static_cast<std::uint64_t>(k.x() + kKeyLimit)) << 2U | spread_bits3(static_cast<std::uint64_t>(k.y() + kKeyLimit)) << 1U |
         spread_bits3(static_cast<std::uint64_t>(k.z() + kKeyLimit));
}

/// An open-addressing hash table (linear probing) from packed keys (< 2^63, see pack_key) to
/// values: one array, no node per entry, for lookups in inner loops (per node, leaf or point).
template <typename Value>
class FlatTable {
 public:
  /// Empties the table and sizes it for @p expected entries (at most half full).
  void reset(std::size_t expected) {
    std::size_t capacity = 16;
    while (capacity < 2 * expected) capacity *= 2;
    keys_.assign(capacity, kEmpty);
    values_.resize(capacity);
    mask_ = capacity - 1;
    shift_ = 64U - static_cast<unsigned>(std::countr_zero(capacity));
    size_ = 0;
  }
  /// The value of @p key, inserted as @p initial when absent; the bool says whether it was.
  std::pair<Value*, bool> try_emplace(std::uint64_t key, const Value& initial) {
    if (2 * (size_ + 1) > keys_.size()) grow();
    std::size_t slot = hash(key) & mask_;
    while (keys_[slot] != kEmpty && keys_[slot] != key) slot = (slot + 1) & mask_;
    if (keys_[slot] == key) return {&values_[slot], false};
    keys_[slot] = key;
    values_[slot] = initial;
    ++size_;
    return {&values_[slot], true};
  }
  /// The value of @p key, or nullptr.
  [[nodiscard]] const Value* find(std::uint64_t key) const noexcept {
    if (keys_.empty()) return nullptr;
    for (std::size_t slot = hash(key) & mask_;; slot = (slot + 1) & mask_) {
      if (keys_[slot] == key) return &values_[slot];
      if (keys_[slot] == kEmpty) return nullptr;
    }
  }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // pack_key never sets bit 63
  // Fibonacci hashing: the top bits of the product depend on all bits of the key.
  [[nodiscard]] std::size_t hash(std::uint64_t key) const noexcept { return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift_); }
  void grow() {
    std::vector<std::uint64_t> keys = std::move(keys_);
    std::vector<Value> values = std::move(values_);
    reset(std::max<std::size_t>(16, keys.size()));
    for (std::size_t k = 0; k < keys.size(); ++k)
      if (keys[k] != kEmpty) (void)try_emplace(keys[k], values[k]);
  }
  std::vector<std::uint64_t> keys_;
  std::vector<Value> values_;
  std::size_t mask_ = 0;
  unsigned shift_ = 63;
  std::size_t size_ = 0;
};

}  // namespace planemap::common
