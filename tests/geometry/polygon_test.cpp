#include "planemap/polygon.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "shapes.hpp"

namespace planemap::geometry {
namespace {

using test::box_ring;
using test::l_shape;

Polygon2 square_with_hole() {
  Polygon2 p{box_ring(0, 0, 4, 4), {box_ring(1, 1, 3, 3)}};
  std::reverse(p.holes[0].begin(), p.holes[0].end());  // holes are CW
  return p;
}

TEST(Polygon, SignedAreaFollowsOrientation) {
  Ring2 ring = box_ring(0, 0, 2, 3);
  EXPECT_DOUBLE_EQ(signed_area(ring), 6.0);
  EXPECT_TRUE(is_ccw(ring));
  std::reverse(ring.begin(), ring.end());
  EXPECT_DOUBLE_EQ(signed_area(ring), -6.0);
  EXPECT_FALSE(is_ccw(ring));
  EXPECT_DOUBLE_EQ(signed_area(l_shape()), 3.0);
  EXPECT_DOUBLE_EQ(signed_area(Ring2{{0, 0}, {1, 1}}), 0.0);
}

TEST(Polygon, AreaSubtractsHolesWhateverTheirOrientation) {
  Polygon2 p = square_with_hole();
  EXPECT_DOUBLE_EQ(area(p), 12.0);
  std::reverse(p.holes[0].begin(), p.holes[0].end());
  EXPECT_DOUBLE_EQ(area(p), 12.0);
}

TEST(Polygon, AreaIsPreciseFarFromTheOrigin) {
  Ring2 ring = box_ring(0, 0, 0.02, 0.02);
  for (auto& p : ring) p += Eigen::Vector2d(5.0e5, 5.0e6);
  // The coordinates themselves carry ~5e-10 m of rounding at 5e6 m; a naive shoelace would be off
  // by ~1e-4 m^2 (products of 1e12 m^2).
  EXPECT_NEAR(signed_area(ring), 4e-4, 1e-10);
}

TEST(Polygon, OrientMakesOuterCcwAndHolesCw) {
  Polygon2 p{box_ring(0, 0, 4, 4), {box_ring(1, 1, 3, 3)}};
  std::reverse(p.outer.begin(), p.outer.end());
  orient(p);
  EXPECT_GT(signed_area(p.outer), 0.0);
  EXPECT_LT(signed_area(p.holes[0]), 0.0);
}

TEST(Polygon, ClassifyPointWithHoles) {
  const Polygon2 p = square_with_hole();
  EXPECT_EQ(classify_point(p, {0.5, 0.5}), Containment::kInside);
  EXPECT_EQ(classify_point(p, {2.0, 2.0}), Containment::kOutside);  // in the hole
  EXPECT_EQ(classify_point(p, {5.0, 2.0}), Containment::kOutside);
  EXPECT_EQ(classify_point(p, {0.0, 2.0}), Containment::kBoundary);
  EXPECT_EQ(classify_point(p, {1.0, 2.0}), Containment::kBoundary);  // on the hole
  EXPECT_EQ(classify_point(p, {1.0 - 1e-7, 2.0}, 1e-6), Containment::kBoundary);
  EXPECT_EQ(classify_point(p, {1.0 - 1e-5, 2.0}, 1e-6), Containment::kInside);
  EXPECT_TRUE(contains(p, {4.0, 4.0}));
  EXPECT_FALSE(contains(p, {2.5, 2.5}));
}

TEST(Polygon, ClassifyPointInReflexCorner) {
  const Ring2 l = l_shape();
  EXPECT_EQ(classify_point(l, {1.5, 1.5}), Containment::kOutside);
  EXPECT_EQ(classify_point(l, {0.5, 1.5}), Containment::kInside);
  EXPECT_EQ(classify_point(l, {1.0, 1.0}), Containment::kBoundary);
  EXPECT_DOUBLE_EQ(distance_to_boundary(l, {1.5, 1.5}), 0.5);
}

TEST(Polygon, SimplicityOfRings) {
  EXPECT_TRUE(is_simple(l_shape()));
  EXPECT_FALSE(is_simple(Ring2{{0, 0}, {1, 1}, {1, 0}, {0, 1}}));           // bow tie
  EXPECT_FALSE(is_simple(Ring2{{0, 0}, {1, 0}, {1, 0}, {1, 1}}));           // repeated vertex
  EXPECT_FALSE(is_simple(Ring2{{0, 0}, {2, 0}, {1, 0}, {1, 1}}));           // spike folding back
  EXPECT_FALSE(is_simple(Ring2{{0, 0}, {2, 0}, {2, 2}, {1, 0}, {0, 2}}));   // vertex touches an edge
  EXPECT_FALSE(is_simple(Ring2{{0, 0}, {1, 0}}));
  EXPECT_FALSE(is_simple(Ring2{{0, 0}, {1, 0}, {2, 0}}));  // zero area
}

TEST(Polygon, SimplicityOfPolygonsWithHoles) {
  EXPECT_TRUE(is_simple(square_with_hole()));
  Polygon2 crossing = square_with_hole();
  crossing.holes[0] = box_ring(3, 3, 5, 5);
  EXPECT_FALSE(is_simple(crossing));
  Polygon2 outside = square_with_hole();
  outside.holes[0] = box_ring(6, 6, 7, 7);
  EXPECT_FALSE(is_simple(outside));
  Polygon2 nested = square_with_hole();
  nested.holes.push_back(box_ring(1.5, 1.5, 2.5, 2.5));
  EXPECT_FALSE(is_simple(nested));
}

TEST(Polygon, ValidityAllowsHolesTouchingAtOneVertex) {
  Polygon2 touching{box_ring(0, 0, 4, 4), {{{0, 2}, {1, 3}, {1, 1}}}};  // hole vertex on the outer edge
  touching.outer.insert(touching.outer.begin() + 4, Eigen::Vector2d(0, 2));  // ... and a shared vertex
  EXPECT_TRUE(is_valid(touching));
  EXPECT_FALSE(is_simple(touching));
  Polygon2 shared_edge{box_ring(0, 0, 4, 4), {{{0, 1}, {0, 3}, {1, 2}}}};
  shared_edge.outer = {{0, 0}, {4, 0}, {4, 4}, {0, 4}, {0, 3}, {0, 1}};
  EXPECT_FALSE(is_valid(shared_edge));
  Polygon2 crossing{box_ring(0, 0, 4, 4), {box_ring(3, 3, 5, 5)}};
  EXPECT_FALSE(is_valid(crossing));
  Polygon2 outside{box_ring(0, 0, 4, 4), {{{4, 4}, {5, 5}, {5, 4}}}};  // touches at a corner, outside
  EXPECT_FALSE(is_valid(outside));
  EXPECT_TRUE(is_valid(square_with_hole()));
  Polygon2 two_touching_holes = square_with_hole();
  two_touching_holes.holes = {{{1, 1}, {1, 2}, {2, 2}}, {{2, 2}, {3, 3}, {3, 2}}};
  EXPECT_TRUE(is_valid(two_touching_holes));
}

TEST(Polygon, Convexity) {
  EXPECT_TRUE(is_convex_ccw(box_ring(0, 0, 1, 1)));
  EXPECT_FALSE(is_convex_ccw(l_shape()));
  Ring2 cw = box_ring(0, 0, 1, 1);
  std::reverse(cw.begin(), cw.end());
  EXPECT_FALSE(is_convex_ccw(cw));
  // A pentagram turns left at every vertex but winds twice.
  Ring2 pentagram;
  for (int i = 0; i < 5; ++i) {
    const double a = 2.0 * std::numbers::pi * (2 * i) / 5.0;
    pentagram.emplace_back(std::cos(a), std::sin(a));
  }
  EXPECT_FALSE(is_convex_ccw(pentagram));
  // A dent of 1e-4 m is accepted only with a larger tolerance.
  const Ring2 dented{{0, 0}, {1, 0}, {1, 1}, {0.5, 1 - 1e-4}, {0, 1}};
  EXPECT_FALSE(is_convex_ccw(dented, 1e-6));
  EXPECT_TRUE(is_convex_ccw(dented, 1e-3));
}

TEST(Polygon, ConvexHullOfRandomPointsEnclosesThem) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Vector2d> points(500);
  for (auto& p : points) p = {n(rng), n(rng)};
  const Ring2 hull = convex_hull(points);
  ASSERT_GE(hull.size(), 3U);
  EXPECT_TRUE(is_convex_ccw(hull, 0.0));
  for (const auto& p : points) EXPECT_NE(classify_point(hull, p), Containment::kOutside);
  // Every hull vertex is an input point.
  for (const auto& v : hull) EXPECT_NE(std::find(points.begin(), points.end(), v), points.end());
}

TEST(Polygon, ConvexHullDropsCollinearAndDegenerates) {
  const Ring2 hull = convex_hull({{0, 0}, {1, 0}, {2, 0}, {2, 2}, {1, 1}, {0, 2}, {0, 1}, {1, 1}});
  EXPECT_EQ(hull.size(), 4U);
  EXPECT_DOUBLE_EQ(signed_area(hull), 4.0);
  EXPECT_EQ(convex_hull({{0, 0}, {1, 1}, {2, 2}}).size(), 2U);
  EXPECT_EQ(convex_hull({{1, 1}, {1, 1}}).size(), 1U);
  EXPECT_TRUE(convex_hull({}).empty());
}

TEST(Polygon, DouglasPeuckerReducesADenseNoisySquare) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(-1e-3, 1e-3);
  Ring2 ring;
  const Ring2 corners = box_ring(0, 0, 1, 1);
  for (int side = 0; side < 4; ++side) {
    const Eigen::Vector2d a = corners[static_cast<std::size_t>(side)];
    const Eigen::Vector2d b = corners[static_cast<std::size_t>((side + 1) % 4)];
    for (int k = 0; k < 100; ++k) ring.push_back(a + (b - a) * (k / 100.0) + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  const Ring2 simple = simplify_ring(ring, 5e-3);
  EXPECT_LE(simple.size(), 6U);
  EXPECT_GE(simple.size(), 4U);
  EXPECT_NEAR(signed_area(simple), 1.0, 0.01);
  for (const auto& p : ring) EXPECT_LE(distance_to_boundary(simple, p), 5e-3);
  EXPECT_EQ(simplify_ring(ring, 0.0).size(), ring.size());
  EXPECT_EQ(simplify_ring(ring, 10.0).size(), 3U);  // never fewer than 3
}

TEST(Polygon, SimplifyPolygonKeepsAHoleInsideABump) {
  // An outward bump on the top edge encloses a small hole; plain Douglas-Peucker at 0.5 m cuts the
  // bump off and leaves the hole outside, so simplify_polygon must retry with a smaller tolerance.
  const Ring2 outer{{0, 0}, {10, 0}, {10, 10}, {6, 10}, {5, 10.4}, {4, 10}, {0, 10}};
  const Ring2 hole{{4.9, 10.05}, {5.0, 10.2}, {5.1, 10.05}};
  ASSERT_EQ(simplify_ring(outer, 0.5).size(), 4U);
  const Polygon2 simplified = simplify_polygon(Polygon2{outer, {hole}}, 0.5);
  EXPECT_TRUE(is_simple(simplified));
  EXPECT_NE(std::find(simplified.outer.begin(), simplified.outer.end(), Eigen::Vector2d(5, 10.4)),
            simplified.outer.end());
  EXPECT_EQ(simplified.outer, outer);  // at 0.25 and below every vertex is needed
  ASSERT_EQ(simplified.holes.size(), 1U);
}

}  // namespace
}  // namespace planemap::geometry


