// The obstacle mesh without the global Delaunay triangulation: the facets delaunay_surface_mesh()
// keeps are exactly the short, not too thin triangles whose open diametral ball holds no other
// point (a Gabriel triangle is a Delaunay facet), and those are found from each point's
// neighbours within the edge bound.
//
// Why the neighbours suffice: a point inside the diametral ball (centre c, radius R) of a triangle
// whose largest angle is at most 90 deg is within R sqrt(2) of one of its vertices, and such a
// triangle with edges <= max_edge has R <= max_edge / sqrt(3), so that point is a neighbour
// (<= 0.82 max_edge) of a vertex. A point of a ball of radius R <= max_edge / 2 is within 2 R of
// every vertex: a neighbour of the first one. Only the balls of obtuse triangles reach farther
// than the neighbours: those are checked against the grid cells they overlap.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "navigable/navigable_detail.hpp"
#include "regions/neighbour_table.hpp"
#include "planemap/error.hpp"

namespace planemap {
namespace navigable_detail {
namespace {

using Scratch = MeshScratch;

bool cell_less(const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
  if (a.x() != b.x()) return a.x() < b.x();
  if (a.y() != b.y()) return a.y() < b.y();
  return a.z() < b.z();
}

Eigen::Vector3i cell_of(const Scratch& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = ((p - s.lower) / s.cell).array().floor();
  return c.cast<int>();
}

// s.order sorted by cell (x, then y, then z), then input index (its order now): cells packed into
// one 64-bit code (bits per axis from the largest cell @p top) and an LSD radix sort, 11 bits a
// pass, which is stable; std::sort where the codes would not fit in 63 bits.
void sort_cell_points(const Eigen::Vector3i& top, Scratch& s) {
  const auto bits = [](int v) { return static_cast<int>(std::bit_width(static_cast<std::uint32_t>(v))); };
  const int by = bits(top.y()), bz = bits(top.z()), total = bits(top.x()) + by + bz;
  if (total > 63) {
    std::sort(s.order.begin(), s.order.end(), [](const CellPoint& a, const CellPoint& b) {
      return cell_less(a.cell, b.cell) || (a.cell == b.cell && a.input < b.input);
    });
    return;
  }
  s.sort_keys.clear();
  for (const CellPoint& o : s.order) {
    const auto x = static_cast<std::uint64_t>(o.cell.x()), y = static_cast<std::uint64_t>(o.cell.y()), z = static_cast<std::uint64_t>(o.cell.z());
    s.sort_keys.emplace_back((((x << by) | y) << bz) | z, o.input);
  }
  s.sort_buffer.resize(s.sort_keys.size());
  for (int shift = 0; shift < total; shift += 11) {
    std::array<std::uint32_t, 2049> start{};
    for (const auto& k : s.sort_keys) ++start[((k.first >> shift) & 2047U) + 1];
    for (std::size_t d = 1; d < start.size(); ++d) start[d] += start[d - 1];
    for (const auto& k : s.sort_keys) s.sort_buffer[start[(k.first >> shift) & 2047U]++] = k;
    s.sort_keys.swap(s.sort_buffer);
  }
  // Back from the codes.
  const std::uint64_t mask_y = (std::uint64_t{1} << by) - 1U, mask_z = (std::uint64_t{1} << bz) - 1U;
  for (std::size_t k = 0; k < s.sort_keys.size(); ++k) {
    const auto [code, input] = s.sort_keys[k];
    s.order[k] = {Eigen::Vector3i(static_cast<int>(code >> (by + bz)), static_cast<int>((code >> bz) & mask_y), static_cast<int>(code & mask_z)), input};
  }
}

// The points, centred, sorted by grid cell (x, then y, then z: the cells z0..z1 of one x-y column
// are one run) and by input index within a cell. Cells are at least max_edge wide, wider where
// the points spread over more than 2^29 of them.
void sort_by_cell(const std::vector<Eigen::Vector3d>& input, double max_edge, Scratch& s) {
  Eigen::Vector3d lo = input[0], hi = input[0], centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : input) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    centre += p;
  }
  centre /= static_cast<double>(input.size());
  s.lower = lo - centre;
  s.extent = (hi - lo).maxCoeff();
  s.cell = std::max(max_edge, s.extent / static_cast<double>(1 << 29));
  s.order.clear();
  Eigen::Vector3i top = Eigen::Vector3i::Zero();  // the cells are >= 0: lower is the points' minimum
  for (std::uint32_t i = 0; i < input.size(); ++i) {
    s.order.push_back({cell_of(s, input[i] - centre), i});
    top = top.cwiseMax(s.order.back().cell);
  }
  sort_cell_points(top, s);
  s.points.clear();
  s.cells.clear();
  for (const CellPoint& o : s.order) {
    s.points.push_back(input[o.input] - centre);
    s.cells.push_back(o.cell);
  }
}

// Per point (in sorted order), its neighbours within max_edge, ascending (CSR). Each pair is found
// once, from its first point, by sweeping the columns that follow it in cell order (its own
// column past it, the next one in y, and the three next in x) with one forward-only cursor each;
// both ends' lists get it, in one pass over the pairs in order of their first point, which keeps
// every list ascending (a point's earlier neighbours come in before its later ones). A point equal
// to one of a lower input index is a duplicate: no neighbours, nobody's neighbour.
void find_neighbours(Scratch& s, double max_edge) {
  const auto n = static_cast<std::uint32_t>(s.points.size());
  const double max_sq = max_edge * max_edge;
  constexpr std::array<std::array<int, 2>, 5> kForwardColumns{{{0, 0}, {0, 1}, {1, -1}, {1, 0}, {1, 1}}};
  std::array<std::uint32_t, 5> cursor{};
  s.duplicate.assign(n, 0);
  s.pairs.clear();
  for (std::uint32_t m = 0; m < n; ++m) {
    const Eigen::Vector3i& c = s.cells[m];
    for (std::size_t d = 0; d < kForwardColumns.size(); ++d) {
      const Eigen::Vector3i low(c.x() + kForwardColumns[d][0], c.y() + kForwardColumns[d][1], c.z() - 1), high(low.x(), low.y(), c.z() + 1);
      std::uint32_t& t = cursor[d];
      while (t < n && cell_less(s.cells[t], low)) ++t;
      for (std::uint32_t j = std::max(t, m + 1); j < n && !cell_less(high, s.cells[j]); ++j) {
        const double dist = (s.points[j] - s.points[m]).squaredNorm();
        if (dist > max_sq) continue;
        if (dist > 0.0) {
          s.pairs.emplace_back(m, j);
        } else {
          s.duplicate[s.order[j].input < s.order[m].input ? m : j] = 1;
        }
      }
    }
  }
  mirrored_lists(n, s.pairs, s.begin, s.neighbours, s.fill);
}

// Duplicates out of the neighbour lists: they lie on every ball through their twin, never inside.
void drop_duplicates(Scratch& s) {
  const auto n = static_cast<std::uint32_t>(s.points.size());
  std::size_t out = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t b = s.begin[i], e = s.begin[i + 1];
    s.begin[i] = static_cast<std::uint32_t>(out);
    if (s.duplicate[i]) continue;  // its twin is the point: no neighbours
    for (std::uint32_t k = b; k < e; ++k)
      if (!s.duplicate[s.neighbours[k]]) s.neighbours[out++] = s.neighbours[k];
  }
  s.begin[n] = static_cast<std::uint32_t>(out);
  s.neighbours.resize(out);
  // Their coordinates beside them, one array per axis: the ball tests' scans are vectorized.
  for (auto& axis : s.neighbour_xyz) axis.resize(out);
  for (std::size_t k = 0; k < out; ++k)
    for (std::size_t a = 0; a < 3; ++a) s.neighbour_xyz[a][k] = s.points[s.neighbours[k]][static_cast<Eigen::Index>(a)];
}

