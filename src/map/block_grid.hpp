#pragma once
// Sparse voxel storage of the occupancy map: hashed blocks of 8^3 cells (Bonxai / VDB style).
// A block is 16 cm at 2 cm cells; a ray crosses one every ~5 cells, so the hash is probed rarely
// and the per-cell work is an array access and a bit in a mask.

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

namespace planemap::map_internal {

// 8^3 cells per block by default; PLANEMAP_MAP_BLOCK_BITS (2, 3 or 4) rebuilds the map layer with
// 4^3 or 16^3 blocks, for the comparison in docs/BENCHMARKS.md.
#ifndef PLANEMAP_MAP_BLOCK_BITS
#define PLANEMAP_MAP_BLOCK_BITS 3
#endif
inline constexpr int kBlockBits = PLANEMAP_MAP_BLOCK_BITS;
static_assert(kBlockBits >= 2 && kBlockBits <= 4, "blocks of 4^3, 8^3 or 16^3 cells");
inline constexpr int kBlockSize = 1 << kBlockBits;  // cells per block edge
inline constexpr int kBlockCells = kBlockSize * kBlockSize * kBlockSize;
inline constexpr int kMaskWords = kBlockCells / 64;
inline constexpr std::uint32_t kNone = 0xFFFFFFFFU;

using Mask = std::array<std::uint64_t, kMaskWords>;

inline bool test_bit(const Mask& mask, int i) noexcept {
  return ((mask[static_cast<std::size_t>(i >> 6)] >> (i & 63)) & 1U) != 0U;
}
inline bool any_bit(const Mask& mask) noexcept {
  for (const std::uint64_t word : mask) {
    if (word != 0U) return true;
  }
  return false;
}
inline void set_bit(Mask& mask, int i) noexcept { mask[static_cast<std::size_t>(i >> 6)] |= std::uint64_t{1} << (i & 63); }
inline void clear_bit(Mask& mask, int i) noexcept {
  mask[static_cast<std::size_t>(i >> 6)] &= ~(std::uint64_t{1} << (i & 63));
}
// Bit count without libgcc's out-of-line __popcountdi2 (the baseline x86-64 target has no POPCNT).
inline int popcount64(std::uint64_t x) noexcept {
  x -= (x >> 1U) & 0x5555555555555555ULL;
  x = (x & 0x3333333333333333ULL) + ((x >> 2U) & 0x3333333333333333ULL);
  x = (x + (x >> 4U)) & 0x0F0F0F0F0F0F0F0FULL;
  return static_cast<int>((x * 0x0101010101010101ULL) >> 56U);
}

inline int count_bits(const Mask& mask) noexcept {
  int n = 0;
  for (const std::uint64_t word : mask) n += popcount64(word);
  return n;
}

/// Calls f(cell index) for every set bit, ascending.
template <typename F>
void for_each_bit(const Mask& mask, F&& f) {
  for (int w = 0; w < kMaskWords; ++w) {
    for (std::uint64_t word = mask[static_cast<std::size_t>(w)]; word != 0U; word &= word - 1U) {
      f(w * 64 + std::countr_zero(word));
    }
  }
}

/// Block index of a cell key (floor division by 8; >> on negative ints is arithmetic in C++20).
inline Eigen::Vector3i block_of(const Eigen::Vector3i& key) noexcept {
  return Eigen::Vector3i(key.x() >> kBlockBits, key.y() >> kBlockBits, key.z() >> kBlockBits);
}
/// Index of a cell inside its block: x + 8 y + 64 z.
inline int cell_of(const Eigen::Vector3i& key) noexcept {
  constexpr int m = kBlockSize - 1;
  return (key.x() & m) | ((key.y() & m) << kBlockBits) | ((key.z() & m) << (2 * kBlockBits));
}
inline Eigen::Vector3i key_of(const Eigen::Vector3i& block, int cell) noexcept {
  constexpr int m = kBlockSize - 1;
  return Eigen::Vector3i((block.x() << kBlockBits) | (cell & m), (block.y() << kBlockBits) | ((cell >> kBlockBits) & m),
                         (block.z() << kBlockBits) | (cell >> (2 * kBlockBits)));
}

/// Log-odds of a block's known cells, stored in the smallest of three exact forms:
/// - one value, when all known cells share it: a scan updates a cell at most once, so the free
///   space that the same rays crossed holds l_miss after one scan and the clamp after a few;
/// - a palette: a byte per cell indexing the few distinct values a block holds (sums of hits,
///   misses and near misses, clamped), 512 B instead of 2 KiB;
/// - 512 floats, only when a block holds more than 256 distinct values.
class CellValues {
 public:
  /// Entries a palette holds at most (its per-cell index is a byte); more values go dense.
  static constexpr std::size_t kMaxPalette = 256;

