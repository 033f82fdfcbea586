// The only CGAL translation unit of planemap: a 2D regularized alpha shape and its boundary edges.
// CGAL is compiled once here; everything else in the geometry layer is plain Eigen.

#include <CGAL/Alpha_shape_2.h>
#include <CGAL/Alpha_shape_face_base_2.h>
#include <CGAL/Alpha_shape_vertex_base_2.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/spatial_sort.h>

#include <utility>
#include <vector>

#include "geometry/alpha_shape.hpp"

namespace planemap::geometry::detail {
namespace {

// Exact predicates keep the Delaunay triangulation valid for duplicate and collinear inputs;
// the alpha comparison itself uses double circumradii of centred points.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Alpha_shape_vertex_base_2<Kernel, CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>>;
using FaceBase = CGAL::Alpha_shape_face_base_2<Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
using AlphaShape = CGAL::Alpha_shape_2<Delaunay>;

// The plain triangulation for the direct classification: vertex numbers and an "in the shape"
// flag per face.
using PlainTds = CGAL::Triangulation_data_structure_2<CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>,
                                                      CGAL::Triangulation_face_base_with_info_2<bool, Kernel>>;
using PlainDelaunay = CGAL::Delaunay_triangulation_2<Kernel, PlainTds>;

std::vector<Kernel::Point_2> to_cgal(const std::vector<Eigen::Vector2d>& points) {
  std::vector<Kernel::Point_2> out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& p : points) out.emplace_back(p.x(), p.y());
  return out;
}

// Numbers the finite vertices (duplicates were merged by the triangulation) and records them.
template <typename Triangulation>
std::vector<Eigen::Vector2d> number_vertices(Triangulation& shape) {
  std::vector<Eigen::Vector2d> vertices;
  vertices.reserve(shape.number_of_vertices());
  for (auto v = shape.finite_vertices_begin(); v != shape.finite_vertices_end(); ++v) {
    v->info() = static_cast<int>(vertices.size());
    vertices.emplace_back(v->point().x(), v->point().y());
  }
  return vertices;
}

// Orients a REGULAR edge so that its INTERIOR face is on the left: the vertices ccw(i), cw(i) of
// face f are in f's counter-clockwise order.
std::pair<int, int> oriented_edge(const AlphaShape& shape, const AlphaShape::Edge& edge) {
  AlphaShape::Face_handle face = edge.first;
  int i = edge.second;
  if (shape.classify(face) != AlphaShape::INTERIOR) {
    const AlphaShape::Face_handle opposite = face->neighbor(i);
    i = opposite->index(face);
    face = opposite;
  }
  return {face->vertex(AlphaShape::ccw(i))->info(), face->vertex(AlphaShape::cw(i))->info()};
}

// CGAL::Alpha_shape_2 in REGULARIZED mode: builds the whole alpha spectrum, then lists the
// REGULAR edges for our alpha.
AlphaBoundary boundary_by_alpha_shape_2(const std::vector<Kernel::Point_2>& points, double squared_radius) {
  AlphaShape shape(points.begin(), points.end(), squared_radius, AlphaShape::REGULARIZED);
  AlphaBoundary boundary;
  if (shape.dimension() < 2) return boundary;  // collinear or fewer than 3 distinct points
  boundary.vertices = number_vertices(shape);
  for (auto e = shape.alpha_shape_edges_begin(); e != shape.alpha_shape_edges_end(); ++e) {
    if (shape.classify(*e) == AlphaShape::REGULAR) boundary.edges.push_back(oriented_edge(shape, *e));
  }
  return boundary;
}

// The same shape straight from the Delaunay triangulation: a finite face is INTERIOR exactly when
// its squared circumradius (CGAL's Compute_squared_radius_2, the value Alpha_shape_2 stores as the
// face's alpha) is <= alpha, and a REGULAR edge separates an interior face from a non-interior
// one. Skipping the spectrum (sorted maps over every face, edge and vertex) is ~3x faster.
AlphaBoundary boundary_by_delaunay_faces(std::vector<Kernel::Point_2> points, double squared_radius) {
  // Inserted along a Hilbert curve, each from the last one's face: what the range constructor does,
  // but the curve's splits at the middle of each box rather than its median point take half the
  // sort's time (a quarter of the whole triangulation on the ground's points), for the same triangulation.
  CGAL::spatial_sort(points.begin(), points.end(), Kernel(), CGAL::Hilbert_sort_middle_policy());
  PlainDelaunay dt;
  PlainDelaunay::Face_handle hint;
  for (const Kernel::Point_2& p : points) hint = dt.insert(p, hint)->face();
  AlphaBoundary boundary;
  if (dt.dimension() < 2) return boundary;
  boundary.vertices = number_vertices(dt);
  const auto squared_circumradius = Kernel().compute_squared_radius_2_object();
  for (auto f = dt.all_faces_begin(); f != dt.all_faces_end(); ++f) {
    f->info() = !dt.is_infinite(f) &&
                squared_circumradius(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point()) <= squared_radius;
  }
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    if (!f->info()) continue;
    for (int i = 0; i < 3; ++i) {  // edge opposite vertex i, CCW in f: interior on its left
      if (!f->neighbor(i)->info()) {
        boundary.edges.emplace_back(f->vertex(PlainDelaunay::ccw(i))->info(), f->vertex(PlainDelaunay::cw(i))->info());
      }
    }
  }
  return boundary;
}

}  // namespace

AlphaBoundary regularized_alpha_boundary(const std::vector<Eigen::Vector2d>& points, double squared_radius,
                                         bool use_alpha_shape_2) {
  std::vector<Kernel::Point_2> cgal_points = to_cgal(points);
  return use_alpha_shape_2 ? boundary_by_alpha_shape_2(cgal_points, squared_radius)
                           : boundary_by_delaunay_faces(std::move(cgal_points), squared_radius);
}

}  // namespace planemap::geometry::detail
