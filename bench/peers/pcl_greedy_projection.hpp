#pragma once
// The PCL peer of the obstacle mesh (benchmarks and reference only; never part of the library):
// pcl::NormalEstimation (KdTree, k nearest) -> pcl::GreedyProjectionTriangulation on the points
// with their normals. This header does not include PCL: only bench/peers/pcl_greedy_projection.cpp does.

#include <vector>

#include <Eigen/Core>

#include "planemap/navigable_space.hpp"

namespace planemap_bench {

struct PclGreedySettings {
  int normal_k = 20;                  ///< NormalEstimation::setKSearch.
  double search_radius = 0.09;        ///< setSearchRadius: the longest edge [m] (our mesh_max_edge).
  double mu = 2.5;                    ///< setMu: edges up to mu times the nearest neighbour's distance (PCL tutorial: 2.5).
  int max_neighbours = 100;           ///< setMaximumNearestNeighbors (tutorial: 100).
  double max_surface_angle_deg = 45;  ///< setMaximumSurfaceAngle (tutorial: 45 deg).
  double min_angle_deg = 10;          ///< setMinimumAngle (tutorial: 10 deg).
  double max_angle_deg = 120;         ///< setMaximumAngle (tutorial: 120 deg).
};

/// The triangles of PCL's greedy projection triangulation of @p points (vertices: the points, in order).
[[nodiscard]] planemap::TriangleMesh pcl_greedy_projection(const std::vector<Eigen::Vector3d>& points, const PclGreedySettings& settings = {});

}  // namespace planemap_bench