  [[nodiscard]] float get(int cell) const noexcept {
    if (dense_) return dense_[static_cast<std::size_t>(cell)];
    if (index_) return palette_[index_[static_cast<std::size_t>(cell)]];
    return uniform_;
  }

  /// Stores @p value in @p cell; @p only_known: no other cell of the block is known.
  void set(int cell, float value, bool only_known) {
    const auto c = static_cast<std::size_t>(cell);
    if (dense_) {
      dense_[c] = value;
      return;
    }
    if (!index_) {
      if (only_known || value == uniform_) {
        uniform_ = value;
        return;
      }
      index_ = std::make_unique<std::uint8_t[]>(kBlockCells);  // zeros: every cell at palette entry 0
      palette_.assign(1, uniform_);
    }
    if (const int e = find_or_add_entry(value); e >= 0) {
      index_[c] = static_cast<std::uint8_t>(e);
    } else {
      to_dense();
      dense_[c] = value;
    }
  }

  /// Asks the cache for the per-cell entries or values, if any.
  void prefetch() const noexcept {
    if (index_) {
      for (std::size_t line = 0; line < static_cast<std::size_t>(kBlockCells); line += 64) __builtin_prefetch(index_.get() + line);
    }
  }
  /// Which of the three forms holds the values.
  [[nodiscard]] bool is_uniform() const noexcept { return !dense_ && !index_; }
  [[nodiscard]] bool is_palette() const noexcept { return !dense_ && index_ != nullptr; }
  /// Every known cell holds @p value (uniform form).
  void set_uniform(float value) noexcept {
    dense_.reset(), index_.reset(), palette_ = {};
    uniform_ = value;
  }
  /// Palette form with @p values (at most 256), every cell at entry 0 until set_entry().
  void make_palette(const float* values, std::size_t count) {
    dense_.reset();
    index_ = std::make_unique<std::uint8_t[]>(kBlockCells);
    palette_.assign(values, values + count);
  }
  /// Palette form: the entry of @p cell, the value of entry @p e, and the number of entries.
  [[nodiscard]] std::uint8_t entry(int cell) const noexcept { return index_[static_cast<std::size_t>(cell)]; }
  [[nodiscard]] float entry_value(std::size_t e) const noexcept { return palette_[e]; }
  [[nodiscard]] std::size_t num_entries() const noexcept { return palette_.size(); }
  void set_entry(int cell, std::uint8_t e) noexcept { index_[static_cast<std::size_t>(cell)] = e; }
  /// Palette form: the entry holding @p value, added when absent; -1 when the palette is full.
  [[nodiscard]] int find_or_add_entry(float value) {
    const auto found = std::find(palette_.begin(), palette_.end(), value);
    if (found != palette_.end()) return static_cast<int>(found - palette_.begin());
    if (palette_.size() == kMaxPalette) return -1;
    palette_.push_back(value);
    return static_cast<int>(palette_.size() - 1);
  }

