// Navigable space: cube-plane cuts against hand-computed polygons, the merge rule on constructed
// neighbour pairs, the obstacle mesh against a brute-force Gabriel check, and end to end on
// constructed steps and ramps and on the simulated scenes against ground truth.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "navigable/navigable_detail.hpp"
#include "planemap/error.hpp"
#include "planemap/navigable_evaluation.hpp"
#include "planemap/navigable_space.hpp"
#include "planemap/polygon.hpp"
#include "planemap/simulate.hpp"

namespace planemap {
namespace {

constexpr double kDeg = M_PI / 180.0;

double polygon_area(const Polygon3d& polygon, const Eigen::Vector3d& normal) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < polygon.size(); ++k) sum += polygon[k].cross(polygon[(k + 1) % polygon.size()]);
  return 0.5 * sum.dot(normal.normalized());  // > 0 when CCW seen from the normal
}

TEST(CubePlaneCut, HorizontalPlaneGivesTheSquare) {
  const Polygon3d cut = cube_plane_cut(Eigen::Vector3d::Zero(), 1.0, Eigen::Vector3d::UnitZ(), 0.25);
  ASSERT_EQ(cut.size(), 4U);
  for (const auto& p : cut) EXPECT_NEAR(p.z(), 0.25, 1e-12);
  EXPECT_NEAR(polygon_area(cut, Eigen::Vector3d::UnitZ()), 1.0, 1e-12);  // CCW from the normal
}

TEST(CubePlaneCut, CornerPlaneGivesATriangleAndTheMiddleOneAHexagon) {
  const Eigen::Vector3d n(1, 1, 1);
  const Polygon3d triangle = cube_plane_cut(Eigen::Vector3d::Zero(), 1.0, n, 0.5);  // x + y + z = 0.5
  ASSERT_EQ(triangle.size(), 3U);
  EXPECT_NEAR(polygon_area(triangle, n), std::sqrt(3.0) / 8.0, 1e-12);  // equilateral, side 0.5 sqrt(2)
  const Polygon3d hexagon = cube_plane_cut(Eigen::Vector3d::Zero(), 1.0, n, 1.5);
  ASSERT_EQ(hexagon.size(), 6U);
  EXPECT_NEAR(polygon_area(hexagon, n), 3.0 * std::sqrt(3.0) / 4.0, 1e-12);  // regular, side sqrt(2)/2
  for (const auto& p : hexagon) EXPECT_NEAR(p.sum(), 1.5, 1e-12);
}

TEST(CubePlaneCut, TiltedPlaneThroughTwoFacesGivesARectangle) {
  // z = 0.5 + 0.2 (x - 0.5) in a cube of edge 2 at (-1, -1, -1) (the paper's p1..p4).
  const Eigen::Vector3d n = Eigen::Vector3d(-0.2, 0.0, 1.0);
  const Polygon3d cut = cube_plane_cut(Eigen::Vector3d(-1, -1, -1), 2.0, n, 0.5 - 0.1);
  ASSERT_EQ(cut.size(), 4U);
  EXPECT_NEAR(polygon_area(cut, n), 2.0 * 2.0 * std::sqrt(1.04), 1e-9);
}

TEST(CubePlaneCut, MissesAndTouchesAreEmpty) {
  EXPECT_TRUE(cube_plane_cut(Eigen::Vector3d::Zero(), 1.0, Eigen::Vector3d::UnitZ(), 2.0).empty());
  EXPECT_TRUE(cube_plane_cut(Eigen::Vector3d::Zero(), 1.0, Eigen::Vector3d(1, 1, 1), 0.0).empty());  // one corner
  EXPECT_TRUE(cube_plane_cut(Eigen::Vector3d::Zero(), 1.0, Eigen::Vector3d(1, 1, 0), 0.0).empty());  // one edge
  EXPECT_EQ(cube_plane_cut(Eigen::Vector3d::Zero(), 1.0, Eigen::Vector3d::UnitZ(), 0.0).size(), 4U);  // a face
  EXPECT_TRUE(cube_plane_cut(Eigen::Vector3d::Zero(), 0.0, Eigen::Vector3d::UnitZ(), 0.0).empty());
}

TEST(ClipToBox, ClipsAConvexPolygon) {
  const Polygon3d square{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const Polygon3d clipped = clip_to_box(square, Eigen::Vector3d(0.5, -1, -1), Eigen::Vector3d(2, 0.25, 1));
  EXPECT_NEAR(polygon_area(clipped, Eigen::Vector3d::UnitZ()), 0.5 * 0.25, 1e-12);
  EXPECT_TRUE(clip_to_box(square, Eigen::Vector3d(2, 2, -1), Eigen::Vector3d(3, 3, 1)).empty());
}

// Two 0.2 m leaves side by side along x (b at x + 0.2), planes given as heights.
bool connect_side_by_side(double height_a, double height_b, double slope_b_deg = 0.0, double dz_b = 0.0) {
  NavigableSpaceConfig config;
  const Eigen::Vector3d n_b = Eigen::Vector3d(-std::sin(slope_b_deg * kDeg), 0.0, std::cos(slope_b_deg * kDeg));
  // Plane b passes through (0.2, 0.1, height_b) on the shared face.
  return leaves_connect(Eigen::Vector3d(0, 0, 0), 0.2, Eigen::Vector3d::UnitZ(), height_a, Eigen::Vector3d(0.2, 0, dz_b), 0.2, n_b,
                        n_b.dot(Eigen::Vector3d(0.2, 0.1, height_b)), config);
}

TEST(LeavesConnect, MergeRuleOnConstructedPairs) {
  EXPECT_TRUE(connect_side_by_side(0.10, 0.10));          // one floor
  EXPECT_TRUE(connect_side_by_side(0.10, 0.13));          // a 3 cm step, below the 5 cm limit
  EXPECT_FALSE(connect_side_by_side(0.05, 0.15));         // a 10 cm step
  EXPECT_TRUE(connect_side_by_side(0.10, 0.10, 10.0));    // a ramp starting at the shared face
  // The ramp's plane must reach the shared face: a plane that crosses it above the cube does not.
  EXPECT_FALSE(connect_side_by_side(0.10, 0.25));
  // Not touching: b one leaf further.
  NavigableSpaceConfig config;
  EXPECT_FALSE(leaves_connect(Eigen::Vector3d(0, 0, 0), 0.2, Eigen::Vector3d::UnitZ(), 0.1, Eigen::Vector3d(0.4, 0, 0), 0.2,
                              Eigen::Vector3d::UnitZ(), 0.1, config));
  // Stacked: a floor at 0.199 in the lower leaf and at 0.201 in the upper one is one surface.
  EXPECT_TRUE(leaves_connect(Eigen::Vector3d(0, 0, 0), 0.2, Eigen::Vector3d::UnitZ(), 0.199, Eigen::Vector3d(0, 0, 0.2), 0.2,
                             Eigen::Vector3d::UnitZ(), 0.201, config));
  // A larger neighbour (0.4 m) touching along part of a face.
  EXPECT_TRUE(leaves_connect(Eigen::Vector3d(0, 0, 0), 0.2, Eigen::Vector3d::UnitZ(), 0.1, Eigen::Vector3d(0.2, -0.2, 0), 0.4,
                             Eigen::Vector3d::UnitZ(), 0.11, config));
}

// A leaf's patch as leaf_patch() makes it: the x-y rectangle on the plane, CCW from above.
Polygon3d patch_on(double x0, double y0, double x1, double y1, const Eigen::Vector3d& normal, double offset) {
  Polygon3d patch;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x1, y1), Eigen::Vector2d(x0, y1)})
    patch.emplace_back(p.x(), p.y(), navigable_detail::plane_height(normal, offset, p.x(), p.y()));
  return patch;
}