// A triangle's diametral ball: its circumcircle's centre (in its plane) and radius.
struct Ball {
  Eigen::Vector3d centre;
  double radius_sq = 0.0;
};

// Whether a point other than the vertices lies strictly inside the ball; among the first vertex's
// neighbours when the ball is small (2 R within that vertex's list radius), else among all three
// vertices' and, for a ball that reaches past them (@p beyond), in every grid column it overlaps
// (or among all points, for a ball wider than the cloud or than sqrt(n) columns).
bool ball_holds_a_point(const Scratch& s, const std::array<std::uint32_t, 3>& t, const Ball& ball, bool small, bool beyond) {
  const auto inside = [&](std::uint32_t p) {
    return p != t[0] && p != t[1] && p != t[2] && !s.duplicate[p] && (s.points[p] - ball.centre).squaredNorm() < ball.radius_sq;
  };
  // The vertices' neighbours (no duplicates there): every one tested, without branches.
  for (std::size_t vertex = 0; vertex < (small ? 1U : 3U); ++vertex) {
    const std::uint32_t v = t[vertex];
    unsigned any = 0;  // bitwise on purpose: no branch per neighbour
    const double *x = s.neighbour_xyz[0].data(), *y = s.neighbour_xyz[1].data(), *z = s.neighbour_xyz[2].data();
    const std::uint32_t* ids = s.neighbours.data();
    const double cx = ball.centre.x(), cy = ball.centre.y(), cz = ball.centre.z(), r2 = ball.radius_sq;
    for (std::uint32_t k = s.begin[v]; k < s.begin[v + 1]; ++k) {
      const double dx = x[k] - cx, dy = y[k] - cy, dz = z[k] - cz;
      const std::uint32_t p = ids[k];
      any |= static_cast<unsigned>(dx * dx + dy * dy + dz * dz < r2) & static_cast<unsigned>(p != t[0]) & static_cast<unsigned>(p != t[1]) &
             static_cast<unsigned>(p != t[2]);
    }
    if (any != 0) return true;
  }
  if (!beyond) return false;
  const auto n = static_cast<std::uint32_t>(s.points.size());
  const double r = std::sqrt(ball.radius_sq), columns = std::pow(2.0 * r / s.cell + 1.0, 2.0);
  if (r > s.extent || columns > static_cast<double>(n)) {
    for (std::uint32_t p = 0; p < n; ++p)
      if (inside(p)) return true;
    return false;
  }
  const Eigen::Vector3i lo = cell_of(s, (ball.centre.array() - r).matrix()), hi = cell_of(s, (ball.centre.array() + r).matrix());
  for (int x = lo.x(); x <= hi.x(); ++x) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      const Eigen::Vector3i first(x, y, lo.z()), last(x, y, hi.z());
      auto j = static_cast<std::uint32_t>(std::lower_bound(s.cells.begin(), s.cells.end(), first, cell_less) - s.cells.begin());
      for (; j < n && !cell_less(last, s.cells[j]); ++j)
        if (inside(j)) return true;
    }
  }
  return false;
}

