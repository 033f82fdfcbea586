#include "planemap/planar_region_pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planemap/error.hpp"
#include "planemap/plane_frame.hpp"
#include "planemap/polygon.hpp"
#include "planemap/simulate.hpp"

namespace planemap {
namespace {

// An unorganized cloud of two horizontal rectangles (a floor patch and a 20 cm step), seen from a
// sensor 1.6 m above: dense enough for 2 cm nodes.
PointCloud floor_and_step(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0F, 0.002F);
  PointCloud cloud;
  for (float x = 0.0F; x < 1.0F; x += 0.006F)
    for (float y = 0.0F; y < 0.8F; y += 0.006F) cloud.points.emplace_back(x + 0.001F, y + 0.001F, 0.01F + noise(rng));
  for (float x = 1.3F; x < 1.9F; x += 0.006F)
    for (float y = 0.0F; y < 0.5F; y += 0.006F) cloud.points.emplace_back(x + 0.001F, y + 0.001F, 0.21F + noise(rng));
  cloud.set_unorganized();
  cloud.sensor_pose.translation() = Eigen::Vector3d(0.9, 0.4, 1.6);
  return cloud;
}

double polygon_area(const PlanarRegion& region, const Polygon3d& polygon) {
  const geometry::PlaneFrame frame = geometry::make_plane_frame(region.normal, region.offset, region.centroid);
  geometry::Ring2 ring;
  for (const auto& v : polygon) ring.push_back(frame.to_2d(v));
  return std::abs(geometry::signed_area(ring));
}

TEST(PlanarRegionPipeline, FindsBothSurfacesWithInnerPolygons) {
  PlanarRegionPipeline pipeline;
  const PointCloud cloud = floor_and_step(1);
  const PlanarRegionResult result = pipeline.update(cloud);
  ASSERT_EQ(result.document.regions.size(), 2U);
  for (const auto& region : result.document.regions) {
    EXPECT_GT(region.normal.z(), 0.9999) << "horizontal, toward the sensor";
    const bool floor = std::abs(region.offset - 0.01) < 0.005;
    const bool step = std::abs(region.offset - 0.21) < 0.005;
    EXPECT_TRUE(floor || step) << region.offset;
    const double true_area = floor ? 0.8 : 0.3;
    // Inner approximation: never larger than the surface, and most of it.
    EXPECT_LE(region.area, true_area * 1.01);
    EXPECT_GE(region.area, true_area * 0.85);
    double pieces = 0.0;
    for (const auto& polygon : region.convex_polygons) {
      pieces += polygon_area(region, polygon);
      for (const auto& v : polygon) {
        EXPECT_LT(std::abs(region.normal.dot(v) - region.offset), 1e-6);
        EXPECT_GE(v.x(), (floor ? 0.0 : 1.3) - 0.005);
        EXPECT_LE(v.x(), (floor ? 1.0 : 1.9) + 0.005);
        EXPECT_GE(v.y(), -0.005);
        EXPECT_LE(v.y(), (floor ? 0.8 : 0.5) + 0.005);
      }
    }
    EXPECT_LE(pieces, region.area * 1.001);
    EXPECT_GE(pieces, region.area * 0.8);
  }
}

// A rim node's mean lies inside the surface by half the part of its cell the surface fills; its
// points' extent reaches the edge. A 0.513 x 0.413 m rectangle whose edges fall inside cells: the
// polygon with the extent covers more of it, and still stays within the points (5 mm apart, so
// the extent of a uniform spread reaches half a spacing, 2.5 mm, past the outermost ones).
TEST(PlanarRegionPipeline, RimNodesExtentBringsThePolygonToTheObservedEdge) {
  PointCloud cloud;
  const Eigen::Vector2d low(0.107, 0.093), high(0.62, 0.506);
  for (double x = low.x() + 0.0025; x < high.x(); x += 0.005)
    for (double y = low.y() + 0.0025; y < high.y(); y += 0.005) cloud.points.emplace_back(x, y, 0.3);
  cloud.set_unorganized();
  cloud.sensor_pose.translation() = Eigen::Vector3d(0.3, 0.3, 1.5);
  const auto region_with_extent = [&](double extent) {
    PlanarRegionConfig config;
    config.hull_node_extent = extent;
    PlanarRegionPipeline pipeline(config);
    const PlanarRegionResult result = pipeline.update(cloud);
    EXPECT_EQ(result.document.regions.size(), 1U) << extent;
    return result.document.regions.empty() ? PlanarRegion{} : result.document.regions.front();
  };
  const PlanarRegion means = region_with_extent(0.0), extent = region_with_extent(1.0);
  const double true_area = (high - low).prod(), perimeter = 2.0 * (high - low).sum();
  EXPECT_LE(extent.area, true_area);
  EXPECT_GT(extent.area - means.area, 0.003 * perimeter) << "the rim strip, a third to half a cell wide";
  EXPECT_GT(extent.area, true_area - 0.003 * perimeter);
  for (const auto& polygon : extent.convex_polygons)
    for (const auto& v : polygon) {
      EXPECT_GE(v.x(), low.x() - 0.003);
      EXPECT_LE(v.x(), high.x() + 0.003);
      EXPECT_GE(v.y(), low.y() - 0.003);
      EXPECT_LE(v.y(), high.y() + 0.003);
    }
}

TEST(PlanarRegionPipeline, LabelsFollowTheInputOrderAndTheRegions) {
  PlanarRegionPipeline pipeline;
  const PointCloud cloud = floor_and_step(2);
  const PlanarRegionResult result = pipeline.update(cloud);
  ASSERT_EQ(result.labels.size(), cloud.size());
  ASSERT_EQ(result.document.regions.size(), 2U);
  std::size_t labelled = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (result.labels[i] < 0) continue;
    ++labelled;
    const auto& region = *std::find_if(result.document.regions.begin(), result.document.regions.end(),
                                       [&](const PlanarRegion& r) { return r.id == result.labels[i]; });
    EXPECT_LT(std::abs(region.normal.dot(cloud.points[i].cast<double>()) - region.offset), 0.02);
  }
  EXPECT_GT(labelled, cloud.size() * 95 / 100);
}