namespace planemap::geometry {
namespace {

// is_simple() and is_valid() find crossing edges with a sweep, not all pairs: check them against
// the all-pairs definition on random rings, about half of which cross themselves, and random holes.
using Vec2 = Eigen::Vector2d;
using test::box_ring;

namespace brute_force {
double orient(const Vec2& a, const Vec2& b, const Vec2& c) { return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x(); }
bool proper_or_touching(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  return ((o1 > 0) != (o2 > 0) || o1 == 0 || o2 == 0) && ((o3 > 0) != (o4 > 0) || o3 == 0 || o4 == 0) &&
         std::max(a.x(), b.x()) >= std::min(c.x(), d.x()) && std::max(c.x(), d.x()) >= std::min(a.x(), b.x()) &&
         std::max(a.y(), b.y()) >= std::min(c.y(), d.y()) && std::max(c.y(), d.y()) >= std::min(a.y(), b.y());
}
bool simple(const Ring2& r) {
  const std::size_t n = r.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;
      if (proper_or_touching(r[i], r[(i + 1) % n], r[j], r[(j + 1) % n])) return false;
    }
  return true;
}
bool rings_meet(const Ring2& a, const Ring2& b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      if (proper_or_touching(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
  return false;
}
}  // namespace brute_force

Ring2 random_star(std::mt19937& rng, Vec2 centre, double radius, int vertices, double jitter) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Ring2 ring;
  for (int k = 0; k < vertices; ++k) {
    const double angle = 2.0 * 3.14159265358979 * (k + jitter * (unit(rng) - 0.5) * 4.0) / vertices;
    const double r = radius * (0.3 + 0.7 * unit(rng));
    ring.push_back(centre + r * Vec2(std::cos(angle), std::sin(angle)));
  }
  return ring;
}

TEST(Polygon, SimplicityByTheSweepEqualsAllPairs) {
  std::mt19937 rng(7);
  int crossing = 0, trials = 0;
  for (int vertices : {5, 12, 40, 150}) {
    for (int t = 0; t < 60; ++t, ++trials) {
      const Ring2 ring = random_star(rng, {0.0, 0.0}, 1.0, vertices, t % 2 ? 0.0 : 1.0);
      const bool expected = brute_force::simple(ring);
      crossing += expected ? 0 : 1;
      ASSERT_EQ(is_simple(ring), expected) << vertices << " vertices, trial " << t;
    }
  }
  EXPECT_GT(crossing, trials / 5);  // the jittered stars cross themselves: both outcomes are exercised
  EXPECT_LT(crossing, trials);
}

TEST(Polygon, HoleContactByTheSweepEqualsAllPairs) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> where(-0.8, 0.8);
  int meeting = 0;
  for (int t = 0; t < 200; ++t) {
    Polygon2 polygon{box_ring(-1, -1, 1, 1), {random_star(rng, {where(rng), where(rng)}, 0.35, 9, 0.0)}};
    std::reverse(polygon.holes[0].begin(), polygon.holes[0].end());
    const bool meet = brute_force::rings_meet(polygon.outer, polygon.holes[0]);
    meeting += meet ? 1 : 0;
    const bool hole_simple = brute_force::simple(polygon.holes[0]);
    if (meet || !hole_simple) EXPECT_FALSE(is_simple(polygon)) << "trial " << t;
    else EXPECT_TRUE(is_simple(polygon)) << "trial " << t;  // a star around its centre inside the box
  }
  EXPECT_GT(meeting, 10);
  EXPECT_LT(meeting, 190);
}

}  // namespace
}  // namespace planemap::geometry