// The triangles with point i (sorted order) as their first vertex: pairs j < k of i's later
// neighbours that are neighbours of each other, with no angle below min_angle and an empty
// diametral ball; stored with their input indices, ascending.
void triangles_from(const Scratch& s, std::uint32_t i, double max_edge, double min_sin, std::vector<Candidate>& candidates, TriangleMesh& mesh) {
  const double max_sq = max_edge * max_edge, min_sin_sq = min_sin * min_sin;
  const bool per_point = !s.reach.empty();
  // An edge's bound: max_edge, or with per-point reaches the smaller of its ends' (squared).
  const auto bound_sq = [&](std::uint32_t p, std::uint32_t q) {
    if (!per_point) return max_sq;
    const double r = std::min(s.reach[p], s.reach[q]);
    return r * r;
  };
  // The radius a point's neighbour list is complete to (squared).
  const auto list_sq = [&](std::uint32_t p) {
    if (!per_point) return max_sq;
    const double r = std::min(max_edge, 2.0 * s.reach[p]);
    return r * r;
  };
  // i's later neighbours that an edge from i may reach, with their offsets from i.
  const Eigen::Vector3d& a = s.points[i];
  candidates.clear();
  for (std::uint32_t x = s.begin[i]; x < s.begin[i + 1]; ++x) {
    const std::uint32_t j = s.neighbours[x];
    if (j < i) continue;
    const Eigen::Vector3d offset = s.points[j] - a;
    const double sq = offset.squaredNorm();
    if (sq <= bound_sq(i, j)) candidates.push_back({j, offset, sq});
  }
  for (std::size_t x = 0; x < candidates.size(); ++x) {
    const auto& [j, ab, ab2] = candidates[x];
    for (std::size_t y = x + 1; y < candidates.size(); ++y) {
      const auto& [k, ac, ac2] = candidates[y];
      const double bc2 = (ac - ab).squaredNorm();
      if (bc2 > bound_sq(j, k)) continue;
      // Smallest angle from the sides (as delaunay_surface_mesh): sin = 2 area / (two longer
      // sides), compared squared; n = twice the area along the normal.
      std::array<double, 3> sq{ab2, bc2, ac2};
      std::sort(sq.begin(), sq.end());
      const Eigen::Vector3d n = ab.cross(ac);
      const double area2 = n.squaredNorm();
      if (!(area2 >= min_sin_sq * sq[1] * sq[2]) || !(area2 > 0.0)) continue;
      const Eigen::Vector3d to_centre = (ac2 * n.cross(ab) + ab2 * ac.cross(n)) / (2.0 * area2);
      const Ball ball{a + to_centre, to_centre.squaredNorm()};
      // R <= half the first vertex's list radius (max_edge, or twice its reach); obtuse.
      const bool small = 4.0 * ball.radius_sq <= list_sq(i), beyond = !small && sq[2] > sq[0] + sq[1];
      if (ball_holds_a_point(s, {i, j, k}, ball, small, beyond)) continue;
      std::array<std::int32_t, 3> ids{static_cast<std::int32_t>(s.order[i].input), static_cast<std::int32_t>(s.order[j].input),
                                      static_cast<std::int32_t>(s.order[k].input)};
      std::sort(ids.begin(), ids.end());
      mesh.triangles.push_back(ids);
    }
  }
}

