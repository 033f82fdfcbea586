#pragma once
/// @file navigable_space.hpp
/// @brief Navigable space and obstacle meshes from octree leaves, after "6D SLAM with navigable
/// space" (Sections III-IV): per leaf a least-squares plane (eq. 2) and the MSE planarity test
/// (eq. 3); adjacent planar leaves whose cut polygons meet on their shared boundary merge into
/// navigable spaces (Algorithm 1, within the robot's slope and step limits); the points of every
/// other leaf become one obstacle mesh of their Delaunay (Gabriel) facets (eq. 1).
///
/// The octree is the OccupancyMap's (one map for planar regions and navigable space): its cells
/// are the finest leaves, and a leaf of level k is a cube of 2^k x 2^k x 2^k cells whose point
/// statistics are the sums of its cells' (exact: the cells keep count, mean and covariance of all
/// their points). Leaves are chosen top-down like an octree's: a cube of the top level that is
/// planar stays whole, one that is not is split into its 8 children, down to single cells.
///
/// @par Frames and units
/// Metres and degrees. The map frame must have z up (gravity-aligned): slopes and step heights are
/// measured against +z, and the traversability grid is the map's x-y plane.
///
/// @par Threads
/// extract_navigable_space() only reads the map; it may run concurrently with other readers (each
/// with its own NavigableSpaceWorkspace).
/// NavigableSpacePipeline is not thread-safe: one per thread.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "planemap/concave_hull.hpp"
#include "planemap/convex_decomposition.hpp"
#include "planemap/filters.hpp"
#include "planemap/occupancy_map.hpp"
#include "planemap/point_cloud.hpp"
#include "planemap/regions.hpp"

