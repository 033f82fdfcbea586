// The octree leaves of navigable-space extraction: cells of the occupancy map grouped top-down into
// cubes of 2^k cells, each with its least-squares plane (eq. 2) and MSE (eq. 3).

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "navigable/navigable_detail.hpp"
#include "planemap/error.hpp"

namespace planemap::navigable_detail {
namespace {


// Bits 0-5 of an index to bits 0, 3, ..., 15: one axis of a Morton code below a top cube of at
// most 2^6 cells (NavigableSpaceConfig::leaf_levels <= 6).
constexpr std::array<std::uint32_t, 64> kSpreadBits = [] {
  std::array<std::uint32_t, 64> spread{};
  for (std::uint32_t v = 0; v < 64; ++v) spread[v] = static_cast<std::uint32_t>(common::spread_bits3(v));
  return spread;
}();

// The Morton code of a cell inside its top cube (x the high bit of each level).
std::uint32_t morton_below(const Eigen::Vector3i& key, int levels) {
  const int low = (1 << levels) - 1;
  return kSpreadBits[static_cast<std::size_t>(key.x() & low)] << 2U | kSpreadBits[static_cast<std::size_t>(key.y() & low)] << 1U |
         kSpreadBits[static_cast<std::size_t>(key.z() & low)];
}

struct Builder {
  const NavigableSpaceConfig& config;
  Leaves& out;
  const std::vector<std::uint32_t>& morton;  // per cell, in cell order

  // Eq. 2 by total least squares on the sums of the node's cells (exact: every point counts), then
  // eq. 3: the MSE of the plane is the smallest eigenvalue of the points' covariance.
  void visit(int level, const Eigen::Vector3i& key, std::uint32_t begin, std::uint32_t end) {
    const double edge = out.edge(level);
    const Eigen::Vector3d centre = (key.cast<double>().array() + 0.5).matrix() * edge;
    double n = 0.0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), view = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
    for (std::uint32_t c = begin; c < end; ++c) {
      const Cell& cell = out.cells[c];
      const Eigen::Vector3d d = cell.mean - centre;
      const double w = cell.point_count;
      n += w;
      sum += w * d;
      sum_sq += w * (cell.covariance + d * d.transpose());
      view += cell.view_sum;
    }
    NavigableLeaf leaf;
    leaf.level = level;
    leaf.key = key;
    leaf.num_points = static_cast<std::uint32_t>(n);
    const Eigen::Vector3d mean = sum / n;
    leaf.mean = centre + mean;
    const Eigen::Matrix3d covariance = sum_sq / n - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    solver.computeDirect(covariance);
    const Eigen::Vector3d lambda = solver.eigenvalues().cwiseMax(0.0);
    leaf.normal = solver.eigenvectors().col(0).normalized();
    if (leaf.normal.dot(view) < 0.0) leaf.normal = -leaf.normal;  // toward the sensors that saw it
    leaf.offset = leaf.normal.dot(leaf.mean);
    leaf.sparse = n < config.min_leaf_points || std::sqrt(lambda[1]) < config.min_leaf_spread * edge;
    leaf.mse = leaf.sparse ? std::numeric_limits<double>::quiet_NaN() : lambda[0];
    leaf.planar = !leaf.sparse && lambda[0] < config.max_plane_mse;
    for (std::uint32_t c = begin; c < end && leaf.planar; ++c) {
      leaf.planar = std::abs(leaf.normal.dot(out.cells[c].mean) - leaf.offset) <= config.max_cell_distance;
    }
    // A non-planar node is split into its children, down to single cells; sparse ones are not:
    // their children would be sparser still.
    if (!leaf.planar && !leaf.sparse && level > 0) {
      split(level, key, begin, end);
      return;
    }
    leaf.cls = leaf.planar || leaf.sparse ? LeafClass::kUnknown : LeafClass::kObstacle;
    out.leaves.push_back(leaf);
    out.covariance.push_back(covariance);
    out.cell_begin.push_back(begin);
    out.cell_end.push_back(end);
  }

  // The children of a node are consecutive runs of its cells with the same Morton digit.
  void split(int level, const Eigen::Vector3i& key, std::uint32_t begin, std::uint32_t end) {
    const auto shift = static_cast<std::uint32_t>(3 * (level - 1));
    std::uint32_t run = begin;
    while (run < end) {
      const std::uint32_t digit = (morton[run] >> shift) & 7U;
      std::uint32_t stop = run;
      while (stop < end && ((morton[stop] >> shift) & 7U) == digit) ++stop;
      const Eigen::Vector3i child = 2 * key + Eigen::Vector3i(static_cast<int>(digit >> 2U) & 1, static_cast<int>(digit >> 1U) & 1,
                                                              static_cast<int>(digit) & 1);
      visit(level - 1, child, run, stop);
      run = stop;
    }
  }
};

// The occupied cells of the map with their point statistics, in Morton order: the cells of every
// top cube, and of every cube below it, are consecutive (octree order).
void gather_cells(const OccupancyMap& map, std::vector<Cell>& cells) {
  map.append_occupied_statistics(cells);
  for (const Cell& s : cells) {
    if (s.key.cwiseAbs().maxCoeff() >= kKeyLimit) {
      throw InvalidArgument("navigable space: map cell (" + std::to_string(s.key.x()) + ", " + std::to_string(s.key.y()) + ", " +
                            std::to_string(s.key.z()) + ") is beyond 2^20 cells from the map origin; bring the scans near it");
    }
  }
}

Eigen::Vector3i top_of(const Eigen::Vector3i& key, int levels) { return {key.x() >> levels, key.y() >> levels, key.z() >> levels}; }

}  // namespace