// Points (a subset of a vertex list, by index) binned in cubes of their search radius, for nearest
// neighbour queries within it.
class PointBins {
 public:
  PointBins(const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::uint32_t>& subset, double radius)
      : subset_(subset), radius_(radius) {
    if (subset.empty()) return;
    lower_ = vertices[subset.front()];
    for (const std::uint32_t i : subset) lower_ = lower_.cwiseMin(vertices[i]);
    std::vector<Eigen::Vector3i> keys(subset.size());
    for (std::size_t k = 0; k < subset.size(); ++k) {
      keys[k] = bin(vertices[subset[k]]);
      if (keys[k].maxCoeff() >= kKeyLimit - 1) return;  // spread over more than 2^20 bins: no neighbours at all
    }
    bins_ = regions_detail::group_by_key(keys);
  }
  /// The nearest binned point to vertex i within the radius whose offset has a negative dot product
  /// with @p side (any, for a zero side), other than i and its duplicates; -1 for none.
  [[nodiscard]] std::int64_t nearest(const std::vector<Eigen::Vector3d>& vertices, std::uint32_t i, const Eigen::Vector3d& side) const {
    if (bins_.first.empty()) return -1;
    const Eigen::Vector3d& p = vertices[i];
    const Eigen::Vector3i c = bin(p);
    const bool any_side = side.squaredNorm() == 0.0;
    double best = radius_ * radius_;
    std::int64_t found = -1;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::int32_t b = bins_.numbering.find(pack_key(Eigen::Vector3i(c.x() + dx, c.y() + dy, c.z() + dz)));
          if (b < 0) continue;
          for (std::int32_t k = bins_.first[static_cast<std::size_t>(b)]; k < bins_.first[static_cast<std::size_t>(b) + 1]; ++k) {
            const std::uint32_t j = subset_[static_cast<std::size_t>(bins_.order[static_cast<std::size_t>(k)])];
            const Eigen::Vector3d offset = vertices[j] - p;
            const double d = offset.squaredNorm();
            if (d > 0.0 && d <= best && (any_side || offset.dot(side) < 0.0)) best = d, found = j;
          }
        }
    return found;
  }

 private:
  [[nodiscard]] Eigen::Vector3i bin(const Eigen::Vector3d& p) const { return ((p - lower_) / radius_).array().floor().cast<int>(); }
  const std::vector<std::uint32_t>& subset_;
  double radius_;
  Eigen::Vector3d lower_ = Eigen::Vector3d::Zero();
  regions_detail::KeyGroups bins_;  // the subset's positions grouped by bin
};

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

// Per point (sorted order), the longest edge it may have: max(min_edge, spacing_ratio x the distance
// to its nearest neighbour), at most max_edge.
void spacing_reach(Scratch& s, double max_edge, const SpacingRule& rule) {
  const auto n = static_cast<std::uint32_t>(s.points.size());
  s.reach.assign(n, rule.min_edge);
  for (std::uint32_t m = 0; m < n; ++m) {
    double nearest = std::numeric_limits<double>::infinity();
    for (std::uint32_t k = s.begin[m]; k < s.begin[m + 1]; ++k) nearest = std::min(nearest, (s.points[s.neighbours[k]] - s.points[m]).squaredNorm());
    if (std::isfinite(nearest)) s.reach[m] = std::min(max_edge, std::max(rule.min_edge, rule.spacing_ratio * std::sqrt(nearest)));
  }
}

