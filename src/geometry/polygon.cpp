#include "planemap/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "geometry/predicates.hpp"

namespace planemap::geometry {
namespace {

using detail::cross;
using detail::orient2d;
using detail::point_segment_distance;
using detail::segments_intersect;
using detail::touch_at_shared_vertex;
using detail::Vec2;

// Even-odd crossing test (ray towards +x); the caller handles points on the boundary.
bool crossing_number_inside(const Ring2& ring, const Vec2& p) noexcept {
  bool inside = false;
  const std::size_t n = ring.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = ring[i];
    const Vec2& b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

// Exact on-edge test used when no tolerance is given: collinear and within the segment box.
bool on_boundary_exact(const Ring2& ring, const Vec2& p) noexcept {
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = ring[i];
    const Vec2& b = ring[(i + 1) % n];
    if (orient2d(a, b, p) == 0.0 && detail::on_segment_box(a, b, p)) return true;
  }
  return false;
}

// Two consecutive edges p->q->r overlap when r folds back onto p->q (a zero-width spike).
bool folds_back(const Vec2& p, const Vec2& q, const Vec2& r) noexcept {
  return orient2d(p, q, r) == 0.0 && (p - q).dot(r - q) > 0.0;
}

// Whether edges i and j (i < j) of one ring are neighbours sharing a vertex.
bool adjacent_edges(std::size_t i, std::size_t j, std::size_t n) noexcept {
  return j == i + 1 || (i == 0 && j == n - 1);
}

// Axis-aligned bounds of a ring, to skip the ring pairs that cannot meet.
struct Box {
  Vec2 lo;
  Vec2 hi;
};

Box bounds(const Ring2& ring) noexcept {
  Box box{ring.front(), ring.front()};
  for (const Vec2& p : ring) {
    box.lo = box.lo.cwiseMin(p);
    box.hi = box.hi.cwiseMax(p);
  }
  return box;
}

bool boxes_overlap(const Box& a, const Box& b) noexcept {
  return (a.lo.array() <= b.hi.array()).all() && (b.lo.array() <= a.hi.array()).all();
}

// Calls stop(i, j) for the pairs of edges whose bounding boxes overlap (closed boxes), until it
// returns true; edge i of a ring runs from vertex i to i + 1. With @p b null the pairs are those of
// ring a with itself (i < j), else one edge of a (i) and one of b (j). A sweep over the edges sorted
// by their lowest x: O(n log n) plus the overlapping pairs, instead of all n^2 pairs, which made the
// simplicity checks of long hull rings the slowest part of the polygon stage.
template <class Stop>
bool any_overlapping_edges(const Ring2& a, const Ring2* b, Stop&& stop) {
  struct Span {
    double x_lo, x_hi, y_lo, y_hi;
    std::uint32_t index;
    bool of_b;
  };
  std::vector<Span> spans;
  // Between two rings, only the edges of each that overlap the other's box can meet: a hole checked
  // against the outer ring of a ground region with hundreds of holes sorts a few of the outer
  // ring's edges instead of all of them (the simplification of such a polygon took 86-244 ms).
  const auto add_ring = [&](const Ring2& ring, bool of_b, const Box* other) {
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const Vec2& p = ring[i];
      const Vec2& q = ring[(i + 1) % ring.size()];
      const Span span{std::min(p.x(), q.x()), std::max(p.x(), q.x()), std::min(p.y(), q.y()), std::max(p.y(), q.y()),
                      static_cast<std::uint32_t>(i), of_b};
      if (other != nullptr && (span.x_hi < other->lo.x() || span.x_lo > other->hi.x() || span.y_hi < other->lo.y() ||
                               span.y_lo > other->hi.y())) {
        continue;
      }
      spans.push_back(span);
    }
  };
  if (b == nullptr) {
    add_ring(a, false, nullptr);
  } else {
    const Box box_a = bounds(a), box_b = bounds(*b);
    add_ring(a, false, &box_b);
    add_ring(*b, true, &box_a);
  }
  std::sort(spans.begin(), spans.end(), [](const Span& l, const Span& r) { return l.x_lo < r.x_lo; });
  std::vector<const Span*> active;
  for (const Span& span : spans) {
    // Edges ending left of this one's start cannot meet it or any later edge.
    active.erase(std::remove_if(active.begin(), active.end(), [&](const Span* s) { return s->x_hi < span.x_lo; }), active.end());
    for (const Span* other : active) {
      if (other->y_hi < span.y_lo || span.y_hi < other->y_lo) continue;
      if (b == nullptr) {
        if (stop(std::min(other->index, span.index), std::max(other->index, span.index))) return true;
      } else if (other->of_b != span.of_b) {
        const Span* in_a = span.of_b ? other : &span;
        const Span* in_b = span.of_b ? &span : other;
        if (stop(in_a->index, in_b->index)) return true;
      }
    }
    active.push_back(&span);
  }
  return false;
}

// Whether any edge of ring a meets any edge of ring b (closed segments).
bool rings_meet(const Ring2& a, const Ring2& b) {
  return any_overlapping_edges(a, &b, [&](std::size_t i, std::size_t j) {
    return segments_intersect(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()]);
  });
}