void build_leaves(const OccupancyMap& map, const NavigableSpaceConfig& config, Leaves& out, LeafScratch& scratch) {
  // 1. Empty the buffers (their memory stays) and gather the occupied cells in octree order.
  out.cells.clear();
  out.cell_begin.clear();
  out.cell_end.clear();
  out.leaves.clear();
  out.covariance.clear();
  out.resolution = map.resolution();
  out.top_level = config.leaf_levels;
  gather_cells(map, out.cells);
  if (out.cells.empty()) return;
  // 2. Each cell's place below its top cube.
  const int levels = config.leaf_levels;
  scratch.morton.clear();
  scratch.morton.reserve(out.cells.size());
  for (const Cell& cell : out.cells) scratch.morton.push_back(morton_below(cell.key, levels));
  // 3. Top-down: each top cube (a run of cells), split where it is not planar.
  Builder builder{config, out, scratch.morton};
  const auto num_cells = static_cast<std::uint32_t>(out.cells.size());
  std::uint32_t begin = 0;
  while (begin < num_cells) {
    const Eigen::Vector3i top = top_of(out.cells[begin].key, levels);
    std::uint32_t end = begin + 1;
    while (end < num_cells && top_of(out.cells[end].key, levels) == top) ++end;
    builder.visit(levels, top, begin, end);
    begin = end;
  }
  // 4. Navigable candidates: planar and within the slope limit of up (the normal faces the sensor,
  //    so ceilings and undersides point down and are not candidates).
  const double min_up = std::cos(config.max_slope_deg * M_PI / 180.0);
  for (NavigableLeaf& leaf : out.leaves) {
    if (leaf.planar && leaf.normal.z() < min_up) leaf.cls = LeafClass::kObstacle;
  }
}

LeafIndex::LeafIndex(const Leaves& leaves) : by_level_(static_cast<std::size_t>(leaves.top_level + 1)) {
  std::vector<std::size_t> per_level(by_level_.size(), 0);
  for (const NavigableLeaf& leaf : leaves.leaves)
    for (int m = leaf.level; m < static_cast<int>(per_level.size()); ++m) ++per_level[static_cast<std::size_t>(m)];  // at most
  for (std::size_t m = 0; m < by_level_.size(); ++m) by_level_[m].reset(per_level[m]);
  for (std::size_t i = 0; i < leaves.leaves.size(); ++i) {
    const NavigableLeaf& leaf = leaves.leaves[i];
    (void)by_level_[static_cast<std::size_t>(leaf.level)].try_emplace(pack_key(leaf.key), static_cast<std::int32_t>(i));
    // Its ancestors are split cubes: listed once, the climb stops at the first one already there.
    for (int m = leaf.level + 1; m < static_cast<int>(by_level_.size()); ++m) {
      const int shift = m - leaf.level;
      const Eigen::Vector3i k(leaf.key.x() >> shift, leaf.key.y() >> shift, leaf.key.z() >> shift);
      if (!by_level_[static_cast<std::size_t>(m)].try_emplace(pack_key(k), kSplit).second) break;
    }
  }
}

std::int32_t LeafIndex::find(int level, const Eigen::Vector3i& key) const {
  if (key.cwiseAbs().maxCoeff() >= kKeyLimit) return -1;
  // Up from the cube itself: the first cube listed is the leaf holding it, or a split cube (then
  // the cube is split itself or empty, and no larger leaf holds it). Mostly one or two lookups.
  for (int m = level; m < static_cast<int>(by_level_.size()); ++m) {
    const int shift = m - level;
    const Eigen::Vector3i k(key.x() >> shift, key.y() >> shift, key.z() >> shift);
    if (const std::int32_t* entry = by_level_[static_cast<std::size_t>(m)].find(pack_key(k))) return *entry == kSplit ? -1 : *entry;
  }
  return -1;
}

void LeafIndex::touching(const Leaves& leaves, std::int32_t index, std::vector<std::int32_t>& out) const {
  out.clear();
  const NavigableLeaf& leaf = leaves.leaves[static_cast<std::size_t>(index)];
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const std::int32_t other = find(leaf.level, leaf.key + Eigen::Vector3i(dx, dy, dz));
        if (other < 0 || other == index || std::find(out.begin(), out.end(), other) != out.end()) continue;
        out.push_back(other);
      }
    }
  }
}

}  // namespace planemap::navigable_detail
