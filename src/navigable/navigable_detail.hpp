#pragma once
// Internals of the navigable layer: the octree leaves over the map's cells and their lookup.

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <utility>
#include <numeric>
#include <vector>

#include <Eigen/Core>

#include "common/flat_table.hpp"
#include "planemap/navigable_space.hpp"

namespace planemap::navigable_detail {

/// One occupied map cell with its point statistics: the map's own record, appended in one copy.
using Cell = NodeStatistics;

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

/// The lists of a symmetric relation from its pairs, each given once (a != b): b goes to a's list
/// and a to b's, every list in the order of the pairs (CSR: i's list is list[begin[i], begin[i + 1])).
/// @p next is scratch.
template <typename Index>
void mirrored_lists(std::size_t n, const std::vector<std::pair<Index, Index>>& pairs, std::vector<std::uint32_t>& begin,
                    std::vector<Index>& list, std::vector<std::uint32_t>& next) {
  begin.assign(n + 1, 0);
  for (const auto& [a, b] : pairs) ++begin[static_cast<std::size_t>(a) + 1], ++begin[static_cast<std::size_t>(b) + 1];
  std::partial_sum(begin.begin(), begin.end(), begin.begin());
  list.resize(begin[n]);
  next.assign(begin.begin(), begin.end() - 1);
  for (const auto& [a, b] : pairs) {
    list[next[static_cast<std::size_t>(a)]++] = b;
    list[next[static_cast<std::size_t>(b)]++] = a;
  }
}

/// The buffers build_leaves() fills on the way (kept between extractions).
struct LeafScratch {
  std::vector<std::uint32_t> morton;  // per cell, in octree order
};

/// Builds the leaves top-down (eqs. 2-3 per node) into @p out (its buffers cleared, not freed) and
/// classifies planar / sparse / non-planar. Navigability (slope) is set here; merging and spaces are not.
/// @throws InvalidArgument when a cell key is beyond +-2^20 (the lookup's packing).
void build_leaves(const OccupancyMap& map, const NavigableSpaceConfig& config, Leaves& out, LeafScratch& scratch);

/// A point of gabriel_surface_mesh() with its grid cell.
struct CellPoint {
  Eigen::Vector3i cell = Eigen::Vector3i::Zero();
  std::uint32_t input = 0;  // index in the input
};

/// A possible second or third vertex of a triangle: its position in sorted order, offset from the
/// first vertex and squared length.
struct Candidate {
  std::uint32_t index = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double sq = 0.0;
};

/// The buffers of gabriel_surface_mesh(): the points sorted by grid cell and their neighbours.
struct MeshScratch {
  std::vector<Eigen::Vector3d> input;               // the obstacle points to mesh (extract_navigable_space)
  std::vector<Eigen::Vector3d> input_view;          // ... and their cells' view_sum (toward the sensor)
  common::FlatTable<std::int32_t> edge_uses;        // per mesh edge (its two vertices packed), the triangles it is in
  std::vector<char> strip_held;                     // add_line_strips(): per point, a triangle's vertex
  std::vector<std::uint32_t> strip_lone;            // ... the points that are not
  std::vector<std::pair<std::uint32_t, std::uint32_t>> strip_pairs;  // ... the pairs to join
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();  // grid origin (centred frame) [m]
  double extent = 0.0;                              // largest side of the points' box [m]
  double cell = 1.0;                                // grid cell edge [m]
  std::vector<CellPoint> order;                     // sorted by cell, then input index
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sort_keys, sort_buffer;  // (packed cell, input) for the radix sort
  std::vector<Eigen::Vector3d> points;              // centred, in that order
  std::vector<Eigen::Vector3i> cells;               // their cells
  std::vector<char> duplicate;                      // equals a point of lower input index
  std::vector<std::uint32_t> begin;                 // CSR: neighbours of m are [begin[m], begin[m + 1])
  std::vector<std::uint32_t> neighbours;            // positions in that order, ascending
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // neighbour pairs (first < second), by first
  std::vector<std::uint32_t> fill;                  // per point, the next free slot of its list
  std::array<std::vector<double>, 3> neighbour_xyz; // their coordinates, one array per axis
  std::vector<std::int32_t> group_parent;           // planar obstacle leaves: union-find over their projected cells
  std::vector<std::int32_t> group_slot;             // ... each root's group
  std::vector<std::pair<Eigen::Vector3i, Eigen::Vector3i>> group_keys;   // ... the cell-key box of each group
  std::vector<std::int32_t> group_joined;           // ... groups joined across gaps not seen free
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> group_boxes;  // ... and its box [m]
  std::vector<double> reach;                        // with a SpacingRule: each point's longest edge [m]
  std::vector<Candidate> candidates;                // one first vertex's candidates
  std::vector<char> sparse_held;                    // per mesh vertex: held by a short triangle, or beside one
  std::vector<Eigen::Vector3d> sparse;              // the points no short triangle holds
  std::vector<std::int32_t> sparse_index;           // ... their indices in the mesh
};

/// An edge bound that grows with the sampling: each point's edges are at most
/// max(min_edge, spacing_ratio x the distance to its nearest neighbour); spacing_ratio 0: off.
struct SpacingRule {
  double spacing_ratio = 0.0;
  double min_edge = 0.0;  // [m]
};

/// gabriel_surface_mesh() in the buffers of @p scratch; with a spacing rule, a triangle is kept
/// only when each edge is within the reach of both its ends (and max_edge).
[[nodiscard]] TriangleMesh gabriel_surface_mesh(const std::vector<Eigen::Vector3d>& points, double max_edge, double min_angle_deg,
                                                MeshScratch& scratch, const SpacingRule& rule = {});
/// @throws InvalidArgument for non-finite points, max_edge not > 0 or min_angle_deg outside [0, 60).
void check_mesh_arguments(const std::vector<Eigen::Vector3d>& points, double max_edge, double min_angle_deg);

/// Extends each boundary edge of @p mesh (an edge of one triangle only) outward by @p reach [m], in
/// that triangle's plane and square to the edge: two triangles and two vertices per edge, appended.
void extend_boundary_edges(double reach, MeshScratch& scratch, TriangleMesh& mesh);

/// Longer strips between two points no triangle holds (the far samples of a column or scan line).
struct LongStrips {
  double max_edge = 0.0;       ///< [m]; <= the short bound: none.
  double spacing_ratio = 3.0;  ///< Each at most this many times the spacing at both its ends (the nearest other such point).
  /// Whether a long pair (vertex indices) may be joined: the caller's free-space test.
  std::function<bool(std::uint32_t, std::uint32_t)> keep;
};

/// Joins each of the first @p num_points vertices of @p mesh that no triangle holds to its nearest
/// other one of them within @p max_edge [m], and to its nearest on the other side (more than 90
/// deg away), by strips 2 @p half_width wide that face the sensor (scratch.input_view, per
/// vertex): a scan line or a column of samples with nothing to make a triangle with. Such points
/// are also joined to each other so along their line up to @p long_strips.max_edge, under its
/// spacing rule and test. Each pair once; four vertices and four triangles each, two of which
/// have the pair as an edge.
void add_line_strips(std::size_t num_points, double max_edge, double half_width, MeshScratch& scratch, TriangleMesh& mesh,
                     const LongStrips& long_strips = {});

using common::FlatTable;
using common::kKeyBits;
using common::kKeyLimit;
using common::pack_key;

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
  static constexpr std::int32_t kSplit = -2;      // a cube split into smaller ones
  std::vector<FlatTable<std::int32_t>> by_level_;  // per level, packed key -> leaf index or kSplit
};

