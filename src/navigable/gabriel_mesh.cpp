// The obstacle mesh without the global Delaunay triangulation: the facets delaunay_surface_mesh()
// keeps are exactly the short, not too thin triangles whose open diametral ball holds no other
// point (a Gabriel triangle is a Delaunay facet), and those are found from each point's
// neighbours within the edge bound.
//
// Why the neighbours suffice: a point inside the diametral ball (centre c, radius R) of a triangle
// whose largest angle is at most 90 deg is within R sqrt(2) of one of its vertices, and such a
// triangle with edges <= max_edge has R <= max_edge / sqrt(3), so that point is a neighbour
// (<= 0.82 max_edge) of a vertex. Obtuse triangles' balls reach farther: they are checked against
// the grid cells the ball overlaps.

#include <algorithm>
#include <cmath>
#include <string>

#include "navigable/navigable_detail.hpp"
#include "planemap/error.hpp"

namespace planemap {
namespace navigable_detail {
namespace {

using Scratch = MeshScratch;

// Grid cell keys wrap at 2^21 per axis: two far cells may share a key, which only adds
// candidates that the distance tests then reject.
std::uint64_t grid_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::uint64_t mask = (1ULL << 21U) - 1U;
  return ((static_cast<std::uint64_t>(x) & mask) << 42U) | ((static_cast<std::uint64_t>(y) & mask) << 21U) | (static_cast<std::uint64_t>(z) & mask);
}

Eigen::Vector3i cell_of(const Eigen::Vector3d& p, double h) {
  return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / h)), static_cast<int>(std::floor(p.y() / h)), static_cast<int>(std::floor(p.z() / h)));
}

// The points by grid cell (edge h): (key, index) pairs sorted by key, so that the cells z0..z1 of
// one x-y column are one run.
void index_by_cell(Scratch& s, double h) {
  const auto n = static_cast<std::uint32_t>(s.points.size());
  s.by_cell.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    const Eigen::Vector3i c = cell_of(s.points[i], h);
    s.by_cell.emplace_back(grid_key(c.x(), c.y(), c.z()), i);
  }
  std::sort(s.by_cell.begin(), s.by_cell.end());
}

// Calls f(j) for every point in grid cells (x, y, z0..z1), until f returns true; returns whether it did.
template <typename F>
bool any_in_column(const Scratch& s, std::int64_t x, std::int64_t y, std::int64_t z0, std::int64_t z1, F&& f) {
  const std::uint64_t first = grid_key(x, y, z0), last = grid_key(x, y, z1);
  if (first > last) {  // the keys wrap inside the run: cell by cell
    for (std::int64_t z = z0; z <= z1; ++z)
      if (any_in_column(s, x, y, z, z, f)) return true;
    return false;
  }
  auto it = std::lower_bound(s.by_cell.begin(), s.by_cell.end(), std::make_pair(first, std::uint32_t{0}));
  for (; it != s.by_cell.end() && it->first <= last; ++it)
    if (f(it->second)) return true;
  return false;
}

// Per point, its neighbours within max_edge in increasing index (CSR). A point equal to one of a
// lower index is a duplicate: it gets no neighbours and is nobody's neighbour.
void build_neighbours(Scratch& s, double h) {
  const auto n = static_cast<std::uint32_t>(s.points.size());
  const double max_sq = h * h;
  s.duplicate.assign(n, 0);
  s.begin.assign(n + 1, 0);
  s.neighbours.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::size_t first = s.neighbours.size();
    const Eigen::Vector3i c = cell_of(s.points[i], h);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        (void)any_in_column(s, c.x() + dx, c.y() + dy, c.z() - 1, c.z() + 1, [&](std::uint32_t j) {
          const double d = (s.points[j] - s.points[i]).squaredNorm();
          if (j == i || d > max_sq) return false;
          if (d == 0.0 && j < i) s.duplicate[i] = 1;
          if (d > 0.0) s.neighbours.push_back(j);
          return false;
        });
    if (s.duplicate[i]) s.neighbours.resize(first);
    std::sort(s.neighbours.begin() + static_cast<std::ptrdiff_t>(first), s.neighbours.end());
    s.begin[i + 1] = static_cast<std::uint32_t>(s.neighbours.size());
  }
  // Duplicates out of the lists: they lie on every ball through their twin, never inside.
  std::size_t out = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t b = s.begin[i], e = s.begin[i + 1];
    s.begin[i] = static_cast<std::uint32_t>(out);
    for (std::uint32_t k = b; k < e; ++k)
      if (!s.duplicate[s.neighbours[k]]) s.neighbours[out++] = s.neighbours[k];
  }
  s.begin[n] = static_cast<std::uint32_t>(out);
  s.neighbours.resize(out);
}

struct Ball {
  Eigen::Vector3d centre;
  double radius_sq = 0.0;
};

// The triangle's diametral ball: its circumcircle's centre in its plane and radius.
Ball diametral_ball(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, n = ab.cross(ac);
  const Eigen::Vector3d centre = a + (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2.0 * n.squaredNorm());
  return {centre, (a - centre).squaredNorm()};
}

