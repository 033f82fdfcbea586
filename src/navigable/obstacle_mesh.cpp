// The obstacle mesh (Section III, eq. 1): the 3D Delaunay triangulation of the obstacle points
// (CGAL), of which the facets that look like the surface are kept. The only CGAL translation unit
// of the navigable layer; the pipeline meshes with gabriel_surface_mesh() (the same facets, found
// locally), this is the reference it is tested and benchmarked against.

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "navigable/navigable_detail.hpp"
#include "planemap/navigable_space.hpp"

namespace planemap {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::int32_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CGAL::Delaunay_triangulation_cell_base_3<Kernel>>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;

// Smallest angle of a triangle from its sides: sin(theta_min) = 2 area / (product of the two longer sides).
double min_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  std::array<double, 3> sides{(b - a).norm(), (c - b).norm(), (a - c).norm()};
  std::sort(sides.begin(), sides.end());
  const double twice_area = (b - a).cross(c - a).norm();
  if (!(sides[1] > 0.0)) return 0.0;
  return std::asin(std::min(1.0, twice_area / (sides[1] * sides[2]))) * 180.0 / M_PI;
}

}  // namespace

TriangleMesh delaunay_surface_mesh(const std::vector<Eigen::Vector3d>& points, double max_edge, double min_angle) {
  navigable_detail::check_mesh_arguments(points, max_edge, min_angle);
  TriangleMesh mesh;
  mesh.vertices = points;
  if (points.size() < 3) return mesh;
  // Centred coordinates: map-frame points may be kilometres from the origin.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  std::vector<std::pair<Delaunay::Point, std::int32_t>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i] - centre;
    input.emplace_back(Delaunay::Point(p.x(), p.y(), p.z()), static_cast<std::int32_t>(i));
  }
  const Delaunay delaunay(input.begin(), input.end());  // spatially sorted insertion; duplicates merge
  const double max_edge_sq = max_edge * max_edge;
  for (auto facet = delaunay.finite_facets_begin(); facet != delaunay.finite_facets_end(); ++facet) {
    const auto& cell = facet->first;
    const int opposite = facet->second;
    std::array<std::int32_t, 3> ids{};
    for (int k = 0; k < 3; ++k) ids[static_cast<std::size_t>(k)] = cell->vertex(Delaunay::vertex_triple_index(opposite, k))->info();
    const Eigen::Vector3d& a = points[static_cast<std::size_t>(ids[0])];
    const Eigen::Vector3d& b = points[static_cast<std::size_t>(ids[1])];
    const Eigen::Vector3d& c = points[static_cast<std::size_t>(ids[2])];
    // Longer edges bridge objects or gaps; non-Gabriel facets are the inner faces of flat
    // tetrahedra (slivers) on a sampled surface; needles carry no surface.
    if ((b - a).squaredNorm() > max_edge_sq || (c - b).squaredNorm() > max_edge_sq || (a - c).squaredNorm() > max_edge_sq) continue;
    if (!delaunay.is_Gabriel(*facet)) continue;
    if (min_angle_deg(a, b, c) < min_angle) continue;
    mesh.triangles.push_back(ids);
  }
  return mesh;
}

}  // namespace planemap
