#pragma once
/// @file occupancy_map.hpp
/// @brief Probabilistic occupancy map with per-node surface statistics and normals (the paper's
/// "octree construction", Sec. III-B): log-odds hit / miss / near-miss updates along the rays of
/// each scan, and for every occupied node the statistics of its points and a RANSAC normal that is
/// improved by one iteration per update.
///
/// Storage: hashed blocks of 8 x 8 x 8 cells (a Bonxai / VDB-like sparse grid) instead of an
/// octree; lookups are O(1) instead of 16 levels of pointer chasing. The queries are the octree
/// ones: cell at a point, occupied leaves, leaf iteration, occupied neighbours within a radius
/// (pruning whole blocks). Export to OctoMap `.bt` / `.ot` gives a real octomap::OcTree.
///
/// @par Threads
/// Not thread-safe for concurrent writes: insert() and clear() need exclusive access. All const
/// member functions may run concurrently with each other while no writer runs.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "planemap/point_cloud.hpp"

namespace planemap {

namespace map_internal {
struct MapStorage;
}  // namespace map_internal

/// How the normal of a node is estimated.
enum class NormalMode {
  /// The paper: one RANSAC iteration (3 random points of the node's reservoir) per update, kept
  /// when it has more inliers than the node's current plane, then refined by least squares on the
  /// inlier points. Converges over consecutive updates; robust to edges in the node.
  kRansac,
  /// Smallest eigenvector of the covariance of all the node's points (computed when queried; no
  /// per-update cost, no reservoir).
  kPca,
};

/// Settings of an OccupancyMap (KISS-ICP style: plain values, SI units). Defaults are the paper's
/// and OctoMap's. Checked by the OccupancyMap constructor (validate()).
struct OccupancyMapConfig {
  double resolution = 0.02;          ///< Cell edge [m]; the paper uses 2 cm. > 0.
  double max_range = 10.0;           ///< Farther points are no hits; their rays are cut here [m]. > 0 (inf: none).
  double prob_hit = 0.7;             ///< P(occupied | hit) of the cell holding a point, in (0.5, 1).
  double prob_miss = 0.4;            ///< P(occupied | miss) of a cell a ray crosses, in (0, 0.5).
  double prob_near_miss = 0.45;      ///< The paper's near-miss: crossed cells close to the hit, in [prob_miss, 0.5].
  double near_miss_radius = 0.04;    ///< Crossed cells whose centre is within this of the ray's hit get prob_near_miss [m]. >= 0; 0 disables. Not given in the paper: 2 cells.
  double clamp_min = 0.1192;         ///< Lower probability clamp (OctoMap default, ~0.12), in (0, occupancy_threshold).
  double clamp_max = 0.971;          ///< Upper probability clamp (OctoMap default, ~0.97), in (occupancy_threshold, 1).
  double occupancy_threshold = 0.5;  ///< A cell is occupied when P >= this (OctoMap's rule), in (0, 1).
  bool cast_rays = true;             ///< Free-space updates along each ray (false: only hits).
  /// Cast one ray per distinct end cell, to its centre (OctoMap's insertPointCloud(discretize=true)).
  /// Faster for dense scans, free cells differ slightly from exact rays. Surface statistics still use every point.
  bool discretize = false;
  NormalMode normal_mode = NormalMode::kRansac;
  double ransac_inlier_distance = 0.005;  ///< Point-to-plane distance of a RANSAC / least-squares inlier [m]. > 0.
  int reservoir_size = 16;           ///< Recent points kept per node for RANSAC, in [3, kMaxReservoir].
  std::uint64_t seed = 0;            ///< Seed of the RANSAC sampling (deterministic for a seed).

  static constexpr int kMaxReservoir = 16;

