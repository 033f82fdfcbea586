// Chaining the directed boundary edges of a regularized alpha shape into simple rings, and grouping
// the rings into polygons with holes.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "geometry/alpha_shape.hpp"
#include "geometry/predicates.hpp"

namespace planemap::geometry::detail {
namespace {

// Clockwise angle in (0, 2 pi] that turns direction a onto direction b.
double clockwise_angle(const Vec2& a, const Vec2& b) noexcept {
  double angle = -std::atan2(cross(a, b), a.dot(b));
  if (angle <= 0.0) angle += 2.0 * std::numbers::pi;
  return angle;
}

// The successor of every directed edge in a walk along the boundary with the interior on the
// left. At a vertex where several components (or a hole and its outer ring) touch, the successor
// is the first outgoing edge clockwise from the reversed incoming edge: the edge that closes the
// same interior wedge, so a walk never crosses over to the other side of a pinch point.
std::vector<int> successor_edges(const AlphaBoundary& boundary) {
  std::vector<std::vector<int>> outgoing(boundary.vertices.size());
  for (std::size_t e = 0; e < boundary.edges.size(); ++e) {
    outgoing[static_cast<std::size_t>(boundary.edges[e].first)].push_back(static_cast<int>(e));
  }
  std::vector<int> next(boundary.edges.size(), -1);
  for (std::size_t e = 0; e < boundary.edges.size(); ++e) {
    const auto [from, to] = boundary.edges[e];
    const auto& candidates = outgoing[static_cast<std::size_t>(to)];
    if (candidates.size() == 1) {
      next[e] = candidates.front();
      continue;
    }
    const Vec2& v = boundary.vertices[static_cast<std::size_t>(to)];
    const Vec2 back = boundary.vertices[static_cast<std::size_t>(from)] - v;
    double best = std::numeric_limits<double>::infinity();
    for (const int c : candidates) {
      const Vec2 out = boundary.vertices[static_cast<std::size_t>(boundary.edges[static_cast<std::size_t>(c)].second)] - v;
      const double angle = clockwise_angle(back, out);
      if (angle < best) {
        best = angle;
        next[e] = c;
      }
    }
  }
  return next;
}

// Splits a closed vertex walk at repeated vertices into rings without repeated vertices (a hole
// touching its outer ring at one vertex comes back as one walk through that vertex twice).
// @p position is scratch space: vertex -> index in the stack, -1 when absent; left all -1.
void split_walk(const std::vector<int>& walk, std::vector<int>& position, std::vector<std::vector<int>>& rings) {
  std::vector<int> stack;
  for (const int v : walk) {
    const int at = position[static_cast<std::size_t>(v)];
    if (at < 0) {
      position[static_cast<std::size_t>(v)] = static_cast<int>(stack.size());
      stack.push_back(v);
      continue;
    }
    // The walk came back to v: the vertices since its first visit close a loop.
    std::vector<int> loop(stack.begin() + at, stack.end());
    for (std::size_t k = 1; k < loop.size(); ++k) position[static_cast<std::size_t>(loop[k])] = -1;
    stack.resize(static_cast<std::size_t>(at) + 1);
    if (loop.size() >= 3) rings.push_back(std::move(loop));
  }
  for (const int v : stack) position[static_cast<std::size_t>(v)] = -1;
  if (stack.size() >= 3) rings.push_back(std::move(stack));
}

// Follows the successor permutation from every unused edge; each orbit is one closed walk.
std::vector<std::vector<int>> chain_rings(const AlphaBoundary& boundary) {
  const std::vector<int> next = successor_edges(boundary);
  std::vector<bool> used(boundary.edges.size(), false);
  std::vector<std::vector<int>> rings;
  std::vector<int> position(boundary.vertices.size(), -1);
  for (std::size_t start = 0; start < boundary.edges.size(); ++start) {
    if (used[start]) continue;
    std::vector<int> walk;
    for (int e = static_cast<int>(start); e >= 0 && !used[static_cast<std::size_t>(e)]; e = next[static_cast<std::size_t>(e)]) {
      used[static_cast<std::size_t>(e)] = true;
      walk.push_back(boundary.edges[static_cast<std::size_t>(e)].first);
    }
    split_walk(walk, position, rings);
  }
  return rings;
}

bool lower(const Vec2& a, const Vec2& b) noexcept { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); }

}  // namespace

std::vector<Polygon2> assemble_polygons(const AlphaBoundary& boundary) {
  std::vector<Polygon2> polygons;
  std::vector<Ring2> holes;
  for (const std::vector<int>& indices : chain_rings(boundary)) {
    Ring2 ring;
    ring.reserve(indices.size());
    for (const int i : indices) ring.push_back(boundary.vertices[static_cast<std::size_t>(i)]);
    // Start at the lowest vertex: simplification anchors there, and the triangulation's face order
    // (which changes with the points triangulated) must not move the result.
    std::rotate(ring.begin(), std::min_element(ring.begin(), ring.end(), lower), ring.end());
    // Interior on the left of every edge: outer boundaries come out CCW, holes CW.
    if (signed_area(ring) > 0.0) {
      polygons.push_back(Polygon2{std::move(ring), {}});
    } else if (signed_area(ring) < 0.0) {
      holes.push_back(std::move(ring));
    }
  }
  // Rings in order of their lowest vertices, for the same reason.
  const auto by_start = [](const Ring2& a, const Ring2& b) { return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(), lower); };
  std::sort(holes.begin(), holes.end(), by_start);
  std::sort(polygons.begin(), polygons.end(), [&](const Polygon2& a, const Polygon2& b) { return by_start(a.outer, b.outer); });
  for (Ring2& hole : holes) {
    // The midpoint of a hole edge lies strictly inside the outer rings around the hole (it is on
    // no other boundary); the smallest such ring is the hole's own (islands nest inside holes).
    const Vec2 probe = 0.5 * (hole[0] + hole[1]);
    Polygon2* owner = nullptr;
    for (Polygon2& candidate : polygons) {
      if (classify_point(candidate.outer, probe) == Containment::kInside &&
          (owner == nullptr || signed_area(candidate.outer) < signed_area(owner->outer))) {
        owner = &candidate;
      }
    }
    if (owner != nullptr) owner->holes.push_back(std::move(hole));
  }
  return polygons;
}

}  // namespace planemap::geometry::detail
