// The shared-edge refinement of the polygon stage: boundary vertices of neighbouring regions moved
// onto the line where their planes meet (a tread's front edge onto its riser's top edge). An alpha
// hull lies about a cell inside a surface's true edge; between two surfaces that meet, the planes'
// intersection is the edge, far better known than either hull.

#include "pipeline/shared_edges.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

namespace planemap::pipeline_detail {
namespace {

// A neighbour's plane line on a polygon's plane: a point and a unit direction in its 2D frame.
struct Line2 {
  Eigen::Vector2d point, direction;
  [[nodiscard]] double distance(const Eigen::Vector2d& q) const {
    const Eigen::Vector2d d = q - point;
    return std::abs(direction.x() * d.y() - direction.y() * d.x());
  }
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector2d& q) const { return point + direction * direction.dot(q - point); }
};

// The line where the planes of @p a and @p b meet, in @p a's frame; none when they are closer to
// parallel than @p min_sin (the line's position is then ill-conditioned).
std::optional<Line2> intersection_line(const geometry::PlaneFrame& a, const geometry::PlaneFrame& b, double min_sin) {
  const Eigen::Vector3d direction = a.normal.cross(b.normal);
  const double sin2 = direction.squaredNorm();
  if (sin2 < min_sin * min_sin) return std::nullopt;
  // The point of the line nearest the origin: d_a (n_b x dir) + d_b (dir x n_a), over |dir|^2.
  const Eigen::Vector3d point = (a.offset * b.normal.cross(direction) + b.offset * direction.cross(a.normal)) / sin2;
  const Eigen::Vector3d unit = direction / std::sqrt(sin2);
  return Line2{a.to_2d(point), Eigen::Vector2d(a.u.dot(unit), a.v.dot(unit)).normalized()};
}

// A polygon's boundary in 3D (every ring's edges) and its box, for the "near the neighbour" test.
struct Boundary3 {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> edges;
  Eigen::AlignedBox3d box;
};
Boundary3 boundary_3d(const FlatPolygon& flat) {
  Boundary3 out;
  const auto add_ring = [&](const geometry::Ring2& ring) {
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const Eigen::Vector3d p = flat.frame.to_3d(ring[i]), q = flat.frame.to_3d(ring[(i + 1) % ring.size()]);
      out.edges.emplace_back(p, q);
      out.box.extend(p);
    }
  };
  add_ring(flat.polygon.outer);
  for (const geometry::Ring2& hole : flat.polygon.holes) add_ring(hole);
  return out;
}

double distance_to(const Boundary3& boundary, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : boundary.edges) {
    const Eigen::Vector3d ab = b - a;
    const double t = ab.squaredNorm() > 0.0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (p - (a + t * ab)).squaredNorm());
  }
  return std::sqrt(best);
}

// The lines of the neighbours near one vertex: the nearest, and a second one for a corner.
struct VertexLines {
  const Line2* nearest = nullptr;
  const Line2* second = nullptr;
  double nearest_distance = std::numeric_limits<double>::infinity();
};

// Where a vertex goes: onto its nearest line, or to the crossing of its two lines when that is close.
Eigen::Vector2d target(const Eigen::Vector2d& q, const VertexLines& lines, double max_distance) {
  if (lines.second != nullptr) {
    const Line2& a = *lines.nearest;
    const Line2& b = *lines.second;
    const double det = a.direction.x() * b.direction.y() - a.direction.y() * b.direction.x();
    if (std::abs(det) > 0.5) {  // crossing at more than 30 deg: a well-defined corner
      const Eigen::Vector2d d = b.point - a.point;
      const double t = (d.x() * b.direction.y() - d.y() * b.direction.x()) / det;
      const Eigen::Vector2d corner = a.point + t * a.direction;
      if ((corner - q).norm() <= 2.0 * max_distance) return corner;
    }
  }
  return lines.nearest->project(q);
}

// Moves the vertices of @p ring per @p lines (one entry per vertex), then drops vertices that
// landed on their predecessor. Returns how many moved.
std::size_t move_ring(geometry::Ring2& ring, const std::vector<VertexLines>& lines, double max_distance) {
  std::size_t moved = 0;
  geometry::Ring2 out;
  out.reserve(ring.size());
  for (std::size_t i = 0; i < ring.size(); ++i) {
    Eigen::Vector2d q = ring[i];
    if (lines[i].nearest != nullptr) q = target(q, lines[i], max_distance), ++moved;
    if (out.empty() || (q - out.back()).norm() > 1e-9) out.push_back(q);
  }
  if (out.size() > 1 && (out.front() - out.back()).norm() <= 1e-9) out.pop_back();
  ring = std::move(out);
  return moved;
}

}  // namespace

std::size_t refine_shared_edges(std::vector<FlatPolygon>& polygons, const SharedEdgeSettings& settings) {
  if (!settings.enabled || polygons.size() < 2) return 0;
  const double min_sin = std::sin(settings.min_angle_deg * std::numbers::pi / 180.0);
  const double near = 2.0 * settings.max_distance;
  std::vector<Boundary3> boundaries;
  boundaries.reserve(polygons.size());
  for (const FlatPolygon& flat : polygons) boundaries.push_back(boundary_3d(flat));
  // Every polygon's moves are decided on the hulls as they came (the neighbours' boundaries are not
  // the refined ones), so the result does not depend on the regions' order.
  std::vector<geometry::Polygon2> refined(polygons.size());
  std::size_t total = 0;
  for (std::size_t a = 0; a < polygons.size(); ++a) {
    std::vector<Line2> lines;
    std::vector<std::size_t> line_of;  // the neighbour of each line
    Eigen::AlignedBox3d reach = boundaries[a].box;
    reach.min().array() -= near, reach.max().array() += near;
    for (std::size_t b = 0; b < polygons.size(); ++b) {
      if (b == a || !reach.intersects(boundaries[b].box)) continue;
      if (const auto line = intersection_line(polygons[a].frame, polygons[b].frame, min_sin)) lines.push_back(*line), line_of.push_back(b);
    }
    refined[a] = polygons[a].polygon;
    if (lines.empty()) continue;
    std::size_t moved = 0;
    const auto refine_ring = [&](geometry::Ring2& ring) {
      std::vector<VertexLines> near_lines(ring.size());
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Eigen::Vector3d p = polygons[a].frame.to_3d(ring[i]);
        for (std::size_t l = 0; l < lines.size(); ++l) {
          const double distance = lines[l].distance(ring[i]);
          if (distance > settings.max_distance || distance_to(boundaries[line_of[l]], p) > near) continue;
          VertexLines& v = near_lines[i];
          if (distance < v.nearest_distance) v.second = v.nearest, v.nearest = &lines[l], v.nearest_distance = distance;
          else if (v.second == nullptr) v.second = &lines[l];
        }
      }
      moved += move_ring(ring, near_lines, settings.max_distance);
    };
    refine_ring(refined[a].outer);
    for (geometry::Ring2& hole : refined[a].holes) refine_ring(hole);
    const bool rings_kept = refined[a].outer.size() >= 3 &&
                            std::all_of(refined[a].holes.begin(), refined[a].holes.end(), [](const geometry::Ring2& h) { return h.size() >= 3; });
    if (moved == 0 || !rings_kept || !geometry::is_valid(refined[a])) {
      refined[a] = polygons[a].polygon;
      continue;
    }
    total += moved;
  }
  for (std::size_t a = 0; a < polygons.size(); ++a) polygons[a].polygon = std::move(refined[a]);
  return total;
}

}  // namespace planemap::pipeline_detail
