// Mean Shift (Section IV): known clusters, a facade split by a gap, segments of extracted planes.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <random>

#include "planemap/error.hpp"
#include "planemap/mean_shift.hpp"

namespace planemap {
namespace {

constexpr double kPi = 3.14159265358979323846;

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}
double gaussian(std::mt19937_64& rng) {
  const double a = std::max(uniform(rng, 0.0, 1.0), 1e-300);
  return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * kPi * uniform(rng, 0.0, 1.0));
}

/// A rectangle [x0, x1] x [y0, y1] sampled on a grid of @p step with 1 mm jitter.
void add_rectangle(std::vector<Eigen::Vector2d>& out, double x0, double x1, double y0, double y1, double step,
                   std::mt19937_64& rng) {
  for (double y = y0; y <= y1 + 1e-9; y += step) {
    for (double x = x0; x <= x1 + 1e-9; x += step) out.emplace_back(x + 0.001 * gaussian(rng), y + 0.001 * gaussian(rng));
  }
}

TEST(MeanShift, ThreeGaussianBlobsGiveThreeModesAtTheirCentres) {
  const std::vector<Eigen::Vector2d> centres = {{0, 0}, {6, 0}, {2, 5}};
  std::mt19937_64 rng(3);
  std::vector<Eigen::Vector2d> points;
  std::vector<int> truth;
  for (int b = 0; b < 3; ++b) {
    for (int k = 0; k < 3000 - 500 * b; ++k) {
      points.emplace_back(centres[static_cast<std::size_t>(b)] + 0.4 * Eigen::Vector2d(gaussian(rng), gaussian(rng)));
      truth.push_back(b);
    }
  }
  for (const auto kernel : {MeanShiftKernel::kFlat, MeanShiftKernel::kGaussian}) {
    MeanShiftSettings settings;
    settings.bandwidth = 0.6;
    settings.kernel = kernel;
    const MeanShiftResult result = mean_shift(points, settings);
    // Three clusters hold the blobs; a flat kernel leaves the odd isolated tail point (nothing else
    // within one bandwidth) as its own mode.
    std::size_t big = 0, small_points = 0;
    for (const std::size_t size : result.cluster_sizes) {
      if (size >= 50) {
        ++big;
      } else {
        small_points += size;
      }
    }
    ASSERT_EQ(big, 3U) << static_cast<int>(kernel);
    EXPECT_LT(small_points, 10U);
    for (int b = 0; b < 3; ++b) {  // largest first: cluster b is blob b
      EXPECT_LT((result.modes[static_cast<std::size_t>(b)] - centres[static_cast<std::size_t>(b)]).norm(), 0.08)
          << "blob " << b << " kernel " << static_cast<int>(kernel);
    }
    // Almost every point with its blob (the tails between blobs may go either way).
    std::size_t agree = 0;
    for (std::size_t i = 0; i < points.size(); ++i) agree += result.labels[i] == truth[i] ? 1 : 0;
    EXPECT_GT(static_cast<double>(agree), 0.995 * static_cast<double>(points.size()));
    EXPECT_EQ(result.cluster_sizes[0] + result.cluster_sizes[1] + result.cluster_sizes[2] + small_points, points.size());
  }
}

TEST(MeanShift, FacadeWithAOneMetreGapIsTwoSegments) {
  std::mt19937_64 rng(5);
  std::vector<Eigen::Vector2d> points;
  add_rectangle(points, 0.0, 8.0, 0.0, 6.0, 0.05, rng);   // left part of the facade
  const std::size_t left = points.size();
  add_rectangle(points, 9.0, 20.0, 0.0, 6.0, 0.05, rng);  // a 1 m gap (a passage), then the right part
  MeanShiftSettings settings;
  settings.bandwidth = 0.5;
  for (const auto kernel : {MeanShiftKernel::kFlat, MeanShiftKernel::kGaussian}) {
    settings.kernel = kernel;
    const MeanShiftResult result = mean_shift(points, settings);
    ASSERT_EQ(result.modes.size(), 2U) << static_cast<int>(kernel);
    // The larger right part is cluster 0; every point on its own side.
    for (std::size_t i = 0; i < points.size(); ++i) {
      ASSERT_EQ(result.labels[i], i < left ? 1 : 0) << "point " << i << " kernel " << static_cast<int>(kernel);
    }
  }
}

