#pragma once
/// @file filters.hpp
/// @brief Point cloud filters applied before the map update (the paper's Sec. III-A and Fig. 2):
/// bounding box, robot self-filter, flying-point filter, NaN removal.
///
/// Every filter is a free function with a settings struct, in two forms:
///  - `*_indices(cloud, config)`: indices of the kept points, ascending. Non-finite points are never
///    kept (they are not points).
///  - `*(cloud, config)`: the filtered cloud. When the input is organized (height > 1) and
///    `keep_organized` is set (the default), the result keeps width x height and the attributes of
///    every point, and each rejected point becomes NaN, so that scan-line neighbours stay neighbours
///    (what the flying-point filter and image-based consumers need). Otherwise only the kept points
///    are returned, unorganized, with their attributes.
/// Coordinates are the cloud's world positions `origin + points[i]` in double, so boxes and bodies
/// are given in the cloud frame's true coordinates (also for georeferenced clouds).
///
/// @par Threads
/// Pure functions: safe to call concurrently.

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "planemap/point_cloud.hpp"

namespace planemap {

/// Axis-aligned box, given in its own frame placed by T_cloud_box (identity: the cloud frame).
/// Defaults keep everything. Used as the paper's workspace bounding box (Fig. 2).
struct BoxFilterConfig {
  Eigen::Vector3d min_corner = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());  ///< [m], in the box frame.
  Eigen::Vector3d max_corner = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());   ///< [m], >= min_corner.
  Eigen::Isometry3d T_cloud_box = Eigen::Isometry3d::Identity();  ///< Pose of the box frame in the cloud frame.
  bool keep_inside = true;     ///< false: keep the points outside the box instead.
  bool keep_organized = true;  ///< Organized input: rejected points become NaN (see the file comment).
  /// @throws InvalidArgument for NaN corners or min_corner > max_corner on an axis.
  void validate() const;
};

[[nodiscard]] std::vector<std::size_t> crop_box_indices(const PointCloud& cloud, const BoxFilterConfig& config);
[[nodiscard]] PointCloud crop_box(const PointCloud& cloud, const BoxFilterConfig& config);

/// A convex body approximating a robot link. Capsules and cylinders lie along the body's z axis,
/// centred on its origin.
struct ConvexBody {
  enum class Shape { kBox, kSphere, kCapsule, kCylinder };
  Shape shape = Shape::kSphere;
  Eigen::Isometry3d T_frame_body = Eigen::Isometry3d::Identity();  ///< Pose of the body in SelfFilterConfig's frame.
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();          ///< kBox: half sizes [m].
  double radius = 0.0;       ///< kSphere, kCapsule, kCylinder [m].
  double half_length = 0.0;  ///< kCapsule: half length of the axis segment; kCylinder: half height [m].

  [[nodiscard]] static ConvexBody box(const Eigen::Isometry3d& T_frame_body, const Eigen::Vector3d& half_extents);
  [[nodiscard]] static ConvexBody sphere(const Eigen::Isometry3d& T_frame_body, double radius);
  [[nodiscard]] static ConvexBody capsule(const Eigen::Isometry3d& T_frame_body, double radius, double half_length);
  [[nodiscard]] static ConvexBody cylinder(const Eigen::Isometry3d& T_frame_body, double radius, double half_length);
};

/// Robot self-filter (Sec. III-A): removes the points inside convex outer approximations of the
/// links. The bodies are given in one frame (the sensor frame, or the robot body frame) whose pose
/// in the cloud frame is T_cloud_frame.
struct SelfFilterConfig {
  std::vector<ConvexBody> bodies;
  Eigen::Isometry3d T_cloud_frame = Eigen::Isometry3d::Identity();  ///< Pose of the bodies' frame in the cloud frame.
  /// True: the bodies' frame is the sensor's (T_cloud_frame is then taken relative to each cloud's
  /// origin + sensor_pose), so one config serves every scan of a sensor that moves with the robot.
  bool frame_is_sensor = false;
  double padding = 0.0;        ///< Every body is inflated by this [m]. >= 0.
  bool keep_organized = true;  ///< Organized input: rejected points become NaN.
  /// @throws InvalidArgument for negative or non-finite sizes or padding.
  void validate() const;
};

