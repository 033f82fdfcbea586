#pragma once
/// @file poses.hpp
/// @brief Trajectory files: KITTI pose format (12 numbers per line, row-major 3x4 T_world_sensor) and
/// TUM format (`timestamp tx ty tz qx qy qz qw` per line, T_world_sensor).

#include <filesystem>
#include <vector>

#include <Eigen/Geometry>

namespace planemap {

/// Reads a KITTI pose file. @throws InputError naming the file and line (wrong count of numbers,
/// non-finite values, a rotation that is not orthonormal within 1e-3).
[[nodiscard]] std::vector<Eigen::Isometry3d> read_kitti_poses(const std::filesystem::path& file);

/// Writes poses in KITTI format atomically. @throws OutputError.
void write_kitti_poses(const std::filesystem::path& file, const std::vector<Eigen::Isometry3d>& poses);

/// A TUM trajectory: one timestamp per pose.
struct TumTrajectory {
  std::vector<double> timestamps;          ///< [s]
  std::vector<Eigen::Isometry3d> poses;    ///< T_world_sensor
};

/// Reads a TUM trajectory file (`timestamp tx ty tz qx qy qz qw` per line; blank lines and lines whose
/// first non-blank character is `#` are skipped). The quaternion is normalized.
/// @note Timestamps in seconds, translations in metres.
/// @throws InputError naming the file and line (wrong count of numbers, non-finite values, a quaternion
/// whose norm is not 1 within 1e-3).
[[nodiscard]] TumTrajectory read_tum_poses(const std::filesystem::path& file);

/// Writes poses in TUM format atomically, timestamps with 9 decimals (nanoseconds), the rest with 12
/// significant digits.
/// @throws InvalidArgument when the sizes differ or a timestamp or pose is not finite; OutputError.
void write_tum_poses(const std::filesystem::path& file, const std::vector<Eigen::Isometry3d>& poses,
                     const std::vector<double>& timestamps);

}  // namespace planemap