namespace planemap {

/// Every parameter of navigable-space extraction. Defaults are for a small wheeled robot and
/// LIDAR noise of about 1 cm.
struct NavigableSpaceConfig {
  /// The map (its cells are the finest leaves). 5 cm cells and a 30 m range suit a wheeled robot:
  /// the plane fits use every point whatever the cell size.
  OccupancyMapConfig map{.resolution = 0.05, .max_range = 30.0, .near_miss_radius = 0.1, .normal_mode = NormalMode::kPca};
  /// Organized scans: mixed returns at depth jumps are dropped before the map (as the planar-region
  /// pipeline does); they float in the gaps between objects, where the mesh would join them.
  bool use_flying_point_filter = true;
  /// The filter keeps the true returns beside an occluding edge (keep_continued_surfaces): the far
  /// cars' and facades' samples next to their outlines, which the mesh needs.
  FlyingPointFilterConfig flying_points{.keep_continued_surfaces = true};
  /// Top leaves are 2^leaf_levels cells wide (32 x 5 cm = 1.6 m), in [0, 6]. Large leaves fit the
  /// far, sparse scan lines of a LIDAR (2 m apart on the road at 20 m); where they are not planar the
  /// octree splits them, down to single cells (bench/navigable_bench.cpp --leaf-levels compares).
  int leaf_levels = 5;
  double max_plane_mse = 1.0e-4;    ///< sigma of eq. 3: a leaf is planar when its MSE is below this [m^2] ((1 cm)^2).
  /// ... and when every cell's mean (its points' noise averaged) is this close to the plane [m]:
  /// a small obstacle barely moves a large leaf's MSE, but its cells stand out.
  double max_cell_distance = 0.02;
  int min_leaf_points = 8;          ///< Fewer points cannot test planarity: the leaf is sparse.
  /// A leaf whose points spread less than this in their second direction (square root of the middle
  /// eigenvalue, relative to the leaf edge) is a line (one scan line): its plane is undetermined.
  double min_leaf_spread = 0.1;
  double max_slope_deg = 20.0;      ///< Steepest surface the robot drives on [deg] (ramps up to this join the floor).
  double max_step_height = 0.05;    ///< Highest step between neighbouring leaves the robot crosses [m].
  double face_tolerance = 0.02;     ///< Cut polygons "meet" when they reach the shared boundary within this [m].
  /// Navigable spaces smaller than this are flat tops of obstacles (box lids, table tops): obstacles [m^2].
  double min_space_area = 1.0;
  /// Sparse leaves whose points reach this far above their lowest point (a pole seen by one scan
  /// line), or stand this high above the navigable ground around them (a facade's scan line), are
  /// obstacles, as are those touching a non-sparse obstacle leaf (a kerb's foot) or such a tall
  /// sparse one (a car's lowest scan line) and those where the cells of one x-y column, theirs and
  /// their neighbours', rise by max_step_height or more (the scan lines on a kerb's face); the
  /// others that no navigable neighbour explains stay unknown [m].
  double sparse_obstacle_height = 0.1;
  double mesh_max_edge = 0.09;      ///< Obstacle-mesh triangles with a longer edge are dropped [m] (< 10 cm: no bridges between objects).
  /// Obstacle points that no triangle holds (samples farther apart than mesh_max_edge: a car or a
  /// facade 20 m away, between scan lines), and that have no other obstacle point within
  /// mesh_max_edge / mesh_sparse_spacing_ratio, are meshed among themselves with edges up to this
  /// [m]; <= mesh_max_edge: off. Such a triangle with an edge over mesh_max_edge never crosses a
  /// cell the rays showed free (probability at or below one miss).
  double mesh_sparse_max_edge = 0.35;
  /// ... and each of its edges is at most this many times the spacing at both its ends (the distance
  /// to the nearest other such point, the next sample on its scan line), so the bound grows with
  /// range as the samples spread; >= 1.
  double mesh_sparse_spacing_ratio = 3.0;
  double mesh_min_angle_deg = 3.0;  ///< Triangles with a smaller angle (needles, slivers' faces) are dropped [deg].
  /// The obstacle mesh's vertices are cell means, half a cell inside the outline the cells sample:
  /// each boundary edge of its triangles (an edge of one triangle only) is extended outward, in its
  /// triangle's plane, by this many map cells, in [0, 2]; 0: off. The patches of planar leaves
  /// reach half a cell past their cells already. A point that no triangle holds (a lone scan line,
  /// a column of samples) is joined to its nearest points along its line by strips as wide on
  /// either side, facing the sensor: within mesh_max_edge, or up to mesh_sparse_max_edge to another
  /// such point under the sparse triangles' spacing rule and free-space test.
  double mesh_boundary_extension = 0.5;
  /// Boundary of each space: alpha shape of its cells' means in the x-y plane; 0.75 leaf edges
  /// bridge the gaps between a LIDAR's scan lines.
  geometry::ConcaveHullSettings hull{.alpha_radius = 0.15, .simplify_tolerance = 0.01};
  geometry::ConvexDecompositionSettings decomposition{.concavity_tolerance = 0.02};
  double grid_resolution = 0.05;    ///< Traversability grid cell [m].
  double robot_height = 1.0;        ///< Obstacles higher than this above the ground do not block the grid (ceilings, canopies) [m].

  /// @throws InvalidArgument naming the first out-of-range parameter and its value.
  void validate() const;
};

/// What a leaf is.
enum class LeafClass : std::uint8_t {
  kNavigable,     ///< Planar, within the slope limit, in a navigable space.
  kObstacle,      ///< Non-planar at the finest level, steep or facing down, too small a space, or a sparse leaf that is tall or touches one of these.
  kUnknown,       ///< Sparse (too few points, or a line) and explained by no navigable neighbour.
};

/// One leaf of the octree with its least-squares plane.
struct NavigableLeaf {
  int level = 0;                                   ///< Edge = resolution * 2^level.
  Eigen::Vector3i key = Eigen::Vector3i::Zero();   ///< Leaf index at its level: floor(p / edge).
  std::uint32_t num_points = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< Unit; upward (n_z >= 0) for navigable leaves.
  double offset = 0.0;                             ///< normal . x = offset.
  double mse = 0.0;                                ///< Eq. 3 [m^2]; NaN for sparse leaves.
  bool planar = false;
  bool sparse = false;
  LeafClass cls = LeafClass::kUnknown;
  std::int32_t space = -1;                         ///< Navigable space id, or -1.
};

/// A triangle mesh (map frame, metres).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::int32_t, 3>> triangles;  ///< Vertex indices.
};

