#include "planemap/convex_decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
#include <string>

#include "geometry/acd.hpp"
#include "planemap/error.hpp"

namespace planemap::geometry {
namespace {

using detail::PocketAnalysis;
using detail::Vec2;
using detail::VertexRef;

// Scale-dependent constants of one decomposition.
struct Context {
  ConvexDecompositionSettings settings;
  double diameter = 1.0;    // D: bounding-box diagonal of the input [m]
  double length_eps = 0.0;  // numerical length tolerance, 1e-12 D [m]
  double threshold = 0.0;   // max(tau, length_eps): deeper pockets are cut [m]
};

void check_settings(const ConvexDecompositionSettings& s) {
  const auto bad = [](double v) { return !std::isfinite(v) || v < 0.0; };
  if (bad(s.concavity_tolerance)) {
    throw InvalidArgument("convex decomposition: concavity_tolerance must be finite and >= 0 (got " +
                          std::to_string(s.concavity_tolerance) + " m)");
  }
  if (bad(s.concavity_weight) || bad(s.distance_weight)) {
    throw InvalidArgument("convex decomposition: concavity_weight and distance_weight must be finite and >= 0");
  }
}

// Drops repeated consecutive vertices (and a repeated closing vertex); rings that keep fewer
// than 3 vertices or no area are degenerate and come back empty.
Ring2 clean_ring(const Ring2& ring) {
  Ring2 out;
  for (const Vec2& p : ring) {
    if (p.allFinite() && (out.empty() || p != out.back())) out.push_back(p);
  }
  while (out.size() > 1 && out.front() == out.back()) out.pop_back();
  if (out.size() < 3 || signed_area(out) == 0.0) out.clear();
  return out;
}

// The input as the algorithm wants it: outer CCW, holes CW, no degenerate rings.
Polygon2 clean_polygon(const Polygon2& polygon) {
  Polygon2 out{clean_ring(polygon.outer), {}};
  if (out.outer.empty()) return out;
  for (const Ring2& hole : polygon.holes) {
    Ring2 h = clean_ring(hole);
    if (!h.empty()) out.holes.push_back(std::move(h));
  }
  orient(out);
  return out;
}

Context make_context(const Polygon2& polygon, const ConvexDecompositionSettings& settings) {
  Vec2 lo = polygon.outer.front();
  Vec2 hi = lo;
  for (const Vec2& p : polygon.outer) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Context ctx{settings, (hi - lo).norm(), 0.0, 0.0};
  ctx.length_eps = 1e-12 * ctx.diameter;
  ctx.threshold = std::max(settings.concavity_tolerance, ctx.length_eps);
  return ctx;
}

// Lien & Amato's cut score: prefer ends that are themselves concave, and short cuts.
double cut_score(const Context& ctx, double concavity_of_end, double length) {
  return (1.0 + ctx.settings.concavity_weight * concavity_of_end / ctx.diameter) /
         (ctx.settings.distance_weight + length / ctx.diameter);
}

// A possible end of a cut, with Lien & Amato's score; resolving ends come first.
struct Candidate {
  VertexRef end;
  double score = 0.0;
  bool resolving = false;
};

// Ends on ring @p target for a cut from @p from: in the interior angle at both ends, not a
// neighbour of from, not at from's position. Sorted best first.
std::vector<Candidate> cut_candidates(std::span<const Ring2> rings, VertexRef from, std::size_t target,
                                      const std::vector<double>& concavity, const Context& ctx, bool must_resolve) {
  const Ring2& src = rings[from.ring];
  const Vec2& p = src[from.index];
  const Ring2& dst = rings[target];
  const std::size_t n = dst.size();
  std::vector<Candidate> out;
  for (std::size_t x = 0; x < n; ++x) {
    if (target == from.ring && (x == from.index || (x + 1) % n == from.index || (from.index + 1) % n == x)) continue;
    const double length = (dst[x] - p).norm();
    if (length <= ctx.length_eps || !detail::in_cone(src, from.index, dst[x]) || !detail::in_cone(dst, x, p)) continue;
    const bool resolving = detail::resolves(src, from.index, dst[x]);
    if (must_resolve && !resolving) continue;
    out.push_back({{target, x}, cut_score(ctx, concavity[x], length), resolving});
  }
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) {
    return a.resolving != b.resolving ? a.resolving : a.score > b.score;
  });
  return out;
}

