// Degenerate input through the whole planar-region pipeline (issue 9): each case ends in a clear
// result or a clear error, never a crash, a hang or a region made of nothing.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "planemap/error.hpp"
#include "planemap/planar_region_pipeline.hpp"

namespace planemap {
namespace {

PointCloud unorganized(std::vector<Eigen::Vector3f> points, const Eigen::Vector3d& sensor = {0.5, 0.5, 1.5}) {
  PointCloud cloud;
  cloud.points = std::move(points);
  cloud.set_unorganized();
  cloud.sensor_pose.translation() = sensor;
  return cloud;
}

// A 1 x 1 m horizontal square sampled every 5 mm at height z, with Gaussian noise sigma (0: exact).
std::vector<Eigen::Vector3f> square(float z, float sigma, std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0F, sigma > 0.0F ? sigma : 1.0F);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 200; ++j) points.emplace_back(0.0025F + 0.005F * i, 0.0025F + 0.005F * j, z + (sigma > 0.0F ? noise(rng) : 0.0F));
  return points;
}

// A field of /proc/self/status in bytes (VmRSS, VmHWM), 0 when it cannot be read.
std::size_t status_bytes(const char* field) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(field, 0) == 0) return static_cast<std::size_t>(std::stoull(line.substr(std::strlen(field) + 1))) * 1024U;
  }
  return 0;
}

// Resets VmHWM to the current VmRSS (Linux: "5" in clear_refs); false where that is not allowed.
bool reset_peak_resident() { return static_cast<bool>(std::ofstream("/proc/self/clear_refs") << "5" << std::flush); }

void expect_no_regions(const PointCloud& cloud) {
  PlanarRegionPipeline pipeline;
  const PlanarRegionResult result = pipeline.update(cloud);
  EXPECT_TRUE(result.document.regions.empty());
  EXPECT_EQ(result.labels, std::vector<std::int32_t>(cloud.size(), -1));
}

TEST(DegenerateInput, OnePointGivesNoRegion) { expect_no_regions(unorganized({{0.1F, 0.2F, 0.0F}})); }

TEST(DegenerateInput, IdenticalPointsGiveNoRegion) {
  expect_no_regions(unorganized(std::vector<Eigen::Vector3f>(5000, Eigen::Vector3f(0.3F, 0.3F, 0.0F))));
  expect_no_regions(unorganized(std::vector<Eigen::Vector3f>(10, Eigen::Vector3f(0.3F, 0.3F, 0.0F))));  // Open3D's crash case
}

TEST(DegenerateInput, CollinearPointsGiveNoRegion) {
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 4000; ++i) line.emplace_back(0.0005F * i, 0.25F, 0.0F);  // 2 m, a point every 0.5 mm
  expect_no_regions(unorganized(line));
}

TEST(DegenerateInput, NoiselessPlaneIsOneExactRegion) {
  PlanarRegionPipeline pipeline;
  const PlanarRegionResult result = pipeline.update(unorganized(square(0.25F, 0.0F)));
  ASSERT_EQ(result.document.regions.size(), 1U);
  const PlanarRegion& region = result.document.regions.front();
  EXPECT_NEAR(region.normal.z(), 1.0, 1e-9);
  EXPECT_NEAR(region.offset, 0.25, 1e-6);
  EXPECT_NEAR(region.area, 1.0, 0.1);
  EXPECT_LE(region.area, 1.0);  // an inner approximation of the observed square
}

// The hull of a dense region is computed from its samples near the rim and a quarter of the others
// (alpha >= 2.5 cells); its outline, hole included, is that of all samples. 2.49 cells keeps every
// sample: the two polygons must agree to a fraction of a cell.
TEST(DegenerateInput, ThinnedHullSamplesKeepTheOutlineAndTheHole) {
  std::vector<Eigen::Vector3f> holed;
  for (const Eigen::Vector3f& p : square(0.0F, 0.0F))
    if (!(p.x() > 0.4F && p.x() < 0.7F && p.y() > 0.3F && p.y() < 0.6F)) holed.push_back(p);  // a 30 x 30 cm hole
  const auto region_with_alpha = [&](double alpha) {
    PlanarRegionConfig config;
    config.hull.alpha_radius = alpha;
    PlanarRegionPipeline pipeline(config);
    const PlanarRegionResult result = pipeline.update(unorganized(holed));
    EXPECT_EQ(result.document.regions.size(), 1U) << alpha;
    return result.document.regions.empty() ? PlanarRegion{} : result.document.regions.front();
  };
  const PlanarRegion thinned = region_with_alpha(0.05), whole = region_with_alpha(0.0498);
  ASSERT_EQ(thinned.holes.size(), 1U);
  ASSERT_EQ(whole.holes.size(), 1U);
  EXPECT_NEAR(thinned.area, 1.0 - 0.09, 0.07);  // an inner approximation: about a cell in from every rim
  EXPECT_NEAR(thinned.area, whole.area, 0.005);
  for (const Eigen::Vector3d& v : thinned.holes.front()) {  // the hole's rim where the samples stop
    EXPECT_GT(v.x(), 0.38);
    EXPECT_LT(v.x(), 0.72);
    EXPECT_GT(v.y(), 0.28);
    EXPECT_LT(v.y(), 0.62);
  }
}

