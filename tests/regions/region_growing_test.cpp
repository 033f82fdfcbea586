#include "planemap/region_growing.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "planemap/error.hpp"

namespace planemap {
namespace {

constexpr double kResolution = 0.02;

struct KeyLess {
  bool operator()(const Eigen::Vector3i& a, const Eigen::Vector3i& b) const {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  }
};

// Buckets points into cells and computes what a map node would hold (mean, covariance, PCA normal
// toward the sensor): the reference the map layer's nodes must agree with.
std::vector<SurfaceNode> nodes_from_points(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& sensor) {
  std::map<Eigen::Vector3i, std::vector<Eigen::Vector3d>, KeyLess> cells;
  for (const auto& p : points) cells[(p / kResolution).array().floor().cast<int>().matrix()].push_back(p);
  std::vector<SurfaceNode> nodes;
  for (const auto& [key, members] : cells) {
    SurfaceNode node;
    node.key = key;
    node.num_points = static_cast<std::uint32_t>(members.size());
    for (const auto& p : members) node.mean += p / static_cast<double>(members.size());
    for (const auto& p : members) node.covariance += (p - node.mean) * (p - node.mean).transpose() / static_cast<double>(members.size());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(node.covariance);
    node.normal = solver.eigenvectors().col(0);
    if (node.normal.dot(sensor - node.mean) < 0) node.normal = -node.normal;
    node.has_normal = members.size() >= 3;
    nodes.push_back(node);
  }
  return nodes;
}

// Points on an axis-aligned horizontal rectangle at height z, 5 mm apart, with Gaussian noise.
void add_horizontal(std::vector<Eigen::Vector3d>& points, double x0, double x1, double y0, double y1, double z,
                    double noise, std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, noise);
  for (double x = x0; x < x1; x += 0.005)
    for (double y = y0; y < y1; y += 0.005) points.emplace_back(x, y, z + gauss(rng));
}

// Points on a vertical rectangle x = const (a riser facing -x).
void add_riser(std::vector<Eigen::Vector3d>& points, double x, double y0, double y1, double z0, double z1, std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 0.002);
  for (double y = y0; y < y1; y += 0.005)
    for (double z = z0; z < z1; z += 0.005) points.emplace_back(x + gauss(rng), y, z);
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) * 180.0 / 3.14159265358979;
}

RegionGrowingConfig test_config() {
  RegionGrowingConfig config;
  config.resolution = kResolution;
  return config;
}

const Eigen::Vector3d kSensor(-1.0, 0.5, 1.6);

TEST(RegionGrowing, OnePlaneIsOneRegionWithAnAccurateNormal) {
  std::mt19937 rng(1);
  std::vector<Eigen::Vector3d> points;
  add_horizontal(points, 0.01, 0.81, 0.01, 0.61, 0.3, 0.003, rng);
  const auto nodes = nodes_from_points(points, kSensor);
  RegionGrower grower(test_config());
  const auto& regions = grower.update(nodes);
  ASSERT_EQ(regions.size(), 1U);
  EXPECT_LT(angle_deg(regions[0].normal, Eigen::Vector3d::UnitZ()), 0.2);
  EXPECT_GT(regions[0].normal.z(), 0.0) << "normal must point toward the sensor";
  EXPECT_NEAR(regions[0].offset, 0.3, 0.002);
  // Nearly every node of the plane is in the region; the few left out are border cells holding a
  // handful of points along a line, whose normals are noise.
  EXPECT_GE(regions[0].num_points, static_cast<std::int64_t>(points.size()) * 97 / 100);
  EXPECT_GE(regions[0].nodes.size(), nodes.size() * 97 / 100);
}