// Whether rings a and b cross or share more than isolated vertices.
bool rings_cross(const Ring2& a, const Ring2& b) {
  return any_overlapping_edges(a, &b, [&](std::size_t i, std::size_t j) {
    const Vec2& a0 = a[i];
    const Vec2& a1 = a[(i + 1) % a.size()];
    const Vec2& b0 = b[j];
    const Vec2& b1 = b[(j + 1) % b.size()];
    return segments_intersect(a0, a1, b0, b1) && !touch_at_shared_vertex(a0, a1, b0, b1);
  });
}

// Whether every vertex of @p inner not on @p outer's boundary has classification @p expected.
bool vertices_off_boundary_are(const Ring2& inner, const Ring2& outer, Containment expected) noexcept {
  bool any = false;
  for (const Vec2& p : inner) {
    const Containment c = classify_point(outer, p);
    if (c == Containment::kBoundary) continue;
    if (c != expected) return false;
    any = true;
  }
  // All vertices on the other ring: decide by an edge midpoint instead.
  return any || classify_point(outer, 0.5 * (inner[0] + inner[1])) == expected;
}

// Douglas-Peucker on the open chain ring[first..last] (cyclic indices), marking kept vertices.
void douglas_peucker(const Ring2& ring, std::size_t first, std::size_t last, double tolerance,
                     std::vector<bool>& keep) {
  const std::size_t n = ring.size();
  std::vector<std::pair<std::size_t, std::size_t>> stack{{first, last}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    double worst = -1.0;
    std::size_t worst_index = a;
    for (std::size_t k = (a + 1) % n; k != b; k = (k + 1) % n) {
      const double d = point_segment_distance(ring[k], ring[a], ring[b]);
      if (d > worst) {
        worst = d;
        worst_index = k;
      }
    }
    if (worst > tolerance) {
      keep[worst_index] = true;
      stack.emplace_back(a, worst_index);
      stack.emplace_back(worst_index, b);
    }
  }
}

// Whether a simplified ring can replace rings[index] (rings[0] outer, the rest holes) with the
// polygon still valid by is_valid()'s rules: simple, crossing no other ring, holes inside the
// outer ring and outside each other. Touching at shared vertices stays allowed.
bool acceptable_replacement(const std::vector<Ring2>& rings, std::size_t index, const Ring2& candidate) {
  if (!is_simple(candidate)) return false;
  const Box box = bounds(candidate);
  for (std::size_t k = 0; k < rings.size(); ++k) {
    if (k == index) continue;
    const bool near = boxes_overlap(box, bounds(rings[k]));
    if (near && rings_cross(candidate, rings[k])) return false;
    if (index == 0) {
      if (!vertices_off_boundary_are(rings[k], candidate, Containment::kInside)) return false;
    } else if (k == 0) {
      if (!vertices_off_boundary_are(candidate, rings[0], Containment::kInside)) return false;
    } else if (near && (!vertices_off_boundary_are(candidate, rings[k], Containment::kOutside) ||
                        !vertices_off_boundary_are(rings[k], candidate, Containment::kOutside))) {
      return false;
    }
  }
  return true;
}

}  // namespace

