#pragma once
/// @file region_growing.hpp
/// @brief Node propagation (Algorithm 1 of "Detecting Usable Planar Regions for Legged Robot
/// Locomotion"): groups map nodes with like surfaces into planar regions, and updates those regions
/// incrementally as the map changes, keeping their ids.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace planemap {

/// What region growing needs to know about one occupied map node.
/// @note Units: metres. `key` is the integer cell index (floor(position / resolution)).
struct SurfaceNode {
  Eigen::Vector3i key = Eigen::Vector3i::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();             ///< Mean of the node's points.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();       ///< Covariance of the node's points [m^2].
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();          ///< Unit, oriented toward the sensor.
  std::uint32_t num_points = 0;
  bool has_normal = false;        ///< False when the node has too few points for a plane.
  /// Unit direction from the node toward the sensor(s) that saw it (MapNode::view_direction); orients
  /// the region normals. Zero when unknown: the node normals orient them then.
  Eigen::Vector3d to_sensor = Eigen::Vector3d::Zero();
};

/// Parameters of Algorithm 1. Defaults follow the paper (2 cm nodes, 50-100 node minimum).
struct RegionGrowingConfig {
  double resolution = 0.02;               ///< Node size [m]; must match the map.
  double search_radius = 0.05;            ///< Growth: neighbour radius between node centres [m] (>= resolution);
                                          ///< 2.5 cells bridge the gaps between a spinning LIDAR's lines.
  double neighbourhood_radius = 0.03;     ///< A node's local plane: PCA of node means within this [m].
  double max_plane_distance = 0.015;      ///< Additive rule: |n . mean - d| of a node to the region plane [m];
                                          ///< 2 cm lets a top take in the low edge of a neighbour tilted 15 deg.
  double max_normal_angle_deg = 20.0;     ///< Additive rule: angle between node and region normals [deg].
  double flat_node_max_normal_angle_deg = 10.0;  ///< ... for a node flat enough to seed (its close neighbourhood
                                          ///< defines a plane, surface variance < seed_max_surface_variance) [deg];
                                          ///< at most max_normal_angle_deg applies. Keeps a block top out of its
                                          ///< 15 deg tilted neighbour.
  double sparse_refit_surface_variance = 0.1;  ///< A sparse node (its plane from 5-12 cm around it) whose plane's
                                          ///< surface variance exceeds this holds two surfaces (a far tread and its
                                          ///< riser): its plane is refit from the neighbours within one cell of it,
                                          ///< up to twice. 1/3 or more: never.
  double seed_max_surface_variance = 0.01;///< Seeds: nodes flatter than this (lambda_min / trace).
  std::uint32_t min_neighbourhood_points = 8;  ///< Points a node's local plane needs (spread in two directions).
                                          ///< A node short of them within neighbourhood_radius tries
                                          ///< search_radius, then the nodes within two cells of twice the
                                          ///< resolution (8-12 cm at 2 cm), and grows over those cells
                                          ///< too (sparse far surfaces);
                                          ///< a node short even there joins on distance alone and neither
                                          ///< seeds nor propagates.
  double min_reliable_node_fraction = 0.5;///< Regions mostly made of such sparse nodes are clutter.
  int min_region_nodes = 50;              ///< Smaller regions are dropped (paper: 50-100 at 2 cm).
  double max_thickness_std = 0.012;       ///< StdDevThreshold: std of the points along the normal [m].
  double min_ellipse_coverage = 0.25;     ///< EllipsoidalThreshold: node area / (pi * 2 sigma1 * 2 sigma2).
  double max_curvature = 1.5;             ///< Regions whose node means bend more than this are dropped [1/m]:
                                          ///< largest principal curvature of a quadric fitted over the
                                          ///< region's plane (a plane ~0, a 0.29 m barrel's mantle strips
                                          ///< 1.4-2.7 measured, stair treads <= 0.6). 0: no test.
  double scan_line_join_distance = 0.2;   ///< Before the thresholds, coplanar regions (merge_max_angle_deg,
                                          ///< merge_max_distance) join when one is a strip (scan_line_max_width_std)
                                          ///< and their nodes lie in the same or neighbouring cells of a grid this
                                          ///< size [m] (>= resolution, <= 2): the scan lines across a far tread. 0: no joining.
  double line_node_attach_distance = 0.1; ///< After merging, a free node on a lone scan line (no plane of its own)
                                          ///< joins the region whose plane it lies on with nodes in the same or a
                                          ///< neighbouring cell of a grid of this size [m], when two of its neighbours
                                          ///< lie on it too; it shapes polygons and labels, not the plane
                                          ///< (>= resolution, <= 2). 0: none.
  double scan_line_max_width_std = 0.05;  ///< A strip: std of its node means across it at most this [m].
  double merge_max_angle_deg = 5.0;       ///< MergeRegions: normals closer than this ...
  double merge_max_distance = 0.02;       ///< ... centroids within this of each other's plane [m] ...
                                          ///< ... and nodes touching (within search_radius).
  int refit_interval = 32;                ///< Refit the region plane every N added nodes while growing.
  int border_refinement_passes = 3;       ///< After merging, a node on a region's border moves to the touching
                                          ///< region whose plane its mean lies closer to (by max_plane_distance / 4)
                                          ///< if that region's additive rule accepts it; each pass goes one node
                                          ///< deeper (a block top's rim taken by its tilted neighbour). In [0, 16]; 0: off.

  /// @throws InvalidArgument naming the first out-of-range parameter.
  void validate() const;
};

/// One planar region: its plane from PCA of all its points, and the nodes it holds.
struct GrownRegion {
  std::int32_t id = -1;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< Oriented toward the sensor (its nodes' to_sensor, else their normals).
  double offset = 0.0;                                ///< normal . x = offset.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_devs = Eigen::Vector3d::Zero(); ///< Along the principal axes, largest first [m].
  std::int64_t num_points = 0;                        ///< Points of the nodes the plane was fitted to.
  /// Indices into the node list of the last update, sorted; also the nodes of lone scan lines
  /// attached after merging (line_node_attach_distance), which have no say in the plane.
  std::vector<std::int32_t> nodes;
};

/// Region growing with memory (the paper's incremental update). Not thread-safe; one per map.
class RegionGrower {
 public:
  explicit RegionGrower(const RegionGrowingConfig& config = {});

  /// Grows regions over @p nodes. Regions of the previous call are updated, not recomputed: nodes that
  /// no longer pass the additive rule are removed, empty regions dropped, growth restarts from the
  /// surviving regions, then new seeds are tried. Ids of surviving regions are kept.
  /// @return regions sorted by id; node indices refer to @p nodes.
  [[nodiscard]] const std::vector<GrownRegion>& update(const std::vector<SurfaceNode>& nodes);

  /// Region id per node of the last update, -1 for none.
  [[nodiscard]] const std::vector<std::int32_t>& node_labels() const noexcept { return node_labels_; }
  [[nodiscard]] const std::vector<GrownRegion>& regions() const noexcept { return regions_; }
  [[nodiscard]] const RegionGrowingConfig& config() const noexcept { return config_; }
  /// Forgets all regions (the next update starts from scratch, new ids).
  void reset();

 private:
  RegionGrowingConfig config_;
  std::vector<GrownRegion> regions_;
  std::vector<std::vector<Eigen::Vector3i>> region_keys_;  ///< Node keys per region, for the next update.
  std::vector<std::int32_t> node_labels_;
  std::int32_t next_id_ = 0;
};

}  // namespace planemap