void expect_face(const navigable_detail::DropFace& face, const navigable_detail::DropFace& expected) {
  for (std::size_t k = 0; k < 4; ++k) EXPECT_LT((face[k] - expected[k]).norm(), 1e-9) << "corner " << k << ": " << face[k].transpose();
}

TEST(DropFaces, OnTheSharedSideWhereOnePatchIsAboveTheOtherByMoreThanAStep) {
  using navigable_detail::add_drop_faces;
  using navigable_detail::DropFace;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Polygon3d top = patch_on(0.0, 0.0, 0.2, 0.2, up, 0.1);       // 10 cm above
  const Polygon3d floor = patch_on(0.2, 0.05, 0.4, 0.3, up, 0.0);    // beside it, over part of its side
  std::vector<DropFace> faces;
  add_drop_faces(top, up, 0.1, floor, up, 0.0, 0.05, faces);
  ASSERT_EQ(faces.size(), 1U);
  expect_face(faces[0], {Eigen::Vector3d(0.2, 0.05, 0.1), Eigen::Vector3d(0.2, 0.2, 0.1), Eigen::Vector3d(0.2, 0.2, 0.0), Eigen::Vector3d(0.2, 0.05, 0.0)});
  // Either order: the face runs from the upper patch down.
  faces.clear();
  add_drop_faces(floor, up, 0.0, top, up, 0.1, 0.05, faces);
  ASSERT_EQ(faces.size(), 1U);
  expect_face(faces[0], {Eigen::Vector3d(0.2, 0.05, 0.1), Eigen::Vector3d(0.2, 0.2, 0.1), Eigen::Vector3d(0.2, 0.2, 0.0), Eigen::Vector3d(0.2, 0.05, 0.0)});
  // A 10 cm difference is within a 12 cm step limit.
  faces.clear();
  add_drop_faces(top, up, 0.1, floor, up, 0.0, 0.12, faces);
  EXPECT_TRUE(faces.empty());
  // A ramp's side (z = y / 2) above the floor: the face starts where the drop passes 5 cm.
  const Eigen::Vector3d ramp_normal = Eigen::Vector3d(0.0, -0.5, 1.0).normalized();
  const Polygon3d ramp = patch_on(0.0, 0.0, 0.2, 0.2, ramp_normal, 0.0);
  const Polygon3d beside = patch_on(0.2, 0.0, 0.4, 0.2, up, 0.0);
  add_drop_faces(ramp, ramp_normal, 0.0, beside, up, 0.0, 0.05, faces);
  ASSERT_EQ(faces.size(), 1U);
  expect_face(faces[0], {Eigen::Vector3d(0.2, 0.1, 0.05), Eigen::Vector3d(0.2, 0.2, 0.1), Eigen::Vector3d(0.2, 0.2, 0.0), Eigen::Vector3d(0.2, 0.1, 0.0)});
  // Along y too: the floor in front of the top's side y = 0.2.
  faces.clear();
  add_drop_faces(top, up, 0.1, patch_on(0.1, 0.2, 0.3, 0.4, up, 0.0), up, 0.0, 0.05, faces);
  ASSERT_EQ(faces.size(), 1U);
  expect_face(faces[0], {Eigen::Vector3d(0.1, 0.2, 0.1), Eigen::Vector3d(0.2, 0.2, 0.1), Eigen::Vector3d(0.2, 0.2, 0.0), Eigen::Vector3d(0.1, 0.2, 0.0)});
  // No shared side: a gap between them, one over the other, or touching at a corner only.
  faces.clear();
  add_drop_faces(top, up, 0.1, patch_on(0.25, 0.0, 0.4, 0.2, up, 0.0), up, 0.0, 0.05, faces);
  add_drop_faces(top, up, 0.1, patch_on(0.0, 0.0, 0.2, 0.2, up, 0.0), up, 0.0, 0.05, faces);
  add_drop_faces(top, up, 0.1, patch_on(0.2, 0.2, 0.4, 0.4, up, 0.0), up, 0.0, 0.05, faces);
  EXPECT_TRUE(faces.empty());
}

bool inside_diametral_sphere(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Circumcentre of abc in its plane.
  const Eigen::Vector3d ab = b - a, ac = c - a, n = ab.cross(ac);
  const Eigen::Vector3d centre = a + (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2.0 * n.squaredNorm());
  return (p - centre).norm() < (a - centre).norm() * (1.0 - 1e-9);
}

TEST(DelaunaySurfaceMesh, KeepsShortGabrielFacetsOfANoisySurface) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 400; ++i) {  // a wavy 0.6 x 0.6 m surface, ~3 cm spacing
    const double x = 0.6 * u(rng), y = 0.6 * u(rng);
    points.emplace_back(x, y, 0.05 * std::sin(6.0 * x) + noise(rng));
  }
  const TriangleMesh mesh = delaunay_surface_mesh(points, 0.09, 3.0);
  ASSERT_EQ(mesh.vertices.size(), points.size());
  ASSERT_GT(mesh.triangles.size(), 300U);
  std::set<std::int32_t> used;
  for (const auto& t : mesh.triangles) {
    const auto& a = points[static_cast<std::size_t>(t[0])];
    const auto& b = points[static_cast<std::size_t>(t[1])];
    const auto& c = points[static_cast<std::size_t>(t[2])];
    EXPECT_LE(std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()}), 0.09 + 1e-12);
    // Brute force: no other input point inside the facet's diametral sphere (Gabriel).
    for (std::size_t q = 0; q < points.size(); ++q) {
      if (static_cast<std::int32_t>(q) == t[0] || static_cast<std::int32_t>(q) == t[1] || static_cast<std::int32_t>(q) == t[2]) continue;
      ASSERT_FALSE(inside_diametral_sphere(points[q], a, b, c)) << "point " << q << " inside a kept facet's diametral sphere";
    }
    used.insert(t.begin(), t.end());
  }
  EXPECT_GT(used.size(), points.size() * 9 / 10);  // the mesh reaches almost every sample
}

TEST(DelaunaySurfaceMesh, DoesNotBridgeObjectsFartherApartThanTheBound) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      points.emplace_back(0.02 * i, 0.02 * j, 0.0);         // object 1: x in [0, 0.18]
      points.emplace_back(0.30 + 0.02 * i, 0.02 * j, 0.001 * i);  // object 2, 12 cm away
    }
  const TriangleMesh mesh = delaunay_surface_mesh(points, 0.09, 3.0);
  EXPECT_FALSE(mesh.triangles.empty());
  for (const auto& t : mesh.triangles) {
    const bool first = points[static_cast<std::size_t>(t[0])].x() < 0.25;
    for (const std::int32_t v : t) EXPECT_EQ(points[static_cast<std::size_t>(v)].x() < 0.25, first);
  }
}

TEST(DelaunaySurfaceMesh, DegenerateAndBadInput) {
  EXPECT_TRUE(delaunay_surface_mesh({}, 0.1, 3.0).triangles.empty());
  EXPECT_TRUE(delaunay_surface_mesh({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()}, 0.1, 3.0).triangles.empty());
  const std::vector<Eigen::Vector3d> same(10, Eigen::Vector3d(1, 2, 3));  // 10 duplicates
  EXPECT_TRUE(delaunay_surface_mesh(same, 0.1, 3.0).triangles.empty());
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 20; ++i) line.emplace_back(0.01 * i, 0.0, 0.0);
  EXPECT_TRUE(delaunay_surface_mesh(line, 0.1, 3.0).triangles.empty());
  EXPECT_THROW((void)delaunay_surface_mesh({Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()}, 0.1, 3.0),
               InvalidArgument);
  EXPECT_THROW((void)delaunay_surface_mesh(line, 0.0, 3.0), InvalidArgument);
  EXPECT_THROW((void)delaunay_surface_mesh(line, 0.1, 60.0), InvalidArgument);
}

