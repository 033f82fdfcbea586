#pragma once
// Internal building blocks of the approximate convex decomposition (Lien & Amato 2006): pockets
// and SL-concavity, cone and visibility tests for cuts, ray casts for bisector cuts, and the ring
// surgery (split at a diagonal, bridge a hole). Rings may be weakly simple: after a hole bridge a
// ring visits the bridge's two ends twice, so every test works on ring *indices*, each with its
// own angle, never on positions alone.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "geometry/predicates.hpp"
#include "planemap/polygon.hpp"

namespace planemap::geometry::detail {

/// Angular tolerance on unit-vector cross products (sin of the angle).
inline constexpr double kAngleEps = 1e-12;

/// A pocket: the ring chain strictly between ring vertices a and b, consecutive on the convex hull.
struct Pocket {
  std::size_t a = 0;
  std::size_t b = 0;
  double depth = 0.0;       ///< Largest SL-concavity in the chain (the pocket's concavity).
  double line_depth = 0.0;  ///< Largest distance of a chain vertex from the bridge *line*.
  bool degenerate = false;  ///< a and b coincide (a hole hanging off a hull vertex).
};

struct PocketAnalysis {
  std::vector<double> concavity;  ///< Per vertex; 0 on the hull.
  std::vector<int> pocket;        ///< Per vertex: index into pockets, -1 on the hull.
  std::vector<Pocket> pockets;
};

/// SL-concavity of every vertex of a CCW (possibly weakly simple) ring; bridges shorter than
/// @p length_eps count as degenerate (concavity = distance to the bridge point).
[[nodiscard]] PocketAnalysis analyse_pockets(const Ring2& ring, double length_eps);

/// Whether the interior angle at ring[i] exceeds 180 deg (or is a 360 deg spike).
[[nodiscard]] bool is_reflex(const Ring2& ring, std::size_t i) noexcept;

/// Whether the direction from ring[i] to @p target points strictly into the interior angle at i.
[[nodiscard]] bool in_cone(const Ring2& ring, std::size_t i, const Vec2& target) noexcept;

/// Whether a cut from reflex ring[i] towards @p target leaves both angles at i <= 180 deg.
[[nodiscard]] bool resolves(const Ring2& ring, std::size_t i, const Vec2& target) noexcept;

/// Direction bisecting the interior angle at ring[i] (unit).
[[nodiscard]] Vec2 interior_bisector(const Ring2& ring, std::size_t i) noexcept;

/// A vertex of one ring in a set of rings.
struct VertexRef {
  std::size_t ring = 0;
  std::size_t index = 0;
};

/// Whether the segment between two ring vertices crosses no edge of any ring and passes through
/// no vertex; touching other copies of its own end points (weakly simple rings) is allowed.
[[nodiscard]] bool segment_clear(std::span<const Ring2> rings, VertexRef from, VertexRef to) noexcept;

/// segment_clear() for many segments among the same rings (a hole's bridge candidates, tried best
/// first): the edges are bucketed on a grid once, so that each test reads only the edges in the
/// cells its box covers instead of every edge. The same answers as segment_clear(); @p rings must
/// outlive the grid, unchanged.
class EdgeGrid {
 public:
  explicit EdgeGrid(std::span<const Ring2> rings);
  [[nodiscard]] bool segment_clear(VertexRef from, VertexRef to) const noexcept;

 private:
  [[nodiscard]] std::pair<int, int> cell_range(double lo, double hi, double origin, int cells) const noexcept;
  std::span<const Ring2> rings_;
  Vec2 origin_ = Vec2::Zero();
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::uint32_t> begin_;  // per cell, its first entry in edges_ (one past the last cell too)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges_;  // (ring, edge) per entry, cell by cell
};

/// The first boundary point hit by a ray from a ring vertex.
struct RayHit {
  std::size_t ring = 0;
  std::size_t edge = 0;   ///< The edge edge -> edge + 1 of that ring.
  double along = 0.0;     ///< Position on the edge in [0, 1].
  Vec2 point = Vec2::Zero();
};
[[nodiscard]] std::optional<RayHit> cast_ray(std::span<const Ring2> rings, VertexRef from, const Vec2& direction,
                                             double min_distance) noexcept;

/// The two rings of ring cut along the diagonal between indices i and j (i != j), both CCW.
[[nodiscard]] std::pair<Ring2, Ring2> split_ring(const Ring2& ring, std::size_t i, std::size_t j);

/// One ring running along a, across the bridge a[ia] - b[ib], around b and back: joins a hole
/// to the ring around it (or two holes).
[[nodiscard]] Ring2 bridge_rings(const Ring2& a, std::size_t ia, const Ring2& b, std::size_t ib);

/// Convex polygon @p convex clipped to the half-plane left of the directed line through
/// @p origin along @p direction, shifted left by @p offset (Sutherland-Hodgman, one plane).
[[nodiscard]] Ring2 clip_half_plane(const Ring2& convex, const Vec2& origin, const Vec2& direction, double offset);

/// Removes consecutive vertices closer than @p length_eps and vertices that are collinear with
/// their neighbours within @p length_eps.
[[nodiscard]] Ring2 remove_degenerate_vertices(const Ring2& ring, double length_eps);

}  // namespace planemap::geometry::detail