double signed_area(const Ring2& ring) noexcept {
  const std::size_t n = ring.size();
  if (n < 3) return 0.0;
  // Shoelace relative to the first vertex: subtracting it keeps the products small for rings far
  // from the frame origin.
  double twice = 0.0;
  for (std::size_t i = 1; i + 1 < n; ++i) twice += cross(ring[i] - ring[0], ring[i + 1] - ring[0]);
  return 0.5 * twice;
}

double area(const Polygon2& polygon) noexcept {
  double a = std::abs(signed_area(polygon.outer));
  for (const Ring2& hole : polygon.holes) a -= std::abs(signed_area(hole));
  return a;
}

bool is_ccw(const Ring2& ring) noexcept { return signed_area(ring) > 0.0; }

void orient(Polygon2& polygon) {
  if (signed_area(polygon.outer) < 0.0) std::reverse(polygon.outer.begin(), polygon.outer.end());
  for (Ring2& hole : polygon.holes) {
    if (signed_area(hole) > 0.0) std::reverse(hole.begin(), hole.end());
  }
}

Containment classify_point(const Ring2& ring, const Vec2& p, double tolerance) noexcept {
  if (ring.size() < 3) return Containment::kOutside;
  if (tolerance > 0.0 ? distance_to_boundary(ring, p) <= tolerance : on_boundary_exact(ring, p)) {
    return Containment::kBoundary;
  }
  return crossing_number_inside(ring, p) ? Containment::kInside : Containment::kOutside;
}

Containment classify_point(const Polygon2& polygon, const Vec2& p, double tolerance) noexcept {
  const Containment outer = classify_point(polygon.outer, p, tolerance);
  if (outer != Containment::kInside) return outer;
  for (const Ring2& hole : polygon.holes) {
    const Containment in_hole = classify_point(hole, p, tolerance);
    if (in_hole == Containment::kBoundary) return Containment::kBoundary;
    if (in_hole == Containment::kInside) return Containment::kOutside;
  }
  return Containment::kInside;
}

bool contains(const Polygon2& polygon, const Vec2& p, double tolerance) noexcept {
  return classify_point(polygon, p, tolerance) != Containment::kOutside;
}

double distance_to_boundary(const Ring2& ring, const Vec2& p) noexcept {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i) best = std::min(best, point_segment_distance(p, ring[i], ring[(i + 1) % n]));
  return best;
}

bool is_simple(const Ring2& ring) {
  const std::size_t n = ring.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (ring[i] == ring[(i + 1) % n]) return false;
    if (folds_back(ring[i], ring[(i + 1) % n], ring[(i + 2) % n])) return false;
  }
  // Edges that share a vertex are skipped: folds are checked above.
  return !any_overlapping_edges(ring, nullptr, [&](std::size_t i, std::size_t j) {
    return !adjacent_edges(i, j, n) && segments_intersect(ring[i], ring[(i + 1) % n], ring[j], ring[(j + 1) % n]);
  });
}

bool is_simple(const Polygon2& polygon) {
  if (!is_simple(polygon.outer)) return false;
  for (std::size_t h = 0; h < polygon.holes.size(); ++h) {
    const Ring2& hole = polygon.holes[h];
    if (!is_simple(hole) || rings_meet(polygon.outer, hole)) return false;
    if (classify_point(polygon.outer, hole.front()) != Containment::kInside) return false;
    for (std::size_t k = h + 1; k < polygon.holes.size(); ++k) {
      const Ring2& other = polygon.holes[k];
      if (rings_meet(hole, other)) return false;
      // Disjoint rings: nested iff one vertex of one lies inside the other.
      if (classify_point(other, hole.front()) == Containment::kInside) return false;
      if (classify_point(hole, other.front()) == Containment::kInside) return false;
    }
  }
  return true;
}

bool is_valid(const Polygon2& polygon) {
  if (!is_simple(polygon.outer)) return false;
  for (std::size_t h = 0; h < polygon.holes.size(); ++h) {
    const Ring2& hole = polygon.holes[h];
    if (!is_simple(hole) || rings_cross(polygon.outer, hole)) return false;
    if (!vertices_off_boundary_are(hole, polygon.outer, Containment::kInside)) return false;
    for (std::size_t k = h + 1; k < polygon.holes.size(); ++k) {
      const Ring2& other = polygon.holes[k];
      if (rings_cross(hole, other)) return false;
      if (!vertices_off_boundary_are(hole, other, Containment::kOutside)) return false;
      if (!vertices_off_boundary_are(other, hole, Containment::kOutside)) return false;
    }
  }
  return true;
}