TEST(RegionGrowing, AStencilWiderThanABrickGivesTheSameRegion) {
  // 9.5 cells of search radius reach past the neighbouring 8^3-cell brick of the node index.
  std::mt19937 rng(1);
  std::vector<Eigen::Vector3d> points;
  add_horizontal(points, 0.01, 0.81, 0.01, 0.61, 0.3, 0.003, rng);
  const auto nodes = nodes_from_points(points, kSensor);
  RegionGrowingConfig wide = test_config();
  wide.search_radius = 9.5 * kResolution;
  RegionGrower narrow_grower(test_config()), wide_grower(wide);
  const auto& narrow_regions = narrow_grower.update(nodes);
  const auto& wide_regions = wide_grower.update(nodes);
  ASSERT_EQ(narrow_regions.size(), 1U);
  ASSERT_EQ(wide_regions.size(), 1U);
  EXPECT_EQ(wide_regions[0].nodes, narrow_regions[0].nodes);
  EXPECT_LT(angle_deg(wide_regions[0].normal, narrow_regions[0].normal), 1e-6);
}

TEST(RegionGrowing, StairStepsAreSeparateRegions) {
  std::mt19937 rng(2);
  std::vector<Eigen::Vector3d> points;
  for (int step = 0; step < 4; ++step) {
    const double x0 = 0.3 * step, z = 0.17 * (step + 1);
    add_horizontal(points, x0 + 0.001, x0 + 0.299, 0.001, 0.799, z, 0.002, rng);
    add_riser(points, x0 + 0.0001, 0.001, 0.799, z - 0.17 + 0.001, z - 0.001, rng);
  }
  const auto nodes = nodes_from_points(points, kSensor);
  RegionGrower grower(test_config());
  const auto& regions = grower.update(nodes);
  int tops = 0;
  for (const auto& region : regions) {
    // No region spans two steps (17 cm apart): every node lies within the additive rule's distance
    // of its region's plane (edge cells of a riser may join a top: they touch it).
    for (const std::int32_t node : region.nodes)
      EXPECT_LT(std::abs(region.normal.dot(nodes[static_cast<std::size_t>(node)].mean) - region.offset),
                test_config().max_plane_distance + 0.002) << region.id;
    if (angle_deg(region.normal, Eigen::Vector3d::UnitZ()) < 1.0) ++tops;
  }
  EXPECT_EQ(tops, 4);
  EXPECT_GE(regions.size(), 7U);  // four tops and at least three of the four risers
}

TEST(RegionGrowing, ABarrelsMantleIsNoPlaneButATableTopBesideItIs) {
  // A vertical cylinder of radius 0.29 m (the mixed scene's barrels), seen from the sensor side:
  // each node turns ~4 deg from its neighbour, so the additive rule grows strips along the mantle
  // that stay thin enough for the StdDevThreshold; the curvature test drops them.
  std::mt19937 rng(4);
  std::normal_distribution<double> gauss(0.0, 0.002);
  std::vector<Eigen::Vector3d> points;
  const Eigen::Vector3d axis(0.0, 0.5, 0.0);
  const double radius = 0.29;
  for (double angle = 0.6 * 3.14159265358979; angle < 1.4 * 3.14159265358979; angle += 0.005 / radius)
    for (double z = 0.0; z < 0.6; z += 0.005)
      points.push_back(axis + Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0) * (radius + gauss(rng)) + Eigen::Vector3d(0, 0, z));
  add_horizontal(points, -1.0, -0.6, 0.0, 0.6, 0.4, 0.002, rng);  // a table top beside it
  const auto nodes = nodes_from_points(points, kSensor);
  const auto is_top = [](const GrownRegion& region) { return angle_deg(region.normal, Eigen::Vector3d::UnitZ()) < 1.0; };

  RegionGrowingConfig off = test_config();
  off.max_curvature = 0.0;
  RegionGrower without_test(off);
  const auto& strips = without_test.update(nodes);
  ASSERT_GE(std::count_if(strips.begin(), strips.end(), [&](const GrownRegion& r) { return !is_top(r); }), 1)
      << "without the test the mantle gives strips (else this scene tests nothing)";

  RegionGrower with_test(test_config());
  const auto& regions = with_test.update(nodes);
  ASSERT_EQ(regions.size(), 1U);
  EXPECT_TRUE(is_top(regions[0]));
  EXPECT_NEAR(regions[0].offset, 0.4, 0.002);
}