// Triangles as sorted vertex triples.
std::set<std::array<std::int32_t, 3>> triangle_set(const TriangleMesh& mesh) {
  std::set<std::array<std::int32_t, 3>> out;
  for (auto t : mesh.triangles) {
    std::sort(t.begin(), t.end());
    out.insert(t);
  }
  return out;
}

// Noisy samples of a wavy surface, a blob (a bush: points in a volume) and far sparse points.
std::vector<Eigen::Vector3d> mixed_samples() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 600; ++i) {
    const double x = 0.8 * u(rng), y = 0.8 * u(rng);
    points.emplace_back(x, y, 0.05 * std::sin(6.0 * x) + noise(rng));
  }
  for (int i = 0; i < 300; ++i) points.emplace_back(1.5 + 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
  for (int i = 0; i < 100; ++i) points.emplace_back(3.0 + 0.07 * i, 0.5 * u(rng), 0.02 * u(rng));  // a sparse scan line
  return points;
}

TEST(GabrielSurfaceMesh, FindsTheFacetsOfTheDelaunayMesher) {
  const std::vector<Eigen::Vector3d> points = mixed_samples();
  for (const double min_angle : {0.0, 3.0, 20.0}) {
    const TriangleMesh local = gabriel_surface_mesh(points, 0.09, min_angle);
    const TriangleMesh delaunay = delaunay_surface_mesh(points, 0.09, min_angle);
    ASSERT_EQ(local.vertices.size(), points.size());
    EXPECT_GT(local.triangles.size(), 500U);
    EXPECT_EQ(local.triangles.size(), triangle_set(local).size()) << "each triangle once";
    EXPECT_EQ(triangle_set(local), triangle_set(delaunay)) << "min angle " << min_angle;
    for (const auto& t : local.triangles) EXPECT_TRUE(t[0] < t[1] && t[1] < t[2]);
  }
  // Far from the origin, as map-frame points can be.
  std::vector<Eigen::Vector3d> far = points;
  for (Eigen::Vector3d& p : far) p += Eigen::Vector3d(4000.0, -2500.0, 30.0);
  EXPECT_EQ(triangle_set(gabriel_surface_mesh(far, 0.09, 3.0)), triangle_set(delaunay_surface_mesh(far, 0.09, 3.0)));
  // Clusters 10,000 km apart along each axis: cell codes of more than 63 bits (the comparison sort).
  std::vector<Eigen::Vector3d> spread = points;
  for (const Eigen::Vector3d& offset : {Eigen::Vector3d(1e7, 0, 0), Eigen::Vector3d(0, 1e7, 0), Eigen::Vector3d(0, 0, 1e7)})
    for (const Eigen::Vector3d& p : points) spread.push_back(p + offset);
  const TriangleMesh spread_mesh = gabriel_surface_mesh(spread, 0.09, 3.0);
  EXPECT_EQ(spread_mesh.triangles.size(), 4 * gabriel_surface_mesh(points, 0.09, 3.0).triangles.size());
  EXPECT_EQ(triangle_set(spread_mesh), triangle_set(delaunay_surface_mesh(spread, 0.09, 3.0)));
}

TEST(GabrielSurfaceMesh, DegenerateAndBadInput) {
  EXPECT_TRUE(gabriel_surface_mesh({}, 0.1, 3.0).triangles.empty());
  const std::vector<Eigen::Vector3d> same(10, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(gabriel_surface_mesh(same, 0.1, 3.0).triangles.empty());
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 20; ++i) line.emplace_back(0.01 * i, 0.0, 0.0);
  EXPECT_TRUE(gabriel_surface_mesh(line, 0.1, 0.0).triangles.empty());
  // A duplicated triangle corner counts once: one triangle, on the lowest indices.
  const std::vector<Eigen::Vector3d> corner{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0, 0.05, 0),
                                            Eigen::Vector3d(0.05, 0, 0)};
  const TriangleMesh one = gabriel_surface_mesh(corner, 0.09, 3.0);
  ASSERT_EQ(one.triangles.size(), 1U);
  EXPECT_EQ(one.triangles[0], (std::array<std::int32_t, 3>{0, 1, 2}));
  EXPECT_THROW((void)gabriel_surface_mesh({Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()}, 0.1, 3.0),
               InvalidArgument);
  EXPECT_THROW((void)gabriel_surface_mesh(line, 0.0, 3.0), InvalidArgument);
  EXPECT_THROW((void)gabriel_surface_mesh(line, 0.1, 60.0), InvalidArgument);
}

// A unit square of two triangles in a tilted plane: its four outer edges get a strip each, in the
// plane and square to the edge, and its diagonal (two triangles) none.
TEST(ExtendBoundaryEdges, StripsBeyondTheOuterEdgesInTheTrianglesPlane) {
  const Eigen::Isometry3d T = Eigen::Translation3d(5.0, -2.0, 1.0) * Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized());
  TriangleMesh mesh;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(0, 1, 0)})
    mesh.vertices.push_back(T * p);
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  navigable_detail::MeshScratch scratch;
  navigable_detail::extend_boundary_edges(0.1, scratch, mesh);
  ASSERT_EQ(mesh.triangles.size(), 2U + 4U * 2U);
  ASSERT_EQ(mesh.vertices.size(), 4U + 4U * 2U);
  const Eigen::Vector3d normal = T.linear() * Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector2d> added;
  for (std::size_t v = 4; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3d local = T.inverse() * mesh.vertices[v];
    EXPECT_NEAR(normal.dot(mesh.vertices[v] - mesh.vertices[0]), 0.0, 1e-12) << "in the plane";
    added.push_back(local.head<2>());
  }
  // Each added vertex is a corner moved 0.1 out across one of its two edges.
  std::vector<Eigen::Vector2d> expected{{0, -0.1}, {1, -0.1}, {1.1, 0}, {1.1, 1}, {1, 1.1}, {0, 1.1}, {-0.1, 1}, {-0.1, 0}};
  for (const Eigen::Vector2d& e : expected) {
    EXPECT_TRUE(std::any_of(added.begin(), added.end(), [&](const Eigen::Vector2d& a) { return (a - e).norm() < 1e-12; }))
        << e.transpose();
  }
  // Every strip triangle has an area of 0.05 (half of 1 x 0.1): none is degenerate or doubled.
  double strip_area = 0.0;
  for (std::size_t t = 2; t < mesh.triangles.size(); ++t) {
    const auto& [a, b, c] = mesh.triangles[t];
    const double area = 0.5 * (mesh.vertices[b] - mesh.vertices[a]).cross(mesh.vertices[c] - mesh.vertices[a]).norm();
    EXPECT_NEAR(area, 0.05, 1e-12);
    strip_area += area;
  }
  EXPECT_NEAR(strip_area, 0.4, 1e-12);
  // No boundary, nothing to extend; an empty mesh stays empty.
  TriangleMesh closed;
  closed.vertices = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1)};
  closed.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  navigable_detail::extend_boundary_edges(0.1, scratch, closed);
  EXPECT_EQ(closed.triangles.size(), 4U);
  TriangleMesh empty;
  navigable_detail::extend_boundary_edges(0.1, scratch, empty);
  EXPECT_TRUE(empty.triangles.empty());
}