  /// @throws InvalidArgument naming the first bad member and its value.
  void validate() const;
};

/// Cell state. Unknown cells were never observed.
enum class CellState : std::uint8_t { kUnknown, kFree, kOccupied };

/// A snapshot of one observed cell and its surface statistics (map frame, metres).
struct MapNode {
  Eigen::Vector3i key = Eigen::Vector3i::Zero();       ///< Integer cell index: floor(p / resolution).
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    ///< Cell centre [m].
  float log_odds = 0.0F;
  double probability = 0.5;                            ///< Occupancy probability.
  bool occupied = false;
  std::uint32_t point_count = 0;                       ///< Points in the node since its statistics restarted (a miss that leaves it free restarts them).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();      ///< Mean of those points [m] (valid when point_count > 0).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< Their covariance [m^2] (population, 1/n).
  /// Unit normal oriented toward the sensor(s) that saw the points; empty when fewer than 3 points
  /// (kPca) or no RANSAC plane yet (kRansac).
  std::optional<Eigen::Vector3d> normal;
  /// Smallest eigenvalue / trace of the covariance (0 on a perfect plane, 1/3 for isotropic
  /// scatter); NaN when point_count < 3.
  double surface_variance = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t plane_inliers = 0;                     ///< kRansac: reservoir points within ransac_inlier_distance of the plane.
  /// Unit mean of the directions from the node's points to the sensor(s) that saw them (zero without
  /// points): which side of a surface the sensor is on, even when the node has no normal yet.
  Eigen::Vector3d view_direction = Eigen::Vector3d::Zero();
};

/// The point statistics of one occupied node: what a plane fit over several nodes needs (a
/// lighter snapshot than MapNode: no normal, no eigen decomposition).
struct NodeStatistics {
  Eigen::Vector3i key = Eigen::Vector3i::Zero();
  std::uint32_t point_count = 0;                         ///< > 0.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();        ///< [m], map frame.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< Population (1/n) [m^2].
  Eigen::Vector3d view_sum = Eigen::Vector3d::Zero();    ///< Sum of unit vectors point -> sensor (orients normals).
};

/// What one insert() did.
struct InsertStats {
  std::size_t hits = 0;          ///< Points within max_range (surface samples; hit cells are updated once per scan).
  std::size_t hit_cells = 0;     ///< Distinct cells updated as hits.
  std::size_t free_cells = 0;    ///< Distinct cells updated as (near-)misses.
  std::size_t near_miss_cells = 0;  ///< Of those, updated with prob_near_miss.
  std::size_t beyond_range = 0;  ///< Points farther than max_range (only their cut ray is used).
  std::size_t invalid = 0;       ///< Non-finite points, ignored.
};

/// The occupancy map. Cell i covers [key * resolution, (key + 1) * resolution) on each axis, exactly
/// like an OctoMap key at depth 16 (OctoMap key = our key + 32768), so exports line up cell by cell.
///
/// Per scan (insert), like OctoMap's insertPointCloud: every cell holding a point within max_range
/// gets one hit update; every other cell crossed by a ray from the sensor to a point (Amanatides-Woo
/// 3D DDA, the same traversal as OctoMap's computeRayKeys) gets ONE miss update, or the near-miss
/// update when a ray crosses it within near_miss_radius of that ray's hit (Eq. 1 in log-odds,
/// clamped). A cell that falls below the occupancy threshold forgets its surface statistics, so an
/// object that was removed decays to free (Fig. 5) and does not leave stale normals.
///
/// Memory: block_bytes() (~2.5 KiB) per allocated block of 512 cells (~4.9 B per cell: float
/// log-odds, state masks, links to the 6 neighbour blocks) and, per node holding points,
/// surface_bytes() (296 B: double running sums, RANSAC support, plane, 16-point int16 reservoir)
/// plus a 4-byte id. Measured totals are in docs/BENCHMARKS.md.
class OccupancyMap {
 public:
  /// @throws InvalidArgument when @p config is invalid.
  explicit OccupancyMap(const OccupancyMapConfig& config = {});
  ~OccupancyMap();
  OccupancyMap(const OccupancyMap&) = delete;
  OccupancyMap& operator=(const OccupancyMap&) = delete;
  OccupancyMap(OccupancyMap&&) noexcept;             ///< The moved-from map may only be destroyed or assigned.
  OccupancyMap& operator=(OccupancyMap&&) noexcept;

  /// Integrates one scan. Points are `origin + points[i]` in the cloud frame, T_map_cloud maps them
  /// into the map frame, and the sensor is at `origin + sensor_pose.translation()` in the cloud frame.
  /// For a cloud in the sensor frame (sensor_pose = identity) T_map_cloud is T_map_sensor.
  /// Non-finite points are ignored; an empty cloud is a no-op.
  /// @throws InvalidArgument when a point lies outside the map's addressable range (|p| / resolution >= 2^30).
  InsertStats insert(const PointCloud& cloud, const Eigen::Isometry3d& T_map_cloud);
  /// Same, with points already in the map frame (T_map_cloud = identity).
  InsertStats insert(const PointCloud& cloud) { return insert(cloud, Eigen::Isometry3d::Identity()); }
  /// Same, from raw map-frame points and the sensor origin in the map frame.
  InsertStats insert(std::span<const Eigen::Vector3f> points_map, const Eigen::Vector3f& sensor_origin_map);

  /// Removes every cell; keeps the configuration.
  void clear();

  [[nodiscard]] const OccupancyMapConfig& config() const noexcept;
  [[nodiscard]] double resolution() const noexcept;
  /// Key of the cell holding @p point_map: floor(point / resolution).
  [[nodiscard]] Eigen::Vector3i key_at(const Eigen::Vector3d& point_map) const noexcept;
  [[nodiscard]] Eigen::Vector3d cell_center(const Eigen::Vector3i& key) const noexcept;

  [[nodiscard]] CellState state(const Eigen::Vector3i& key) const noexcept;
  [[nodiscard]] CellState state_at(const Eigen::Vector3d& point_map) const noexcept { return state(key_at(point_map)); }
  /// Log-odds of an observed cell; empty when unknown.
  [[nodiscard]] std::optional<float> log_odds(const Eigen::Vector3i& key) const noexcept;
  /// Occupancy probability of an observed cell; empty when unknown.
  [[nodiscard]] std::optional<double> probability(const Eigen::Vector3i& key) const noexcept;
  /// Full snapshot (occupancy and surface) of an observed cell; empty when unknown.
  [[nodiscard]] std::optional<MapNode> node(const Eigen::Vector3i& key) const;
  [[nodiscard]] std::optional<MapNode> node_at(const Eigen::Vector3d& point_map) const { return node(key_at(point_map)); }