// Each neighbour list cut to twice its point's reach (at most max_edge). Still complete for the
// ball tests: a triangle kept under the rule has its longest edge L within the reach of its two
// ends, and its third vertex's reach is at least half of L (the longer of its two edges); a point
// inside the ball of a non-obtuse triangle is within 0.82 L of a vertex, so within twice that
// vertex's reach; the small-ball shortcut is taken only for 2 R within the first vertex's list.
void prune_to_reach(Scratch& s, double max_edge) {
  const auto n = static_cast<std::uint32_t>(s.points.size());
  std::size_t out = 0;
  for (std::uint32_t m = 0; m < n; ++m) {
    const std::uint32_t b = s.begin[m], e = s.begin[m + 1];
    s.begin[m] = static_cast<std::uint32_t>(out);
    const double radius = std::min(max_edge, 2.0 * s.reach[m]), radius_sq = radius * radius;
    for (std::uint32_t k = b; k < e; ++k) {
      if ((s.points[s.neighbours[k]] - s.points[m]).squaredNorm() > radius_sq) continue;
      s.neighbours[out] = s.neighbours[k];
      for (auto& axis : s.neighbour_xyz) axis[out] = axis[k];
      ++out;
    }
  }
  s.begin[n] = static_cast<std::uint32_t>(out);
  s.neighbours.resize(out);
  for (auto& axis : s.neighbour_xyz) axis.resize(out);
}

void extend_boundary_edges(double reach, MeshScratch& scratch, TriangleMesh& mesh) {
  // Vertex indices < 2^31: a packed pair stays below 2^63, as the table's keys must.
  const auto edge_key = [](std::int32_t a, std::int32_t b) {
    return static_cast<std::uint64_t>(std::min(a, b)) << 32U | static_cast<std::uint32_t>(std::max(a, b));
  };
  // 1. How many triangles each edge is in.
  FlatTable<std::int32_t>& uses = scratch.edge_uses;
  uses.reset(3 * mesh.triangles.size() / 2);
  for (const auto& t : mesh.triangles)
    for (std::size_t k = 0; k < 3; ++k) ++*uses.try_emplace(edge_key(t[k], t[(k + 1) % 3]), 0).first;
  // 2. Per edge of one triangle, the strip beyond it: away from the triangle's third vertex.
  const std::size_t num_triangles = mesh.triangles.size();
  for (std::size_t i = 0; i < num_triangles; ++i) {
    const std::array<std::int32_t, 3> t = mesh.triangles[i];
    for (std::size_t k = 0; k < 3; ++k) {
      const std::int32_t ia = t[k], ib = t[(k + 1) % 3];
      if (*uses.find(edge_key(ia, ib)) != 1) continue;
      const Eigen::Vector3d a = mesh.vertices[static_cast<std::size_t>(ia)], b = mesh.vertices[static_cast<std::size_t>(ib)];
      const Eigen::Vector3d along = (b - a).normalized();
      Eigen::Vector3d out = 0.5 * (a + b) - mesh.vertices[static_cast<std::size_t>(t[(k + 2) % 3])];
      out -= out.dot(along) * along;
      if (!(out.squaredNorm() > 0.0)) continue;
      out *= reach / out.norm();
      const auto first = static_cast<std::int32_t>(mesh.vertices.size());
      mesh.vertices.push_back(a + out);
      mesh.vertices.push_back(b + out);
      mesh.triangles.push_back({ia, ib, first + 1});
      mesh.triangles.push_back({ia, first + 1, first});
    }
  }
}