// A line of five samples 4 cm apart seen from above, and a triangle beside it: the line gets one
// strip per pair of neighbours along it (none across the gap to the lone sample 20 cm on, none
// from the triangle's vertices), each 2 x 1 cm wide in the plane facing the sensor.
TEST(AddLineStrips, JoinsAPointNoTriangleHoldsToItsNeighboursAlongItsLine) {
  TriangleMesh mesh;
  for (int k = 0; k < 5; ++k) mesh.vertices.emplace_back(0.04 * k, 0.0, 0.0);
  mesh.vertices.emplace_back(0.36, 0.0, 0.0);  // alone: 20 cm from the line's end
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0.5, 0), Eigen::Vector3d(0.05, 0.5, 0), Eigen::Vector3d(0, 0.55, 0)}) mesh.vertices.push_back(p);
  mesh.triangles = {{6, 7, 8}};
  navigable_detail::MeshScratch scratch;
  scratch.input_view.assign(mesh.vertices.size(), Eigen::Vector3d::UnitZ());
  navigable_detail::add_line_strips(mesh.vertices.size(), 0.09, 0.01, scratch, mesh);
  ASSERT_EQ(mesh.triangles.size(), 1U + 4U * 4U) << "four pairs along the line, four triangles each";
  std::set<std::pair<std::int32_t, std::int32_t>> pairs;
  double area = 0.0;
  for (std::size_t t = 1; t < mesh.triangles.size(); ++t) {
    const auto& [a, b, c] = mesh.triangles[t];
    const Eigen::Vector3d n = (mesh.vertices[b] - mesh.vertices[a]).cross(mesh.vertices[c] - mesh.vertices[a]);
    EXPECT_NEAR(n.x(), 0.0, 1e-15);
    EXPECT_NEAR(n.y(), 0.0, 1e-15);  // in the plane z = 0, which faces the sensor above
    area += 0.5 * n.norm();
    if (b < 5) pairs.emplace(std::min(a, b), std::max(a, b));
    for (const std::int32_t v : {a, b, c}) EXPECT_TRUE(v < 5 || v >= 9) << "the lone sample and the triangle's vertices get none";
  }
  EXPECT_EQ(pairs, (std::set<std::pair<std::int32_t, std::int32_t>>{{0, 1}, {1, 2}, {2, 3}, {3, 4}}));
  EXPECT_NEAR(area, 4 * 0.04 * 0.02, 1e-12);
  for (const auto& p : {Eigen::Vector3d(0.06, 0.009, 0.0), Eigen::Vector3d(0.15, -0.009, 0.0)}) {
    bool covered = false;  // inside one of the strips' triangles (all in z = 0)
    for (std::size_t t = 1; t < mesh.triangles.size() && !covered; ++t) {
      const auto& tri = mesh.triangles[t];
      const auto side = [&](int i, int j) {
        const Eigen::Vector3d e = mesh.vertices[tri[j]] - mesh.vertices[tri[i]], q = p - mesh.vertices[tri[i]];
        return e.x() * q.y() - e.y() * q.x();
      };
      const double s0 = side(0, 1), s1 = side(1, 2), s2 = side(2, 0);
      covered = (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
    }
    EXPECT_TRUE(covered) << p.transpose();
  }
  // Seen end-on (the sensor along the line) there is no strip; one point alone makes none.
  TriangleMesh end_on;
  end_on.vertices = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.04, 0, 0)};
  scratch.input_view.assign(2, Eigen::Vector3d::UnitX());
  navigable_detail::add_line_strips(2, 0.09, 0.01, scratch, end_on);
  EXPECT_TRUE(end_on.triangles.empty());
  TriangleMesh one;
  one.vertices = {Eigen::Vector3d(0, 0, 0)};
  navigable_detail::add_line_strips(1, 0.09, 0.01, scratch, one);
  EXPECT_TRUE(one.triangles.empty());
}

// A far column of four samples 15 cm apart (beyond the 9 cm bound) seen from the side: joined by
// the long strips when their test keeps them, not when it refuses; and a sample whose spacing is
// 4 cm (a neighbour that close) is joined to nothing 15 cm away (3 x 4 cm < 15 cm).
TEST(AddLineStrips, LongStripsFollowTheSpacingRuleAndTheirTest) {
  const auto column = [](bool crowded) {
    TriangleMesh mesh;
    for (int k = 0; k < 4; ++k) mesh.vertices.emplace_back(20.0, 3.0, 0.2 + 0.15 * k);
    if (crowded) mesh.vertices.emplace_back(20.0, 3.04, 0.2);  // 4 cm beside the lowest sample
    return mesh;
  };
  navigable_detail::MeshScratch scratch;
  const auto strips = [&](TriangleMesh mesh, bool keep) {
    const auto samples = static_cast<std::int32_t>(mesh.vertices.size());
    scratch.input_view.assign(mesh.vertices.size(), Eigen::Vector3d(-1.0, 0.0, 0.0));
    const navigable_detail::LongStrips long_strips{.max_edge = 0.35, .spacing_ratio = 3.0,
                                                   .keep = [keep](std::uint32_t, std::uint32_t) { return keep; }};
    navigable_detail::add_line_strips(mesh.vertices.size(), 0.09, 0.025, scratch, mesh, long_strips);
    std::set<std::pair<std::int32_t, std::int32_t>> pairs;
    for (const auto& [a, b, c] : mesh.triangles)
      if (b < samples) pairs.emplace(std::min(a, b), std::max(a, b));  // the half with the pair as an edge
    return pairs;
  };
  using Pairs = std::set<std::pair<std::int32_t, std::int32_t>>;
  EXPECT_EQ(strips(column(false), true), (Pairs{{0, 1}, {1, 2}, {2, 3}}));
  EXPECT_TRUE(strips(column(false), false).empty());
  // The crowded sample and the lowest one: one short strip; the lowest is joined to nothing above.
  EXPECT_EQ(strips(column(true), true), (Pairs{{0, 4}, {1, 2}, {2, 3}}));
}

// A constructed terrain seen from above: floor z = 0 for x < 0, then either a step of @p step
// (with its riser, unless @p riser is false) or a ramp of @p ramp_deg, both 3 m wide (y in [-1.5, 1.5]).
PointCloud terrain(double step, double ramp_deg, bool riser = true) {
  PointCloud cloud;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.003);
  const auto add = [&](double x, double y, double z) { cloud.points.emplace_back(x, y, z + noise(rng)); };
  for (double x = -2.0; x < 2.0; x += 0.02) {
    for (double y = -1.5; y < 1.5; y += 0.02) {
      if (x < 0.0) add(x, y, 0.0);
      else add(x, y, step + std::tan(ramp_deg * kDeg) * x);
    }
  }
  for (double z = 0.0; riser && z < step; z += 0.02)
    for (double y = -1.5; y < 1.5; y += 0.02) add(0.0, y, z);
  cloud.sensor_pose = Eigen::Translation3d(-3.0, 0.0, 3.0) * Eigen::Isometry3d::Identity();
  cloud.set_unorganized();
  return cloud;
}

// The spaces that hold the floor (x < -0.5) and the far side (x > 0.5) points.
std::pair<std::set<std::int32_t>, std::set<std::int32_t>> spaces_of_sides(const PointCloud& cloud, const std::vector<std::int32_t>& labels) {
  std::set<std::int32_t> floor, far;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (labels[i] < 0) continue;
    if (cloud.points[i].x() < -0.5) floor.insert(labels[i]);
    if (cloud.points[i].x() > 0.5) far.insert(labels[i]);
  }
  return {floor, far};
}

TEST(NavigableSpace, ATallStepSeparatesTwoSpacesAndALowOneDoesNot) {
  for (const double step : {0.15, 0.03}) {
    NavigableSpacePipeline pipeline;
    const PointCloud cloud = terrain(step, 0.0);
    const NavigableSpaceUpdate update = pipeline.update(cloud);
    const auto [floor, far] = spaces_of_sides(cloud, update.labels);
    ASSERT_EQ(floor.size(), 1U) << "step " << step;
    ASSERT_EQ(far.size(), 1U) << "step " << step;
    if (step > pipeline.config().max_step_height) {
      EXPECT_NE(*floor.begin(), *far.begin()) << "a " << step << " m step must separate the spaces";
    } else {
      EXPECT_EQ(*floor.begin(), *far.begin()) << "a " << step << " m step is within the limit";
    }
  }
}