/// A vertical face where a navigable patch ends above a touching one by more than the step height:
/// the upper edge's two corners, then the lower edge's in reverse order (a quad).
using DropFace = std::array<Eigen::Vector3d, 4>;

/// What merge_leaves() finds.
struct MergeResult {
  std::vector<NavigableSpace> spaces;  ///< Ids 0.. by decreasing area, with their patches.
  /// The drops between touching navigable leaves (a ramp's side above the floor beside it, whose
  /// points the planes of both absorb): obstacles the robot can neither climb nor drive off.
  std::vector<DropFace> drops;
};

/// Unions planar navigable leaves that connect (Algorithm 1), lets sparse leaves adopt the plane of
/// a navigable neighbour they fit, forms spaces, turns spaces below min_space_area into obstacles,
/// and finds the drops between the patches. Sets leaf.cls and leaf.space.
[[nodiscard]] MergeResult merge_leaves(Leaves& leaves, const NavigableSpaceConfig& config);

/// The drop faces on the side two touching patches (x-y rectangles on their planes, as leaf_patch()
/// makes them) share, where one lies above the other by more than @p max_step; none when they
/// share no side.
void add_drop_faces(const Polygon3d& a, const Eigen::Vector3d& normal_a, double offset_a, const Polygon3d& b,
                    const Eigen::Vector3d& normal_b, double offset_b, double max_step, std::vector<DropFace>& out);

/// The traversability grid: free under the patches, occupied under obstacle cells between a step
/// and the robot's height above the ground and on either side of each drop's upper edge, unknown
/// elsewhere.
/// @throws InvalidArgument when the grid would exceed 4e8 cells.
[[nodiscard]] TraversabilityGrid build_grid(const Leaves& leaves, const std::vector<NavigableSpace>& spaces, const std::vector<DropFace>& drops,
                                            const NavigableSpaceConfig& config);

/// The heights of obstacle cells per x-y column of map cells.
class ObstacleColumns {
 public:
  void add(const Cell& cell);
  /// Whether an obstacle in @p column reaches from more than @p max_step above @p z to less than
  /// @p robot_height above it: a surface at z there is under an obstacle.
  [[nodiscard]] bool blocks(const Eigen::Vector2i& column, double z, double max_step, double robot_height) const;

 private:
  FlatTable<std::pair<double, double>> extent_;  // lowest, highest cell mean z
};

/// The leaf's square on its plane (Fig. 4's patch), cut to the x-y footprint of its cells that are
/// not under an obstacle; empty when all are.
[[nodiscard]] Polygon3d leaf_patch(const Leaves& leaves, std::int32_t index, const ObstacleColumns& obstacles, double max_step, double robot_height);

/// Height of the plane normal . x = offset above (x, y); the normal must not be horizontal.
[[nodiscard]] inline double plane_height(const Eigen::Vector3d& normal, double offset, double x, double y) noexcept {
  return (offset - normal.x() * x - normal.y() * y) / normal.z();
}

}  // namespace planemap::navigable_detail

namespace planemap {

/// What NavigableSpaceWorkspace keeps.
struct NavigableSpaceWorkspace::Buffers {
  navigable_detail::Leaves leaves;
  navigable_detail::LeafScratch leaf_scratch;
  navigable_detail::MeshScratch mesh_scratch;
};

}  // namespace planemap
