// The construction of regions_detail::NeighbourTable (the window fill, block by block) and the key
// grouping it is built from.
#include "regions/neighbour_table.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>
#include <utility>

#include "planemap/error.hpp"

namespace planemap::regions_detail {
namespace {

using common::pack_key;

// 16^3 blocks: fewer keys lie in an apron than with 8^3 (425 -> 377 M instructions for the two
// tables of two head-LIDAR updates); 32^3 took fewer still but a 187 KB window, and was no faster.
constexpr int kBlockBits = 4;
constexpr int kBlock = 1 << kBlockBits;

// The blocks are offset by half a block: a map's floor usually lies at z = 0, which with blocks at
// multiples of 16 cells put its two layers of cells on both sides of a block boundary, every key in
// the other layer's window too (3.0 windows per key on the head-LIDAR scan instead of 1.6).
constexpr int kBlockShift = kBlock / 2;
int block_of(int coordinate) { return (coordinate + kBlockShift) >> kBlockBits; }
Eigen::Vector3i block_key(const Eigen::Vector3i& key) { return {block_of(key.x()), block_of(key.y()), block_of(key.z())}; }
// The key of the first cell of @p block.
Eigen::Vector3i block_origin(const Eigen::Vector3i& block) { return block * kBlock - Eigen::Vector3i::Constant(kBlockShift); }

// The stencil as rows along x: per (dz, dy), the offsets dx in [-half, half], the centre excluded.
// A key's rows are read from the window's row masks and packed side by side into 64-bit words
// (a row never straddles two), so that its neighbours are the set bits of a few words: one loop
// per word instead of a data-dependent branch per row.
struct Row {
  int half;
  std::uint32_t bits;  // the row's 2 half + 1 cells, less the centre on the centre row
  int row_offset;      // dy + side dz: the row's index in the window less the centre's
  int word, shift;     // where its bits go: word index, lowest bit
};
struct Stencil {
  std::vector<Row> rows;
  int reach = 0, side = 0, max_d2 = 0;  // side: of the window, <= 36 (radius <= 10 cells): a row fits 64 bits
  std::size_t size = 0;                 // offsets
  int words = 0;
  std::vector<int> cell_offset;          // per packed bit (64 per word): the cell's window index less the centre's
  std::vector<std::uint16_t> bit_d2;     // per packed bit: its squared offset [cells^2]
};
Stencil make_stencil(double radius) {
  Stencil stencil;
  stencil.reach = static_cast<int>(std::floor(radius + 1e-9));
  stencil.side = kBlock + 2 * stencil.reach;
  struct Extent {
    int dy, dz, half;
  };
  std::vector<Extent> extents;
  for (const auto& offset : neighbour_offsets(radius, 1.0)) {
    stencil.max_d2 = std::max(stencil.max_d2, offset.squaredNorm());
    if (extents.empty() || extents.back().dy != offset.y() || extents.back().dz != offset.z()) extents.push_back({offset.y(), offset.z(), 0});
    extents.back().half = std::max(extents.back().half, std::abs(offset.x()));
  }
  int filled = 64;  // bits used in the current word: none yet
  for (const Extent& e : extents) {
    Row r{e.half, (std::uint32_t{2} << (2 * e.half)) - 1U, e.dy + stencil.side * e.dz, stencil.words - 1, filled};
    if (e.dy == 0 && e.dz == 0) r.bits &= ~(std::uint32_t{1} << e.half);  // the node itself
    const int width = 2 * e.half + 1;
    if (filled + width > 64) {
      ++stencil.words, filled = 0;
      stencil.cell_offset.resize(64 * static_cast<std::size_t>(stencil.words), 0);
      stencil.bit_d2.resize(64 * static_cast<std::size_t>(stencil.words), 0);
      r.word = stencil.words - 1, r.shift = 0;
    }
    for (int at = 0; at < width; ++at) {
      const auto bit = static_cast<std::size_t>(64 * r.word + r.shift + at);
      stencil.cell_offset[bit] = at - e.half + stencil.side * r.row_offset;
      stencil.bit_d2[bit] = static_cast<std::uint16_t>((at - e.half) * (at - e.half) + e.dy * e.dy + e.dz * e.dz);
    }
    filled += width;
    stencil.size += static_cast<std::size_t>(std::popcount(r.bits));
    stencil.rows.push_back(r);
  }
  return stencil;
}

// Keys grouped by block, and the keys in that order: the window fill reads them in sequence.
struct BlockOrder {
  KeyGroups groups;
  std::vector<Eigen::Vector3i> sorted_keys;
};
BlockOrder group_by_block(const std::vector<Eigen::Vector3i>& keys) {
  std::vector<Eigen::Vector3i> blocks(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) blocks[i] = block_key(keys[i]);
  BlockOrder out{group_by_key(blocks), std::vector<Eigen::Vector3i>(keys.size())};
  for (std::size_t k = 0; k < keys.size(); ++k) out.sorted_keys[k] = keys[static_cast<std::size_t>(out.groups.order[k])];
  return out;
}

// Block number by block coordinates: a dense grid over the blocks' bounding box (padded by the
// apron) when that is at most 64 cells per block (and 32 MB), one load per lookup; else the hash numbering.
class BlockLookup {
 public:
  BlockLookup(const std::vector<Eigen::Vector3i>& blocks, const KeyNumbering& numbering, int pad) : numbering_(numbering) {
    if (blocks.empty()) return;
    low_ = blocks.front(), size_ = blocks.front();
    for (const auto& b : blocks) low_ = low_.cwiseMin(b), size_ = size_.cwiseMax(b);
    low_.array() -= pad;
    size_ = size_ - low_ + Eigen::Vector3i::Constant(pad + 1);
    const double cells = static_cast<double>(size_.x()) * size_.y() * size_.z();
    if (cells > 64.0 * static_cast<double>(blocks.size()) + 65536.0 || cells > 8.0e6) return;
    grid_.assign(static_cast<std::size_t>(cells), -1);
    for (std::size_t b = 0; b < blocks.size(); ++b) grid_[index(blocks[b])] = static_cast<std::int32_t>(b);
  }
  /// Block number at @p block, -1 for none; @p block within the padded box when the grid is dense.
  [[nodiscard]] std::int32_t find(const Eigen::Vector3i& block) const {
    return grid_.empty() ? numbering_.find(pack_key(block)) : grid_[index(block)];
  }