// The best candidate whose segment crosses no boundary (visibility is the expensive test, so it
// runs in score order and stops at the first success).
std::optional<VertexRef> first_clear(std::span<const Ring2> rings, VertexRef from, const std::vector<Candidate>& candidates) {
  // A hole in a ground region with hundreds of others tried ~100 candidates against ~4,000 edges
  // each: past a few candidates the edges are bucketed once (the same answers).
  constexpr std::size_t kGridAfter = 8;
  std::optional<detail::EdgeGrid> grid;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const VertexRef end = candidates[k].end;
    if (k == kGridAfter) grid.emplace(rings);
    if (grid ? grid->segment_clear(from, end) : detail::segment_clear(rings, from, end)) return end;
  }
  return std::nullopt;
}

// The edge running opposite to edge m of @p ring (the other side of a doubled bridge edge), if any.
std::optional<std::size_t> twin_edge(const Ring2& ring, std::size_t m) {
  const std::size_t n = ring.size();
  for (std::size_t t = 0; t < n; ++t) {
    if (t != m && ring[t] == ring[(m + 1) % n] && ring[(t + 1) % n] == ring[m]) return t;
  }
  return std::nullopt;
}

// Turns a ray hit into a vertex: the edge end it is (numerically) at, or a new Steiner vertex
// inserted into the edge - and into its twin when the edge is one side of a doubled bridge, so
// the cut ends at a vertex of both sides. Indices of @p from shift with insertions before it.
VertexRef vertex_at_hit(std::vector<Ring2>& rings, const detail::RayHit& hit, VertexRef& from, const Context& ctx,
                        bool& inserted) {
  Ring2& ring = rings[hit.ring];
  const std::size_t next = (hit.edge + 1) % ring.size();
  const double edge_length = (ring[next] - ring[hit.edge]).norm();
  if (hit.along * edge_length <= ctx.length_eps) return {hit.ring, hit.edge};
  if ((1.0 - hit.along) * edge_length <= ctx.length_eps) return {hit.ring, next};
  std::vector<std::size_t> positions{hit.edge + 1};  // insertion indices, before any insertion
  if (const auto twin = twin_edge(ring, hit.edge)) positions.push_back(*twin + 1);
  std::sort(positions.rbegin(), positions.rend());  // back to front: earlier indices stay valid
  std::size_t at = hit.edge + 1;
  for (const std::size_t pos : positions) {
    ring.insert(ring.begin() + static_cast<std::ptrdiff_t>(pos), hit.point);
    if (from.ring == hit.ring && from.index >= pos) ++from.index;
    if (pos < at) ++at;
  }
  inserted = true;
  return {hit.ring, at};
}

// The fallback cut of the paper's Fig. 8: along the bisector of the angle at @p from to the
// first boundary point. Returns the (possibly new) end, after checking the cut is a valid diagonal.
std::optional<VertexRef> bisector_cut(std::vector<Ring2>& rings, VertexRef& from, const Context& ctx,
                                      bool& steiner) {
  const Vec2 direction = detail::interior_bisector(rings[from.ring], from.index);
  const auto hit = detail::cast_ray(rings, from, direction, ctx.length_eps);
  if (!hit || (hit->ring == from.ring && rings.size() > 1)) return std::nullopt;  // a hole cannot bridge to itself
  const VertexRef end = vertex_at_hit(rings, *hit, from, ctx, steiner);
  const Ring2& src = rings[from.ring];
  const Ring2& dst = rings[end.ring];
  const std::size_t n = dst.size();
  if (end.ring == from.ring && (end.index == from.index || (end.index + 1) % n == from.index ||
                                (from.index + 1) % n == end.index)) {
    return std::nullopt;
  }
  if (!detail::in_cone(src, from.index, dst[end.index]) || !detail::in_cone(dst, end.index, src[from.index]) ||
      !detail::segment_clear(rings, from, end)) {
    return std::nullopt;
  }
  return end;
}

// The notch to cut next: the deepest reflex vertex of a pocket deeper than the threshold
// (pockets hanging off a single hull point - holes not yet cut open - always come first).
std::optional<std::size_t> deepest_notch(const Ring2& ring, const PocketAnalysis& pa, const Context& ctx) {
  std::optional<std::size_t> best;
  double best_key = -1.0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    if (pa.pocket[i] < 0) continue;
    const detail::Pocket& pocket = pa.pockets[static_cast<std::size_t>(pa.pocket[i])];
    if (!pocket.degenerate && pocket.depth <= ctx.threshold) continue;
    if (!detail::is_reflex(ring, i)) continue;
    const double key = pocket.degenerate ? std::numeric_limits<double>::max() : pa.concavity[i];
    if (key > best_key) {
      best_key = key;
      best = i;
    }
  }
  return best;
}

