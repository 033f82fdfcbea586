#pragma once
/// @file planar_region_pipeline.hpp
/// @brief The whole method of "Detecting Usable Planar Regions for Legged Robot Locomotion":
/// filters -> occupancy map with per-node normals -> region growing -> concave hulls -> convex
/// polygons, updated scan after scan.

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include "planemap/concave_hull.hpp"
#include "planemap/convex_decomposition.hpp"
#include "planemap/filters.hpp"
#include "planemap/occupancy_map.hpp"
#include "planemap/point_cloud.hpp"
#include "planemap/region_growing.hpp"
#include "planemap/regions.hpp"

namespace planemap {

/// Refinement of the edges neighbouring regions share from their planes' intersection (the
/// issue's optional step 5): a tread's front edge and its riser's top edge both move onto the line
/// where the two planes meet, the step's edge, which an alpha hull misses by about a cell.
/// @note Off by default. A boundary vertex moves onto the line of a neighbour's plane when it lies
///       within max_distance of that line and within 2 max_distance of the neighbour's boundary; a
///       vertex near two such lines goes to their crossing (a corner where three planes meet). So a
///       polygon may reach past its hull by up to max_distance, to the line where the planes meet.
struct SharedEdgeSettings {
  bool enabled = false;
  double max_distance = 0.02;   ///< [m]: a cell, about the gap an alpha hull leaves at a true edge.
  double min_angle_deg = 30.0;  ///< Planes closer than this [deg] have no well-placed common line.

  /// @throws InvalidArgument for a max_distance outside (0, 1] m or an angle outside (0, 90] deg.
  void validate() const;
};

/// Every parameter of the pipeline. Defaults follow the paper (2 cm nodes, alpha 2.5 cells).
struct PlanarRegionConfig {
  bool use_box_filter = false;               ///< Crop to @ref box first (off: keep everything).
  BoxFilterConfig box;                       ///< In the cloud's frame.
  SelfFilterConfig self_filter;              ///< Robot bodies to remove (none by default).
  bool use_flying_point_filter = true;       ///< Organized scans: mixed returns at depth jumps.
  FlyingPointFilterConfig flying_points;
  OccupancyMapConfig map;
  RegionGrowingConfig growing;               ///< resolution is taken from map.resolution.
  /// Alpha 2.5 cells; boundaries simplified by a quarter cell (a footstep planner needs no more).
  geometry::ConcaveHullSettings hull{.alpha_radius = 0.05, .simplify_tolerance = 0.005};
  /// tau = 1 cm: notches shallower than half a cell do not split a region into more polygons.
  geometry::ConvexDecompositionSettings decomposition{.concavity_tolerance = 0.01};
  int min_hull_points = 8;                   ///< Regions with fewer points get no polygon.
  /// A region sampled more sparsely than its cells (a far tread between scan lines 10 cm apart)
  /// gets a wider alpha: this many times the mean spacing of its node samples, sqrt(footprint /
  /// count) with the footprint in cells of 4 map cells, when that exceeds hull.alpha_radius. At 2.5
  /// a fully sampled 2 cm surface keeps about the 5 cm alpha. 0: hull.alpha_radius for every region.
  double hull_alpha_spacing_factor = 2.5;
  /// The hull's samples are the node means, and on a region's rim (a node with an empty cell among
  /// its 8 in the plane) also the ends of its points' in-plane extent: mean +- this times
  /// sqrt(3 lambda) along each principal axis of the points' covariance projected on the plane (the
  /// half-width of a uniform spread, so 1 reaches the outermost points), at most half a cell. A rim
  /// node's mean lies inside the surface by half the part of its cell that the surface fills; the
  /// extent gives that strip back. In [0, 1]; 0: the means alone.
  double hull_node_extent = 1.0;
  SharedEdgeSettings shared_edges;          ///< Off by default.

  /// @throws InvalidArgument naming the first out-of-range parameter.
  void validate() const;
};

/// The result of one update: the regions contract and a label per input point.
struct PlanarRegionResult {
  RegionsDocument document;                  ///< Regions in the map frame, timings per stage.
  std::vector<std::int32_t> labels;          ///< Per input point (input order): region id or -1.
};

/// Step 1 of the pipeline on its own: indices (input order) of the points that pass the NaN, bounding
/// box, self and (organized clouds only) flying-point filters of @p config; what update() maps.
[[nodiscard]] std::vector<std::size_t> planar_region_filter_indices(const PointCloud& cloud, const PlanarRegionConfig& config);

/// Keeps the map and the regions between scans: each update adds a scan and updates the regions
/// incrementally, keeping their ids. Not thread-safe: one pipeline per thread.
class PlanarRegionPipeline {
 public:
  explicit PlanarRegionPipeline(const PlanarRegionConfig& config = {});

  /// Adds one scan. The sensor origin for ray casting is T_map_cloud * cloud.sensor_pose.
  /// @note An empty cloud (or one filtered to nothing) leaves the map as it is and returns the
  ///       current regions.
  /// @note The map holds float coordinates: every kept point and the sensor must lie within
  ///       2^19 cells of the map origin (10.5 km at 2 cm), where a float still resolves 1/16 of a
  ///       cell. Georeferenced scans (UTM) need a T_map_cloud that brings them near the map origin.
  /// @throws InvalidArgument for an inconsistent cloud, or points beyond that range.
  [[nodiscard]] PlanarRegionResult update(const PointCloud& cloud, const Eigen::Isometry3d& T_map_cloud = Eigen::Isometry3d::Identity());

  [[nodiscard]] const OccupancyMap& map() const noexcept { return map_; }
  [[nodiscard]] const PlanarRegionConfig& config() const noexcept { return config_; }

 private:
  PlanarRegionConfig config_;
  OccupancyMap map_;
  RegionGrower grower_;
  std::vector<SurfaceNode> surface_nodes_;  // the map's nodes as region growing reads them, rebuilt each update
};

/// The pipeline over a sequence of scans: the last update's regions and every scan's labels.
struct PlanarRegionSequenceResult {
  PlanarRegionResult last;            ///< The result of the last update (its labels: the last scan's).
  std::vector<std::int32_t> labels;   ///< Every scan's labels as of its own update, concatenated in input order.
};

/// Feeds @p clouds to @p pipeline in order, cloud i at @p T_map_clouds[i] (identity for all when
/// empty), calling @p after_each (if set) after each update, e.g. for a progress bar.
/// @throws InvalidArgument when T_map_clouds is neither empty nor one per cloud; as update().
[[nodiscard]] PlanarRegionSequenceResult update_sequence(PlanarRegionPipeline& pipeline, const std::vector<PointCloud>& clouds,
                                                         const std::vector<Eigen::Isometry3d>& T_map_clouds = {},
                                                         const std::function<void()>& after_each = {});

}  // namespace planemap
