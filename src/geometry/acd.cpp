#include "geometry/acd.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace planemap::geometry::detail {
namespace {

std::size_t prev_index(std::size_t i, std::size_t n) noexcept { return (i + n - 1) % n; }
std::size_t next_index(std::size_t i, std::size_t n) noexcept { return (i + 1) % n; }

// Unit vectors from ring[i] back to its predecessor (a) and on to its successor (b); the
// interior is the sector swept counter-clockwise from b to a.
std::pair<Vec2, Vec2> edge_units(const Ring2& ring, std::size_t i) noexcept {
  const std::size_t n = ring.size();
  const Vec2 a = (ring[prev_index(i, n)] - ring[i]).normalized();
  const Vec2 b = (ring[next_index(i, n)] - ring[i]).normalized();
  return {a, b};
}

// Marks the ring vertices lying on the convex hull (strict hull vertices, by position, so that
// both copies of a bridge end are marked). Andrew's monotone chain over distinct positions.
std::vector<bool> hull_flags(const Ring2& ring) {
  const std::size_t n = ring.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto less = [&](std::size_t i, std::size_t j) {
    return ring[i].x() < ring[j].x() || (ring[i].x() == ring[j].x() && ring[i].y() < ring[j].y());
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::size_t> unique;  // one representative index per distinct position
  for (const std::size_t i : order) {
    if (unique.empty() || ring[unique.back()] != ring[i]) unique.push_back(i);
  }
  std::vector<std::size_t> hull(2 * unique.size() + 1);
  std::size_t k = 0;
  for (const std::size_t i : unique) {
    while (k >= 2 && orient2d(ring[hull[k - 2]], ring[hull[k - 1]], ring[i]) <= 0.0) --k;
    hull[k++] = i;
  }
  for (std::size_t u = unique.size() - 1, lower = k + 1; u-- > 0;) {
    while (k >= lower && orient2d(ring[hull[k - 2]], ring[hull[k - 1]], ring[unique[u]]) <= 0.0) --k;
    hull[k++] = unique[u];
  }
  std::vector<bool> flags(n, false);
  for (std::size_t h = 0; h < k; ++h) flags[hull[h]] = true;
  for (std::size_t s = 1; s < n; ++s) {  // copies share their representative's flag
    if (ring[order[s]] == ring[order[s - 1]]) flags[order[s]] = flags[order[s - 1]];
  }
  return flags;
}

// Fills the concavities of the chain strictly between a and b and returns its pocket record.
Pocket measure_pocket(const Ring2& ring, std::size_t a, std::size_t b, double length_eps, PocketAnalysis& out) {
  const std::size_t n = ring.size();
  Pocket pocket{a, b, 0.0, 0.0, (ring[a] - ring[b]).norm() <= length_eps};
  const Vec2 bridge = ring[b] - ring[a];
  const double bridge_length = bridge.norm();
  const int id = static_cast<int>(out.pockets.size());
  for (std::size_t k = next_index(a, n); k != b; k = next_index(k, n)) {
    // SL-concavity: straight-line distance to the bridge (Lien & Amato, section 3.1).
    const double c = point_segment_distance(ring[k], ring[a], ring[b]);
    out.concavity[k] = c;
    out.pocket[k] = id;
    pocket.depth = std::max(pocket.depth, c);
    if (!pocket.degenerate) pocket.line_depth = std::max(pocket.line_depth, cross(bridge, ring[k] - ring[a]) / bridge_length);
  }
  return pocket;
}

// Which side of segment [p, q] the edge's bounding box lies on, to skip most edges cheaply.
bool boxes_disjoint(const Vec2& p, const Vec2& q, const Vec2& e0, const Vec2& e1) noexcept {
  return std::max(e0.x(), e1.x()) < std::min(p.x(), q.x()) || std::min(e0.x(), e1.x()) > std::max(p.x(), q.x()) ||
         std::max(e0.y(), e1.y()) < std::min(p.y(), q.y()) || std::min(e0.y(), e1.y()) > std::max(p.y(), q.y());
}

// Whether edge m of ring r ends at one of the vertices (by index) the segment joins.
bool edge_touches(std::size_t r, std::size_t m, std::size_t n, VertexRef v) noexcept {
  return r == v.ring && (m == v.index || next_index(m, n) == v.index);
}

// Whether edge m of ring r blocks the segment [p, q] between vertices from and to.
bool edge_blocks(const Vec2& p, const Vec2& q, std::size_t r, std::size_t m, const Ring2& ring, VertexRef from,
                 VertexRef to) noexcept {
  const std::size_t n = ring.size();
  const Vec2& e0 = ring[m];
  const Vec2& e1 = ring[next_index(m, n)];
  if (boxes_disjoint(p, q, e0, e1) || edge_touches(r, m, n, from) || edge_touches(r, m, n, to)) return false;
  return segments_intersect(p, q, e0, e1) && !touch_at_shared_vertex(p, q, e0, e1);
}

}  // namespace

PocketAnalysis analyse_pockets(const Ring2& ring, double length_eps) {
  const std::size_t n = ring.size();
  PocketAnalysis out;
  out.concavity.assign(n, 0.0);
  out.pocket.assign(n, -1);
  const std::vector<bool> on_hull = hull_flags(ring);
  const auto first = static_cast<std::size_t>(std::find(on_hull.begin(), on_hull.end(), true) - on_hull.begin());
  if (first == n) return out;
  // Walk once around the ring from a hull vertex; every gap between consecutive hull vertices is
  // a pocket whose bridge is the hull edge (or, for coinciding ends, a point).
  std::size_t last = first;
  for (std::size_t step = 1; step <= n; ++step) {
    const std::size_t k = (first + step) % n;
    if (!on_hull[k]) continue;
    if (next_index(last, n) != k) out.pockets.push_back(measure_pocket(ring, last, k, length_eps, out));
    last = k;
  }
  return out;
}

bool is_reflex(const Ring2& ring, std::size_t i) noexcept {
  const auto [a, b] = edge_units(ring, i);
  const double s = cross(b, a);
  if (s < -kAngleEps) return true;
  return std::abs(s) <= kAngleEps && a.dot(b) > 0.0;  // 360 deg spike
}

bool in_cone(const Ring2& ring, std::size_t i, const Vec2& target) noexcept {
  const Vec2 offset = target - ring[i];
  if (offset.squaredNorm() == 0.0) return false;
  const Vec2 d = offset.normalized();
  const auto [a, b] = edge_units(ring, i);
  const double s = cross(b, a);
  if (s > kAngleEps) return cross(b, d) > kAngleEps && cross(d, a) > kAngleEps;  // convex
  if (s < -kAngleEps) return cross(a, d) < -kAngleEps || cross(d, b) < -kAngleEps;  // reflex
  if (a.dot(b) < 0.0) return cross(b, d) > kAngleEps;  // straight: the half-plane on the left
  return std::abs(cross(a, d)) > kAngleEps || a.dot(d) < 0.0;  // spike: all but its own direction
}

bool resolves(const Ring2& ring, std::size_t i, const Vec2& target) noexcept {
  const Vec2 offset = target - ring[i];
  if (offset.squaredNorm() == 0.0) return false;
  const Vec2 d = offset.normalized();
  const auto [a, b] = edge_units(ring, i);
  // Angles b -> d and d -> a (counter-clockwise) are both <= 180 deg.
  return cross(b, d) >= -kAngleEps && cross(d, a) >= -kAngleEps;
}

Vec2 interior_bisector(const Ring2& ring, std::size_t i) noexcept {
  const auto [a, b] = edge_units(ring, i);
  const Vec2 sum = a + b;
  // For a reflex angle a + b points into the exterior wedge; for a spike it is 2a.
  if (sum.squaredNorm() < 1e-24) return Vec2(-b.y(), b.x());  // straight: the left normal
  const Vec2 d = -sum.normalized();
  return is_reflex(ring, i) ? d : Vec2(-d);
}

bool segment_clear(std::span<const Ring2> rings, VertexRef from, VertexRef to) noexcept {
  const Vec2& p = rings[from.ring][from.index];
  const Vec2& q = rings[to.ring][to.index];
  for (std::size_t r = 0; r < rings.size(); ++r) {
    for (std::size_t m = 0; m < rings[r].size(); ++m)
      if (edge_blocks(p, q, r, m, rings[r], from, to)) return false;
  }
  return true;
}

EdgeGrid::EdgeGrid(std::span<const Ring2> rings) : rings_(rings) {
  Eigen::AlignedBox2d box;
  std::size_t num_edges = 0;
  for (const Ring2& ring : rings) {
    for (const Vec2& p : ring) box.extend(p);
    num_edges += ring.size();
  }
  if (num_edges == 0) {
    begin_.assign(2, 0);
    return;
  }
  // About two edges per cell: cells of twice the spacing of the edges spread over the box.
  const Vec2 extent = box.sizes().cwiseMax(1e-9);
  cell_ = std::max(2.0 * std::sqrt(extent.x() * extent.y() / static_cast<double>(num_edges)), 1e-9);
  cell_ = std::max({cell_, extent.x() / 4096.0, extent.y() / 4096.0});
  origin_ = box.min();
  nx_ = static_cast<int>(extent.x() / cell_) + 1;
  ny_ = static_cast<int>(extent.y() / cell_) + 1;
  // Each edge in every cell its box covers: counted, then filled.
  const auto for_each_cell = [&](const Vec2& a, const Vec2& b, auto&& f) {
    const auto [x0, x1] = cell_range(std::min(a.x(), b.x()), std::max(a.x(), b.x()), origin_.x(), nx_);
    const auto [y0, y1] = cell_range(std::min(a.y(), b.y()), std::max(a.y(), b.y()), origin_.y(), ny_);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) f(static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x));
  };
  begin_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) + 1, 0);
  for (const Ring2& ring : rings)
    for (std::size_t m = 0; m < ring.size(); ++m) for_each_cell(ring[m], ring[next_index(m, ring.size())], [&](std::size_t c) { ++begin_[c + 1]; });
  std::partial_sum(begin_.begin(), begin_.end(), begin_.begin());
  edges_.resize(begin_.back());
  std::vector<std::uint32_t> fill(begin_.begin(), begin_.end() - 1);
  for (std::size_t r = 0; r < rings.size(); ++r) {
    const Ring2& ring = rings[r];
    for (std::size_t m = 0; m < ring.size(); ++m) {
      for_each_cell(ring[m], ring[next_index(m, ring.size())],
                    [&](std::size_t c) { edges_[fill[c]++] = {static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(m)}; });
    }
  }
}

