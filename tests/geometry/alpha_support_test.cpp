// detail::alpha_shape_support against the brute force: the alpha shape of all the points, edge for
// edge, on dense, sparse, scan-line and holed point sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>

#include "geometry/alpha_shape.hpp"
#include "planemap/concave_hull.hpp"
#include "shapes.hpp"

namespace planemap::geometry {
namespace {

using Edge = std::pair<std::pair<double, double>, std::pair<double, double>>;

// The shape's boundary edges by their end points' coordinates (vertex numbers differ between
// triangulations).
std::set<Edge> boundary_edges(const std::vector<Eigen::Vector2d>& points, double alpha) {
  const detail::AlphaBoundary boundary = detail::regularized_alpha_boundary(points, cgal_alpha(alpha), false);
  std::set<Edge> edges;
  for (const auto& [from, to] : boundary.edges) {
    const Eigen::Vector2d& a = boundary.vertices[static_cast<std::size_t>(from)];
    const Eigen::Vector2d& b = boundary.vertices[static_cast<std::size_t>(to)];
    edges.insert({{a.x(), a.y()}, {b.x(), b.y()}});
  }
  return edges;
}

// The same edges from the support as from every point; returns the support's share of the points.
double expect_same_shape(const std::vector<Eigen::Vector2d>& points, double alpha, const char* what) {
  const std::vector<Eigen::Vector2d> support = detail::alpha_shape_support(points, alpha);
  const std::set<Edge> all = boundary_edges(points, alpha), thinned = boundary_edges(support, alpha);
  EXPECT_FALSE(all.empty()) << what;
  EXPECT_EQ(thinned.size(), all.size()) << what << " alpha " << alpha;
  EXPECT_TRUE(thinned == all) << what << " alpha " << alpha;
  return static_cast<double>(support.size()) / static_cast<double>(points.size());
}

// A 3 m x 2.5 m patch sampled every 2 cm (jittered), with a round hole, a 12 cm slot (wider than two
// alphas of 5 cm, narrower than two of 7.3 and 12 cm) and a notch: the interior of a dense region.
std::vector<Eigen::Vector2d> holed_patch(double h, unsigned seed) {
  return test::sample_shape(
      [](const Eigen::Vector2d& p) {
        const bool hole = (p - Eigen::Vector2d(0.6, 0.7)).norm() < 0.25;
        const bool slot = p.x() > 1.2 && p.x() < 1.32 && p.y() > 0.3 && p.y() < 1.2;
        const bool notch = p.x() > 2.5 && p.y() > 2.0;
        return !hole && !slot && !notch;
      },
      Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(3.0, 2.5), h, seed);
}

TEST(AlphaShapeSupport, DenseHoledPatchKeepsItsShapeFromUnderHalfItsPoints) {
  const std::vector<Eigen::Vector2d> points = holed_patch(0.02, 11);
  for (const double alpha : {0.05, 0.073, 0.12}) {
    const double share = expect_same_shape(points, alpha, "holed patch");
    EXPECT_LT(share, 0.30) << alpha;  // the interior thinned to about one point per 1.06 alpha window (22-27 % kept)
  }
}

// Scan lines across a patch, 2 cm apart along a line and 4-16 cm between lines: some gaps wider
// than two alphas (never bridged), some narrower, as on the far ground of a head-LIDAR scan.
TEST(AlphaShapeSupport, ScanLinesWithGapsOnEitherSideOfTwoAlphas) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.004, 0.004);
  std::vector<Eigen::Vector2d> points;
  double y = 0.0;
  for (int line = 0; line < 40; ++line) {
    y += 0.04 + 0.12 * std::abs(std::sin(0.7 * line));
    for (double x = 0.0; x < 3.0; x += 0.02) points.emplace_back(x + jitter(rng), y + jitter(rng));
  }
  for (const double alpha : {0.05, 0.073, 0.1}) expect_same_shape(points, alpha, "scan lines");
}

// Uniform random points of varying density: clumps and voids of every size.
TEST(AlphaShapeSupport, RandomPointsOfVaryingDensity) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector2d> points;
  while (points.size() < 20000) {
    const Eigen::Vector2d p(2.0 * unit(rng), 2.0 * unit(rng));
    const double density = 0.5 + 0.5 * std::sin(3.0 * p.x()) * std::cos(4.0 * p.y());  // 0 to 1
    if (unit(rng) < density) points.push_back(p);
  }
  for (const double alpha : {0.01, 0.02, 0.04}) expect_same_shape(points, alpha, "random");
}

