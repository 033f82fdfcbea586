#pragma once
// Region growing's cell indices: distinct integer keys numbered and grouped, the stencil of a radius,
// and every key's neighbours within it (the node index and the coarse-cell index are both built so).

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "common/flat_table.hpp"

namespace planemap::regions_detail {

/// Numbers distinct packed keys 0, 1, 2, ... in the order they are first inserted (one probe per
/// key, where sorting the keys to find the distinct ones cost more than the searches it served).
class KeyNumbering {
 public:
  [[nodiscard]] std::int32_t find(std::uint64_t packed) const {
    const std::int32_t* number = table_.find(packed);
    return number == nullptr ? -1 : *number;
  }
  std::int32_t insert(std::uint64_t packed) {
    const auto [number, inserted] = table_.try_emplace(packed, static_cast<std::int32_t>(size_));
    if (inserted) ++size_;
    return *number;
  }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }

 private:
  common::FlatTable<std::int32_t> table_;
  std::size_t size_ = 0;
};

/// Items grouped by a key: the groups numbered in the order items first reach them, then the items
/// sorted by group with a counting sort (stable: by item index within a group).
struct KeyGroups {
  KeyNumbering numbering;
  std::vector<Eigen::Vector3i> keys;  ///< per group, its key
  std::vector<std::int32_t> group_of;  ///< per item, its group
  std::vector<std::int32_t> first;     ///< per group, its first position in order (one past the last group too)
  std::vector<std::int32_t> order;     ///< item indices, group by group
};
[[nodiscard]] KeyGroups group_by_key(const std::vector<Eigen::Vector3i>& item_keys);
/// The same groups, numbers and order as group_by_key, but without the numbering (left empty): when
/// the items come in runs of a common parent cell (each key shifted right by @p parent_bits, each
/// parent in one run, as the map lists its 8^3-cell blocks), each run's keys are numbered with a
/// dense array of the parent's children instead of a hash table of all keys; otherwise by group_by_key.
/// @throws InvalidArgument for @p parent_bits outside [1, 4].
[[nodiscard]] KeyGroups group_by_key_in_parent_runs(const std::vector<Eigen::Vector3i>& item_keys, int parent_bits);

/// All cell offsets (not the centre) whose centres lie within @p radius of the centre's, x fastest,
/// then y, then z: a radius search visits only these, never the whole map (the paper prunes octants;
/// a hashed grid needs no pruning at all).
[[nodiscard]] std::vector<Eigen::Vector3i> neighbour_offsets(double radius, double resolution);

/// Every key's neighbours within a radius, found once and listed with their squared offsets in
/// cells: a later pass filters a key's short list instead of probing each stencil cell in a hash
/// table. The lists are found block by block (16^3 blocks, offset by half a block so that a floor at
/// z = 0 lies inside one layer of them): the keys of a block and of the blocks around it
/// within the stencil's reach are written into a dense window (the block and its apron) with an
/// occupancy bit mask per window row, and each key of the block gathers its stencil's rows from the
/// masks into 64-bit words and lists their set bits, touching only the occupied cells (a head-LIDAR map node has ~14 of the 80 cells of a
/// 2.5-cell stencil).
class NeighbourTable {
 public:
  /// Neighbours within @p radius [cells] of each of @p keys (distinct); indices are positions in @p keys.
  /// @note @p radius at most 10 cells (the window's rows are 64-bit masks).
  /// @throws InvalidArgument for a radius outside [0, 10] or NaN.
  NeighbourTable(const std::vector<Eigen::Vector3i>& keys, double radius);

  /// How many neighbours @p key has (within the table's radius).
  [[nodiscard]] std::uint32_t size(std::size_t key) const { return count_[key]; }

  /// Calls @p visit(index) for each neighbour of @p key whose squared offset is at most
  /// @p max_d2 cells^2, in the stencil's offset order (x fastest, then y, then z).
  template <class Visit>
  void for_each(std::size_t key, int max_d2, Visit&& visit) const {
    const std::uint32_t end = begin_[key] + count_[key];
    if (max_d2 >= max_d2_) {  // the whole list
      for (std::uint32_t k = begin_[key]; k < end; ++k) visit(neighbour_[k]);
      return;
    }
    for_each_kept(key, [max_d2](std::int32_t, int d2) { return d2 <= max_d2; }, visit);
  }
  /// Calls @p visit(index) for each neighbour of @p key for which @p keep(index, squared offset)
  /// holds, in the same order. Which neighbours pass is a coin flip for the branch predictor, so
  /// @p keep is evaluated without a branch for up to 64 of them before any is visited: @p visit may
  /// change what @p keep reads only for the neighbour it visits.
  template <class Keep, class Visit>
  void for_each_kept(std::size_t key, Keep&& keep, Visit&& visit) const {
    const std::uint32_t end = begin_[key] + count_[key];
    std::int32_t picked[64];
    for (std::uint32_t k = begin_[key]; k < end;) {
      const std::uint32_t stop = std::min<std::uint32_t>(end, k + 64);
      std::uint32_t n = 0;
      for (; k < stop; ++k) {
        picked[n] = neighbour_[k];
        n += static_cast<std::uint32_t>(keep(neighbour_[k], static_cast<int>(d2_[k])));
      }
      for (std::uint32_t t = 0; t < n; ++t) visit(picked[t]);
    }
  }
  /// Calls @p visit(index, squared offset) for every neighbour of @p key, in the same order.
  template <class Visit>
  void for_each_with_offset(std::size_t key, Visit&& visit) const {
    for (std::uint32_t k = begin_[key]; k < begin_[key] + count_[key]; ++k) visit(neighbour_[k], static_cast<int>(d2_[k]));
  }

 private:
  std::vector<std::uint32_t> begin_, count_;  // per key, its span of neighbour_ / d2_
  std::unique_ptr<std::int32_t[]> neighbour_;  // grown uninitialised: a zeroed array costs a pass over it
  std::unique_ptr<std::uint16_t[]> d2_;
  int max_d2_ = 0;  // of the stencil
};

}  // namespace planemap::regions_detail