// A step whose riser no ray saw: the floor's and the top's planar leaves touch, and the mesh gets
// the vertical face between their patches along the step's edge, the grid occupied cells there;
// a step within the limit gets neither.
TEST(NavigableSpace, AStepBetweenTwoPatchesIsADropFaceInTheMesh) {
  NavigableSpacePipeline pipeline;
  const NavigableSpaceResult tall = pipeline.update(terrain(0.12, 0.0, false)).result;
  ASSERT_GT(tall.num_drop_faces, 0U);
  const TriangleMesh& mesh = tall.obstacle_mesh;
  ASSERT_GE(mesh.vertices.size(), 4 * tall.num_drop_faces);
  double length = 0.0;
  for (std::size_t v = mesh.vertices.size() - 4 * tall.num_drop_faces; v < mesh.vertices.size(); v += 4) {
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_NEAR(mesh.vertices[v + k].x(), 0.0, 1e-9);
      EXPECT_NEAR(mesh.vertices[v + k].z(), k < 2 ? 0.12 : 0.0, 0.01);
    }
    length += std::abs(mesh.vertices[v + 1].y() - mesh.vertices[v].y());
  }
  EXPECT_GE(length, 0.9 * 3.0) << "the faces run along the step's 3 m edge";
  // The grid: occupied either side of the edge (no obstacle cell marks it), free away from it.
  const TraversabilityGrid& grid = tall.grid;
  const auto cell = [&](double x, double y) {
    const auto column = static_cast<int>(std::floor((x - grid.origin.x()) / grid.resolution));
    const auto row = static_cast<int>(std::floor((y - grid.origin.y()) / grid.resolution));
    return grid.cells[static_cast<std::size_t>(row) * static_cast<std::size_t>(grid.width) + static_cast<std::size_t>(column)];
  };
  std::size_t blocked = 0, rows = 0;
  for (double y = -1.2; y <= 1.2; y += grid.resolution, ++rows)
    blocked += cell(-0.25 * grid.resolution, y) == TraversabilityGrid::kOccupied && cell(0.25 * grid.resolution, y) == TraversabilityGrid::kOccupied;
  EXPECT_GE(blocked, rows * 9 / 10);
  EXPECT_EQ(cell(-1.0, 0.0), TraversabilityGrid::kFree);
  EXPECT_EQ(cell(1.0, 0.0), TraversabilityGrid::kFree);
  NavigableSpacePipeline low;
  const NavigableSpaceResult within = low.update(terrain(0.03, 0.0, false)).result;
  EXPECT_EQ(within.num_drop_faces, 0U);
  EXPECT_EQ(std::count(within.grid.cells.begin(), within.grid.cells.end(), TraversabilityGrid::kOccupied), 0);
}

// The mixed scene's drops lie along the outline of the ramp and platform (x in [0, 3], y in [-2,
// -0.8]), not inside: a patch is the bounding box of its leaf's cells, and the floor's 1.6 m leaf,
// which holds a few cells at the ramp's foot, has one that reaches under the ramp; a face is kept
// only where both leaves have cells beside it (one stood 55 cm inside the ramp without that).
TEST(NavigableSpace, DropFacesLieOnTheOutlineOfTheRampAndPlatform) {
  SimulationConfig sim_config;
  sim_config.scene = SceneKind::kMixed;
  const Simulation sim = simulate(sim_config);
  NavigableSpacePipeline pipeline;
  const NavigableSpaceResult result = pipeline.update(sim.scans[0].cloud).result;
  ASSERT_GE(result.num_drop_faces, 5U);
  const auto& vertices = result.obstacle_mesh.vertices;
  for (std::size_t v = vertices.size() - 4 * result.num_drop_faces; v < vertices.size(); ++v) {
    const Eigen::Vector3d& p = vertices[v];
    const double to_outline = std::min({std::abs(p.y() + 0.8), std::abs(p.y() + 2.0), std::abs(p.x()), std::abs(p.x() - 3.0)});
    EXPECT_LE(to_outline, 0.06) << "drop face corner " << p.transpose();
  }
}

// The leaves must partition the map's cells whatever the top-leaf size, also where a top leaf is
// smaller than the map's storage blocks (the cells arrive in Morton order, not block by block).
TEST(NavigableSpace, LeavesPartitionTheMapsCellsAtEveryTopLeafSize) {
  const PointCloud cloud = terrain(0.15, 0.0);  // both sides of x = 0 and y = 0: negative keys too
  for (int levels = 0; levels <= 6; ++levels) {
    NavigableSpaceConfig config;
    config.leaf_levels = levels;
    NavigableSpacePipeline pipeline(config);
    const NavigableSpaceUpdate update = pipeline.update(cloud);
    std::size_t map_points = 0;
    pipeline.map().for_each_occupied_statistics([&](const NodeStatistics& s) { map_points += s.point_count; });
    const double resolution = pipeline.map().resolution();
    std::set<std::tuple<int, int, int, int>> cubes;
    std::size_t leaf_points = 0;
    for (const NavigableLeaf& leaf : update.result.leaves) {
      ASSERT_LE(leaf.level, levels);
      EXPECT_TRUE(cubes.insert({leaf.level, leaf.key.x(), leaf.key.y(), leaf.key.z()}).second) << "a cube listed twice at levels " << levels;
      const double edge = resolution * (1 << leaf.level);
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(leaf.mean[a], leaf.key[a] * edge - 1e-9);
        EXPECT_LE(leaf.mean[a], (leaf.key[a] + 1) * edge + 1e-9);
      }
      leaf_points += leaf.num_points;
    }
    // No leaf lies inside another: none of a leaf's enclosing cubes is a leaf.
    for (const NavigableLeaf& leaf : update.result.leaves) {
      for (int m = leaf.level + 1; m <= levels; ++m) {
        const int shift = m - leaf.level;
        EXPECT_EQ(cubes.count({m, leaf.key.x() >> shift, leaf.key.y() >> shift, leaf.key.z() >> shift}), 0U) << "levels " << levels;
      }
    }
    EXPECT_EQ(leaf_points, map_points) << "levels " << levels;
    EXPECT_GT(update.result.spaces.size(), 0U) << "levels " << levels;
  }
}

TEST(NavigableSpace, ARampWithinTheSlopeLimitJoinsTheFloorAndASteeperOneDoesNot) {
  NavigableSpacePipeline gentle;
  const PointCloud ramp = terrain(0.0, 10.0);
  const NavigableSpaceUpdate joined = gentle.update(ramp);
  const auto [floor, far] = spaces_of_sides(ramp, joined.labels);
  ASSERT_EQ(floor.size(), 1U);
  EXPECT_EQ(far, floor);
  NavigableSpacePipeline steep;
  const PointCloud wall_like = terrain(0.0, 30.0);  // above the 20 degree limit
  const NavigableSpaceUpdate split = steep.update(wall_like);
  const auto [floor2, far2] = spaces_of_sides(wall_like, split.labels);
  EXPECT_EQ(floor2.size(), 1U);
  EXPECT_TRUE(far2.empty()) << "a 30 degree slope is not navigable";
  // The steep ramp is an obstacle: in the mesh, and occupied in the grid.
  EXPECT_GT(split.result.obstacle_mesh.triangles.size(), 100U);
  const TraversabilityGrid& grid = split.result.grid;
  const int x = static_cast<int>((1.5 - grid.origin.x()) / grid.resolution), y = static_cast<int>((0.0 - grid.origin.y()) / grid.resolution);
  EXPECT_EQ(grid.cells[static_cast<std::size_t>(y * grid.width + x)], TraversabilityGrid::kOccupied);
  const int fx = static_cast<int>((-1.0 - grid.origin.x()) / grid.resolution);
  EXPECT_EQ(grid.cells[static_cast<std::size_t>(y * grid.width + fx)], TraversabilityGrid::kFree);
}

