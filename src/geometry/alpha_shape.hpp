#pragma once
// Internal: the CGAL-facing part of the concave hull, and the chaining of its boundary edges into
// polygons. alpha_shape_cgal.cpp is the only translation unit that includes CGAL.

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "planemap/polygon.hpp"

namespace planemap::geometry::detail {

/// Boundary of a regularized alpha shape: its vertices and directed edges, each edge oriented so
/// that the shape's interior lies on its left.
struct AlphaBoundary {
  std::vector<Eigen::Vector2d> vertices;
  std::vector<std::pair<int, int>> edges;  ///< (from, to) indices into vertices.
};

/// Regularized alpha shape of @p points with CGAL alpha @p squared_radius, by CGAL::Alpha_shape_2
/// (REGULARIZED) or by classifying the CGAL Delaunay faces directly (the same shape, faster).
/// Empty when the points do not span a 2D triangulation.
[[nodiscard]] AlphaBoundary regularized_alpha_boundary(const std::vector<Eigen::Vector2d>& points,
                                                       double squared_radius, bool use_alpha_shape_2);

/// The points of @p points that the regularized alpha shape of radius @p alpha_radius needs: its
/// boundary edges are exactly those of all of @p points (alpha_support.cpp says why). Keeps every
/// point within about alpha_radius of a gap in the points and about one per square of 1.06
/// alpha_radius deeper inside; all of @p points when they are fewer than 512 or spread too thinly
/// for the grid.
[[nodiscard]] std::vector<Eigen::Vector2d> alpha_shape_support(const std::vector<Eigen::Vector2d>& points,
                                                               double alpha_radius);

/// Chains boundary edges into closed rings and groups them into polygons: CCW rings are outer
/// boundaries, CW rings holes of the smallest outer ring that encloses them. Each ring starts at
/// its lowest vertex (smallest x, then y), whatever the order of the edges.
[[nodiscard]] std::vector<Polygon2> assemble_polygons(const AlphaBoundary& boundary);

}  // namespace planemap::geometry::detail