// Splits @p ring at notch r by Lien & Amato's scored diagonal, else by the bisector cut.
std::optional<std::pair<Ring2, Ring2>> cut_at_notch(const Ring2& ring, std::size_t r, const PocketAnalysis& pa,
                                                    const Context& ctx, ConvexDecompositionResult& out) {
  std::vector<Ring2> rings{ring};
  VertexRef from{0, r};
  std::optional<VertexRef> end = first_clear(rings, from, cut_candidates(rings, from, 0, pa.concavity, ctx, true));
  bool steiner = false;
  if (!end) end = bisector_cut(rings, from, ctx, steiner);
  if (!end || !detail::resolves(rings[0], from.index, rings[0][end->index])) return std::nullopt;
  auto parts = detail::split_ring(rings[0], from.index, end->index);
  if (signed_area(parts.first) <= 0.0 || signed_area(parts.second) <= 0.0) return std::nullopt;
  ++out.num_cuts;
  if (steiner) ++out.num_steiner_points;
  return parts;
}

// A half-plane: the points left of the directed line through origin along direction, moved
// left by offset.
struct HalfPlane {
  Vec2 origin;
  Vec2 direction;
  double offset = 0.0;
};

// Half-planes that each exclude a whole pocket (the region between its chain and its bridge):
// the line parallel to the bridge through the deepest vertex, and the supporting line of every
// inner edge of the pocket's convex hull. The pocket lies inside its hull, so each works.
std::vector<HalfPlane> pocket_half_planes(const Ring2& ring, const detail::Pocket& pocket) {
  const Vec2& a = ring[pocket.a];
  const Vec2& b = ring[pocket.b];
  std::vector<HalfPlane> planes{{a, b - a, pocket.line_depth}};
  std::vector<Vec2> points{a, b};
  for (std::size_t k = (pocket.a + 1) % ring.size(); k != pocket.b; k = (k + 1) % ring.size()) points.push_back(ring[k]);
  const Ring2 hull = convex_hull(points);  // CCW, its edge a -> b is the bridge
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec2& u = hull[i];
    const Vec2& v = hull[(i + 1) % hull.size()];
    if (!(u == a && v == b)) planes.push_back({v, u - v, 0.0});  // keep the side away from the pocket
  }
  return planes;
}

// Replaces a final (approximately convex) ring by a convex polygon inside it: its convex hull
// clipped, pocket by pocket (deepest first), by the excluding half-plane that keeps the most
// area. Every pocket is cut away, so no point of the result is outside the ring; the loss per
// pocket is at most the slab of the pocket's depth (<= tau) along its bridge.
void emit_inner_approximation(const Ring2& ring, const PocketAnalysis& pa, const Context& ctx,
                              ConvexDecompositionResult& out) {
  std::vector<const detail::Pocket*> pockets;
  for (const detail::Pocket& pocket : pa.pockets) {
    if (pocket.degenerate) {  // no half-plane removes a hole hanging off one hull point
      ++out.num_dropped;
      return;
    }
    if (pocket.line_depth > ctx.length_eps) pockets.push_back(&pocket);
  }
  std::sort(pockets.begin(), pockets.end(), [](const auto* x, const auto* y) { return x->line_depth > y->line_depth; });
  Ring2 piece = convex_hull(ring);
  for (const detail::Pocket* pocket : pockets) {
    Ring2 best;
    double best_area = -1.0;
    for (const HalfPlane& h : pocket_half_planes(ring, *pocket)) {
      Ring2 clipped = detail::clip_half_plane(piece, h.origin, h.direction, h.offset);
      const double a = signed_area(clipped);
      if (a > best_area) {
        best_area = a;
        best = std::move(clipped);
      }
    }
    piece = std::move(best);
  }
  piece = detail::remove_degenerate_vertices(piece, ctx.length_eps);
  if (piece.size() < 3 || signed_area(piece) <= ctx.length_eps * ctx.diameter) {
    ++out.num_dropped;
    return;
  }
  out.pieces.push_back(std::move(piece));
}

