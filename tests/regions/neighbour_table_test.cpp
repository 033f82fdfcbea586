// regions_detail::NeighbourTable against a brute-force radius search: the same neighbours with the
// same squared offsets, in the stencil's order, for stencils within a block's apron and wider than
// a block, keys on both sides of zero, spread over many blocks (the hashed block lookup) or packed
// into a few (the dense one); and group_by_key against a std::map.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "planemap/error.hpp"
#include "regions/neighbour_table.hpp"

namespace planemap {
namespace {

using regions_detail::group_by_key;
using regions_detail::NeighbourTable;

std::vector<Eigen::Vector3i> random_keys(std::size_t n, int span, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> coordinate(-span, span);
  std::set<std::tuple<int, int, int>> seen;
  std::vector<Eigen::Vector3i> keys;
  while (keys.size() < n) {
    const Eigen::Vector3i k(coordinate(random), coordinate(random), coordinate(random));
    if (seen.emplace(k.x(), k.y(), k.z()).second) keys.push_back(k);
  }
  return keys;
}

// (neighbour index, squared offset) in the stencil's order: z, then y, then x.
std::vector<std::pair<std::int32_t, int>> brute_force(const std::vector<Eigen::Vector3i>& keys, std::size_t i, double radius) {
  std::vector<std::tuple<int, int, int, std::int32_t>> found;
  for (std::size_t j = 0; j < keys.size(); ++j) {
    const Eigen::Vector3i d = keys[j] - keys[i];
    if (j == i || std::sqrt(d.cast<double>().squaredNorm()) > radius + 1e-9) continue;  // no int overflow far apart
    found.emplace_back(d.z(), d.y(), d.x(), static_cast<std::int32_t>(j));
  }
  std::sort(found.begin(), found.end());
  std::vector<std::pair<std::int32_t, int>> out;
  for (const auto& [z, y, x, j] : found) out.emplace_back(j, x * x + y * y + z * z);
  return out;
}

void expect_matches_brute_force(const std::vector<Eigen::Vector3i>& keys, double radius) {
  const NeighbourTable table(keys, radius);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    std::vector<std::pair<std::int32_t, int>> listed;
    table.for_each_with_offset(i, [&](std::int32_t j, int d2) { listed.emplace_back(j, d2); });
    ASSERT_EQ(listed, brute_force(keys, i, radius)) << "key " << i << " (" << keys[i].transpose() << "), radius " << radius;
    // The filtered walk is the list cut at a squared offset.
    std::vector<std::int32_t> within_one, expected;
    table.for_each(i, 1, [&](std::int32_t j) { within_one.push_back(j); });
    for (const auto& [j, d2] : listed)
      if (d2 <= 1) expected.push_back(j);
    ASSERT_EQ(within_one, expected) << "key " << i;
  }
}

TEST(NeighbourTable, MatchesABruteForceSearchForEveryStencil) {
  // Dense keys in a small box (the dense block lookup), half the cells occupied.
  const auto dense = random_keys(3000, 9, 1);
  // Sparse keys over a wide box (hashed lookup; most neighbourhoods near-empty).
  const auto sparse = random_keys(3000, 120, 2);
  for (const double radius : {1.0, std::sqrt(3.0), 2.5, 4.0, 9.5, 10.0}) {
    expect_matches_brute_force(dense, radius);
    expect_matches_brute_force(sparse, radius);
  }
}

TEST(NeighbourTable, KeysOnBlockEdgesAndFarApart) {
  // A line across block boundaries (x = -17 .. 17 crosses the 16-cell blocks, offset by half a
  // block, at -8 and 8), a floor's two layers z = -1, 0 on both sides of the unshifted boundary, and
  // two isolated keys millions of cells away.
  std::vector<Eigen::Vector3i> keys;
  for (int x = -17; x <= 17; ++x) keys.emplace_back(x, -1, 15);
  for (int x = -10; x <= 10; x += 2)
    for (int y = 6; y <= 10; ++y) keys.emplace_back(x, y, x % 4 == 0 ? -1 : 0), keys.emplace_back(x + 1, y, -8);
  keys.emplace_back(1 << 19, -(1 << 19), 3);
  keys.emplace_back((1 << 19) - 2, -(1 << 19), 3);
  expect_matches_brute_force(keys, 2.5);
  const NeighbourTable table(keys, 2.5);
  int around_far = 0;
  table.for_each(keys.size() - 1, 100, [&](std::int32_t j) { around_far += j == static_cast<std::int32_t>(keys.size()) - 2 ? 1 : 0; });
  EXPECT_EQ(around_far, 1);
}

TEST(NeighbourTable, ARadiusBeyondTheWindowIsRejected) {
  const std::vector<Eigen::Vector3i> keys{Eigen::Vector3i(0, 0, 0), Eigen::Vector3i(1, 0, 0)};
  EXPECT_THROW(NeighbourTable(keys, 10.5), InvalidArgument);
  EXPECT_THROW(NeighbourTable(keys, -1.0), InvalidArgument);
  EXPECT_THROW(NeighbourTable(keys, std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
}

TEST(NeighbourTable, NoKeysAndOneKey) {
  const NeighbourTable empty({}, 2.5);
  const NeighbourTable one({Eigen::Vector3i(4, -4, 0)}, 2.5);
  int visits = 0;
  one.for_each(0, 100, [&](std::int32_t) { ++visits; });
  EXPECT_EQ(visits, 0);
  // A radius under one cell: a stencil of no offsets, so no neighbours even for adjacent keys.
  const NeighbourTable none({Eigen::Vector3i(0, 0, 0), Eigen::Vector3i(1, 0, 0)}, 0.0);
  none.for_each(0, 100, [&](std::int32_t) { ++visits; });
  none.for_each(1, 100, [&](std::int32_t) { ++visits; });
  EXPECT_EQ(visits, 0);
}

TEST(GroupByKey, GroupsInFirstReachedOrderAndItemsStablyWithin) {
  std::mt19937 random(3);
  std::uniform_int_distribution<int> coordinate(-3, 3);
  std::vector<Eigen::Vector3i> keys;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3i k(coordinate(random), coordinate(random), coordinate(random));
    keys.push_back(k);
    if (i % 3 == 0) keys.push_back(k);  // runs of equal keys, which skip the lookup
  }
  const regions_detail::KeyGroups groups = group_by_key(keys);
  std::map<std::tuple<int, int, int>, int> number;
  std::vector<std::vector<std::int32_t>> members;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto [it, inserted] = number.emplace(std::make_tuple(keys[i].x(), keys[i].y(), keys[i].z()), static_cast<int>(members.size()));
    if (inserted) members.emplace_back();
    members[static_cast<std::size_t>(it->second)].push_back(static_cast<std::int32_t>(i));
    ASSERT_EQ(groups.group_of[i], it->second) << "item " << i;
  }
  ASSERT_EQ(groups.keys.size(), members.size());
  for (std::size_t g = 0; g < members.size(); ++g) {
    const std::vector<std::int32_t> listed(groups.order.begin() + groups.first[g], groups.order.begin() + groups.first[g + 1]);
    EXPECT_EQ(listed, members[g]) << "group " << g;
  }
}

// group_by_key_in_parent_runs against group_by_key: keys listed parent by parent (as the map lists
// its blocks: the dense path), and the same keys shuffled so that parents come back (the fallback).
TEST(GroupByKey, InParentRunsGivesTheSameGroupsWithOrWithoutRuns) {
  std::mt19937 random(5);
  std::uniform_int_distribution<int> coordinate(-12, 12);
  std::vector<Eigen::Vector3i> keys;
  for (int i = 0; i < 3000; ++i) keys.emplace_back(coordinate(random), coordinate(random), coordinate(random));
  const auto parent_of = [](const Eigen::Vector3i& k) { return std::make_tuple(k.x() >> 2, k.y() >> 2, k.z() >> 2); };
  std::vector<Eigen::Vector3i> by_parent = keys;
  std::stable_sort(by_parent.begin(), by_parent.end(), [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b) { return parent_of(a) < parent_of(b); });
  for (const auto* input : {&by_parent, &keys}) {
    const regions_detail::KeyGroups expected = group_by_key(*input);
    const regions_detail::KeyGroups groups = regions_detail::group_by_key_in_parent_runs(*input, 2);
    EXPECT_EQ(groups.group_of, expected.group_of);
    EXPECT_EQ(groups.keys, expected.keys);
    EXPECT_EQ(groups.first, expected.first);
    EXPECT_EQ(groups.order, expected.order);
  }
  // Negative keys shift toward minus infinity: -1 and 0 are in different parents, -4 and -1 in one.
  const regions_detail::KeyGroups edge = regions_detail::group_by_key_in_parent_runs(
      {Eigen::Vector3i(-4, 0, 0), Eigen::Vector3i(-1, 0, 0), Eigen::Vector3i(-4, 0, 0), Eigen::Vector3i(0, 0, 0)}, 2);
  EXPECT_EQ(edge.group_of, (std::vector<std::int32_t>{0, 1, 0, 2}));
  EXPECT_TRUE(regions_detail::group_by_key_in_parent_runs({}, 2).keys.empty());
  EXPECT_THROW((void)regions_detail::group_by_key_in_parent_runs(keys, 0), InvalidArgument);
  EXPECT_THROW((void)regions_detail::group_by_key_in_parent_runs(keys, 5), InvalidArgument);
}

}  // namespace
}  // namespace planemap