// Points exactly on a grid (every quad cocircular) and far from the origin: the support may pick
// either diagonal but never changes which squares are in the shape.
TEST(AlphaShapeSupport, ExactGridFarFromTheOrigin) {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 120; ++i)
    for (int j = 0; j < 90; ++j)
      if ((i - 40) * (i - 40) + (j - 45) * (j - 45) > 100) points.emplace_back(1000.0 + 0.02 * i, -500.0 + 0.02 * j);
  // Diagonals aside, the shape is the same: compare areas of the assembled polygons.
  const auto area_of = [](const std::vector<Eigen::Vector2d>& p) {
    double sum = 0.0;
    for (const Polygon2& polygon : detail::assemble_polygons(detail::regularized_alpha_boundary(p, cgal_alpha(0.05), false)))
      sum += area(polygon);
    return sum;
  };
  const std::vector<Eigen::Vector2d> support = detail::alpha_shape_support(points, 0.05);
  EXPECT_LT(support.size(), points.size() / 2);
  EXPECT_NEAR(area_of(support), area_of(points), 1e-9);
  EXPECT_NEAR(area_of(points), 2.38 * 1.78 - 3.14159 * 0.2 * 0.2, 0.01);
}

// The hull the library computes (through the support) is the brute-force one, ring for ring.
TEST(AlphaShapeSupport, ConcaveHullIsThatOfAllThePoints) {
  const std::vector<Eigen::Vector2d> points = holed_patch(0.02, 4);
  ConcaveHullSettings settings;
  settings.alpha_radius = 0.05;
  const ConcaveHullResult hull = compute_concave_hull(points, settings);
  Eigen::Vector2d lo = points.front(), hi = lo;
  for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  std::vector<Eigen::Vector2d> centred = points;
  for (auto& p : centred) p -= 0.5 * (lo + hi);
  std::vector<Polygon2> brute = detail::assemble_polygons(detail::regularized_alpha_boundary(centred, cgal_alpha(0.05), false));
  ASSERT_EQ(hull.components.size(), brute.size());
  std::sort(brute.begin(), brute.end(), [](const Polygon2& a, const Polygon2& b) { return area(a) > area(b); });
  for (std::size_t c = 0; c < brute.size(); ++c) {
    ASSERT_EQ(hull.components[c].outer.size(), brute[c].outer.size());
    ASSERT_EQ(hull.components[c].holes.size(), brute[c].holes.size());
    for (std::size_t i = 0; i < brute[c].outer.size(); ++i)
      EXPECT_LT((hull.components[c].outer[i] - brute[c].outer[i] - 0.5 * (lo + hi)).norm(), 1e-12);
  }
  EXPECT_EQ(hull.components.front().holes.size(), 2U);  // the round hole and the slot
}

// Holes of 4 cm among 2 cm samples: too small for a gap, but a 3 x 3 window over one is often left
// empty by the thinning, and only refilling those keeps the shape (at 4 cm this set differs without it).
TEST(AlphaShapeSupport, SmallHolesEmptyWindowsThatTheSupportRefills) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector2d> centres;
  for (int k = 0; k < 400; ++k) centres.emplace_back(2.0 * unit(rng), 2.0 * unit(rng));
  const std::vector<Eigen::Vector2d> points = test::sample_shape(
      [&](const Eigen::Vector2d& p) {
        return std::none_of(centres.begin(), centres.end(), [&](const Eigen::Vector2d& c) { return (p - c).norm() < 0.02; });
      },
      Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(2.0, 2.0), 0.02, 6);
  for (const double alpha : {0.04, 0.05, 0.06}) expect_same_shape(points, alpha, "small holes");
}

TEST(AlphaShapeSupport, FewOrDegeneratePointsAreKeptAsTheyAre) {
  const std::vector<Eigen::Vector2d> few = holed_patch(0.2, 1);
  EXPECT_EQ(detail::alpha_shape_support(few, 0.05).size(), few.size());
  EXPECT_TRUE(detail::alpha_shape_support({}, 0.05).empty());
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i < 2000; ++i) line.emplace_back(0.001 * i, 0.0);
  EXPECT_EQ(detail::alpha_shape_support(line, 0.05).size(), line.size());  // all within alpha of a gap
  std::vector<Eigen::Vector2d> far_apart = {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1000.0, 1000.0)};
  for (int i = 0; i < 600; ++i) far_apart.emplace_back(0.01 * (i % 30), 0.01 * (i / 30));
  EXPECT_EQ(detail::alpha_shape_support(far_apart, 0.01).size(), far_apart.size());  // the grid would be too large
}

}  // namespace
}  // namespace planemap::geometry
