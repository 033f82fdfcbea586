// common::DistinctCells against a std::set of the same cells: its raster path (a compact box) and
// its sorting path (a box far larger than the cells), negative cells, repeats and reuse.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <set>
#include <utility>

#include "../../src/common/distinct_cells.hpp"

namespace planemap {
namespace {

std::size_t brute_force(const std::vector<std::pair<std::int64_t, std::int64_t>>& cells) {
  return std::set<std::pair<std::int64_t, std::int64_t>>(cells.begin(), cells.end()).size();
}

TEST(DistinctCells, CountsEachCellOnceOnTheRasterAndBySorting) {
  std::mt19937_64 random(7);
  common::DistinctCells counter;
  // Spans: cells packed in a small box (the raster) up to spread over 2^40 (sorted).
  for (const std::int64_t span : {std::int64_t{1}, std::int64_t{30}, std::int64_t{1000}, std::int64_t{1} << 40}) {
    for (const std::size_t n : {std::size_t{1}, std::size_t{17}, std::size_t{5000}}) {
      std::uniform_int_distribution<std::int64_t> coordinate(-span, span);
      std::vector<std::pair<std::int64_t, std::int64_t>> cells;
      for (std::size_t i = 0; i < n; ++i) cells.emplace_back(coordinate(random), coordinate(random));
      for (std::size_t i = 0; i < n / 2; ++i) cells.push_back(cells[i]);  // repeats
      counter.clear();
      for (const auto& [a, b] : cells) counter.add(a, b);
      EXPECT_EQ(counter.distinct(), brute_force(cells)) << "span " << span << ", " << n << " cells";
    }
  }
}

TEST(DistinctCells, EmptyAndAThinRow) {
  common::DistinctCells counter;
  EXPECT_EQ(counter.distinct(), 0U);
  // One row 10^6 cells wide with 3 cells: the raster would be 1 bit high, wider than 64 bits per cell.
  counter.add(-500000, 4);
  counter.add(500000, 4);
  counter.add(0, 4);
  counter.add(0, 4);
  EXPECT_EQ(counter.distinct(), 3U);
  counter.clear();
  EXPECT_EQ(counter.distinct(), 0U);
}

}  // namespace
}  // namespace planemap