[[nodiscard]] std::vector<std::size_t> self_filter_indices(const PointCloud& cloud, const SelfFilterConfig& config);
[[nodiscard]] PointCloud self_filter(const PointCloud& cloud, const SelfFilterConfig& config);

/// Flying-point (mixed pixel / veil) filter (Sec. III-A, Fig. 3): flying points fall in line with
/// the laser. For each pair of neighbours (p_near, p_far) seen from the sensor at
/// `origin + sensor_pose.translation()`, when the segment p_far -> p_near makes an angle below
/// max_angle_deg with the view ray of p_far AND the range difference exceeds min_depth_jump, p_far
/// is rejected: it lies in the "shadow" of p_near. The nearer point is kept, so a foreground edge
/// survives; the first background point behind an edge is removed too (like ROS's ScanShadowsFilter).
///
/// Neighbours: organized clouds use the scan line (the next column in the same row; rows are
/// scan lines) and, when use_columns is set, also the next row. Unorganized clouds use the
/// documented fallback: the same test against up to max_neighbors nearest points in the sensor's
/// spherical image (azimuth / elevation), within max_neighbor_angle_deg.
struct FlyingPointFilterConfig {
  double max_angle_deg = 10.0;          ///< Segment-to-ray angle below which a pair is "in line" [deg], in (0, 90).
  double min_depth_jump = 0.05;         ///< Range difference above which a pair is a jump [m]. >= 0.
  bool use_columns = false;             ///< Organized: also test vertical neighbours (off: a grazing floor across rings would be cut).
  /// Organized: a run of at least this many in-line pairs in a row along a scan line or down an
  /// image column (scan line to scan line), with steady range steps, is a surface seen at a grazing
  /// angle (a table top from across the room), not mixed returns, and keeps its points; 0: every
  /// in-line pair rejects its farther point (the paper's test alone). Mixed returns come one or
  /// two to a depth jump, at arbitrary depths.
  int min_surface_run = 4;
  /// Organized: consecutive range steps of such a run differ by at most this factor (>= 1).
  double surface_max_step_ratio = 1.5;
  /// Organized: the farther point of a jump pair is kept when the surface goes on beyond it along
  /// the same line: its next neighbour lies within min_depth_jump of it (a door's reveal behind a
  /// facade's corner), or the two range steps beyond it are steady within a factor of 2 (a car's
  /// flank seen obliquely). A mixed return floats between the two surfaces; one that lands where
  /// the far one goes on is that close to the truth. Off: the paper's test, which also drops
  /// every true return beside an occluding edge.
  bool keep_continued_surfaces = false;
  int max_neighbors = 4;                ///< Unorganized: nearest angular neighbours tested. >= 1.
  double max_neighbor_angle_deg = 0.5;  ///< Unorganized: angular search radius [deg], in (0, 10]; ~2 beam spacings.
  bool keep_organized = true;           ///< Organized input: rejected points become NaN.
  /// @throws InvalidArgument naming the bad member.
  void validate() const;
};

[[nodiscard]] std::vector<std::size_t> flying_point_filter_indices(const PointCloud& cloud,
                                                                   const FlyingPointFilterConfig& config);
[[nodiscard]] PointCloud flying_point_filter(const PointCloud& cloud, const FlyingPointFilterConfig& config);

/// The finite points with their attributes, unorganized (NaN removal).
[[nodiscard]] PointCloud remove_non_finite(const PointCloud& cloud);

/// The points @p kept_indices (ascending) of @p cloud: organized and keep_organized -> same size,
/// the others NaN; otherwise only those, unorganized. Attributes and extra fields follow.
/// @throws InvalidArgument when an index is out of range.
[[nodiscard]] PointCloud extract(const PointCloud& cloud, std::span<const std::size_t> kept_indices,
                                 bool keep_organized);

}  // namespace planemap