// A kerb's face seen by three scan lines (a far spinning LIDAR's rings), each a line of sparse cells
// beside dense road and sidewalk. The lines rise by more than a step within one x-y column, so the
// middle one is an obstacle too, not only the top one that stands 10 cm above the road (without
// the column rule, half of its cells were unknown). The bottom one, 3 cm up, is within a step of the
// road and joins the road's leaves at the kerb's foot: not checked.
TEST(NavigableSpace, ScanLinesStackedOnAKerbsFaceAreObstacles) {
  PointCloud cloud;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  const auto add = [&](double x, double y, double z) { cloud.points.emplace_back(x, y, z + noise(rng)); };
  for (double y = -1.0; y < 1.0; y += 0.02) {
    for (double x = -1.5; x < 0.95; x += 0.02) add(x, y, 0.0);   // road
    for (double x = 1.01; x < 2.5; x += 0.02) add(x, y, 0.15);   // sidewalk
  }
  for (const double z : {0.03, 0.08, 0.12})
    for (double y = -1.0; y < 1.0; y += 0.04) cloud.points.emplace_back(0.97, y, z);  // the face: one 5 cm cell row in x
  cloud.sensor_pose = Eigen::Translation3d(-3.0, 0.0, 1.5) * Eigen::Isometry3d::Identity();
  cloud.set_unorganized();
  NavigableSpacePipeline pipeline;
  const NavigableSpaceUpdate update = pipeline.update(cloud);
  for (const double z : {0.08, 0.12}) {
    std::size_t cells = 0;  // obstacle cells of the line (one mean each): 40 along its 2 m
    for (const Eigen::Vector3d& p : update.result.obstacle_points) cells += std::abs(p.x() - 0.97) < 0.02 && std::abs(p.z() - z) < 0.01;
    EXPECT_EQ(cells, 40U) << "the scan line at z = " << z << " m";
  }
  // The road and the sidewalk stay navigable: two spaces, the kerb (15 cm) between them.
  EXPECT_EQ(update.result.spaces.size(), 2U);
}

// A far car's lowest scan line: a few samples 6 cm above the road, in the car's shadow (no road
// under them), in a top leaf of their own beside the one holding the column of samples on the
// car's front (both sparse: too few points). Neither tall, nor 10 cm above the ground, nor beside a
// non-sparse obstacle, nor over a rising column: they were left unknown. The column beside them
// reaches up, so they are the car's.
TEST(NavigableSpace, ALowSparseLineBesideATallSparseOneIsAnObstacle) {
  PointCloud cloud;
  for (double y = -1.0; y < 1.0; y += 0.02)
    for (double x = -1.5; x < -0.1; x += 0.02) cloud.points.emplace_back(x, y, 0.0);  // road, up to the shadow
  for (double z = 0.15; z < 0.95; z += 0.15) cloud.points.emplace_back(1.58, 0.01, z);  // the car's front: one column
  for (const double y : {-0.09, -0.03, 0.03, 0.09}) cloud.points.emplace_back(1.62, y, 0.06);  // its lowest line, next top leaf
  cloud.sensor_pose = Eigen::Translation3d(-3.0, 0.0, 1.5) * Eigen::Isometry3d::Identity();
  cloud.set_unorganized();
  NavigableSpacePipeline pipeline;
  const NavigableSpaceUpdate update = pipeline.update(cloud);
  std::size_t line = 0, column = 0;
  for (const Eigen::Vector3d& p : update.result.obstacle_points) {
    line += std::abs(p.x() - 1.62) < 0.02 && std::abs(p.z() - 0.06) < 0.02;
    column += std::abs(p.x() - 1.58) < 0.02 && p.z() > 0.1;
  }
  EXPECT_EQ(column, 6U) << "the column reaches up: an obstacle";
  EXPECT_EQ(line, 4U) << "the line's four cells, one sample each";
  EXPECT_EQ(update.result.spaces.size(), 1U);
}