std::pair<int, int> EdgeGrid::cell_range(double lo, double hi, double origin, int cells) const noexcept {
  const auto clamp = [&](double v) { return std::clamp(static_cast<int>(std::floor((v - origin) / cell_)), 0, cells - 1); };
  return {clamp(lo), clamp(hi)};
}

bool EdgeGrid::segment_clear(VertexRef from, VertexRef to) const noexcept {
  const Vec2& p = rings_[from.ring][from.index];
  const Vec2& q = rings_[to.ring][to.index];
  const auto [x0, x1] = cell_range(std::min(p.x(), q.x()), std::max(p.x(), q.x()), origin_.x(), nx_);
  const auto [y0, y1] = cell_range(std::min(p.y(), q.y()), std::max(p.y(), q.y()), origin_.y(), ny_);
  // The tests of detail::segment_clear, on the edges of the cells the segment's box covers (an
  // edge in several of them is tested again: the answer does not depend on order or repeats).
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const std::size_t c = static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x);
      for (std::uint32_t k = begin_[c]; k < begin_[c + 1]; ++k) {
        const auto [r, m] = edges_[k];
        if (edge_blocks(p, q, r, m, rings_[r], from, to)) return false;
      }
    }
  }
  return true;
}

std::optional<RayHit> cast_ray(std::span<const Ring2> rings, VertexRef from, const Vec2& direction,
                               double min_distance) noexcept {
  const Vec2& p = rings[from.ring][from.index];
  std::optional<RayHit> best;
  double best_t = std::numeric_limits<double>::infinity();
  for (std::size_t r = 0; r < rings.size(); ++r) {
    const Ring2& ring = rings[r];
    const std::size_t n = ring.size();
    for (std::size_t m = 0; m < n; ++m) {
      if (edge_touches(r, m, n, from)) continue;
      const Vec2& e0 = ring[m];
      const Vec2 e = ring[next_index(m, n)] - e0;
      // Only edges the ray leaves the interior through: the interior is on their left, so the ray
      // crosses them left to right (denom > 0). Of the two copies of a doubled bridge edge this
      // picks the one facing the ray; parallel edges are skipped.
      const double denom = cross(direction, e);
      if (denom <= kAngleEps * e.norm()) continue;
      const double t = cross(e0 - p, e) / denom;
      const double s = cross(e0 - p, direction) / denom;
      if (t <= min_distance || t >= best_t || s < 0.0 || s > 1.0) continue;
      best_t = t;
      best = RayHit{r, m, s, p + t * direction};
    }
  }
  return best;
}