/// One navigable space: the leaves it merges and their square patches (Fig. 4).
struct NavigableSpace {
  std::int32_t id = -1;
  std::vector<std::int32_t> leaves;        ///< Indices into NavigableSpaceResult::leaves.
  /// Per leaf: its square on its plane (4 corners, CCW from above), cut to its observed cells that
  /// are not under an obstacle; empty when all of them are.
  std::vector<Polygon3d> patches;
  double patch_area = 0.0;                 ///< Sum of the patches' areas [m^2].
};

/// A 2D traversability grid in the ROS map_server convention.
struct TraversabilityGrid {
  static constexpr std::uint8_t kFree = 254;
  static constexpr std::uint8_t kOccupied = 0;
  static constexpr std::uint8_t kUnknown = 205;
  int width = 0;
  int height = 0;
  double resolution = 0.05;                      ///< [m]
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< Map-frame x-y of cell (0, 0)'s lower-left corner [m].
  std::vector<std::uint8_t> cells;               ///< Row-major, row 0 at origin.y() (the bottom of the image).
};

/// Everything extract_navigable_space() finds.
struct NavigableSpaceResult {
  std::vector<NavigableLeaf> leaves;
  std::vector<NavigableSpace> spaces;
  RegionsDocument document;   ///< One "navigable" region per space: boundary and convex polygons on the surface.
  TriangleMesh obstacle_mesh;
  /// One point per cell of every obstacle leaf (the mean of its points): the obstacles as points,
  /// e.g. for another mesher or for voxel descriptors.
  std::vector<Eigen::Vector3d> obstacle_points;
  TraversabilityGrid grid;
  std::size_t num_obstacle_points = 0;   ///< Points of non-planar obstacle leaves triangulated (one per cell).
  std::size_t num_obstacle_patches = 0;  ///< Patches of planar obstacle leaves (walls, steep faces): one per group of their cells that free space separates.
  /// Vertical faces in the mesh (two triangles each) where a navigable patch ends above a touching
  /// one by more than max_step_height: a ramp's side above the floor beside it, whose points both
  /// leaves' planes absorb. Their quads are the mesh's last 4 x num_drop_faces vertices.
  std::size_t num_drop_faces = 0;
};

/// The buffers of one extraction (cells in octree order, leaves, the mesh's neighbourhoods), kept
/// between calls: an extraction that reuses them touches memory the previous one faulted in,
/// instead of allocating every buffer anew. Not thread-safe: one per thread.
class NavigableSpaceWorkspace {
 public:
  struct Buffers;  // defined by the navigable layer
  NavigableSpaceWorkspace();
  ~NavigableSpaceWorkspace();
  NavigableSpaceWorkspace(NavigableSpaceWorkspace&&) noexcept;
  NavigableSpaceWorkspace& operator=(NavigableSpaceWorkspace&&) noexcept;
  [[nodiscard]] Buffers& buffers() noexcept { return *buffers_; }

 private:
  std::unique_ptr<Buffers> buffers_;
};

/// Runs Sections III-IV on the current map: leaves, planes, merging, spaces, obstacle mesh, grid.
/// Timings per stage (leaves, merge, polygons, mesh, grid, total) go to document.timings_ms.
/// @throws InvalidArgument when @p config is invalid or its map resolution differs from the map's.
[[nodiscard]] NavigableSpaceResult extract_navigable_space(const OccupancyMap& map, const NavigableSpaceConfig& config);
/// The same, in the buffers of @p workspace (what NavigableSpacePipeline does between scans).
[[nodiscard]] NavigableSpaceResult extract_navigable_space(const OccupancyMap& map, const NavigableSpaceConfig& config,
                                                           NavigableSpaceWorkspace& workspace);

/// The cut polygon of the plane normal . x = offset with the axis-aligned cube [lo, lo + edge]^3:
/// 3 to 6 corners, CCW seen from the normal; empty when the plane misses the cube (or only
/// touches an edge or a corner).
[[nodiscard]] Polygon3d cube_plane_cut(const Eigen::Vector3d& lo, double edge, const Eigen::Vector3d& normal, double offset);