TEST(NavigableSpace, RegionsContractAndOutputs) {
  NavigableSpacePipeline pipeline;
  const NavigableSpaceUpdate update = pipeline.update(terrain(0.15, 0.0));
  ASSERT_EQ(update.result.document.regions.size(), 2U);
  for (const PlanarRegion& region : update.result.document.regions) {
    EXPECT_EQ(region.kind, "navigable");
    EXPECT_GT(region.area, 5.0);
    EXPECT_FALSE(region.convex_polygons.empty());
    EXPECT_GT(region.normal.z(), 0.99);
  }
  const auto dir = std::filesystem::temp_directory_path() / "planemap_navigable_test";
  std::filesystem::create_directories(dir);
  write_traversability(dir / "t.pgm", dir / "t.yaml", update.result.grid);
  write_mesh_ply(dir / "o.ply", update.result.obstacle_mesh);
  write_patches_ply(dir / "p.ply", update.result);
  std::ifstream pgm(dir / "t.pgm", std::ios::binary);
  std::string magic, comment;
  int width = 0, height = 0, max = 0;
  pgm >> magic;
  pgm.ignore();
  std::getline(pgm, comment);
  pgm >> width >> height >> max;
  EXPECT_EQ(magic, "P5");
  EXPECT_EQ(width, update.result.grid.width);
  EXPECT_EQ(height, update.result.grid.height);
  EXPECT_EQ(std::filesystem::file_size(dir / "t.pgm") - static_cast<std::uintmax_t>(pgm.tellg()) - 1,
            static_cast<std::uintmax_t>(width) * static_cast<std::uintmax_t>(height));
  std::ifstream yaml(dir / "t.yaml");
  const std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("image: t.pgm"), std::string::npos);
  EXPECT_NE(text.find("mode: trinary"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(NavigableSpace, EmptyAndDegenerateInput) {
  NavigableSpacePipeline pipeline;
  const NavigableSpaceUpdate empty = pipeline.update(PointCloud{});
  EXPECT_TRUE(empty.result.spaces.empty());
  EXPECT_TRUE(empty.result.obstacle_mesh.triangles.empty());
  PointCloud same;
  same.points.assign(10, Eigen::Vector3f(1, 2, 0));  // 10 duplicate points
  same.points.emplace_back(NAN, 0, 0);
  same.set_unorganized();
  const NavigableSpaceUpdate duplicates = pipeline.update(same);
  EXPECT_TRUE(duplicates.result.spaces.empty());
  EXPECT_EQ(duplicates.labels.size(), 11U);
  EXPECT_EQ(duplicates.labels.back(), -1);
}

TEST(NavigableSpace, BadParametersAreRejected) {
  NavigableSpaceConfig config;
  config.max_step_height = -0.1;
  EXPECT_THROW({ NavigableSpacePipeline pipeline(config); }, InvalidArgument);
  config = {};
  config.map.resolution = -1.0;
  EXPECT_THROW({ NavigableSpacePipeline pipeline(config); }, InvalidArgument);
  config = {};
  config.leaf_levels = 9;
  EXPECT_THROW({ NavigableSpacePipeline pipeline(config); }, InvalidArgument);
  const OccupancyMap map(OccupancyMapConfig{.resolution = 0.02});
  EXPECT_THROW((void)extract_navigable_space(map, NavigableSpaceConfig{}), InvalidArgument);  // 2 cm map, 5 cm config
  config = {};
  config.mesh_sparse_spacing_ratio = 0.5;
  EXPECT_THROW({ NavigableSpacePipeline pipeline(config); }, InvalidArgument);
  config = {};
  config.mesh_boundary_extension = -0.5;
  EXPECT_THROW({ NavigableSpacePipeline pipeline(config); }, InvalidArgument);
  config = {};
  config.mesh_sparse_max_edge = NAN;
  EXPECT_THROW({ NavigableSpacePipeline pipeline(config); }, InvalidArgument);
  config = {};
  config.flying_points.max_angle_deg = 0.0;
  EXPECT_THROW({ NavigableSpacePipeline pipeline(config); }, InvalidArgument);
}

// One scan line across a depth jump: a near wall (2 m) then a far one (4 m), with one mixed return
// at 3 m between them, as a spinning LIDAR gives at an object's edge.
PointCloud scan_line_with_a_mixed_return() {
  PointCloud cloud;
  for (int k = 0; k < 41; ++k) {
    const double azimuth = (-10.0 + 0.5 * k) * kDeg;
    const double range = k < 20 ? 2.0 / std::cos(azimuth) : k == 20 ? 3.0 : 4.0 / std::cos(azimuth);
    cloud.points.emplace_back(static_cast<float>(range * std::cos(azimuth)), static_cast<float>(range * std::sin(azimuth)), 0.0F);
  }
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  cloud.height = 1;
  return cloud;
}

TEST(NavigableSpace, TheFlyingPointFilterKeepsMixedReturnsOutOfTheMap) {
  const PointCloud line = scan_line_with_a_mixed_return();
  PointCloud organized = line;  // two identical rows: an organized scan
  organized.points.insert(organized.points.end(), line.points.begin(), line.points.end());
  organized.height = 2;
  const Eigen::Vector3d mixed = line.points[20].cast<double>();
  for (const bool filter : {true, false}) {
    NavigableSpaceConfig config;
    config.use_flying_point_filter = filter;
    NavigableSpacePipeline pipeline(config);
    (void)pipeline.update(organized);
    EXPECT_EQ(pipeline.map().state_at(mixed) == CellState::kOccupied, !filter) << (filter ? "filtered" : "unfiltered");
    EXPECT_EQ(pipeline.map().state_at(line.points[5].cast<double>()), CellState::kOccupied) << "the walls stay";
  }
}

// Two lids 12 cm apart at one height, in one planar octree leaf (1.6 m), too small together for a
// space, above a floor the sensor sees through the gap: each lid gets its own patch, and no
// triangle reaches from one to the other. Without the floor, nothing shows the gap free (as between
// a facade's far scan lines): one patch.
TEST(NavigableSpace, CoplanarObstaclesGetOnePatchEachWhereTheGapBetweenThemWasSeenFree) {
  for (const bool floor : {true, false}) {
    PointCloud cloud;
    std::mt19937 rng(4);
    std::normal_distribution<double> noise(0.0, 0.002);
    const auto add = [&](double x, double y, double z) {
      cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z + noise(rng)));
    };
    for (double x = 0.205; x < 0.55; x += 0.01)  // 0.35 x 1 m each, x in [0.2, 0.55] and [0.67, 1.02]
      for (double y = 0.205; y < 1.2; y += 0.01) {
        add(x, y, 0.5);
        add(x + 0.47, y, 0.5);
      }
    for (double x = 0.555; floor && x < 0.67; x += 0.01)
      for (double y = 0.205; y < 1.2; y += 0.01) add(x, y, -1.7);
    cloud.sensor_pose = Eigen::Translation3d(0.61, 0.7, 2.0) * Eigen::Isometry3d::Identity();
    cloud.set_unorganized();
    NavigableSpacePipeline pipeline;
    const NavigableSpaceUpdate update = pipeline.update(cloud);
    const TriangleMesh& mesh = update.result.obstacle_mesh;
    EXPECT_TRUE(update.result.spaces.empty()) << "0.7 m^2 of lids are obstacle tops";
    ASSERT_FALSE(mesh.triangles.empty());
    std::size_t across = 0;
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3d& first = mesh.vertices[static_cast<std::size_t>(t[0])];
      if (std::abs(first.z() - 0.5) > 0.05) continue;  // the floor strip
      for (const std::int32_t v : t) across += (mesh.vertices[static_cast<std::size_t>(v)].x() < 0.61) != (first.x() < 0.61) ? 1 : 0;
    }
    if (floor) {
      EXPECT_EQ(across, 0U) << "a triangle across the gap";
      EXPECT_EQ(update.result.num_obstacle_patches, 2U);
    } else {
      EXPECT_GT(across, 0U) << "one patch over both";
      EXPECT_EQ(update.result.num_obstacle_patches, 1U);
    }
  }
}

// A ground-truth face (convex, vertical at x = @p x, y and z in [0, 1]) of object @p object.
GroundTruthFace wall_face(std::int32_t id, const std::string& object, double x) {
  return GroundTruthFace{id, object, Eigen::Vector3d::UnitX(), x, {{x, 0, 0}, {x, 1, 0}, {x, 1, 1}, {x, 0, 1}}, false};
}

TEST(NavigableEvaluation, CountsTrianglesThatBridgeObjectsApartButNotObjectsThatTouch) {
  // Three walls: box 0 at x = 0, box 1 20 cm behind it, box 2 touching box 0 along its top edge.
  GroundTruth truth;
  truth.faces = {wall_face(0, "box 0 side 0", 0.0), wall_face(1, "box 1 side 0", 0.2),
                 GroundTruthFace{2, "box 2 top", Eigen::Vector3d::UnitZ(), 1.0, {{0, 0, 1}, {0, 1, 1}, {-1, 1, 1}, {-1, 0, 1}}, false}};
  PointCloud scan;
  const auto add = [&](double x, double y, double z, std::int32_t label) {
    scan.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    scan.label.push_back(label);
  };
  for (double y = 0.05; y < 1.0; y += 0.1)
    for (double z = 0.05; z < 0.9; z += 0.1) {  // box 0's points stop 10 cm short of box 2
      add(0.0, y, z, 0);
      add(0.2, y, z, 1);
      add(-z, y, 1.0, 2);
    }
  scan.sensor_pose = Eigen::Translation3d(-3.0, 0.5, 0.5) * Eigen::Isometry3d::Identity();
  scan.set_unorganized();
  NavigableSpaceResult result;
  result.obstacle_mesh.vertices = {{0.0, 0.05, 0.05}, {0.0, 0.15, 0.05}, {0.0, 0.05, 0.15},   // on box 0
                                   {0.2, 0.05, 0.15},                                           // on box 1
                                   {-0.05, 0.15, 1.0}, {0.0, 0.15, 0.85}};                      // on box 2, box 0
  result.obstacle_mesh.triangles = {{0, 1, 2}, {0, 1, 3}, {4, 5, 1}};
  const NavigableEvaluation e = evaluate_navigable(result, truth, {scan});
  ASSERT_EQ(e.bridging.size(), 1U) << "only the triangle from box 0 to box 1";
  EXPECT_EQ(e.bridging[0].triangle, 1U);
  EXPECT_EQ(e.bridging[0].first, "box 0");
  EXPECT_EQ(e.bridging[0].second, "box 1");
  EXPECT_NEAR(e.bridging[0].gap, 0.2, 1e-6);
  // Points beyond max_range are not scored: the map took no hits there.
  NavigableEvaluationSettings near_only;
  near_only.max_range = 3.05;
  const NavigableEvaluation near = evaluate_navigable(result, truth, {scan}, near_only);
  for (const ObstacleScore& o : near.obstacles) {
    if (o.name != "box 1") continue;
    EXPECT_GT(o.beyond_range, 0U);
    EXPECT_LT(o.points, 90U);
  }
}

