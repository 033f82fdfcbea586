#pragma once
/// @file rigid_transform.hpp
/// @brief Least-squares rigid transform between matched points (eq. 5 of the 6D-SLAM paper, solved
/// in closed form by Umeyama / Kabsch), and a RANSAC wrapper robust to wrong matches.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Geometry>

namespace planemap {

/// The rotation and translation T minimising sum_i w_i |T * source_i - target_i|^2 (Umeyama 1991,
/// without scale; the reflection case is corrected). Weights are optional (empty: all 1).
/// @throws InvalidArgument when the sizes differ, fewer than 3 pairs are given, a weight is negative
///         or the sources are degenerate (collinear or coincident: the rotation is not determined).
[[nodiscard]] Eigen::Isometry3d estimate_rigid_transform(std::span<const Eigen::Vector3d> source,
                                                         std::span<const Eigen::Vector3d> target,
                                                         std::span<const double> weights = {});

/// Settings of ransac_rigid_transform(). Defaults suit matched voxel centroids of 1 m voxels.
struct RansacSettings {
  int max_iterations = 500;            ///< Minimal samples (3 pairs each) drawn at most, >= 1.
  double inlier_threshold_m = 0.3;     ///< A pair is an inlier when |T s - t| < this [m], > 0.
  int min_inliers = 6;                 ///< Fewer inliers than this: no transform found, >= 3.
  double confidence = 0.999;           ///< Stop early when this sure of an outlier-free sample, (0, 1).
  std::uint64_t seed = 0;              ///< Same seed, same result.
};

struct RansacResult {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  std::vector<std::size_t> inliers;    ///< Indices of the inlier pairs of the refined transform.
  bool found = false;                  ///< At least min_inliers inliers.
  int iterations = 0;                  ///< Samples drawn.
  double inlier_rmse_m = 0.0;          ///< Over the inliers, after refinement [m].
};

/// RANSAC over the pairs: the best 3-pair sample's transform (most inliers), then refined by
/// estimate_rigid_transform() over its inliers until the inlier set stops changing.
/// Fewer pairs than settings.min_inliers give found = false (not an error).
/// @throws InvalidArgument for sizes that differ or settings out of range.
[[nodiscard]] RansacResult ransac_rigid_transform(std::span<const Eigen::Vector3d> source,
                                                  std::span<const Eigen::Vector3d> target,
                                                  const RansacSettings& settings = {});

}  // namespace planemap
