#pragma once
/// @file concave_hull.hpp
/// @brief Concave hull of a planar region's points by a 2D regularized alpha shape (CGAL: the
/// REGULARIZED mode of CGAL::Alpha_shape_2, see AlphaShapeMethod), chained into polygons with holes.
///
/// The region's points are projected onto its plane (PlaneFrame) and triangulated (Delaunay).
/// A Delaunay triangle belongs to the shape when its circumradius is at most @ref
/// ConcaveHullSettings::alpha_radius; the regularized shape is the union of those triangles,
/// without dangling edges or isolated points. Its boundary edges are chained into rings: each
/// connected component becomes one Polygon2 (outer ring CCW, holes CW), each ring starting at its
/// lowest vertex (smallest x, then y). Points deep inside a dense region are left out of the
/// triangulation: the shape stays exactly that of all the points (src/geometry/alpha_support.cpp
/// proves it); the ground of a 120k-point head-LIDAR scan is triangulated from 18,913 of its
/// 63,301 samples.
///
/// Alpha: CGAL's parameter is the *squared* radius, alpha_cgal = alpha_radius^2 (see
/// cgal_alpha()). A gap between points wider than 2 * alpha_radius is never bridged, and a
/// triangle of points sampled on a grid of spacing h has circumradius h / sqrt(2), so
/// alpha_radius must exceed ~0.71 h for a grid and ~1.5-2 h for irregular samples to fill the
/// interior. The default (default_alpha_radius()) is 2.5 x the 2 cm map cell = 5 cm: the paper's
/// "alpha tied to the 2 cm octree node size", with margin for missing cells.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "planemap/plane_frame.hpp"
#include "planemap/polygon.hpp"

namespace planemap::geometry {

/// The map cell size the defaults are derived from [m] (the paper's 2 cm octree node).
inline constexpr double kDefaultResolution = 0.02;

/// Alpha radius for a map of cell size @p resolution: @p factor x resolution.
/// @note Units are metres.
[[nodiscard]] constexpr double default_alpha_radius(double resolution = kDefaultResolution,
                                                    double factor = 2.5) noexcept {
  return factor * resolution;
}

/// CGAL's alpha (a squared radius, m^2) for an alpha radius in metres.
[[nodiscard]] constexpr double cgal_alpha(double alpha_radius) noexcept { return alpha_radius * alpha_radius; }

/// How the regularized alpha shape is computed; both give the same shape (tested).
enum class AlphaShapeMethod {
  /// CGAL::Delaunay_triangulation_2, each face kept when CGAL's squared circumradius is <= alpha:
  /// exactly Alpha_shape_2's REGULARIZED rule, without building the whole alpha spectrum (~3x
  /// faster). The default.
  kDelaunayFaces,
  /// CGAL::Alpha_shape_2 in REGULARIZED mode, its REGULAR edges: the reference implementation.
  kCgalAlphaShape2,
};

struct ConcaveHullSettings {
  /// Largest circumradius of a Delaunay triangle kept in the shape [m]; must be > 0. Larger is
  /// smoother and closer to the convex hull, smaller follows the points tighter (and splits
  /// sparse regions apart).
  double alpha_radius = default_alpha_radius();
  /// Douglas-Peucker tolerance applied to every ring [m]; 0 keeps every boundary point. Rings are
  /// kept simple (simplify_polygon()).
  double simplify_tolerance = 0.0;
  /// Components with a smaller area are dropped [m^2].
  double min_component_area = 0.0;
  AlphaShapeMethod method = AlphaShapeMethod::kDelaunayFaces;
};

struct ConcaveHullResult {
  /// Every connected component of the alpha shape, largest area first; each outer ring CCW,
  /// holes CW, each component is_valid(): its rings are simple, and a hole may touch its outer
  /// ring or another hole at single vertices (where alpha-shape triangles meet at a point).
  /// Different components may likewise touch at single vertices.
  std::vector<Polygon2> components;
  std::size_t num_points_used = 0;  ///< Finite input points (duplicates included).

  [[nodiscard]] bool empty() const noexcept { return components.empty(); }
  /// The region's boundary: the largest component, or an empty polygon when there is none.
  [[nodiscard]] const Polygon2& boundary() const noexcept;
};

/// Alpha-shape concave hull of 2D points.
///
/// Degenerate inputs give an empty result (no component), never an exception: fewer than 3
/// distinct points, all points collinear, or an alpha radius too small for any triangle.
/// Duplicate points are merged; non-finite points are skipped.
/// @throws InvalidArgument when alpha_radius is not finite and > 0, or simplify_tolerance /
///         min_component_area is negative or not finite.
/// @note Coordinates in metres. Points are centred internally before triangulation, so large
///       coordinates lose no precision in the circumradius test.
[[nodiscard]] ConcaveHullResult compute_concave_hull(const std::vector<Eigen::Vector2d>& points,
                                                     const ConcaveHullSettings& settings = {});

/// Alpha-shape concave hull of 3D points of one planar region: projects them onto @p frame
/// (orthogonally) and calls the 2D overload. Lift the result with lift(frame, polygon).
[[nodiscard]] ConcaveHullResult compute_concave_hull(const PlaneFrame& frame,
                                                     const std::vector<Eigen::Vector3d>& points,
                                                     const ConcaveHullSettings& settings = {});

}  // namespace planemap::geometry