void add_line_strips(std::size_t num_points, double max_edge, double half_width, MeshScratch& scratch, TriangleMesh& mesh,
                     const LongStrips& long_strips) {
  if (num_points < 2) return;
  // 1. The points no triangle holds.
  std::vector<char>& held = scratch.strip_held;
  held.assign(num_points, 0);
  for (const auto& t : mesh.triangles)
    for (const std::int32_t v : t)
      if (static_cast<std::size_t>(v) < num_points) held[static_cast<std::size_t>(v)] = 1;
  std::vector<std::uint32_t>& lone = scratch.strip_lone;
  lone.clear();
  for (std::uint32_t i = 0; i < num_points; ++i)
    if (held[i] == 0) lone.push_back(i);
  std::vector<std::uint32_t> all(num_points);
  std::iota(all.begin(), all.end(), 0U);
  // 2. Each lone point's nearest point within max_edge, and its nearest on the other side; among
  //    the lone points alone, the same up to the long bound, where the spacing rule allows it.
  std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs = scratch.strip_pairs;
  pairs.clear();
  const auto join_along_line = [&](const std::vector<std::uint32_t>& among, double reach, bool is_long) {
    const PointBins bins(mesh.vertices, among, reach);
    // Each lone point's nearest; its distance is the point's spacing (the long strips' rule).
    std::vector<std::int64_t> nearest(num_points, -1);
    std::vector<double> spacing(num_points, 0.0);
    for (const std::uint32_t i : lone) {
      nearest[i] = bins.nearest(mesh.vertices, i, Eigen::Vector3d::Zero());
      if (nearest[i] >= 0) spacing[i] = (mesh.vertices[static_cast<std::size_t>(nearest[i])] - mesh.vertices[i]).norm();
    }
    for (const std::uint32_t i : lone) {
      const std::int64_t first = nearest[i];
      if (first < 0) continue;
      const Eigen::Vector3d side = mesh.vertices[static_cast<std::size_t>(first)] - mesh.vertices[i];
      for (const std::int64_t j : {first, bins.nearest(mesh.vertices, i, side)}) {
        if (j < 0) continue;
        const auto k = static_cast<std::uint32_t>(j);
        if (is_long) {
          const double length = (mesh.vertices[k] - mesh.vertices[i]).norm();
          if (length <= max_edge) continue;  // the short pass's
          if (length > long_strips.spacing_ratio * std::min(spacing[i], spacing[k])) continue;
          if (long_strips.keep && !long_strips.keep(i, k)) continue;
        }
        pairs.emplace_back(std::min(i, k), std::max(i, k));
      }
    }
  };
  join_along_line(all, max_edge, false);
  if (long_strips.max_edge > max_edge) join_along_line(lone, long_strips.max_edge, true);
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  // 3. The strips: across the pair and the direction toward the sensor, so they face it.
  for (const auto& [i, j] : pairs) {
    const Eigen::Vector3d a = mesh.vertices[i], b = mesh.vertices[j];
    Eigen::Vector3d across = (b - a).cross(scratch.input_view[i] + scratch.input_view[j]);
    if (!(across.squaredNorm() > 0.0)) continue;  // seen end-on, or no view direction
    across *= half_width / across.norm();
    // Two halves, each with the pair itself as an edge (so a strip's triangle has both points).
    const auto first = static_cast<std::int32_t>(mesh.vertices.size());
    for (const Eigen::Vector3d& v : {Eigen::Vector3d(a + across), Eigen::Vector3d(b + across), Eigen::Vector3d(b - across), Eigen::Vector3d(a - across)})
      mesh.vertices.push_back(v);
    const auto ia = static_cast<std::int32_t>(i), ib = static_cast<std::int32_t>(j);
    mesh.triangles.push_back({ia, ib, first + 1});
    mesh.triangles.push_back({ia, first + 1, first});
    mesh.triangles.push_back({ia, first + 3, first + 2});
    mesh.triangles.push_back({ia, first + 2, ib});
  }
}

TriangleMesh gabriel_surface_mesh(const std::vector<Eigen::Vector3d>& points, double max_edge, double min_angle, MeshScratch& scratch,
                                  const SpacingRule& rule) {
  check_mesh_arguments(points, max_edge, min_angle);
  TriangleMesh mesh;
  mesh.vertices = points;
  scratch.reach.clear();
  if (points.size() < 3) return mesh;
  // 1. Centred points by grid cell (map-frame points may be kilometres from the origin).
  sort_by_cell(points, max_edge, scratch);
  // 2. Neighbours within the edge bound, duplicates left out; the per-point reach of the spacing rule.
  find_neighbours(scratch, max_edge);
  drop_duplicates(scratch);
  if (rule.spacing_ratio > 0.0) {
    spacing_reach(scratch, max_edge, rule);
    prune_to_reach(scratch, max_edge);
  }
  // 3. The Gabriel triangles, each from its first vertex in cell order.
  const double min_sin = std::sin(min_angle * M_PI / 180.0);
  for (std::uint32_t i = 0; i < scratch.points.size(); ++i)
    if (!scratch.duplicate[i]) triangles_from(scratch, i, max_edge, min_sin, scratch.candidates, mesh);
  return mesh;
}

}  // namespace navigable_detail

TriangleMesh gabriel_surface_mesh(const std::vector<Eigen::Vector3d>& points, double max_edge, double min_angle_deg) {
  navigable_detail::MeshScratch scratch;
  return navigable_detail::gabriel_surface_mesh(points, max_edge, min_angle_deg, scratch);
}

}  // namespace planemap