  /// Calls f(key, log_odds) for every observed cell (leaf iteration), block by block.
  void for_each_cell(const std::function<void(const Eigen::Vector3i&, float)>& f) const;
  /// Calls f(key, log_odds) for every occupied cell.
  void for_each_occupied(const std::function<void(const Eigen::Vector3i&, float)>& f) const;
  /// Calls f(node) for every occupied cell, with its surface statistics.
  void for_each_occupied_node(const std::function<void(const MapNode&)>& f) const;
  /// Calls f(statistics) for every occupied cell holding points, block by block.
  void for_each_occupied_statistics(const std::function<void(const NodeStatistics&)>& f) const;
  /// Appends the statistics of every occupied cell holding points to @p out, without a call per
  /// cell, in the Morton (Z-) order of their keys: the cells of every aligned cube of 2^k cells are
  /// consecutive, in an octree's depth-first order (children x, then y, then z, the low bit last).
  void append_occupied_statistics(std::vector<NodeStatistics>& out) const;
  /// Calls f(statistics, normal) for every occupied cell holding points, block by block, with the
  /// cell's MapNode::normal: what region growing reads, without the rest of MapNode (occupancy
  /// probability, surface variance: an eigen solve per node).
  void for_each_occupied_surface(const std::function<void(const NodeStatistics&, const std::optional<Eigen::Vector3d>&)>& f) const;
  /// Keys of all occupied cells (unordered).
  [[nodiscard]] std::vector<Eigen::Vector3i> occupied_cells() const;
  /// Occupied cells whose centre is within @p radius of @p center_map (unordered). Blocks that are
  /// out of reach are skipped and blocks entirely inside are taken without per-cell distances.
  /// @throws InvalidArgument when radius is negative or not finite.
  [[nodiscard]] std::vector<Eigen::Vector3i> occupied_within(const Eigen::Vector3d& center_map, double radius) const;

  [[nodiscard]] std::size_t num_known_cells() const noexcept;
  [[nodiscard]] std::size_t num_occupied_cells() const noexcept;
  [[nodiscard]] std::size_t num_blocks() const noexcept;
  [[nodiscard]] std::size_t num_surfaces() const noexcept;  ///< Nodes holding surface statistics.
  [[nodiscard]] std::size_t num_scans() const noexcept;     ///< Non-empty insert() calls so far.
  /// Bytes held by blocks, surface records and the block hash table (not the scratch buffers).
  [[nodiscard]] std::size_t memory_usage_bytes() const noexcept;
  /// Bytes of one node's surface record (statistics + reservoir).
  [[nodiscard]] static std::size_t surface_bytes() noexcept;
  /// Bytes of one block of 8^3 cells.
  [[nodiscard]] static std::size_t block_bytes() noexcept;

  /// Writes the map as an OctoMap file through liboctomap (octomap::OcTree at the same resolution,
  /// probabilities and clamps): ".bt" is OctoMap's binary format (writeBinary: occupied / free only),
  /// ".ot" the full format (write: log-odds kept). Open them with octovis or the RViz plugin.
  /// Written atomically.
  /// @throws InvalidArgument for another extension; OutputError when a cell is outside OctoMap's
  ///         16-bit key range (|key| > 32768 cells) or the file cannot be written.
  void write_octomap(const std::filesystem::path& file) const;

 private:
  std::unique_ptr<map_internal::MapStorage> storage_;
};

/// Float map coordinates keep 1/16 of a cell up to 2^19 cells from the map origin (10.5 km at
/// 2 cm); pipelines check their points and sensor origin with this before inserting.
/// @throws InvalidArgument, starting with @p context and naming @p what, when @p point_map is farther.
void require_near_map_origin(const Eigen::Vector3d& point_map, double resolution, const std::string& context, const std::string& what);

/// A scan's points and sensor origin in the map frame, as the map takes them.
struct MapFrameScan {
  std::vector<Eigen::Vector3f> points;               ///< cloud.points[indices[k]] through T_map_cloud (and the cloud's origin).
  Eigen::Vector3d sensor = Eigen::Vector3d::Zero();  ///< T_map_cloud * (origin + sensor_pose.translation()).
};

/// The points @p indices of @p cloud and its sensor in the map frame, each checked with
/// require_near_map_origin() (messages start with @p context).
/// @throws InvalidArgument for a point or a sensor too far from the map origin.
[[nodiscard]] MapFrameScan to_map_frame(const PointCloud& cloud, const std::vector<std::size_t>& indices, const Eigen::Isometry3d& T_map_cloud,
                                        double resolution, const std::string& context);

/// Log-odds of a probability, log(p / (1 - p)), in float as OctoMap stores it.
[[nodiscard]] float probability_to_log_odds(double probability) noexcept;
/// Probability of a log-odds value, 1 - 1 / (1 + exp(l)).
[[nodiscard]] double log_odds_to_probability(double log_odds) noexcept;

}  // namespace planemap
