#pragma once
/// @file point_cloud.hpp
/// @brief The point cloud type: what real sensor data carries, kept through I/O.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace planemap {

/// A per-point field that planemap does not interpret (rgb, normal_x, ...), kept as raw bytes so
/// that reading and writing it again is exact.
struct ExtraField {
  std::string name;
  char type = 'F';          ///< PCD type letter: 'F' float, 'I' signed, 'U' unsigned.
  int size = 4;             ///< Bytes per element (1, 2, 4 or 8).
  int count = 1;            ///< Elements per point.
  std::vector<std::uint8_t> data;  ///< size * count bytes per point, native (little) endian.

  [[nodiscard]] std::size_t bytes_per_point() const noexcept {
    return static_cast<std::size_t>(size) * static_cast<std::size_t>(count);
  }
};

/// A point cloud.
///
/// Coordinates are float, relative to a double-precision @ref origin, so that georeferenced data
/// (UTM, 1e6-1e7 m) keeps millimetre precision: the world position of point i is
/// `origin + points[i].cast<double>()`.
///
/// Optional per-point attributes are either empty or hold exactly size() values.
/// An organized cloud (height > 1) stores row-major width x height points; a missing return is a
/// point with NaN coordinates and keeps its place.
///
/// @note Units are metres and seconds. @ref sensor_pose is T_cloud_sensor: the pose of the sensor in
///       the frame of the points (PCD VIEWPOINT).
struct PointCloud {
  std::vector<Eigen::Vector3f> points;       ///< Relative to origin [m]; NaN for no return.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< Added to every point [m].
  std::vector<float> intensity;              ///< Optional, sensor units.
  std::vector<std::uint16_t> ring;           ///< Optional laser/ring index.
  std::vector<float> time;                   ///< Optional, seconds relative to the scan start.
  std::vector<std::int32_t> label;           ///< Optional, e.g. ground-truth or segment id.
  std::vector<ExtraField> extra_fields;      ///< Fields kept but not interpreted.
  std::uint32_t width = 0;                   ///< Points per row (== size() if unorganized).
  std::uint32_t height = 1;                  ///< Rows; 1 if unorganized.
  Eigen::Isometry3d sensor_pose = Eigen::Isometry3d::Identity();  ///< T_cloud_sensor.

  [[nodiscard]] std::size_t size() const noexcept { return points.size(); }
  [[nodiscard]] bool empty() const noexcept { return points.empty(); }
  [[nodiscard]] bool is_organized() const noexcept { return height > 1; }
  [[nodiscard]] bool has_intensity() const noexcept { return !intensity.empty(); }
  [[nodiscard]] bool has_ring() const noexcept { return !ring.empty(); }
  [[nodiscard]] bool has_time() const noexcept { return !time.empty(); }
  [[nodiscard]] bool has_label() const noexcept { return !label.empty(); }

  /// World (origin-added) position of point i, in double precision.
  [[nodiscard]] Eigen::Vector3d world_point(std::size_t i) const {
    return origin + points[i].cast<double>();
  }

  /// Position of the sensor in the frame of the points (relative to origin, like points).
  [[nodiscard]] Eigen::Vector3d sensor_origin() const { return sensor_pose.translation(); }

  /// Number of points whose three coordinates are finite.
  [[nodiscard]] std::size_t count_finite() const noexcept;

  /// Sets width = size(), height = 1 (an unorganized cloud).
  void set_unorganized() noexcept;

  /// Resizes points and every present attribute to n (new attributes default to zero).
  void resize(std::size_t n);

  /// Appends point i of @p other (with its attributes; attributes must match) to this cloud.
  void push_back_from(const PointCloud& other, std::size_t i);

  /// Checks that attribute sizes match size() and width * height == size().
  /// @throws InvalidArgument naming the inconsistent member.
  void check_consistent() const;
};

/// Axis-aligned bounds of the finite points, relative to origin. Empty cloud: min > max.
struct Bounds {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f max = Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity());
  [[nodiscard]] bool valid() const noexcept { return (min.array() <= max.array()).all(); }
};
[[nodiscard]] Bounds compute_bounds(const PointCloud& cloud) noexcept;

/// Indices of the points whose three coordinates are finite, ascending. (Defined once here: the map
/// layer's filters and the city layer's plane extraction both use it, and a binary may link both.)
[[nodiscard]] std::vector<std::size_t> finite_indices(const PointCloud& cloud);

}  // namespace planemap
