#pragma once
// Counting the distinct cells of a 2D grid that a set of points falls in (a footprint's area), shared
// by region growing's ellipse coverage and the regions pipeline's alpha from the sampling.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace planemap::common {

/// Cells (a, b) of a 2D grid, with reusable buffers; distinct() counts them once each.
class DistinctCells {
 public:
  void clear() noexcept {
    cells_.clear();
    lo_a_ = lo_b_ = std::numeric_limits<std::int64_t>::max();
    hi_a_ = hi_b_ = std::numeric_limits<std::int64_t>::min();
  }
  void add(std::int64_t a, std::int64_t b) {
    cells_.emplace_back(a, b);
    lo_a_ = std::min(lo_a_, a), hi_a_ = std::max(hi_a_, a);
    lo_b_ = std::min(lo_b_, b), hi_b_ = std::max(hi_b_, b);
  }
  /// How many distinct cells were added: on a bit raster of their box when it holds at most 64
  /// bits per cell added (clearing it costs no more than the cells), else by sorting them.
  [[nodiscard]] std::size_t distinct() {
    if (cells_.empty()) return 0;
    const auto width = static_cast<std::uint64_t>(hi_a_ - lo_a_) + 1U, height = static_cast<std::uint64_t>(hi_b_ - lo_b_) + 1U;
    if (width > (std::uint64_t{64} * cells_.size() + 4096U) / height) {
      std::sort(cells_.begin(), cells_.end());
      return static_cast<std::size_t>(std::unique(cells_.begin(), cells_.end()) - cells_.begin());
    }
    raster_.assign((width * height + 63U) / 64U, 0);
    std::size_t count = 0;
    for (const auto& [a, b] : cells_) {
      const std::uint64_t bit = static_cast<std::uint64_t>(b - lo_b_) * width + static_cast<std::uint64_t>(a - lo_a_);
      std::uint64_t& word = raster_[bit / 64U];
      const std::uint64_t mask = std::uint64_t{1} << (bit % 64U);
      count += (word & mask) == 0 ? 1U : 0U;
      word |= mask;
    }
    return count;
  }

 private:
  std::vector<std::pair<std::int64_t, std::int64_t>> cells_;
  std::vector<std::uint64_t> raster_;
  std::int64_t lo_a_ = std::numeric_limits<std::int64_t>::max(), hi_a_ = std::numeric_limits<std::int64_t>::min();
  std::int64_t lo_b_ = std::numeric_limits<std::int64_t>::max(), hi_b_ = std::numeric_limits<std::int64_t>::min();
};

}  // namespace planemap::common
