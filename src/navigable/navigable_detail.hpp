#pragma once
// Internals of the navigable layer: the octree leaves over the map's cells and their lookup.

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "planemap/navigable_space.hpp"

namespace planemap::navigable_detail {

/// One occupied map cell with its point statistics.
struct Cell {
  Eigen::Vector3i key = Eigen::Vector3i::Zero();
  std::uint32_t count = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d view_sum = Eigen::Vector3d::Zero();
};

/// The octree's leaves: leaf i holds cells[cell_begin[i], cell_end[i]) (cells are in octree order).
struct Leaves {
  std::vector<Cell> cells;
  std::vector<NavigableLeaf> leaves;
  std::vector<Eigen::Matrix3d> covariance;  // per leaf, of all its points [m^2]
  std::vector<std::uint32_t> cell_begin;
  std::vector<std::uint32_t> cell_end;
  double resolution = 0.05;
  int top_level = 0;

  [[nodiscard]] double edge(int level) const noexcept { return resolution * static_cast<double>(1 << level); }
  [[nodiscard]] Eigen::Vector3d lower_corner(const NavigableLeaf& leaf) const noexcept {
    return leaf.key.cast<double>() * edge(leaf.level);
  }
};

/// Builds the leaves top-down (eqs. 2-3 per node) and classifies planar / sparse / non-planar.
/// Navigability (slope) is set here; merging and spaces are not.
/// @throws InvalidArgument when a cell key is beyond +-2^20 (the lookup's packing).
[[nodiscard]] Leaves build_leaves(const OccupancyMap& map, const NavigableSpaceConfig& config);

/// Keys with |k| < 2^20 per axis, packed into 63 bits (hash keys).
inline constexpr int kKeyBits = 21;
inline constexpr int kKeyLimit = 1 << (kKeyBits - 1);
[[nodiscard]] inline std::uint64_t pack_key(const Eigen::Vector3i& k) noexcept {
  return (static_cast<std::uint64_t>(k.x() + kKeyLimit) << (2 * kKeyBits)) | (static_cast<std::uint64_t>(k.y() + kKeyLimit) << kKeyBits) |
         static_cast<std::uint64_t>(k.z() + kKeyLimit);
}

/// Finds the leaf that contains a position given at some level.
class LeafIndex {
 public:
  explicit LeafIndex(const Leaves& leaves);
  /// The leaf containing cube @p key of level @p level (itself or an ancestor), or -1 when that cube
  /// is empty or split into smaller leaves.
  [[nodiscard]] std::int32_t find(int level, const Eigen::Vector3i& key) const;
  /// The leaves touching leaf @p index that are of its size or larger (each once).
  void touching(const Leaves& leaves, std::int32_t index, std::vector<std::int32_t>& out) const;

 private:
  std::vector<std::unordered_map<std::uint64_t, std::int32_t>> by_level_;
};

/// Unions planar navigable leaves that connect (Algorithm 1), lets sparse leaves adopt the plane of
/// a navigable neighbour they fit, forms spaces, and turns spaces below min_space_area into obstacles.
/// Sets leaf.cls and leaf.space; returns the spaces (ids 0.. by decreasing area) with their patches.
[[nodiscard]] std::vector<NavigableSpace> merge_leaves(Leaves& leaves, const NavigableSpaceConfig& config);

/// The traversability grid: free under the patches, occupied under obstacle cells between a step
/// and the robot's height above the ground, unknown elsewhere.
/// @throws InvalidArgument when the grid would exceed 4e8 cells.
[[nodiscard]] TraversabilityGrid build_grid(const Leaves& leaves, const std::vector<NavigableSpace>& spaces, const NavigableSpaceConfig& config);

/// The heights of obstacle cells per x-y column of map cells.
class ObstacleColumns {
 public:
  void add(const Cell& cell);
  /// Whether an obstacle in @p column reaches from more than @p max_step above @p z to less than
  /// @p robot_height above it: a surface at z there is under an obstacle.
  [[nodiscard]] bool blocks(const Eigen::Vector2i& column, double z, double max_step, double robot_height) const;

 private:
  std::unordered_map<std::uint64_t, std::pair<double, double>> extent_;  // lowest, highest cell mean z
};

/// The leaf's square on its plane (Fig. 4's patch), cut to the x-y footprint of its cells that are
/// not under an obstacle; empty when all are.
[[nodiscard]] Polygon3d leaf_patch(const Leaves& leaves, std::int32_t index, const ObstacleColumns& obstacles, double max_step, double robot_height);

/// Height of the plane normal . x = offset above (x, y); the normal must not be horizontal.
[[nodiscard]] inline double plane_height(const Eigen::Vector3d& normal, double offset, double x, double y) noexcept {
  return (offset - normal.x() * x - normal.y() * y) / normal.z();
}

}  // namespace planemap::navigable_detail