  /// After a scan: drops the palette entries no known cell uses any more, and the palette itself
  /// when one value is left.
  void compact(const Mask& known) {
    if (!index_) return;
    std::array<std::int16_t, kMaxPalette> remap;
    remap.fill(-1);
    std::array<float, kMaxPalette> used;
    std::size_t num_used = 0;
    for_each_bit(known, [&](int cell) {
      std::uint8_t& entry = index_[static_cast<std::size_t>(cell)];
      if (remap[entry] < 0) {
        remap[entry] = static_cast<std::int16_t>(num_used);
        used[num_used++] = palette_[entry];
      }
      entry = static_cast<std::uint8_t>(remap[entry]);  // unknown cells keep stale entries: never read
    });
    if (num_used == 1) {
      uniform_ = used.front();
      index_.reset();
      palette_ = {};
    } else {
      palette_.assign(used.begin(), used.begin() + static_cast<std::ptrdiff_t>(num_used));
    }
  }

  [[nodiscard]] std::size_t heap_bytes() const noexcept {
    return (dense_ ? kBlockCells * sizeof(float) : 0U) + (index_ ? kBlockCells : 0U) + palette_.capacity() * sizeof(float);
  }

 private:
  void to_dense() {
    dense_ = std::make_unique<float[]>(kBlockCells);
    for (std::size_t c = 0; c < static_cast<std::size_t>(kBlockCells); ++c) {
      dense_[c] = index_[c] < palette_.size() ? palette_[index_[c]] : 0.0F;  // stale entries: unknown cells
    }
    index_.reset();
    palette_ = {};
  }
  float uniform_ = 0.0F;
  std::unique_ptr<std::uint8_t[]> index_;
  std::vector<float> palette_;
  std::unique_ptr<float[]> dense_;
};

struct Block {
  Eigen::Vector3i coord = Eigen::Vector3i::Zero();  // block index
  std::uint32_t index = kNone;                       // position in BlockTable::blocks
  // the six face neighbours (-x, +x, -y, +y, -z, +z), linked when a ray first steps across: a ray
  // leaving a block then costs one load instead of a hash probe
  std::array<Block*, 6> neighbor{};
  CellValues log_odds;                               // valid where `known`
  bool any_known = false;                            // some bit of `known` is set
  Mask known{};
  Mask occupied{};
  // scratch of the scan being inserted (cleared when applied)
  Mask scan_hit{};
  Mask scan_free{};
  Mask scan_near{};
  bool in_scan = false;
  // surface records of the cells holding points: has_surface marks them, surface_ids lists their
  // record indices in cell order (slot = the cell's rank in has_surface); 4 bytes per record, not 4
  // per cell. surface_rank_base[w] counts the set bits of the words before w, so that a lookup (one
  // per inserted point) takes one software bit count instead of up to eight.
  Mask has_surface{};
  std::array<std::uint16_t, kMaskWords> surface_rank_base{};
  std::vector<std::uint32_t> surface_ids;

  [[nodiscard]] int surface_slot(int cell) const noexcept {
    const int word = cell >> 6;
    return surface_rank_base[static_cast<std::size_t>(word)] +
           popcount64(has_surface[static_cast<std::size_t>(word)] & ((std::uint64_t{1} << (cell & 63)) - 1U));
  }
  [[nodiscard]] std::uint32_t surface_id(int cell) const noexcept {
    if (!test_bit(has_surface, cell)) return kNone;
    return surface_ids[static_cast<std::size_t>(surface_slot(cell))];
  }
  void add_surface_id(int cell, std::uint32_t id) {
    if (surface_ids.empty()) surface_ids.reserve(16);  // one allocation for a typical surface block
    surface_ids.insert(surface_ids.begin() + surface_slot(cell), id);
    set_bit(has_surface, cell);
    for (int w = (cell >> 6) + 1; w < kMaskWords; ++w) ++surface_rank_base[static_cast<std::size_t>(w)];
  }
  void remove_surface_id(int cell) {
    surface_ids.erase(surface_ids.begin() + surface_slot(cell));
    clear_bit(has_surface, cell);
    for (int w = (cell >> 6) + 1; w < kMaskWords; ++w) --surface_rank_base[static_cast<std::size_t>(w)];
  }
};

/// Open-addressing (linear probing) hash from block index to its position in `blocks`.
class BlockTable {
 public:
  [[nodiscard]] std::uint32_t find(const Eigen::Vector3i& coord) const noexcept {
    if (slots_.empty()) return kNone;
    for (std::size_t s = hash(coord) & mask_;; s = (s + 1) & mask_) {
      const Slot& slot = slots_[s];
      if (slot.index == kNone) return kNone;
      if (slot.coord == coord) return slot.index;
    }
  }