std::pair<Ring2, Ring2> split_ring(const Ring2& ring, std::size_t i, std::size_t j) {
  if (i > j) std::swap(i, j);
  Ring2 first(ring.begin() + static_cast<std::ptrdiff_t>(i), ring.begin() + static_cast<std::ptrdiff_t>(j) + 1);
  Ring2 second(ring.begin() + static_cast<std::ptrdiff_t>(j), ring.end());
  second.insert(second.end(), ring.begin(), ring.begin() + static_cast<std::ptrdiff_t>(i) + 1);
  return {std::move(first), std::move(second)};
}

Ring2 bridge_rings(const Ring2& a, std::size_t ia, const Ring2& b, std::size_t ib) {
  Ring2 out;
  out.reserve(a.size() + b.size() + 2);
  out.insert(out.end(), a.begin(), a.begin() + static_cast<std::ptrdiff_t>(ia) + 1);
  out.insert(out.end(), b.begin() + static_cast<std::ptrdiff_t>(ib), b.end());
  out.insert(out.end(), b.begin(), b.begin() + static_cast<std::ptrdiff_t>(ib) + 1);
  out.insert(out.end(), a.begin() + static_cast<std::ptrdiff_t>(ia), a.end());
  return out;
}

Ring2 clip_half_plane(const Ring2& convex, const Vec2& origin, const Vec2& direction, double offset) {
  const Vec2 unit = direction.normalized();
  const auto side = [&](const Vec2& p) { return cross(unit, p - origin) - offset; };  // >= 0 kept
  Ring2 out;
  const std::size_t n = convex.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& cur = convex[i];
    const Vec2& nxt = convex[next_index(i, n)];
    const double sc = side(cur);
    const double sn = side(nxt);
    if (sc >= 0.0) out.push_back(cur);
    if ((sc >= 0.0) != (sn >= 0.0)) out.push_back(cur + (nxt - cur) * (sc / (sc - sn)));
  }
  return out;
}

Ring2 remove_degenerate_vertices(const Ring2& ring, double length_eps) {
  Ring2 out;
  for (const Vec2& p : ring) {
    if (out.empty() || (p - out.back()).norm() > length_eps) out.push_back(p);
  }
  while (out.size() > 1 && (out.front() - out.back()).norm() <= length_eps) out.pop_back();
  // Drop vertices within length_eps of the chord of their neighbours, until none is left.
  for (bool changed = true; changed && out.size() >= 3;) {
    changed = false;
    for (std::size_t i = 0; i < out.size() && out.size() >= 3; ++i) {
      const Vec2& prev = out[prev_index(i, out.size())];
      const Vec2& next = out[next_index(i, out.size())];
      const double chord = (next - prev).norm();
      if (chord > 0.0 && std::abs(orient2d(prev, next, out[i])) / chord <= length_eps) {
        out.erase(out.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
      }
    }
  }
  return out;
}

}  // namespace planemap::geometry::detail