TEST(PlanarRegionPipeline, IdsStayStableOverUpdates) {
  PlanarRegionPipeline pipeline;
  const auto first = pipeline.update(floor_and_step(3));
  const auto second = pipeline.update(floor_and_step(4));
  ASSERT_EQ(first.document.regions.size(), second.document.regions.size());
  for (std::size_t r = 0; r < first.document.regions.size(); ++r) {
    EXPECT_EQ(first.document.regions[r].id, second.document.regions[r].id);
    EXPECT_NEAR(first.document.regions[r].offset, second.document.regions[r].offset, 0.002);
  }
  EXPECT_EQ(second.document.timings_ms.count("total"), 1U);
}

TEST(PlanarRegionPipeline, AnOriginOffsetMovesTheRegionsAndNotTheSensor) {
  // The same points and sensor pose, relative to an origin 2 km away (whole cells, so the map's
  // cells line up): the rays start at the sensor, and every region moves by the origin.
  const PointCloud local = floor_and_step(5);
  PointCloud offset = local;
  offset.origin = Eigen::Vector3d(1000.0, -2000.0, 50.0);
  PlanarRegionPipeline a, b;
  const PlanarRegionResult near = a.update(local);
  const PlanarRegionResult far = b.update(offset);
  ASSERT_EQ(near.document.regions.size(), 2U);
  ASSERT_EQ(far.document.regions.size(), near.document.regions.size());
  for (std::size_t r = 0; r < near.document.regions.size(); ++r) {
    const PlanarRegion& n = near.document.regions[r];
    const PlanarRegion& f = far.document.regions[r];
    EXPECT_LT((f.centroid - (n.centroid + offset.origin)).norm(), 1e-3) << r;
    EXPECT_GT(f.normal.dot(n.normal), std::cos(0.1 * 3.14159265358979 / 180.0)) << r;
    EXPECT_NEAR(f.area, n.area, 0.02 * n.area) << r;
  }
  EXPECT_EQ(far.labels, near.labels);
}