 private:
  [[nodiscard]] std::size_t index(const Eigen::Vector3i& block) const {
    const Eigen::Vector3i d = block - low_;
    return static_cast<std::size_t>(d.x()) + static_cast<std::size_t>(size_.x()) * (static_cast<std::size_t>(d.y()) + static_cast<std::size_t>(size_.y()) * static_cast<std::size_t>(d.z()));
  }
  const KeyNumbering& numbering_;
  Eigen::Vector3i low_ = Eigen::Vector3i::Zero(), size_ = Eigen::Vector3i::Zero();
  std::vector<std::int32_t> grid_;
};

// Per block, the keys its window holds: its own and those in the apron of the stencil's reach
// ((1 + 4/16)^3 ~ 2 windows per key on average at a reach of 2; 8^3 blocks gave 3.4), listed by a count and a fill.
struct WindowMembers {
  std::vector<std::uint32_t> begin;  // per block, its first entry in members
  std::vector<std::int32_t> members;  // positions in BlockOrder::sorted_keys
};
WindowMembers window_members(const BlockOrder& order, const BlockLookup& lookup, int reach) {
  const KeyGroups& blocks = order.groups;
  const std::size_t num_blocks = blocks.keys.size();
  // Key k (sorted order) lies in block b; the windows it is in are those of the blocks its
  // reach touches: its own alone for a key deep enough inside (no lookup), else a few more.
  const auto for_each_window = [&](std::size_t b, std::size_t k, auto&& f) {
    const Eigen::Vector3i& key = order.sorted_keys[k];
    const Eigen::Vector3i lo = block_key(key - Eigen::Vector3i::Constant(reach)), hi = block_key(key + Eigen::Vector3i::Constant(reach));
    if (lo == hi) {
      f(b);
      return;
    }
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x)
          if (const std::int32_t w = lookup.find(Eigen::Vector3i(x, y, z)); w >= 0) f(static_cast<std::size_t>(w));
  };
  // The (window, key) pairs in key order, found once, then a counting sort by window (stable: each
  // window's keys stay in key order).
  std::vector<std::pair<std::uint32_t, std::int32_t>> pairs;
  pairs.reserve(order.sorted_keys.size() * 2);
  WindowMembers out;
  out.begin.assign(num_blocks + 1, 0);
  for (std::size_t b = 0; b < num_blocks; ++b) {
    for (auto k = static_cast<std::size_t>(blocks.first[b]); k < static_cast<std::size_t>(blocks.first[b + 1]); ++k) {
      for_each_window(b, k, [&](std::size_t w) {
        pairs.emplace_back(static_cast<std::uint32_t>(w), static_cast<std::int32_t>(k));
        ++out.begin[w + 1];
      });
    }
  }
  std::partial_sum(out.begin.begin(), out.begin.end(), out.begin.begin());
  out.members.resize(out.begin.back());
  std::vector<std::uint32_t> fill(out.begin.begin(), out.begin.end() - 1);
  for (const auto& [w, k] : pairs) out.members[fill[w]++] = k;
  return out;
}

// A block's window: node ids by cell, and per row (y, z) a bit mask of its occupied cells, which
// alone says what is current (stale ids of earlier blocks stay, masked out).
struct Window {
  int side;
  std::vector<std::int32_t> ids;
  std::vector<std::uint64_t> row_mask;
  explicit Window(int s)
      : side(s), ids(static_cast<std::size_t>(s) * s * s, -1), row_mask(static_cast<std::size_t>(s) * s, 0) {}
  void set(const Eigen::Vector3i& local, std::int32_t id) {
    const int row = local.y() + side * local.z();
    ids[static_cast<std::size_t>(local.x() + side * row)] = id;
    row_mask[static_cast<std::size_t>(row)] |= std::uint64_t{1} << local.x();
  }
  void clear(const Eigen::Vector3i& local) { row_mask[static_cast<std::size_t>(local.y() + side * local.z())] = 0; }
};

// Replaces @p storage by an uninitialised array of @p capacity holding its first @p used items.
template <class T>
void grow_storage(std::unique_ptr<T[]>& storage, std::size_t used, std::size_t capacity) {
  auto grown = std::make_unique_for_overwrite<T[]>(capacity);
  if (used > 0) std::copy(storage.get(), storage.get() + used, grown.get());
  storage = std::move(grown);
}

// The counting sort of group_by_key: first and order from group_of.
void sort_by_group(KeyGroups& out) {
  out.first.assign(out.keys.size() + 1, 0);
  for (const std::int32_t g : out.group_of) ++out.first[static_cast<std::size_t>(g) + 1];
  std::partial_sum(out.first.begin(), out.first.end(), out.first.begin());
  std::vector<std::int32_t> next(out.first.begin(), out.first.end() - 1);
  out.order.resize(out.group_of.size());
  for (std::size_t i = 0; i < out.group_of.size(); ++i)
    out.order[static_cast<std::size_t>(next[static_cast<std::size_t>(out.group_of[i])]++)] = static_cast<std::int32_t>(i);
}

// group_by_key's numbering run by run of a common parent: false (and @p out unusable) as soon as a
// parent comes back after a run of another.
bool number_by_parent_runs(const std::vector<Eigen::Vector3i>& item_keys, int parent_bits, KeyGroups& out) {
  const int side = 1 << parent_bits, mask = side - 1;
  // Per child of the current parent, its group, valid while its stamp is the run's.
  std::vector<std::int32_t> group_at(static_cast<std::size_t>(side) * side * side), stamp_at(group_at.size(), -1);
  KeyNumbering parents;
  std::int32_t run = -1;
  Eigen::Vector3i parent = Eigen::Vector3i::Zero();
  for (std::size_t i = 0; i < item_keys.size(); ++i) {
    const Eigen::Vector3i& key = item_keys[i];
    if (i > 0 && key == item_keys[i - 1]) {
      out.group_of[i] = out.group_of[i - 1];
      continue;
    }
    const Eigen::Vector3i p(key.x() >> parent_bits, key.y() >> parent_bits, key.z() >> parent_bits);
    if (run < 0 || p != parent) {
      const std::size_t before = parents.size();
      parents.insert(pack_key(p));
      if (parents.size() == before) return false;  // this parent had a run already
      parent = p, ++run;
    }
    const auto child = static_cast<std::size_t>((key.x() & mask) | ((key.y() & mask) << parent_bits) | ((key.z() & mask) << (2 * parent_bits)));
    if (stamp_at[child] != run) {
      stamp_at[child] = run;
      group_at[child] = static_cast<std::int32_t>(out.keys.size());
      out.keys.push_back(key);
    }
    out.group_of[i] = group_at[child];
  }
  return true;
}

}  // namespace

