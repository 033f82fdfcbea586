// detail::EdgeGrid against detail::segment_clear (the brute force over every edge): the same
// answer for every pair of vertices of a polygon with many holes, before and after a hole bridge.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <utility>

#include "geometry/acd.hpp"

namespace planemap::geometry::detail {
namespace {

// A 2 m x 1 m outer ring with a notched top, and a grid of small square and triangular holes.
std::vector<Ring2> holed_rings() {
  std::vector<Ring2> rings;
  Ring2 outer = {{0.0, 0.0}, {2.0, 0.0}, {2.0, 1.0}, {1.5, 1.0}, {1.4, 0.8}, {1.3, 1.0}, {0.0, 1.0}};
  rings.push_back(outer);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 4; ++j) {
      const Vec2 c(0.15 + 0.2 * i + jitter(rng), 0.15 + 0.2 * j + jitter(rng));
      if ((i + j) % 2 == 0) {
        rings.push_back({c + Vec2(-0.04, -0.04), c + Vec2(-0.04, 0.04), c + Vec2(0.04, 0.04), c + Vec2(0.04, -0.04)});  // CW
      } else {
        rings.push_back({c + Vec2(-0.05, -0.03), c + Vec2(0.0, 0.05), c + Vec2(0.05, -0.03)});  // CW
      }
    }
  return rings;
}

// Returns (pairs, clear pairs).
std::pair<std::size_t, std::size_t> expect_same_answers(const std::vector<Ring2>& rings) {
  const EdgeGrid grid(rings);
  std::size_t pairs = 0, clear = 0;
  for (std::size_t ra = 0; ra < rings.size(); ++ra)
    for (std::size_t a = 0; a < rings[ra].size(); ++a)
      for (std::size_t rb = 0; rb < rings.size(); ++rb)
        for (std::size_t b = 0; b < rings[rb].size(); ++b) {
          if (ra == rb && a == b) continue;
          const VertexRef from{ra, a}, to{rb, b};
          const bool brute = segment_clear(rings, from, to);
          EXPECT_EQ(grid.segment_clear(from, to), brute) << ra << ":" << a << " -> " << rb << ":" << b;
          ++pairs;
          clear += brute ? 1U : 0U;
        }
  return {pairs, clear};
}

void expect_both_answers(std::pair<std::size_t, std::size_t> counts) {
  const auto [pairs, clear] = counts;
  EXPECT_GT(pairs, 10000U);
  EXPECT_GT(clear, pairs / 50);
  EXPECT_LT(clear, pairs / 2);
}

TEST(EdgeGrid, SameAnswersAsEveryEdgeForEveryVertexPair) { expect_both_answers(expect_same_answers(holed_rings())); }

// After bridging a hole the outer ring visits the bridge's ends twice (weakly simple), and its
// edges are long and short together.
TEST(EdgeGrid, SameAnswersOnAWeaklySimpleRingAfterABridge) {
  std::vector<Ring2> rings = holed_rings();
  rings[0] = bridge_rings(rings[0], 0, rings[1], 0);
  rings.erase(rings.begin() + 1);
  expect_both_answers(expect_same_answers(rings));
}

TEST(EdgeGrid, DegenerateRingsAreClearOrNotAsTheBruteForceSays) {
  const std::vector<Ring2> sliver = {{{0.0, 0.0}, {1.0, 0.0}, {1.0, 1e-12}}, {{0.5, -1.0}, {0.5, 1.0}, {0.50001, 0.0}}};
  EXPECT_EQ(expect_same_answers(sliver).first, 30U);
}

}  // namespace
}  // namespace planemap::geometry::detail