TEST(PlanarRegionPipeline, FilterIndicesDropNaNsAndPointsOutsideTheBox) {
  PointCloud cloud;
  cloud.points = {{0.1F, 0.1F, 0.0F}, {std::nanf(""), 0.0F, 0.0F}, {5.0F, 0.0F, 0.0F}, {0.2F, 0.3F, 0.1F}};
  cloud.set_unorganized();
  PlanarRegionConfig config;
  EXPECT_EQ(planar_region_filter_indices(cloud, config), (std::vector<std::size_t>{0, 2, 3}));
  config.use_box_filter = true;
  config.box.min_corner = Eigen::Vector3d(-1, -1, -1);
  config.box.max_corner = Eigen::Vector3d(1, 1, 1);
  EXPECT_EQ(planar_region_filter_indices(cloud, config), (std::vector<std::size_t>{0, 3}));
  EXPECT_TRUE(planar_region_filter_indices(PointCloud{}, config).empty());
}

TEST(PlanarRegionPipeline, EmptyAndAllNaNCloudsGiveNoRegions) {
  PlanarRegionPipeline pipeline;
  EXPECT_TRUE(pipeline.update(PointCloud{}).document.regions.empty());
  PointCloud nan_cloud;
  nan_cloud.points.assign(10, Eigen::Vector3f::Constant(std::nanf("")));
  nan_cloud.set_unorganized();
  const auto result = pipeline.update(nan_cloud);
  EXPECT_TRUE(result.document.regions.empty());
  EXPECT_EQ(result.labels, std::vector<std::int32_t>(10, -1));
}

TEST(PlanarRegionPipeline, InconsistentCloudsAndParametersAreRejected) {
  PlanarRegionConfig config;
  config.map.resolution = -1.0;
  EXPECT_THROW(PlanarRegionPipeline{config}, InvalidArgument);
  config = PlanarRegionConfig{};
  config.hull.alpha_radius = 0.0;
  EXPECT_THROW(PlanarRegionPipeline{config}, InvalidArgument);
  PlanarRegionPipeline pipeline;
  PointCloud broken = floor_and_step(5);
  broken.intensity = {1.0F};
  EXPECT_THROW((void)pipeline.update(broken), InvalidArgument);
}

TEST(PlanarRegionPipeline, SequenceConcatenatesEveryScansLabelsAndChecksThePoses) {
  const std::vector<PointCloud> clouds = {floor_and_step(1), floor_and_step(2)};
  PlanarRegionPipeline one_by_one;
  const PlanarRegionResult first = one_by_one.update(clouds[0]);
  const PlanarRegionResult second = one_by_one.update(clouds[1]);
  PlanarRegionPipeline pipeline;
  int calls = 0;
  const PlanarRegionSequenceResult run = update_sequence(pipeline, clouds, {}, [&] { ++calls; });
  EXPECT_EQ(calls, 2);
  std::vector<std::int32_t> expected = first.labels;
  expected.insert(expected.end(), second.labels.begin(), second.labels.end());
  EXPECT_EQ(run.labels, expected);
  EXPECT_EQ(run.last.labels, second.labels);
  ASSERT_EQ(run.last.document.regions.size(), second.document.regions.size());
  PlanarRegionPipeline other;
  EXPECT_THROW((void)update_sequence(other, clouds, {Eigen::Isometry3d::Identity()}), InvalidArgument);
}

}  // namespace
}  // namespace planemap

namespace planemap {
namespace {

// The contract: every region's normal points toward the sensor. On the default scene most 2 cm
// nodes of the far treads and block tops hold too few points for a normal of their own, so the
// orientation must come from the points' view directions (it came out down for most of them before).
TEST(PlanarRegionPipeline, EveryRegionNormalFacesTheSensor) {
  SimulationConfig sim_config;  // the default scene, one sweep of the head LIDAR
  const Simulation sim = simulate(sim_config);
  const PointCloud& cloud = sim.scans[0].cloud;
  PlanarRegionPipeline pipeline;
  const PlanarRegionResult result = pipeline.update(cloud);
  ASSERT_GE(result.document.regions.size(), 10U);
  const Eigen::Vector3d sensor = cloud.origin + cloud.sensor_origin();
  for (const PlanarRegion& region : result.document.regions) {
    EXPECT_GT(region.normal.dot(sensor - region.centroid), 0.0) << "region " << region.id << " at " << region.centroid.transpose()
                                                               << " has normal " << region.normal.transpose();
  }
}

}  // namespace
}  // namespace planemap