KeyGroups group_by_key(const std::vector<Eigen::Vector3i>& item_keys) {
  KeyGroups out;
  out.group_of.resize(item_keys.size());
  for (std::size_t i = 0; i < item_keys.size(); ++i) {
    if (i > 0 && item_keys[i] == item_keys[i - 1]) {  // runs are common (nodes come block by block): no lookup
      out.group_of[i] = out.group_of[i - 1];
      continue;
    }
    out.group_of[i] = out.numbering.insert(pack_key(item_keys[i]));
    if (static_cast<std::size_t>(out.group_of[i]) == out.keys.size()) out.keys.push_back(item_keys[i]);
  }
  sort_by_group(out);
  return out;
}

KeyGroups group_by_key_in_parent_runs(const std::vector<Eigen::Vector3i>& item_keys, int parent_bits) {
  if (parent_bits < 1 || parent_bits > 4) {
    throw InvalidArgument("group_by_key_in_parent_runs: parent_bits must be in [1, 4], got " + std::to_string(parent_bits));
  }
  KeyGroups out;
  out.group_of.resize(item_keys.size());
  if (!number_by_parent_runs(item_keys, parent_bits, out)) return group_by_key(item_keys);
  sort_by_group(out);
  return out;
}

std::vector<Eigen::Vector3i> neighbour_offsets(double radius, double resolution) {
  const int reach = static_cast<int>(std::floor(radius / resolution + 1e-9));
  std::vector<Eigen::Vector3i> offsets;
  for (int dz = -reach; dz <= reach; ++dz)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx) {
        if ((dx || dy || dz) && std::sqrt(dx * dx + dy * dy + dz * dz) * resolution <= radius + 1e-9) offsets.emplace_back(dx, dy, dz);
      }
  return offsets;
}

