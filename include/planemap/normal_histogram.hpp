#pragma once
/// @file normal_histogram.hpp
/// @brief The voxel descriptor of the 6D-SLAM paper (Section V): the histogram of dot products of
/// every pair of local normals in a voxel, and the Bhattacharyya distance between two such
/// histograms (eq. 4).

#include <span>
#include <vector>

#include <Eigen/Core>

namespace planemap {

/// Histogram of |n_i . n_j| over every pair i < j of @p normals (unit vectors), in @p bins equal bins
/// over [0, 1], normalised to sum 1 (the paper's Q and V).
/// @note PCA normals carry no sign, so the absolute dot product is used: the descriptor of a surface
///       is then the same from every viewpoint. Fewer than 2 normals give an all-zero histogram.
/// @throws InvalidArgument when @p bins < 1 or a normal is not finite.
[[nodiscard]] std::vector<float> normal_dot_histogram(std::span<const Eigen::Vector3f> normals, int bins);

/// Bhattacharyya distance, eq. 4: 1 - sum_i sqrt(Q_i V_i), in [0, 1] for normalised histograms
/// (0: identical, 1: disjoint supports).
/// @throws InvalidArgument when the sizes differ or either is empty.
[[nodiscard]] double bhattacharyya_distance(std::span<const float> q, std::span<const float> v);

}  // namespace planemap