  /// Index of the block at @p coord, created when absent.
  std::uint32_t find_or_create(const Eigen::Vector3i& coord) {
    if ((blocks.size() + 1) * 2 > slots_.size()) grow();
    for (std::size_t s = hash(coord) & mask_;; s = (s + 1) & mask_) {
      Slot& slot = slots_[s];
      if (slot.coord == coord && slot.index != kNone) return slot.index;
      if (slot.index == kNone) {
        slot.coord = coord;
        slot.index = static_cast<std::uint32_t>(blocks.size());
        Block* block = allocate();
        block->coord = coord;
        block->index = slot.index;
        blocks.push_back(block);
        return slot.index;
      }
    }
  }

  void clear() {
    blocks.clear();
    chunks_.clear();
    used_in_chunk_ = kChunk;
    slots_.clear();
    mask_ = 0;
  }

  /// Bytes of the hash table, the block list and the allocated block chunks.
  [[nodiscard]] std::size_t table_bytes() const noexcept {
    return slots_.capacity() * sizeof(Slot) + blocks.capacity() * sizeof(Block*) + chunks_.size() * kChunk * sizeof(Block);
  }

  std::vector<Block*> blocks;  // in creation order; owned by chunks_

 private:
  // Blocks come in chunks of 32 (~80 KiB, below malloc's mmap threshold, so freed chunks are reused
  // rather than unmapped): one allocation per 32 blocks instead of one each, so a
  // scan that creates half a million blocks (a KITTI scan with rays) does not crawl through malloc.
  static constexpr std::size_t kChunk = 32;

  Block* allocate() {
    if (used_in_chunk_ == kChunk) {
      chunks_.push_back(std::make_unique<Block[]>(kChunk));
      used_in_chunk_ = 0;
    }
    return &chunks_.back()[used_in_chunk_++];
  }

  std::vector<std::unique_ptr<Block[]>> chunks_;
  std::size_t used_in_chunk_ = kChunk;

  struct Slot {
    Eigen::Vector3i coord = Eigen::Vector3i::Zero();
    std::uint32_t index = kNone;
  };

  // 21 bits per axis packed, then the splitmix64 finalizer: every input bit reaches the low bits
  // that index the table (a plain multiply-xor leaves them to the low input bits and clusters).
  static std::size_t hash(const Eigen::Vector3i& c) noexcept {
    constexpr std::uint64_t m = 0x1FFFFFULL;
    std::uint64_t h = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.x())) & m) |
                      ((static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.y())) & m) << 21U) |
                      ((static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.z())) & m) << 42U);
    h = (h ^ (h >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    h = (h ^ (h >> 27U)) * 0x94D049BB133111EBULL;
    return static_cast<std::size_t>(h ^ (h >> 31U));
  }

  void grow() {
    const std::size_t capacity = slots_.empty() ? 1024 : slots_.size() * 2;
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(capacity, Slot{});
    mask_ = capacity - 1;
    for (const Slot& slot : old) {
      if (slot.index == kNone) continue;
      std::size_t s = hash(slot.coord) & mask_;
      while (slots_[s].index != kNone) s = (s + 1) & mask_;
      slots_[s] = slot;
    }
  }

  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

}  // namespace planemap::map_internal