NeighbourTable::NeighbourTable(const std::vector<Eigen::Vector3i>& keys, double radius) : begin_(keys.size(), 0), count_(keys.size(), 0) {
  if (!(radius >= 0.0 && radius <= 10.0)) {
    throw InvalidArgument("neighbour table: radius must be in [0, 10] cells, got " + std::to_string(radius));
  }
  const Stencil stencil = make_stencil(radius);
  max_d2_ = stencil.max_d2;
  const BlockOrder order = group_by_block(keys);
  const BlockLookup lookup(order.groups.keys, order.groups.numbering, (stencil.reach + kBlock - 1) / kBlock);
  const WindowMembers windows = window_members(order, lookup, stencil.reach);
  Window window(stencil.side);
  // The lists are written in place through plain pointers, the arrays grown ahead of each key by the
  // stencil's size (a push_back per neighbour would reload the window's fields after every store:
  // they might alias).
  std::size_t used = 0, capacity = 0;
  const auto make_room = [&] {
    if (used + stencil.size <= capacity) return;
    capacity = std::max({2 * capacity, used + stencil.size, keys.size() * 16});
    grow_storage(neighbour_, used, capacity);
    grow_storage(d2_, used, capacity);
  };
  // Key i's list: its stencil rows from the window's masks, packed into words, then their set bits.
  const auto append = [&](std::size_t i, const Eigen::Vector3i& local) {
    make_room();
    const int side = window.side, x = local.x(), base = local.y() + side * local.z();
    const std::uint64_t* masks = window.row_mask.data();
    const std::int32_t* centre = window.ids.data() + x + side * base;
    std::int32_t* out_id = neighbour_.get() + used;
    std::uint16_t* out_d2 = d2_.get() + used;
    const auto emit = [&](std::uint64_t bits, int word) {
      const int* offsets = stencil.cell_offset.data() + 64 * word;
      const std::uint16_t* d2 = stencil.bit_d2.data() + 64 * word;
      for (; bits != 0U; bits &= bits - 1U) {
        const int at = std::countr_zero(bits);
        *out_id++ = centre[offsets[at]];
        *out_d2++ = d2[at];
      }
    };
    std::uint64_t packed = 0;
    int word = 0;
    for (const Row& r : stencil.rows) {
      if (r.word != word) emit(packed, word), packed = 0, word = r.word;
      packed |= ((masks[static_cast<std::size_t>(base + r.row_offset)] >> (x - r.half)) & r.bits) << r.shift;
    }
    emit(packed, word);
    const auto n = static_cast<std::size_t>(out_id - (neighbour_.get() + used));
    begin_[i] = static_cast<std::uint32_t>(used);
    count_[i] = static_cast<std::uint32_t>(n);
    used += n;
  };
  const KeyGroups& blocks = order.groups;
  for (std::size_t b = 0; b < blocks.keys.size(); ++b) {
    // The window: every key of this block and of the blocks around it that lies within reach.
    const Eigen::Vector3i origin = block_origin(blocks.keys[b]) - Eigen::Vector3i::Constant(stencil.reach);
    for (std::uint32_t m = windows.begin[b]; m < windows.begin[b + 1]; ++m) {
      const auto k = static_cast<std::size_t>(windows.members[m]);
      window.set(order.sorted_keys[k] - origin, blocks.order[k]);
    }
    for (std::int32_t k = blocks.first[b]; k < blocks.first[b + 1]; ++k) {
      append(static_cast<std::size_t>(blocks.order[static_cast<std::size_t>(k)]), order.sorted_keys[static_cast<std::size_t>(k)] - origin);
    }
    for (std::uint32_t m = windows.begin[b]; m < windows.begin[b + 1]; ++m)
      window.clear(order.sorted_keys[static_cast<std::size_t>(windows.members[m])] - origin);
  }
}

}  // namespace planemap::regions_detail