bool is_convex_ccw(const Ring2& ring, double tolerance) {
  const std::size_t n = ring.size();
  if (n < 3 || signed_area(ring) <= 0.0) return false;
  double turning = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& prev = ring[(i + n - 1) % n];
    const Vec2& cur = ring[i];
    const Vec2& next = ring[(i + 1) % n];
    const double chord = (next - prev).norm();
    // A reflex vertex of a CCW ring lies left of the chord prev->next; its distance is the dent.
    if (chord > 0.0 && orient2d(prev, next, cur) / chord > tolerance) return false;
    const Vec2 e1 = cur - prev;
    const Vec2 e2 = next - cur;
    if (e1.squaredNorm() > 0.0 && e2.squaredNorm() > 0.0) turning += std::atan2(cross(e1, e2), e1.dot(e2));
  }
  // All left turns can still wind twice (a pentagram); a convex ring turns exactly once.
  return std::abs(turning - 2.0 * std::numbers::pi) < 1e-6;
}

Ring2 convex_hull(const std::vector<Vec2>& points) {
  std::vector<Vec2> sorted = points;
  std::sort(sorted.begin(), sorted.end(),
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  if (sorted.size() < 3) return sorted;
  Ring2 hull(2 * sorted.size());
  std::size_t k = 0;
  // Andrew's monotone chain: lower hull left to right, then upper hull right to left; popping on
  // cross <= 0 drops collinear points.
  for (const Vec2& p : sorted) {
    while (k >= 2 && orient2d(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = sorted.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && orient2d(hull[k - 2], hull[k - 1], sorted[i]) <= 0.0) --k;
    hull[k++] = sorted[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  if (hull.size() < 3) hull.resize(std::min<std::size_t>(hull.size(), 2));
  return hull;
}

Ring2 simplify_ring(const Ring2& ring, double tolerance) {
  const std::size_t n = ring.size();
  if (!(tolerance > 0.0) || n < 4) return ring;
  // Anchor the closed ring at vertex 0 and the vertex farthest from it, then simplify both chains.
  std::size_t far = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if ((ring[i] - ring[0]).squaredNorm() > (ring[far] - ring[0]).squaredNorm()) far = i;
  }
  std::vector<bool> keep(n, false);
  keep[0] = keep[far] = true;
  douglas_peucker(ring, 0, far, tolerance, keep);
  douglas_peucker(ring, far, 0, tolerance, keep);
  if (std::count(keep.begin(), keep.end(), true) < 3) {
    // Everything lies within tolerance of the anchor segment: keep its farthest vertex too.
    std::size_t apex = 1 == far ? 2 % n : 1;
    for (std::size_t i = 1; i < n; ++i) {
      if (i != far && point_segment_distance(ring[i], ring[0], ring[far]) >
                          point_segment_distance(ring[apex], ring[0], ring[far])) {
        apex = i;
      }
    }
    keep[apex] = true;
  }
  Ring2 out;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) out.push_back(ring[i]);
  }
  return out;
}

Polygon2 simplify_polygon(const Polygon2& polygon, double tolerance) {
  std::vector<Ring2> rings;
  rings.reserve(polygon.holes.size() + 1);
  rings.push_back(polygon.outer);
  rings.insert(rings.end(), polygon.holes.begin(), polygon.holes.end());
  if (tolerance > 0.0) {
    for (std::size_t r = 0; r < rings.size(); ++r) {
      double t = tolerance;
      for (int attempt = 0; attempt < 5; ++attempt, t *= 0.5) {
        Ring2 candidate = simplify_ring(rings[r], t);
        if (acceptable_replacement(rings, r, candidate)) {
          rings[r] = std::move(candidate);
          break;
        }
      }
    }
  }
  Polygon2 out;
  out.outer = std::move(rings.front());
  out.holes.assign(std::make_move_iterator(rings.begin() + 1), std::make_move_iterator(rings.end()));
  return out;
}

}  // namespace planemap::geometry
