#pragma once
/// @file descriptor_matching.hpp
/// @brief Matching of non-planar voxels by their normal-pair histograms (6D-SLAM paper, Section V):
/// minimum Bhattacharyya distance (eq. 4) within a search radius, mutual best matches, ratio test.

#include <vector>

#include <Eigen/Core>

#include "planemap/voxel_map.hpp"

namespace planemap {

struct DescriptorMatchSettings {
  /// Map voxels whose key lies within this distance of the scan voxel's key (per axis) are
  /// candidates [m], >= 0. It bounds the error of the predicted pose the matching can correct.
  double search_radius_m = 1.0;
  double max_distance = 0.3;     ///< Largest Bhattacharyya distance of a match, in (0, 1].
  /// Ratio test: best distance < ratio * second-best distance of the scan voxel, in (0, 1]; 1 = off.
  double ratio = 0.9;
  bool mutual = true;            ///< Keep a match only when each voxel is the other's best.
};

struct VoxelMatch {
  VoxelKey source_key = VoxelKey::Zero();
  VoxelKey target_key = VoxelKey::Zero();
  Eigen::Vector3d source_centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_centroid = Eigen::Vector3d::Zero();
  double distance = 1.0;          ///< Bhattacharyya distance of their descriptors.
};

/// Matches every descriptor voxel of @p source to the descriptor voxels of @p target. Both maps must
/// be in the same frame (the scan under its predicted pose) with the same voxel size, and their
/// geometry up to date (VoxelMap::update_geometry()).
/// @throws InvalidArgument for settings out of range or voxel sizes that differ.
[[nodiscard]] std::vector<VoxelMatch> match_voxel_descriptors(const VoxelMap& source, const VoxelMap& target,
                                                              const DescriptorMatchSettings& settings = {});

}  // namespace planemap
