#include "planemap/concave_hull.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "geometry/alpha_shape.hpp"
#include "planemap/error.hpp"

namespace planemap::geometry {
namespace {

void check_settings(const ConcaveHullSettings& settings) {
  if (!std::isfinite(settings.alpha_radius) || !(settings.alpha_radius > 0.0)) {
    throw InvalidArgument("concave hull: alpha_radius must be finite and > 0 (got " +
                          std::to_string(settings.alpha_radius) + " m)");
  }
  if (!std::isfinite(settings.simplify_tolerance) || settings.simplify_tolerance < 0.0) {
    throw InvalidArgument("concave hull: simplify_tolerance must be finite and >= 0");
  }
  if (!std::isfinite(settings.min_component_area) || settings.min_component_area < 0.0) {
    throw InvalidArgument("concave hull: min_component_area must be finite and >= 0");
  }
}

// Finite points only (a point cloud marks missing returns with NaN).
std::vector<Eigen::Vector2d> finite_points(const std::vector<Eigen::Vector2d>& points) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  std::copy_if(points.begin(), points.end(), std::back_inserter(out),
               [](const Eigen::Vector2d& p) { return p.allFinite(); });
  return out;
}

// Centre of the bounding box: subtracting it before triangulating keeps circumradii of points
// far from the frame origin as precise as those of points near it.
Eigen::Vector2d bounding_box_centre(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d lo = points.front();
  Eigen::Vector2d hi = points.front();
  for (const Eigen::Vector2d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return 0.5 * (lo + hi);
}

void translate(Polygon2& polygon, const Eigen::Vector2d& offset) {
  for (Eigen::Vector2d& p : polygon.outer) p += offset;
  for (Ring2& hole : polygon.holes) {
    for (Eigen::Vector2d& p : hole) p += offset;
  }
}

// Simplification, the area filter and the largest-first order the result promises.
std::vector<Polygon2> finish_components(std::vector<Polygon2> components, const ConcaveHullSettings& settings) {
  std::vector<Polygon2> out;
  out.reserve(components.size());
  for (Polygon2& component : components) {
    if (settings.simplify_tolerance > 0.0) component = simplify_polygon(component, settings.simplify_tolerance);
    if (area(component) >= settings.min_component_area) out.push_back(std::move(component));
  }
  std::stable_sort(out.begin(), out.end(), [](const Polygon2& a, const Polygon2& b) { return area(a) > area(b); });
  return out;
}

}  // namespace

const Polygon2& ConcaveHullResult::boundary() const noexcept {
  static const Polygon2 kEmpty;
  return components.empty() ? kEmpty : components.front();
}

ConcaveHullResult compute_concave_hull(const std::vector<Eigen::Vector2d>& points, const ConcaveHullSettings& settings) {
  check_settings(settings);
  ConcaveHullResult result;
  std::vector<Eigen::Vector2d> centred = finite_points(points);
  result.num_points_used = centred.size();
  if (centred.size() < 3) return result;
  const Eigen::Vector2d centre = bounding_box_centre(centred);
  for (Eigen::Vector2d& p : centred) p -= centre;
  // Only the points the shape needs are triangulated: the same boundary from a fraction of a
  // dense region's points.
  const detail::AlphaBoundary boundary =
      detail::regularized_alpha_boundary(detail::alpha_shape_support(centred, settings.alpha_radius), cgal_alpha(settings.alpha_radius),
                                         settings.method == AlphaShapeMethod::kCgalAlphaShape2);
  std::vector<Polygon2> components = detail::assemble_polygons(boundary);
  for (Polygon2& component : components) translate(component, centre);
  result.components = finish_components(std::move(components), settings);
  return result;
}

ConcaveHullResult compute_concave_hull(const PlaneFrame& frame, const std::vector<Eigen::Vector3d>& points,
                                       const ConcaveHullSettings& settings) {
  return compute_concave_hull(project(frame, points), settings);
}

}  // namespace planemap::geometry