/// The merge rule of Algorithm 1 for two touching leaves a and b (cubes [lo, lo + edge]^3 with
/// planes within the slope limit): their cut polygons meet on the closed boundary the cubes share
/// (each plane reaches it within config.face_tolerance) at a point where the two surfaces differ by
/// at most config.max_step_height in height.
[[nodiscard]] bool leaves_connect(const Eigen::Vector3d& lo_a, double edge_a, const Eigen::Vector3d& normal_a, double offset_a,
                                  const Eigen::Vector3d& lo_b, double edge_b, const Eigen::Vector3d& normal_b, double offset_b,
                                  const NavigableSpaceConfig& config);

/// The convex polygon @p polygon clipped to the axis-aligned box [lo, hi] (Sutherland-Hodgman).
[[nodiscard]] Polygon3d clip_to_box(const Polygon3d& polygon, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

/// Delaunay triangulation (CGAL, eq. 1) of @p points, kept where it looks like a surface: the
/// Gabriel facets whose edges are all at most @p max_edge and whose angles are at least
/// @p min_angle_deg. Vertices are the input points (unused ones included, in input order).
/// @throws InvalidArgument for non-finite points or a bound that is not > 0.
[[nodiscard]] TriangleMesh delaunay_surface_mesh(const std::vector<Eigen::Vector3d>& points, double max_edge, double min_angle_deg);

/// The facets delaunay_surface_mesh() keeps, found without the global triangulation: every triangle
/// of input points with edges of at most @p max_edge and angles of at least @p min_angle_deg whose
/// open diametral ball holds no other input point (a Gabriel triangle is a Delaunay facet), each
/// once, with its vertex indices in increasing order. The same triangles as delaunay_surface_mesh()
/// for points in general position (no 4 co-circular points on a kept triangle's ball; there both
/// diagonals' triangles are Gabriel); equal points count once (the lowest index). Vertices are
/// the input points. This is the obstacle mesh of extract_navigable_space().
/// @throws InvalidArgument for non-finite points or a bound that is not > 0.
[[nodiscard]] TriangleMesh gabriel_surface_mesh(const std::vector<Eigen::Vector3d>& points, double max_edge, double min_angle_deg);

/// Writes a binary little-endian PLY mesh (double vertices, int faces) atomically. @throws OutputError.
void write_mesh_ply(const std::filesystem::path& file, const TriangleMesh& mesh);
/// Writes every space's patches as PLY faces coloured per space id, atomically. @throws OutputError.
void write_patches_ply(const std::filesystem::path& file, const NavigableSpaceResult& result);
/// Writes @p pgm_file (binary P5) and the map_server YAML @p yaml_file beside it, atomically.
/// @throws OutputError.
void write_traversability(const std::filesystem::path& pgm_file, const std::filesystem::path& yaml_file,
                          const TraversabilityGrid& grid);

/// Per point of @p cloud (input order): the navigable space of the leaf holding its map cell, or -1
/// (obstacles, unknown, non-finite points). The cloud's points go through T_map_cloud like insert().
[[nodiscard]] std::vector<std::int32_t> navigable_labels(const NavigableSpaceResult& result, const OccupancyMap& map,
                                                         const PointCloud& cloud, const Eigen::Isometry3d& T_map_cloud = Eigen::Isometry3d::Identity());

/// The result of one pipeline update, with per-point labels.
struct NavigableSpaceUpdate {
  NavigableSpaceResult result;
  std::vector<std::int32_t> labels;   ///< Per input point: the navigable space of its cell, or -1.
};

/// Accumulates scans in an occupancy map and extracts navigable space after each.
class NavigableSpacePipeline {
 public:
  /// @throws InvalidArgument when @p config is invalid.
  explicit NavigableSpacePipeline(const NavigableSpaceConfig& config = {});

  /// Adds one scan (ray casting from T_map_cloud * cloud.sensor_pose) and extracts the navigable space.
  /// Non-finite points are skipped.
  /// @throws InvalidArgument for an inconsistent cloud.
  [[nodiscard]] NavigableSpaceUpdate update(const PointCloud& cloud, const Eigen::Isometry3d& T_map_cloud = Eigen::Isometry3d::Identity());

  [[nodiscard]] const OccupancyMap& map() const noexcept { return map_; }
  [[nodiscard]] const NavigableSpaceConfig& config() const noexcept { return config_; }

 private:
  NavigableSpaceConfig config_;
  OccupancyMap map_;
  NavigableSpaceWorkspace workspace_;  // reused by every update's extraction
};

}  // namespace planemap
