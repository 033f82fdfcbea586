// map_internal::Block's surface slots (a record index per cell with points, in cell order, found by
// the cell's rank) against a std::map, through random adds and removes over all eight mask words.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "map/block_grid.hpp"

namespace planemap {
namespace {

using map_internal::Block;
using map_internal::kBlockCells;
using map_internal::kNone;

void expect_same(const Block& block, const std::map<int, std::uint32_t>& reference) {
  for (int cell = 0; cell < kBlockCells; ++cell) {
    const auto it = reference.find(cell);
    ASSERT_EQ(block.surface_id(cell), it == reference.end() ? kNone : it->second) << "cell " << cell;
  }
  ASSERT_EQ(block.surface_ids.size(), reference.size());
}

TEST(BlockSurfaces, SlotsFollowAddsAndRemovesInEveryWord) {
  std::mt19937 random(5);
  std::uniform_int_distribution<int> any_cell(0, kBlockCells - 1);
  Block block;
  std::map<int, std::uint32_t> reference;
  std::uint32_t next_id = 0;
  for (int step = 0; step < 3000; ++step) {
    const int cell = any_cell(random);
    if (reference.count(cell) == 0) {
      block.add_surface_id(cell, next_id);
      reference[cell] = next_id++;
    } else if (step % 3 == 0) {
      block.remove_surface_id(cell);
      reference.erase(cell);
    }
    if (step % 250 == 0) expect_same(block, reference);
  }
  expect_same(block, reference);
  // Emptied again, from the last cell down.
  while (!reference.empty()) {
    block.remove_surface_id(reference.rbegin()->first);
    reference.erase(std::prev(reference.end()));
  }
  expect_same(block, reference);
}

TEST(BlockSurfaces, FirstAndLastCells) {
  Block block;
  block.add_surface_id(kBlockCells - 1, 7);
  block.add_surface_id(0, 3);
  block.add_surface_id(64, 5);  // the first cell of the second word
  EXPECT_EQ(block.surface_id(0), 3U);
  EXPECT_EQ(block.surface_id(64), 5U);
  EXPECT_EQ(block.surface_id(kBlockCells - 1), 7U);
  EXPECT_EQ(block.surface_id(63), kNone);
  block.remove_surface_id(0);
  EXPECT_EQ(block.surface_id(64), 5U);
  EXPECT_EQ(block.surface_id(kBlockCells - 1), 7U);
}

}  // namespace
}  // namespace planemap