TEST(MeanShift, SameInputSameOutputAndNonFinitePoints) {
  std::mt19937_64 rng(9);
  std::vector<Eigen::Vector2d> points;
  add_rectangle(points, 0.0, 3.0, 0.0, 3.0, 0.1, rng);
  points.emplace_back(std::nan(""), 0.0);
  const auto a = mean_shift(points);
  const auto b = mean_shift(points);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.modes, b.modes);
  EXPECT_EQ(a.labels.back(), -1);
  EXPECT_EQ(a.modes.size(), 1U);
}

TEST(MeanShift, EmptyInputAndBadSettings) {
  EXPECT_TRUE(mean_shift({}).modes.empty());
  const auto nan_only = mean_shift({Eigen::Vector2d(std::nan(""), 1.0)});
  EXPECT_TRUE(nan_only.modes.empty());
  EXPECT_EQ(nan_only.labels, std::vector<std::int32_t>{-1});
  const std::vector<Eigen::Vector2d> one = {Eigen::Vector2d(1, 2)};
  const auto single = mean_shift(one);
  ASSERT_EQ(single.modes.size(), 1U);
  EXPECT_EQ(single.modes[0], one[0]);
  const auto bad = [&](auto change) {
    MeanShiftSettings s;
    change(s);
    EXPECT_THROW((void)mean_shift(one, s), InvalidArgument);
  };
  bad([](MeanShiftSettings& s) { s.bandwidth = 0.0; });
  bad([](MeanShiftSettings& s) { s.bandwidth = -1.0; });
  bad([](MeanShiftSettings& s) { s.bandwidth = std::numeric_limits<double>::infinity(); });
  bad([](MeanShiftSettings& s) { s.merge_fraction = 0.0; });
  bad([](MeanShiftSettings& s) { s.convergence_fraction = 1.0; });
  bad([](MeanShiftSettings& s) { s.max_iterations = 0; });
  try {
    MeanShiftSettings s;
    s.bandwidth = -2.0;
    (void)mean_shift(one, s);
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("bandwidth must be finite and > 0"), std::string::npos) << e.what();
  }
}

// Its speed is measured in bench/city_planes_bench.cpp; here only the result.
TEST(MeanShift, SixtyThousandPointsOfOneWallAreOneCluster) {
  std::mt19937_64 rng(11);
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < 60000; ++k) points.emplace_back(uniform(rng, 0, 120), uniform(rng, 0, 20));
  const auto result = mean_shift(points);
  EXPECT_EQ(result.modes.size(), 1U);  // one contiguous wall
  std::size_t assigned = 0;
  for (const auto label : result.labels) assigned += label >= 0 ? 1 : 0;
  EXPECT_EQ(assigned, points.size());
}

TEST(SegmentPlanes, SplitsAPlaneAtItsGapAndRefitsEachSegment) {
  // A facade y = 5 with a 2 m passage, as plane extraction would return it (one plane).
  std::mt19937_64 rng(13);
  std::vector<Eigen::Vector3f> points;
  PlaneExtractionResult planes;
  planes.planes.emplace_back();
  ExtractedPlane& plane = planes.planes.back();
  for (double x = -10; x <= 10; x += 0.1) {
    if (std::abs(x) < 1.0) continue;
    for (double z = 0; z <= 5; z += 0.1) {
      plane.inliers.push_back(points.size());
      points.emplace_back(Eigen::Vector3d(x, 5.0 + 0.005 * gaussian(rng), z).cast<float>());
    }
  }
  plane.normal = -Eigen::Vector3d::UnitY();
  plane.offset = -5.0;
  plane.centroid = Eigen::Vector3d(0, 5, 2.5);
  const PlaneSegmentation result = segment_planes(points, planes);
  ASSERT_EQ(result.segments.size(), 2U);
  EXPECT_TRUE(result.unsegmented.empty());
  for (const auto& segment : result.segments) {
    EXPECT_EQ(segment.plane, 0U);
    EXPECT_GT(segment.normal.dot(plane.normal), 0.9999);
    EXPECT_NEAR(segment.offset, -5.0, 0.003);
    EXPECT_LT(segment.rms, 0.007);
    const bool left = points[segment.indices.front()].x() < 0.0F;
    for (const std::size_t i : segment.indices) EXPECT_EQ(points[i].x() < 0.0F, left);
    EXPECT_NEAR(std::abs(segment.centroid.x()), 5.5, 0.05);
  }
  // An inlier index past the points is refused.
  planes.planes[0].inliers.push_back(points.size());
  EXPECT_THROW((void)segment_planes(points, planes), InvalidArgument);
}

}  // namespace
}  // namespace planemap
