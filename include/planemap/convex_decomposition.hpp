#pragma once
/// @file convex_decomposition.hpp
/// @brief Approximate convex decomposition of a polygon with holes after Lien & Amato
/// ("Approximate convex decomposition of polygons", SoCG 2004 / CGTA 35, 2006), into convex
/// polygons that never reach past the input.
///
/// Algorithm (what this implementation does):
///  1. Holes first. A polygon with a hole is never convex, so every hole is joined to the outer
///     boundary before anything else. A hole that touches the outer ring (or another hole) at a
///     shared vertex, as alpha-shape holes can, is merged there. Otherwise the hole with the
///     deepest vertex goes first: the cut ("bridge") starts at the hole's most concave vertex -
///     the one farthest inside the convex hull of the outer ring - and ends at the best-scoring
///     visible vertex of the outer ring (score as in 3), preferring ends that resolve the hole
///     vertex; failing that, at a vertex of another hole (the two holes merge) or along the
///     vertex's bisector. The polygon becomes one weakly simple ring that runs along both sides
///     of each bridge.
///  2. Concavity is Lien & Amato's straight-line (SL) concavity: the pockets of a ring are the
///     chains between consecutive ring vertices on its convex hull; every vertex of a pocket has
///     concavity = its distance to the pocket's bridge (the hull edge that closes the pocket),
///     hull vertices 0. A notch is a reflex vertex.
///  3. A ring is final when every pocket is at most tau deep (the deepest vertex of each pocket,
///     i.e. the pocket's concavity, <= tau). Otherwise it is cut at its most concave notch r by a
///     diagonal r-x that resolves r (both angles at r become <= 180 deg), x chosen among the
///     visible vertices by Lien & Amato's score
///         f(x) = (1 + s_c * concavity(x) / D) / (s_d + |r - x| / D),
///     D the diameter of the input's bounding box, so that cuts join notches to other notches
///     nearby. When no vertex qualifies, the cut follows the bisector of r's angle to the first
///     boundary point it meets, inserting a Steiner point there (the paper's "bisector" cut).
///     Each cut removes at least one notch, so there are at most (number of notches) cuts.
///  4. Inner approximation of final rings. A final ring with tau > 0 is only approximately
///     convex; it is replaced by its convex hull clipped, pocket by pocket (deepest first), by a
///     half-plane that excludes the whole pocket: of the line parallel to the bridge through the
///     pocket's deepest vertex and the supporting lines of the inner edges of the pocket's convex
///     hull, the one that keeps the most area. The result is convex, lies inside the ring (every
///     pocket is cut away) and is what the footstep planner gets: it never reaches past the
///     observed surface. Each pocket costs at most the hull's points within its depth (<= tau) of
///     the bridge line; a piece thinner than that can vanish (counted in num_dropped). For tau = 0 the
///     pieces are the exact convex pieces (clipped by numerical slivers only), and their areas sum
///     to the input's area to ~1e-12 relative.
///
/// Every output piece is CCW and convex; pieces have pairwise disjoint interiors and lie inside
/// the input polygon.

#include <cstddef>
#include <vector>

#include "planemap/plane_frame.hpp"
#include "planemap/polygon.hpp"

namespace planemap::geometry {

struct ConvexDecompositionSettings {
  /// tau: largest pocket depth a piece may keep before it is inner-approximated [m]. 0 gives an
  /// exact convex decomposition; ~0.01 (half a 2 cm cell) ignores the jaggedness of alpha-shape
  /// boundaries and gives far fewer pieces.
  double concavity_tolerance = 0.0;
  /// s_c in the cut score: weight of the other end's concavity (relative to the diameter D).
  double concavity_weight = 10.0;
  /// s_d in the cut score: offset of the cut length (relative to D); > 0 avoids favouring
  /// vanishingly short cuts without bound.
  double distance_weight = 1.0;
};

struct ConvexDecompositionResult {
  /// Convex pieces, each CCW without repeated or collinear vertices.
  std::vector<Ring2> pieces;
  std::size_t num_hole_bridges = 0;  ///< Holes joined to the boundary (bridges and merges at touch points).
  std::size_t num_cuts = 0;          ///< Cuts at notches (each splits one piece in two).
  std::size_t num_steiner_points = 0;  ///< Bisector cuts that ended on an edge.
  std::size_t num_dropped = 0;  ///< Final rings whose inner approximation was empty (or that could not
                                ///< be cut or approximated safely), left out.
  double input_area = 0.0;   ///< Area of the cleaned input polygon [m^2].
  double output_area = 0.0;  ///< Sum of the pieces' areas [m^2]; <= input_area.
};

/// Approximate convex decomposition of @p polygon (outer ring and holes in any orientation).
///
/// An input with fewer than 3 distinct outer vertices or zero area gives an empty result.
/// Holes that are degenerate (fewer than 3 distinct vertices, zero area) are ignored.
/// @throws InvalidArgument when the tolerance or a weight is negative or not finite.
/// @throws InputError when a hole cannot be joined to the outer boundary (holes crossing the
///         outer ring or each other, holes outside it: an invalid polygon).
/// @note Coordinates and concavity_tolerance in metres. The input should be valid (is_valid());
///       holes touching the boundary at a vertex are handled.
[[nodiscard]] ConvexDecompositionResult decompose_convex(const Polygon2& polygon,
                                                         const ConvexDecompositionSettings& settings = {});

/// A polygon on a plane, in 3D, with its approximate convex decomposition: what a region keeps.
struct PlanePolygons {
  double area = 0.0;                 ///< Of the polygon [m^2].
  Polygon3 polygon;                  ///< Outer ring and holes, lifted onto the plane.
  std::vector<Ring3> convex_pieces;  ///< decompose_convex() of the polygon, lifted.
};

/// Lifts @p polygon (in @p frame's 2D coordinates) and its convex pieces onto the frame's plane.
/// @throws as decompose_convex().
[[nodiscard]] PlanePolygons lift_with_convex_pieces(const PlaneFrame& frame, const Polygon2& polygon,
                                                    const ConvexDecompositionSettings& settings = {});

/// Lien & Amato's straight-line concavity of every vertex of a simple CCW ring: 0 for vertices
/// on the convex hull, else the distance to the bridge of the vertex's pocket.
/// @note Units are metres.
[[nodiscard]] std::vector<double> vertex_concavity(const Ring2& ring);

}  // namespace planemap::geometry