TEST(RegionGrowing, AFlatTopTakesNoBandOfItsTiltedNeighbour) {
  // A flat block top and, 2 cm beside it, a top tilted 15 deg about the axis across their common
  // edge, through the same height at the edge's middle: its nodes within max_plane_distance of the
  // flat plane form an 11 cm band that touches the flat top, and their normals pass 20 deg. The
  // tilted top is the noisier, so the flat one seeds and grows first.
  std::mt19937 rng(8);
  std::normal_distribution<double> gauss(0.0, 0.004);
  std::vector<Eigen::Vector3d> points;
  add_horizontal(points, 0.001, 0.299, 0.001, 0.399, 0.3, 0.001, rng);
  const double slope = std::tan(15.0 * 3.14159265358979 / 180.0);
  for (double x = 0.321; x < 0.519; x += 0.005)
    for (double y = 0.001; y < 0.399; y += 0.005) points.emplace_back(x, y, 0.3 + slope * (y - 0.2) + gauss(rng));
  const auto nodes = nodes_from_points(points, kSensor);
  // Nodes in a region of the other top (a region is the flat top's when its normal is within 7.5
  // deg of vertical), and the number of regions of each kind.
  struct Crossing {
    int foreign_nodes = 0, flat_regions = 0, tilted_regions = 0;
  };
  const auto crossing = [&](const RegionGrowingConfig& config) {
    RegionGrower grower(config);
    Crossing out;
    for (const auto& region : grower.update(nodes)) {
      const bool flat = angle_deg(region.normal, Eigen::Vector3d::UnitZ()) < 7.5;
      ++(flat ? out.flat_regions : out.tilted_regions);
      out.foreign_nodes += static_cast<int>(std::count_if(region.nodes.begin(), region.nodes.end(), [&](std::int32_t n) {
        return (nodes[static_cast<std::size_t>(n)].mean.x() > 0.31) == flat;
      }));
    }
    return out;
  };
  RegionGrowingConfig loose = test_config();
  loose.flat_node_max_normal_angle_deg = loose.max_normal_angle_deg;  // the paper's one angle for every node
  EXPECT_GE(crossing(loose).foreign_nodes, 20) << "with one 20 deg rule a band crosses over (else this tests nothing)";
  const Crossing strict = crossing(test_config());
  EXPECT_EQ(strict.flat_regions, 1);
  EXPECT_EQ(strict.tilted_regions, 1);
  EXPECT_LE(strict.foreign_nodes, 5);
}

TEST(RegionGrowing, ATiltedTopThatGrowsFirstGivesTheFlatTopsRimBack) {
  // The same two tops, now with the flat one the noisier: the tilted top seeds and grows first and
  // takes the flat top's rim, whose nodes' neighbourhoods hold both tops (not flat, so 20 deg
  // applies). The border refinement hands those nodes to the plane they lie on.
  std::mt19937 rng(8);
  std::normal_distribution<double> gauss(0.0, 0.001);
  std::vector<Eigen::Vector3d> points;
  add_horizontal(points, 0.001, 0.299, 0.001, 0.399, 0.3, 0.0025, rng);  // still flat enough to seed
  const double slope = std::tan(15.0 * 3.14159265358979 / 180.0);
  for (double x = 0.321; x < 0.519; x += 0.005)
    for (double y = 0.001; y < 0.399; y += 0.005) points.emplace_back(x, y, 0.3 + slope * (y - 0.2) + gauss(rng));
  const auto nodes = nodes_from_points(points, kSensor);
  // Flat-top nodes (x < 0.31) in the tilted region, and tilted-top nodes in the flat one.
  const auto foreign = [&](const RegionGrowingConfig& config) {
    RegionGrower grower(config);
    std::array<int, 2> out{};  // {flat nodes in the tilted region, tilted nodes in the flat region}
    const auto& regions = grower.update(nodes);
    EXPECT_EQ(regions.size(), 2U);
    for (const auto& region : regions) {
      const bool flat = angle_deg(region.normal, Eigen::Vector3d::UnitZ()) < 7.5;
      for (const std::int32_t n : region.nodes) {
        const bool on_flat_top = nodes[static_cast<std::size_t>(n)].mean.x() < 0.31;
        if (on_flat_top && !flat) ++out[0];
        if (!on_flat_top && flat) ++out[1];
      }
    }
    return out;
  };
  RegionGrowingConfig unrefined = test_config();
  unrefined.border_refinement_passes = 0;
  const auto before = foreign(unrefined);
  const auto after = foreign(test_config());
  std::cout << "[ measure  ] flat-top nodes in the tilted region: " << before[0] << " unrefined, " << after[0]
            << " refined; tilted-top nodes in the flat region: " << before[1] << ", " << after[1] << "\n";
  EXPECT_GE(before[0], 8) << "the tilted top must take the rim first (else this tests nothing)";
  EXPECT_LE(after[0], 3);
  EXPECT_LE(after[1], 2);
}

