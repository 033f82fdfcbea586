#pragma once
/// @file point_to_plane_icp.hpp
/// @brief Scan-to-map ICP on a VoxelMap: point-to-plane on planar voxels (the refinement the 6D-SLAM
/// paper leaves unused), point-to-point to the nearest stored point elsewhere; Gauss-Newton with a
/// Geman-McClure kernel.

#include <cstddef>
#include <span>

#include <Eigen/Geometry>

#include "planemap/voxel_map.hpp"

namespace planemap {

struct IcpSettings {
  int max_iterations = 100;              ///< >= 1.
  double max_correspondence_m = 1.0;     ///< Farther pairs are ignored [m], > 0.
  double kernel_scale_m = 0.3;           ///< Geman-McClure scale [m], > 0.
  double convergence_step = 1e-4;        ///< Stop when the update's norm (rad, m) is below this, > 0.
  bool point_to_plane = true;            ///< false: point-to-point everywhere (KISS-ICP's model).
};

/// What registration found (small_gicp style).
struct RegistrationResult {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  bool converged = false;                ///< The update fell below convergence_step.
  int iterations = 0;
  std::size_t num_correspondences = 0;   ///< Of the last iteration.
  std::size_t num_plane_correspondences = 0;
  double rmse_m = 0.0;                   ///< Of the last iteration's residuals [m].
};

/// Aligns @p source (points in the source frame) to @p target from @p initial_T_target_source.
/// Empty source or map: the initial guess, converged = false.
/// @throws InvalidArgument for settings out of range.
[[nodiscard]] RegistrationResult align_to_voxel_map(std::span<const Eigen::Vector3d> source, const VoxelMap& target,
                                                    const Eigen::Isometry3d& initial_T_target_source,
                                                    const IcpSettings& settings = {});

/// How many points of @p source, under @p T_target_source, lie within @p max_distance_m of a
/// planar voxel's plane of @p target (or of a stored point where no plane is near): the support a
/// pose has in the map, to compare candidate poses.
[[nodiscard]] std::size_t count_supported_points(std::span<const Eigen::Vector3d> source, const VoxelMap& target,
                                                 const Eigen::Isometry3d& T_target_source, double max_distance_m);

}  // namespace planemap
