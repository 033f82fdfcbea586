#pragma once
// The PCL peer of the planar-region pipeline (benchmarks and reference only; never part of the
// library): optional pcl::VoxelGrid -> pcl::NormalEstimation (KdTree, k nearest) ->
// pcl::RegionGrowing -> per cluster a RANSAC plane (pcl::SACSegmentation), its inliers projected on
// it (pcl::ProjectInliers) and their 2D pcl::ConvexHull as the region's one convex polygon.
// The result is a planemap::RegionsDocument (world frame) plus a region id per input point, so that
// planemap::evaluate_regions scores it exactly as it scores planemap. This header does not include
// PCL: only bench/peers/pcl_planar_regions.cpp does.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planemap/regions.hpp"

namespace planemap_bench {

struct PclPeerSettings {
  double voxel_leaf = 0.0;           ///< > 0: pcl::VoxelGrid with this leaf [m] first (0: every point).
  int normal_k = 50;                 ///< NormalEstimation::setKSearch (PCL's region-growing tutorial: 50).
  int neighbours = 30;               ///< RegionGrowing::setNumberOfNeighbours (tutorial: 30).
  double smoothness_deg = 3.0;       ///< RegionGrowing::setSmoothnessThreshold, in degrees (tutorial: 3).
  double curvature = 1.0;            ///< RegionGrowing::setCurvatureThreshold (tutorial: 1.0).
  int min_cluster_size = 50;         ///< Tutorial: 50.
  int max_cluster_size = 1000000;    ///< Tutorial: 1,000,000.
  double plane_distance = 0.02;      ///< SACSegmentation RANSAC inlier distance [m] (our max_plane_distance).
  int plane_iterations = 100;        ///< SACSegmentation max iterations.
  int min_hull_points = 8;           ///< Clusters with fewer plane inliers get no polygon (as ours).

  [[nodiscard]] std::string describe() const;
};

/// PCL's tutorial parameters ("Region growing segmentation"), as they are.
[[nodiscard]] PclPeerSettings pcl_tutorial_settings();
/// The tutorial's, tuned a little on the four accuracy scenes (see docs/BENCHMARKS.md): 4 deg, clusters >= 200.
[[nodiscard]] PclPeerSettings pcl_tuned_settings();
/// Tuned, after a 2 cm pcl::VoxelGrid: 4 deg, clusters >= 50 (our 50-node minimum at 2 cm).
[[nodiscard]] PclPeerSettings pcl_tuned_voxel_settings();

struct PclPeerResult {
  planemap::RegionsDocument document;  ///< World frame; timings_ms: voxel, normals, growing, hulls, total
                                       ///< (wall ms) and the same with _cpu (this thread's CPU ms).
  std::vector<std::int32_t> labels;    ///< Per input point: region id or -1.
  std::size_t segmented_points = 0;    ///< Points PCL segmented (after the voxel grid, if any).
  std::size_t clusters = 0;            ///< RegionGrowing clusters (regions = those with a hull).
};

/// Runs the peer on @p points (world frame), normals oriented toward @p viewpoint (the sensor).
/// Single-threaded (no OpenMP classes). Labelling the input points is not timed.
[[nodiscard]] PclPeerResult pcl_planar_regions(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& viewpoint,
                                               const PclPeerSettings& settings);

}  // namespace planemap_bench