TEST(RegionGrowing, ScanLinesAcrossAFarTreadJoinButTwoLidsDoNot) {
  // Five 5 cm strips 15 cm apart on one plane: what a far tread looks like between scan lines,
  // beyond every growth stencil. Beside them, two coplanar 20 cm squares 11 cm apart.
  std::mt19937 rng(6);
  std::vector<Eigen::Vector3d> points;
  for (int line = 0; line < 5; ++line) add_horizontal(points, 0.2 * line + 0.001, 0.2 * line + 0.051, 0.001, 0.599, 0.3, 0.002, rng);
  add_horizontal(points, 0.001, 0.199, 1.0, 1.2, 0.3, 0.002, rng);
  add_horizontal(points, 0.309, 0.509, 1.0, 1.2, 0.3, 0.002, rng);
  const auto nodes = nodes_from_points(points, kSensor);
  const auto count_in = [&](const std::vector<GrownRegion>& regions, double y0, double y1) {
    int n = 0;
    for (const auto& region : regions) n += region.centroid.y() > y0 && region.centroid.y() < y1 ? 1 : 0;
    return n;
  };
  RegionGrowingConfig apart = test_config();
  apart.scan_line_join_distance = 0.0;
  RegionGrower without_join(apart);
  const auto& separate = without_join.update(nodes);
  EXPECT_EQ(count_in(separate, 0.0, 0.6), 5) << "each strip alone is a region";
  EXPECT_EQ(count_in(separate, 1.0, 1.2), 2);

  RegionGrower with_join(test_config());
  const auto& joined = with_join.update(nodes);
  ASSERT_EQ(count_in(joined, 0.0, 0.6), 1);
  EXPECT_EQ(count_in(joined, 1.0, 1.2), 2) << "two wide coplanar surfaces 11 cm apart stay apart";
  for (const auto& region : joined) {
    EXPECT_LT(angle_deg(region.normal, Eigen::Vector3d::UnitZ()), 0.5);
    EXPECT_NEAR(region.offset, 0.3, 0.002);
  }
}