// Lien & Amato's recursion as a work list: cut the deepest notch while a pocket is deeper than
// tau, emit the inner approximation otherwise. Each cut resolves one notch, so the cut budget
// (a guard against numerical loops) is never reached by valid input.
void decompose_ring(Ring2 ring, const Context& ctx, ConvexDecompositionResult& out) {
  std::size_t budget = 4 * ring.size() + 64;
  std::vector<Ring2> work;
  work.push_back(std::move(ring));
  while (!work.empty()) {
    Ring2 current = std::move(work.back());
    work.pop_back();
    const PocketAnalysis pa = detail::analyse_pockets(current, ctx.length_eps);
    const std::optional<std::size_t> notch = deepest_notch(current, pa, ctx);
    if (notch && budget > 0) {
      --budget;
      if (auto parts = cut_at_notch(current, *notch, pa, ctx, out)) {
        work.push_back(std::move(parts->first));
        work.push_back(std::move(parts->second));
        continue;
      }
    }
    emit_inner_approximation(current, pa, ctx, out);
  }
}

// Depth of every vertex of every hole below the boundary of the outer ring's convex hull: the
// concavity of hole vertices (Lien & Amato, section 5).
std::vector<std::vector<double>> hole_depths(const std::vector<Ring2>& rings) {
  const Ring2 hull = convex_hull(rings[0]);
  std::vector<std::vector<double>> depths(rings.size());
  for (std::size_t k = 1; k < rings.size(); ++k) {
    for (const Vec2& p : rings[k]) depths[k].push_back(distance_to_boundary(hull, p));
  }
  return depths;
}

// Joins hole rings[hole] at vertex h to the ring it is bridged to (the outer ring, else another
// hole); the hole's ring is removed.
void apply_bridge(std::vector<Ring2>& rings, std::size_t hole, std::size_t h, VertexRef end) {
  rings[end.ring] = detail::bridge_rings(rings[end.ring], end.index, rings[hole], h);
  rings.erase(rings.begin() + static_cast<std::ptrdiff_t>(hole));
}

// Tries to bridge hole rings[hole] from its vertex h: to the best visible outer vertex, else to a
// vertex of another hole (merging the two holes), else along h's bisector.
bool bridge_from(std::vector<Ring2>& rings, std::size_t hole, std::size_t h, const std::vector<double>& outer_concavity,
                 const std::vector<std::vector<double>>& depths, const Context& ctx) {
  VertexRef from{hole, h};
  if (auto end = first_clear(rings, from, cut_candidates(rings, from, 0, outer_concavity, ctx, false))) {
    apply_bridge(rings, hole, h, *end);
    return true;
  }
  std::vector<Candidate> others;
  for (std::size_t k = 1; k < rings.size(); ++k) {
    if (k == hole) continue;
    const auto c = cut_candidates(rings, from, k, depths[k], ctx, false);
    others.insert(others.end(), c.begin(), c.end());
  }
  std::sort(others.begin(), others.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  if (auto end = first_clear(rings, from, others)) {
    apply_bridge(rings, hole, h, *end);
    return true;
  }
  std::vector<Ring2> trial = rings;  // the bisector cut may insert a Steiner vertex
  bool steiner = false;
  const std::optional<VertexRef> end = bisector_cut(trial, from, ctx, steiner);
  if (!end) return false;
  rings = std::move(trial);
  apply_bridge(rings, hole, from.index, *end);
  return true;
}

// A hole vertex at the same position as a vertex of another ring: the rings touch there.
struct Touch {
  VertexRef hole;   // on a hole (ring >= 1)
  VertexRef other;  // on the ring it touches, the copy whose angle holds the hole's wedge
};

// Finds a hole touching the outer ring (preferred) or another hole at a shared vertex. Touching
// rings must be merged at that vertex: bridged anywhere else, each ring's angle at the touch
// point would ignore the other ring and the pieces would overlap.
std::optional<Touch> find_touch(const std::vector<Ring2>& rings) {
  struct Entry {
    Vec2 p;
    VertexRef v;
  };
  std::vector<Entry> entries;
  for (std::size_t r = 0; r < rings.size(); ++r) {
    for (std::size_t i = 0; i < rings[r].size(); ++i) entries.push_back({rings[r][i], {r, i}});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.p.x() < b.p.x() || (a.p.x() == b.p.x() && (a.p.y() < b.p.y() || (a.p.y() == b.p.y() && a.v.ring < b.v.ring)));
  });
  std::optional<Touch> best;
  for (std::size_t lo = 0, hi = 0; lo < entries.size(); lo = hi) {
    while (hi < entries.size() && entries[hi].p == entries[lo].p) ++hi;
    for (std::size_t h = lo; h < hi; ++h) {  // a hole vertex here, against every other ring's copy
      const VertexRef hv = entries[h].v;
      if (hv.ring == 0) continue;
      const Ring2& hole = rings[hv.ring];
      const Vec2& wedge_a = hole[(hv.index + hole.size() - 1) % hole.size()];
      const Vec2& wedge_b = hole[(hv.index + 1) % hole.size()];
      for (std::size_t o = lo; o < hi; ++o) {
        const VertexRef ov = entries[o].v;
        if (ov.ring == hv.ring || !detail::in_cone(rings[ov.ring], ov.index, wedge_a) ||
            !detail::in_cone(rings[ov.ring], ov.index, wedge_b)) {
          continue;
        }
        if (!best || (ov.ring == 0 && best->other.ring != 0)) best = Touch{hv, ov};
        if (best->other.ring == 0) return best;
      }
    }
  }
  return best;
}

