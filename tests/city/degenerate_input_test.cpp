// Degenerate input through the city-map steps (issue 9): one point, identical points, collinear
// points, NaN/Inf mixed in, UTM-sized origins. Each ends in a clear result or a clear error.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "planemap/city_map.hpp"
#include "planemap/error.hpp"
#include "planemap/ground_segmentation.hpp"
#include "planemap/mean_shift.hpp"
#include "planemap/plane_extraction.hpp"

namespace planemap {
namespace {

PointCloud cloud_of(std::vector<Eigen::Vector3f> points) {
  PointCloud cloud;
  cloud.points = std::move(points);
  cloud.set_unorganized();
  return cloud;
}

// A flat 20 x 20 m patch of road 1.73 m below the sensor, a point every 10 cm, and a 2 m wall.
std::vector<Eigen::Vector3f> road_and_wall() {
  std::vector<Eigen::Vector3f> points;
  for (int i = -100; i < 100; ++i)
    for (int j = -100; j < 100; ++j) points.emplace_back(0.1F * i + 0.05F, 0.1F * j + 0.05F, -1.73F);
  for (int i = -50; i < 50; ++i)
    for (int k = 0; k < 20; ++k) points.emplace_back(0.1F * i, 6.0F, -1.73F + 0.1F * k);
  return points;
}

TEST(CityDegenerateInput, GroundOfOnePointIsAnErrorOfIdenticalPointsAnAnswer) {
  EXPECT_THROW((void)segment_ground(cloud_of({{3.0F, 1.0F, -1.73F}}), {}), InputError);  // "at least 3 are needed"
  for (const std::size_t n : {std::size_t{10}, std::size_t{5000}}) {
    const PointCloud cloud = cloud_of(std::vector<Eigen::Vector3f>(n, Eigen::Vector3f(3.0F, 1.0F, -1.73F)));
    const GroundSegmentation ground = segment_ground(cloud, {});
    EXPECT_EQ(ground.is_ground.size(), n);
  }
}

TEST(CityDegenerateInput, EmptyAndAllNaNCloudsAreInputErrors) {
  EXPECT_THROW((void)segment_ground(PointCloud{}, {}), InputError);
  const PointCloud nan_cloud = cloud_of(std::vector<Eigen::Vector3f>(100, Eigen::Vector3f::Constant(std::nanf(""))));
  EXPECT_THROW((void)segment_ground(nan_cloud, {}), InputError);
}

TEST(CityDegenerateInput, NaNAndInfinitePointsAreNeverGround) {
  std::vector<Eigen::Vector3f> points = road_and_wall();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<std::size_t> broken;
  for (std::size_t i = 0; i < points.size(); i += 101) {
    points[i] = (i % 2 == 0) ? Eigen::Vector3f(std::nanf(""), 0.0F, 0.0F) : Eigen::Vector3f(1.0F, inf, -1.73F);
    broken.push_back(i);
  }
  const GroundSegmentation ground = segment_ground(cloud_of(points), {});
  for (const std::size_t i : broken) EXPECT_EQ(ground.is_ground[i], 0) << "point " << i;
  std::size_t road = 0;
  for (std::size_t i = 0; i < 40000; ++i) road += ground.is_ground[i];
  EXPECT_GT(road, 40000U * 9 / 10 - broken.size());  // the road is still ground
}

TEST(CityDegenerateInput, DuplicateAndCollinearPointsGiveNoPlane) {
  const std::vector<Eigen::Vector3f> same(10, Eigen::Vector3f(1.0F, 2.0F, 3.0F));
  std::vector<std::size_t> all(same.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  PlaneExtractionSettings settings;
  settings.min_inliers = 5;
  settings.min_remaining = 5;
  EXPECT_TRUE(extract_planes(same, all, settings, Eigen::Vector3d::Zero()).planes.empty());
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 2000; ++i) line.emplace_back(0.01F * i, 0.5F, 0.0F);
  std::vector<std::size_t> on_line(line.size());
  for (std::size_t i = 0; i < on_line.size(); ++i) on_line[i] = i;
  EXPECT_TRUE(extract_planes(line, on_line, {}, Eigen::Vector3d::Zero()).planes.empty());
}

TEST(CityDegenerateInput, MeanShiftOfIdenticalPointsIsOneCluster) {
  const MeanShiftResult result = mean_shift(std::vector<Eigen::Vector2d>(1000, Eigen::Vector2d(4.0, -2.0)));
  ASSERT_EQ(result.modes.size(), 1U);
  EXPECT_NEAR((result.modes[0] - Eigen::Vector2d(4.0, -2.0)).norm(), 0.0, 1e-9);
  EXPECT_EQ(result.cluster_sizes[0], 1000U);
}

TEST(CityDegenerateInput, CityMapperOfDegenerateScansMapsNothingAndSurvives) {
  CityMapper mapper;
  const PointCloud single = cloud_of({{1.0F, 1.0F, -1.73F}});
  const CityScanResult one = mapper.update(single);
  EXPECT_EQ(one.labels.size(), 1U);
  const PointCloud identical = cloud_of(std::vector<Eigen::Vector3f>(3000, Eigen::Vector3f(5.0F, 0.0F, -1.73F)));
  const CityScanResult same = mapper.update(identical);
  EXPECT_EQ(same.labels.size(), 3000U);
  for (const auto& region : same.local.regions) EXPECT_EQ(region.kind, "ground");  // nothing to stand up as a facade
  EXPECT_THROW((void)mapper.update(single, Eigen::Isometry3d(Eigen::Translation3d(std::nan(""), 0.0, 0.0))), InvalidArgument);
}

// A scan stored with a UTM origin maps like the same scan stored locally, shifted by that origin.
TEST(CityDegenerateInput, UtmOriginShiftsTheMapAndNothingElse) {
  PointCloud local = cloud_of(road_and_wall());
  PointCloud utm = local;
  utm.origin = Eigen::Vector3d(512345.0, 5412345.0, 300.0);
  CityMapper local_mapper, utm_mapper;
  const CityScanResult a = local_mapper.update(local);
  const CityScanResult b = utm_mapper.update(utm, Eigen::Isometry3d(Eigen::Translation3d(-utm.origin)));
  ASSERT_EQ(a.local.regions.size(), b.local.regions.size());
  EXPECT_EQ(a.labels, b.labels);
  for (std::size_t r = 0; r < a.local.regions.size(); ++r) {
    EXPECT_NEAR(a.local.regions[r].normal.dot(b.local.regions[r].normal), 1.0, 1e-6);
    EXPECT_NEAR(a.local.regions[r].offset, b.local.regions[r].offset, 1e-3);
  }
}

}  // namespace
}  // namespace planemap