TEST(DegenerateInput, NaNAndInfinitePointsAreIgnored) {
  std::vector<Eigen::Vector3f> points = square(0.0F, 0.002F);
  PlanarRegionPipeline clean_pipeline;
  const PlanarRegionResult clean = clean_pipeline.update(unorganized(points));
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<std::size_t> broken;
  for (std::size_t i = 0; i < points.size(); i += 37) {
    points[i] = (i % 3 == 0) ? Eigen::Vector3f(std::nanf(""), 0.0F, 0.0F) : Eigen::Vector3f(0.1F, i % 2 ? inf : -inf, 0.0F);
    broken.push_back(i);
  }
  PlanarRegionPipeline pipeline;
  const PlanarRegionResult result = pipeline.update(unorganized(points));
  ASSERT_EQ(result.document.regions.size(), clean.document.regions.size());
  ASSERT_EQ(result.document.regions.size(), 1U);
  EXPECT_NEAR(result.document.regions[0].area, clean.document.regions[0].area, 0.02);
  for (const std::size_t i : broken) EXPECT_EQ(result.labels[i], -1) << "point " << i;
}

// UTM-sized coordinates: a scan whose origin is 5,000 km from the map origin. Given a T_map_cloud
// that brings it near the map origin, it gives the same regions as the scan stored locally; given
// none, the pipeline refuses it with a message that says what to do (float map coordinates would
// lose the centimetres there).
TEST(DegenerateInput, UtmCoordinatesNeedAMapFrameNearTheScan) {
  const Eigen::Vector3d utm(512345.0, 5412345.0, 312.0);
  PointCloud local = unorganized(square(0.0F, 0.002F));
  PointCloud far = local;
  far.origin = utm;
  PlanarRegionPipeline local_pipeline, far_pipeline;
  const PlanarRegionResult expected = local_pipeline.update(local);
  const PlanarRegionResult shifted = far_pipeline.update(far, Eigen::Isometry3d(Eigen::Translation3d(-utm)));
  ASSERT_EQ(shifted.document.regions.size(), expected.document.regions.size());
  EXPECT_EQ(shifted.labels, expected.labels);
  EXPECT_NEAR(shifted.document.regions[0].offset, expected.document.regions[0].offset, 1e-6);

  PlanarRegionPipeline refusing;
  try {
    (void)refusing.update(far);
    FAIL() << "a scan 5,000 km from the map origin was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("T_map_cloud"), std::string::npos) << e.what();
  }
}

TEST(DegenerateInput, AbsurdParametersAreRejectedByName) {
  const auto rejects = [](auto&& change, const std::string& name) {
    PlanarRegionConfig config;
    change(config);
    try {
      PlanarRegionPipeline pipeline(config);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  rejects([](PlanarRegionConfig& c) { c.map.resolution = -0.02; }, "resolution");
  rejects([](PlanarRegionConfig& c) { c.map.resolution = std::nan(""); }, "resolution");
  rejects([](PlanarRegionConfig& c) { c.hull.alpha_radius = 0.0; }, "alpha_radius");
  rejects([](PlanarRegionConfig& c) { c.growing.max_plane_distance = std::nan(""); }, "max_plane_distance");
  rejects([](PlanarRegionConfig& c) { c.growing.min_region_nodes = 0; }, "min_region_nodes");
  rejects([](PlanarRegionConfig& c) { c.map.max_range = -1.0; }, "max_range");
  rejects([](PlanarRegionConfig& c) { c.hull_node_extent = std::nan(""); }, "hull_node_extent");
  rejects([](PlanarRegionConfig& c) { c.growing.flat_node_max_normal_angle_deg = 90.0; }, "flat_node_max_normal_angle_deg");
  rejects([](PlanarRegionConfig& c) { c.growing.border_refinement_passes = 17; }, "border_refinement_passes");
}

// 20 million points (issue 9): four 1 m^2 steps sampled every 0.45 mm, 5 M points each, through
// the pipeline with one ray per end cell. The map holds cells, not points, so what the update
// adds to the process's peak memory is the points' own copies (the map-frame points in double, 24
// bytes each) and little more: at most 32 bytes per point (measured: 24.5), beside the cloud's 12.
TEST(DegenerateInput, TwentyMillionPointsInBoundedMemory) {
  constexpr int kSide = 2236;  // 2236^2 = 5.0 M points per step
  PointCloud cloud;
  cloud.points.reserve(4U * kSide * kSide);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0F, 0.002F);
  for (int step = 0; step < 4; ++step) {
    for (int i = 0; i < kSide; ++i) {
      for (int j = 0; j < kSide; ++j) {
        cloud.points.emplace_back(1.2F * static_cast<float>(step) + static_cast<float>(i) / kSide, static_cast<float>(j) / kSide,
                                  0.15F * static_cast<float>(step) + noise(rng));
      }
    }
  }
  cloud.set_unorganized();
  cloud.sensor_pose.translation() = Eigen::Vector3d(2.4, 0.5, 2.0);
  ASSERT_EQ(cloud.size(), 4U * kSide * kSide);
  PlanarRegionConfig config;
  config.map.discretize = true;
  PlanarRegionPipeline pipeline(config);
  const std::size_t before = status_bytes("VmRSS:");
  const bool peak_reset = reset_peak_resident();
  const PlanarRegionResult result = pipeline.update(cloud);
  const std::size_t added = status_bytes("VmHWM:") - before;
  std::printf("[ measure  ] 20M points: peak resident +%.0f MB (%.1f bytes per point), map %.1f MB, %zu regions\n",
              static_cast<double>(added) / 1e6, static_cast<double>(added) / static_cast<double>(cloud.size()),
              static_cast<double>(pipeline.map().memory_usage_bytes()) / 1e6, result.document.regions.size());
  EXPECT_EQ(result.document.regions.size(), 4U);
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the memory bound is not checked under AddressSanitizer (shadow memory and redzones)";
#endif
  if (!peak_reset || before == 0) GTEST_SKIP() << "/proc/self/clear_refs or /proc/self/status is not available here";
  EXPECT_LE(added, 32U * cloud.size());
}

}  // namespace
}  // namespace planemap