// Merges a touching hole into the ring it touches with a zero-length bridge: the merged ring
// visits the touch point twice, once for each wedge of the polygon's interior there.
void merge_touch(std::vector<Ring2>& rings, const Touch& t) {
  const Ring2& a = rings[t.other.ring];
  const Ring2& b = rings[t.hole.ring];
  Ring2 merged(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(t.other.index));
  merged.insert(merged.end(), b.begin() + static_cast<std::ptrdiff_t>(t.hole.index), b.end());
  merged.insert(merged.end(), b.begin(), b.begin() + static_cast<std::ptrdiff_t>(t.hole.index));
  merged.insert(merged.end(), a.begin() + static_cast<std::ptrdiff_t>(t.other.index), a.end());
  rings[t.other.ring] = std::move(merged);
  rings.erase(rings.begin() + static_cast<std::ptrdiff_t>(t.hole.ring));
}

// Resolves holes first (Lien & Amato, section 5): holes touching another ring are merged at the
// touch point; otherwise the hole with the deepest vertex is bridged from that vertex (falling
// back to its next deepest vertices), until one ring is left.
Ring2 resolve_holes(const Polygon2& polygon, const Context& ctx, ConvexDecompositionResult& out) {
  std::vector<Ring2> rings{polygon.outer};
  rings.insert(rings.end(), polygon.holes.begin(), polygon.holes.end());
  while (rings.size() > 1) {
    if (const auto touch = find_touch(rings)) {
      merge_touch(rings, *touch);
      ++out.num_hole_bridges;
      continue;
    }
    const auto depths = hole_depths(rings);
    std::size_t hole = 1;
    for (std::size_t k = 2; k < rings.size(); ++k) {
      if (*std::max_element(depths[k].begin(), depths[k].end()) >
          *std::max_element(depths[hole].begin(), depths[hole].end())) {
        hole = k;
      }
    }
    std::vector<std::size_t> order(rings[hole].size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return depths[hole][a] > depths[hole][b]; });
    const std::vector<double> outer_concavity = detail::analyse_pockets(rings[0], ctx.length_eps).concavity;
    const bool bridged = std::any_of(order.begin(), order.end(), [&](std::size_t h) {
      return bridge_from(rings, hole, h, outer_concavity, depths, ctx);
    });
    if (!bridged) throw InputError("convex decomposition: a hole cannot be joined to the outer boundary (is the polygon valid?)");
    ++out.num_hole_bridges;
  }
  return std::move(rings.front());
}
}  // namespace

ConvexDecompositionResult decompose_convex(const Polygon2& polygon, const ConvexDecompositionSettings& settings) {
  check_settings(settings);
  ConvexDecompositionResult out;
  const Polygon2 clean = clean_polygon(polygon);
  if (clean.empty()) return out;
  out.input_area = area(clean);
  const Context ctx = make_context(clean, settings);
  decompose_ring(resolve_holes(clean, ctx, out), ctx, out);
  for (const Ring2& piece : out.pieces) out.output_area += signed_area(piece);
  return out;
}

std::vector<double> vertex_concavity(const Ring2& ring) {
  if (ring.size() < 3) return std::vector<double>(ring.size(), 0.0);
  return detail::analyse_pockets(ring, 0.0).concavity;
}

PlanePolygons lift_with_convex_pieces(const PlaneFrame& frame, const Polygon2& polygon, const ConvexDecompositionSettings& settings) {
  PlanePolygons out;
  out.area = area(polygon);
  out.polygon = lift(frame, polygon);
  for (const Ring2& piece : decompose_convex(polygon, settings).pieces) out.convex_pieces.push_back(lift(frame, piece));
  return out;
}

}  // namespace planemap::geometry