// Whether a point other than the vertices lies strictly inside the ball; first among the vertices'
// neighbours, then, for an obtuse triangle, in every grid cell the ball overlaps.
bool ball_holds_a_point(const Scratch& s, const std::array<std::uint32_t, 3>& t, const Ball& ball, bool obtuse, double h) {
  const auto inside = [&](std::uint32_t p) {
    return p != t[0] && p != t[1] && p != t[2] && !s.duplicate[p] && (s.points[p] - ball.centre).squaredNorm() < ball.radius_sq;
  };
  for (const std::uint32_t v : t)
    for (std::uint32_t k = s.begin[v]; k < s.begin[v + 1]; ++k)
      if (inside(s.neighbours[k])) return true;
  if (!obtuse) return false;
  const double r = std::sqrt(ball.radius_sq);
  const Eigen::Vector3i lo = cell_of((ball.centre.array() - r).matrix(), h), hi = cell_of((ball.centre.array() + r).matrix(), h);
  const double cells = static_cast<double>(hi.x() - lo.x() + 1) * (hi.y() - lo.y() + 1) * (hi.z() - lo.z() + 1);
  if (cells > static_cast<double>(s.points.size())) {  // a huge ball: every point is cheaper
    for (std::uint32_t p = 0; p < s.points.size(); ++p)
      if (inside(p)) return true;
    return false;
  }
  for (std::int64_t x = lo.x(); x <= hi.x(); ++x)
    for (std::int64_t y = lo.y(); y <= hi.y(); ++y)
      if (any_in_column(s, x, y, lo.z(), hi.z(), inside)) return true;
  return false;
}

// The triangles with i as their smallest vertex: pairs j < k of i's larger neighbours that are
// neighbours of each other, with no angle below min_angle and an empty diametral ball.
void triangles_from(const Scratch& s, std::uint32_t i, double h, double min_sin, TriangleMesh& mesh) {
  const double max_sq = h * h;
  const Eigen::Vector3d& a = s.points[i];
  for (std::uint32_t x = s.begin[i]; x < s.begin[i + 1]; ++x) {
    const std::uint32_t j = s.neighbours[x];
    if (j < i) continue;
    for (std::uint32_t y = x + 1; y < s.begin[i + 1]; ++y) {
      const std::uint32_t k = s.neighbours[y];
      const Eigen::Vector3d &b = s.points[j], &c = s.points[k];
      std::array<double, 3> sq{(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()};
      if (sq[1] > max_sq) continue;
      // Smallest angle from the sides (as delaunay_surface_mesh): sin = 2 area / (two longer sides).
      std::sort(sq.begin(), sq.end());
      const double twice_area = (b - a).cross(c - a).norm();
      if (!(twice_area >= min_sin * std::sqrt(sq[1] * sq[2])) || !(twice_area > 0.0)) continue;
      const std::array<std::uint32_t, 3> t{i, j, k};
      if (ball_holds_a_point(s, t, diametral_ball(a, b, c), sq[2] > sq[0] + sq[1], h)) continue;
      mesh.triangles.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), static_cast<std::int32_t>(k)});
    }
  }
}

}  // namespace

void check_mesh_arguments(const std::vector<Eigen::Vector3d>& points, double max_edge, double min_angle) {
  if (!(max_edge > 0.0) || !std::isfinite(max_edge)) {
    throw InvalidArgument("obstacle mesh: max_edge must be > 0 m, got " + std::to_string(max_edge));
  }
  if (!(min_angle >= 0.0) || min_angle >= 60.0) {
    throw InvalidArgument("obstacle mesh: min_angle_deg must be in [0, 60), got " + std::to_string(min_angle));
  }
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite()) throw InvalidArgument("obstacle mesh: point " + std::to_string(i) + " is not finite");
}

TriangleMesh gabriel_surface_mesh(const std::vector<Eigen::Vector3d>& points, double max_edge, double min_angle, MeshScratch& scratch) {
  check_mesh_arguments(points, max_edge, min_angle);
  TriangleMesh mesh;
  mesh.vertices = points;
  if (points.size() < 3) return mesh;
  // 1. Centred coordinates (map-frame points may be kilometres from the origin).
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  scratch.points.clear();
  for (const Eigen::Vector3d& p : points) scratch.points.push_back(p - centre);
  // 2. Neighbours within the edge bound, through a grid of that edge.
  index_by_cell(scratch, max_edge);
  build_neighbours(scratch, max_edge);
  // 3. The Gabriel triangles, each from its smallest vertex.
  const double min_sin = std::sin(min_angle * M_PI / 180.0);
  for (std::uint32_t i = 0; i < scratch.points.size(); ++i)
    if (!scratch.duplicate[i]) triangles_from(scratch, i, max_edge, min_sin, mesh);
  return mesh;
}

}  // namespace navigable_detail

TriangleMesh gabriel_surface_mesh(const std::vector<Eigen::Vector3d>& points, double max_edge, double min_angle_deg) {
  navigable_detail::MeshScratch scratch;
  return navigable_detail::gabriel_surface_mesh(points, max_edge, min_angle_deg, scratch);
}

}  // namespace planemap