TEST(RegionGrowing, ALoneScanLineBesideARegionJoinsItButAStrayPointDoesNot) {
  // A dense 30 x 30 cm top, a lone scan line on its plane 13 cm beyond one edge (beyond every growth
  // stencil: its nodes have no plane of their own) and a single stray point on the plane 13 cm
  // beyond the opposite edge.
  std::mt19937 rng(10);
  std::vector<Eigen::Vector3d> points;
  add_horizontal(points, 0.011, 0.309, 0.011, 0.309, 0.31, 0.001, rng);
  for (double y = 0.015; y < 0.3; y += 0.01) points.emplace_back(0.43, y, 0.31);
  points.emplace_back(-0.12, 0.15, 0.31);
  const auto nodes = nodes_from_points(points, kSensor);
  const auto count_in = [&](const GrownRegion& region, auto&& where) {
    return std::count_if(region.nodes.begin(), region.nodes.end(), [&](std::int32_t n) { return where(nodes[static_cast<std::size_t>(n)].mean); });
  };
  const auto on_line = [](const Eigen::Vector3d& m) { return m.x() > 0.42; };
  const auto stray = [](const Eigen::Vector3d& m) { return m.x() < 0.0; };
  const long line_nodes = std::count_if(nodes.begin(), nodes.end(), [&](const SurfaceNode& n) { return on_line(n.mean); });

  RegionGrowingConfig off = test_config();
  off.line_node_attach_distance = 0.0;
  RegionGrower without(off);
  const auto& alone = without.update(nodes);
  ASSERT_EQ(alone.size(), 1U);
  EXPECT_EQ(count_in(alone[0], on_line), 0) << "without attaching the line stays out (else this tests nothing)";

  RegionGrower with(test_config());
  for (int update = 0; update < 2; ++update) {  // the same on the next update: attached nodes are not kept
    const auto& regions = with.update(nodes);
    ASSERT_EQ(regions.size(), 1U);
    EXPECT_EQ(count_in(regions[0], on_line), line_nodes) << update;
    EXPECT_EQ(count_in(regions[0], stray), 0) << update;
    EXPECT_EQ(regions[0].nodes.size(), alone[0].nodes.size() + static_cast<std::size_t>(line_nodes)) << update;
    EXPECT_LT(angle_deg(regions[0].normal, alone[0].normal), 1e-9) << "the line has no say in the plane";
    EXPECT_EQ(regions[0].num_points, alone[0].num_points);
  }
}

TEST(RegionGrowing, SmallPatchesAndNoiseMakeNoRegion) {
  std::mt19937 rng(3);
  std::vector<Eigen::Vector3d> points;
  add_horizontal(points, 0.0, 0.1, 0.0, 0.1, 0.01, 0.001, rng);  // 25 nodes (one layer) < 50
  // A bush: points spread through a ball (a box would not do: its faces are planes at node level).
  std::uniform_real_distribution<double> uniform(-0.25, 0.25);
  while (points.size() < 22500) {
    const Eigen::Vector3d p(uniform(rng), uniform(rng), uniform(rng));
    if (p.norm() < 0.25) points.push_back(p + Eigen::Vector3d(1.25, 0.25, 0.25));
  }
  RegionGrower grower(test_config());
  EXPECT_TRUE(grower.update(nodes_from_points(points, kSensor)).empty());
}

TEST(RegionGrowing, EmptyInputGivesNoRegions) {
  RegionGrower grower(test_config());
  EXPECT_TRUE(grower.update({}).empty());
  EXPECT_TRUE(grower.node_labels().empty());
}

TEST(RegionGrowing, IdsAreStableAcrossUpdatesAndNewSurfacesGetNewIds) {
  std::mt19937 rng(4);
  std::vector<Eigen::Vector3d> points;
  add_horizontal(points, 0.0, 0.6, 0.0, 0.6, 0.0, 0.002, rng);
  add_horizontal(points, 1.0, 1.6, 0.0, 0.6, 0.2, 0.002, rng);
  RegionGrower grower(test_config());
  const auto first = grower.update(nodes_from_points(points, kSensor));
  ASSERT_EQ(first.size(), 2U);
  std::map<int, double> offset_by_id;
  for (const auto& region : first) offset_by_id[region.id] = region.offset;

  // Same surfaces, new noise, plus a third one: the two keep their ids, the third gets a new one.
  std::vector<Eigen::Vector3d> more;
  add_horizontal(more, 0.0, 0.6, 0.0, 0.6, 0.0, 0.002, rng);
  add_horizontal(more, 1.0, 1.6, 0.0, 0.6, 0.2, 0.002, rng);
  add_horizontal(more, 2.0, 2.6, 0.0, 0.6, 0.4, 0.002, rng);
  const auto second = grower.update(nodes_from_points(more, kSensor));
  ASSERT_EQ(second.size(), 3U);
  for (const auto& region : second) {
    if (offset_by_id.count(region.id)) EXPECT_NEAR(region.offset, offset_by_id[region.id], 0.003) << region.id;
    else EXPECT_NEAR(region.offset, 0.4, 0.003);
  }
  EXPECT_EQ(second[2].id, 2);

  // The first surface disappears: its region is dropped, the others keep their ids.
  std::vector<Eigen::Vector3d> fewer;
  add_horizontal(fewer, 1.0, 1.6, 0.0, 0.6, 0.2, 0.002, rng);
  add_horizontal(fewer, 2.0, 2.6, 0.0, 0.6, 0.4, 0.002, rng);
  const auto third = grower.update(nodes_from_points(fewer, kSensor));
  ASSERT_EQ(third.size(), 2U);
  EXPECT_EQ(third[0].id, second[1].id);
  EXPECT_EQ(third[1].id, 2);
}