// The figures on the simulated scenes (ground truth faces and labelled points): every
// object of 300 points or more, and those of @p small_objects, 95 % meshed.
void expect_scene_accuracy(SceneKind scene, SensorKind sensor, double min_coverage, const std::set<std::string>& small_objects = {}) {
  SimulationConfig sim_config;
  sim_config.scene = scene;
  sim_config.sensor = sensor;
  const Simulation sim = simulate(sim_config);
  NavigableSpacePipeline pipeline;
  const NavigableSpaceUpdate update = pipeline.update(sim.scans[0].cloud);
  const NavigableEvaluation e = evaluate_navigable(update.result, sim.truth, {sim.scans[0].cloud});
  EXPECT_GE(e.coverage, min_coverage) << to_string(scene);
  EXPECT_TRUE(e.bridging.empty()) << to_string(scene) << ": " << e.bridging.size() << " triangles bridge objects";
  EXPECT_LE(e.on_obstacle + e.over_nothing, 0.01) << to_string(scene);
  std::size_t small_met = 0;
  for (const ObstacleScore& o : e.obstacles) {
    if (o.points < 300 && small_objects.count(o.name) == 0) continue;
    EXPECT_GE(o.within_distance, 0.95) << to_string(scene) << ": " << o.name << " (" << o.points << " points)";
    small_met += small_objects.count(o.name);
  }
  EXPECT_EQ(small_met, small_objects.size()) << "each small object named is scored";
}

// The platform's side (59 points) is mostly the rims of its 5 cm cells: meshed once the mesh's
// boundary edges reach the outline the cells sample (94.9 % with the edges at the cell means).
// Where the ramp is low, its side's points (141 in all) lie in the planar leaves of the ramp and
// the floor beside it: the drop faces between their patches mesh them (85.8 % without).
TEST(NavigableSpaceAccuracy, Mixed) { expect_scene_accuracy(SceneKind::kMixed, SensorKind::kSpinningLidar, 0.95, {"platform", "ramp"}); }
// The shelf board (53 points) is seen at a grazing angle: its front corners are cells with a point
// or two that no triangle holds, meshed by their strips (90.6 % without).
TEST(NavigableSpaceAccuracy, Room) { expect_scene_accuracy(SceneKind::kRoom, SensorKind::kSpinningLidar, 0.95, {"shelf board 0"}); }

// The street from the HDL-64E: far objects are sampled by scan lines 10-20 cm apart, which the
// 9 cm triangles cannot join; the sparse pass, the boundary extension and the strips along lone
// scan lines mesh them without a bridge.
TEST(NavigableSpaceAccuracy, StreetFarObjectsAreMeshedWithoutBridges) {
  SimulationConfig sim_config;
  sim_config.scene = SceneKind::kStreet;
  sim_config.sensor = SensorKind::kVelodyneHdl64;
  const Simulation sim = simulate(sim_config);
  NavigableEvaluationSettings settings;
  NavigableSpaceConfig config;
  settings.max_range = config.map.max_range;
  std::map<std::string, double> meshed[3];
  for (const int run : {0, 1, 2}) {  // the 9 cm triangles alone, everything, everything after the paper's flying-point test
    const bool sparse = run > 0;
    config.mesh_sparse_max_edge = sparse ? NavigableSpaceConfig{}.mesh_sparse_max_edge : 0.0;
    config.mesh_boundary_extension = sparse ? NavigableSpaceConfig{}.mesh_boundary_extension : 0.0;
    config.flying_points.keep_continued_surfaces = run != 2;
    NavigableSpacePipeline pipeline(config);
    const NavigableSpaceUpdate update = pipeline.update(sim.scans[0].cloud);
    const NavigableEvaluation e = evaluate_navigable(update.result, sim.truth, {sim.scans[0].cloud}, settings);
    EXPECT_GE(e.coverage, 0.95);
    EXPECT_LE(e.on_obstacle + e.over_nothing, 0.01);
    EXPECT_TRUE(e.bridging.empty()) << e.bridging.size() << " triangles bridge objects, e.g. " << e.bridging[0].first << " - "
                                    << e.bridging[0].second;
    for (const ObstacleScore& o : e.obstacles) meshed[run][o.name] = o.within_distance;
  }
  // Trees (canopies 15-20 m away) and the far cars: from next to nothing to most of their points.
  for (const std::string name : {"tree north 0", "tree south 0", "car north 1", "car south 1"}) {
    ASSERT_EQ(meshed[1].count(name), 1U) << name;
    EXPECT_LT(meshed[0][name], 0.45) << name;
    EXPECT_GT(meshed[1][name], 0.85) << name;
  }
  // The kerbs' feet (sparse leaves beside the kerbs' obstacle leaves, below the height test) and the
  // scan lines on their faces (a column of cells rising by a step) are obstacles and meshed too:
  // the 95 %.
  for (const std::string name : {"kerb north", "kerb south"}) EXPECT_GE(meshed[1][name], 0.95) << name;
  // The facade 22-30 m away (y = 7 m: on a cell boundary): its scan lines' long triangles have
  // midpoints in the free cells just in front of it, which alone do not make them cross free space
  // (94.9 % when they did).
  EXPECT_GE(meshed[1]["building north 3"], 0.95);
  // Near objects stay as meshed as they were; cars south 0, north 1 and south 1 (9-22 m) are 97,
  // 97 and 95.5 % since their lone scan lines and columns have strips (93.9, 90.1 and 88.8 %
  // without) and car south 1's lowest line, beside the lines on its side, is an obstacle.
  for (const std::string name : {"building north 1", "building south 1", "car north 0", "car south 0", "car north 1", "car south 1",
                                 "pole north 0", "end wall west"}) {
    EXPECT_GE(meshed[1][name], 0.95) << name;
  }
  // The farthest car (25-28 m) and facade (21-30 m): the flying-point filter keeps their true returns
  // beside an occluding edge (a door's reveal behind the facade's corner, the car's flank behind the
  // nearer car), which the paper's test drops with the mixed returns (92.3 and 92.0 % after it).
  for (const std::string name : {"car north 2", "building south 3"}) {
    EXPECT_GE(meshed[1][name], 0.95) << name;
    EXPECT_LT(meshed[2][name], 0.95) << name;
  }
}

// Scans with poses accumulate in the one map: three poses along the mixed scene's path cover more of
// the drivable area than the first alone, with the same accuracy.
TEST(NavigableSpaceAccuracy, ScansAccumulate) {
  SimulationConfig sim_config;
  sim_config.scene = SceneKind::kMixed;
  sim_config.trajectory = true;
  sim_config.num_scans = 3;
  sim_config.step_m = 1.0;
  const Simulation sim = simulate(sim_config);
  std::vector<PointCloud> clouds;
  for (const SimulatedScan& scan : sim.scans) clouds.push_back(scan.cloud);
  NavigableSpacePipeline pipeline;
  const NavigableSpaceUpdate first = pipeline.update(clouds[0]);
  const NavigableEvaluation after_one = evaluate_navigable(first.result, sim.truth, clouds);
  NavigableSpaceUpdate last;
  for (std::size_t k = 1; k < clouds.size(); ++k) last = pipeline.update(clouds[k]);
  const NavigableEvaluation after_all = evaluate_navigable(last.result, sim.truth, clouds);
  EXPECT_EQ(pipeline.map().num_scans(), 3U);
  EXPECT_GT(after_all.coverage, after_one.coverage + 0.02);
  EXPECT_GE(after_all.coverage, 0.95);
  EXPECT_LE(after_all.on_obstacle + after_all.over_nothing, 0.01);
}

}  // namespace
}  // namespace planemap