TEST(RegionGrowing, RegionsThatGrowTogetherMergeAndKeepTheOlderId) {
  std::mt19937 rng(5);
  std::vector<Eigen::Vector3d> halves;
  add_horizontal(halves, 0.0, 0.5, 0.0, 0.6, 0.0, 0.002, rng);
  add_horizontal(halves, 0.7, 1.2, 0.0, 0.6, 0.0, 0.002, rng);
  RegionGrower grower(test_config());
  ASSERT_EQ(grower.update(nodes_from_points(halves, kSensor)).size(), 2U);
  // The gap is observed: growth from region 0 fills it and touches region 1, which merges into 0.
  std::vector<Eigen::Vector3d> whole;
  add_horizontal(whole, 0.0, 1.2, 0.0, 0.6, 0.0, 0.002, rng);
  const auto& merged = grower.update(nodes_from_points(whole, kSensor));
  ASSERT_EQ(merged.size(), 1U);
  EXPECT_EQ(merged[0].id, 0);
}

TEST(RegionGrowing, NodeLabelsMatchRegions) {
  std::mt19937 rng(6);
  std::vector<Eigen::Vector3d> points;
  add_horizontal(points, 0.0, 0.6, 0.0, 0.6, 0.0, 0.002, rng);
  const auto nodes = nodes_from_points(points, kSensor);
  RegionGrower grower(test_config());
  const auto& regions = grower.update(nodes);
  ASSERT_EQ(grower.node_labels().size(), nodes.size());
  std::size_t labelled = 0;
  for (const auto label : grower.node_labels()) labelled += label >= 0 ? 1U : 0U;
  std::size_t in_regions = 0;
  for (const auto& region : regions) in_regions += region.nodes.size();
  EXPECT_EQ(labelled, in_regions);
}

TEST(RegionGrowing, AbsurdParametersAreRejected) {
  // Each case: one parameter of the defaults set to @p value, which the grower must refuse.
  const auto rejects = [](double RegionGrowingConfig::*parameter, double value) {
    RegionGrowingConfig config;
    config.*parameter = value;
    EXPECT_THROW(RegionGrower{config}, InvalidArgument) << value;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rejects(&RegionGrowingConfig::resolution, -0.02);
  rejects(&RegionGrowingConfig::search_radius, 0.001);
  rejects(&RegionGrowingConfig::max_normal_angle_deg, 95);
  rejects(&RegionGrowingConfig::flat_node_max_normal_angle_deg, 0.0);
  rejects(&RegionGrowingConfig::flat_node_max_normal_angle_deg, nan);
  rejects(&RegionGrowingConfig::sparse_refit_surface_variance, -0.1);
  rejects(&RegionGrowingConfig::max_curvature, -1.0);
  rejects(&RegionGrowingConfig::max_curvature, nan);
  rejects(&RegionGrowingConfig::scan_line_join_distance, -0.1);
  rejects(&RegionGrowingConfig::scan_line_join_distance, 1e-6);  // finer than a cell
  rejects(&RegionGrowingConfig::line_node_attach_distance, 0.001);  // finer than a cell
  rejects(&RegionGrowingConfig::line_node_attach_distance, nan);
  rejects(&RegionGrowingConfig::scan_line_max_width_std, 0.0);
}

}  // namespace
}  // namespace planemap
