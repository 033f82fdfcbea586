#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <algorithm>
#include <array>
#include <random>
#include <string>

#include "planemap/error.hpp"
#include "planemap/ground_segmentation.hpp"
#include "planemap/io.hpp"
#include "planemap/semantic_kitti.hpp"
#include "test_data.hpp"


namespace planemap {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A ring set of the HDL-64E over a plane n_down.p = h tilted by `tilt` toward azimuth `tilt_az`,
// 1 cm range noise (seeded), and a wall 5 m away at every azimuth outside [25, 35] deg that hides the
// ground beyond it: only that clean corridor solves Eq. (1) with small sigma.
PointCloud synthetic_rings(double h, double tilt, double tilt_az) {
  PointCloud cloud;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> noise(-0.01, 0.01);
  const Eigen::Vector3d n_down(std::sin(tilt) * std::cos(tilt_az), std::sin(tilt) * std::sin(tilt_az), -std::cos(tilt));
  const auto& el = hdl64e_elevations_deg();
  for (std::size_t r = 0; r < el.size(); ++r) {
    for (int c = 0; c < 2000; ++c) {
      const double az = 2.0 * M_PI * c / 2000.0;
      const Eigen::Vector3d d(std::cos(el[r] * kDeg) * std::cos(az), std::cos(el[r] * kDeg) * std::sin(az), std::sin(el[r] * kDeg));
      double range = d.dot(n_down) > 1e-3 ? h / d.dot(n_down) : 200.0;
      const double az_deg = az / kDeg;
      const double wall = 5.0 / std::cos(el[r] * kDeg);
      if (!(az_deg >= 25.0 && az_deg <= 35.0) && range > wall) range = wall;
      if (range > 120.0) continue;
      range += noise(rng);
      cloud.points.push_back((range * d).cast<float>());
      cloud.ring.push_back(static_cast<std::uint16_t>(r));
    }
  }
  cloud.set_unorganized();
  return cloud;
}

TEST(RingPlane, RecoversHeightAndTiltOfSyntheticRings) {
  const double h = 1.73, tilt = 3.0 * kDeg, tilt_az = 30.0 * kDeg;
  const PointCloud cloud = synthetic_rings(h, tilt, tilt_az);
  GroundSegmentationSettings s;
  s.method = GroundMethod::kRingPlane;
  const GroundSegmentation g = segment_ground(cloud, s);
  ASSERT_TRUE(g.ring_fit.valid);
  const Eigen::Vector3d n_true(-std::sin(tilt) * std::cos(tilt_az), -std::sin(tilt) * std::sin(tilt_az), std::cos(tilt));
  const double angle = std::acos(std::min(1.0, g.ring_fit.plane.normal.dot(n_true))) / kDeg;
  std::printf("[ measure  ] synthetic rings: h %.4f m (true %.2f), normal off by %.3f deg, theta_k %.1f deg, sigma %.4f\n",
              g.ring_fit.height_m, h, angle, g.ring_fit.azimuth_rad / kDeg, g.ring_fit.sigma);
  EXPECT_NEAR(g.ring_fit.height_m, h, 0.01);
  EXPECT_LT(angle, 0.3);
  const double theta = g.ring_fit.azimuth_rad / kDeg;
  EXPECT_TRUE(theta >= 25.0 && theta <= 35.0) << theta;
  EXPECT_EQ(g.ring_fit.samples.size(), 360U);
  EXPECT_FALSE(g.ground_indices.empty());
}

struct KittiResult {
  GroundScore score;
  GroundSegmentation seg;
};

KittiResult run_kitti(const std::string& name, const GroundSegmentationSettings& s) {
  const PointCloud cloud = read_cloud(test::shared_data_dir() / ("kitti/" + name + ".bin"));
  const auto labels = read_semantic_kitti_labels(test::shared_data_dir() / ("kitti/" + name + ".label"), cloud.size());
  KittiResult r{GroundScore{}, segment_ground(cloud, s)};
  r.score = score_ground(r.seg.is_ground, labels);
  return r;
}

class KittiGround : public ::testing::TestWithParam<std::string> {};

TEST_P(KittiGround, PiecewiseMeetsTheIssueTargets) {
  PLANEMAP_REQUIRE_SHARED_DATA("kitti/" + GetParam() + ".label");
  const KittiResult r = run_kitti(GetParam(), {});
  EXPECT_EQ(r.seg.method, GroundMethod::kPiecewise);
  EXPECT_EQ(r.seg.ring_source, RingSource::kScanOrder);
  std::printf("[ measure  ] KITTI %s piecewise (default): P %.2f %% R %.2f %% F1 %.2f %% (tp %zu fp %zu fn %zu)\n",
              GetParam().c_str(), 100 * r.score.precision(), 100 * r.score.recall(), 100 * r.score.f1(),
              r.score.true_positives, r.score.false_positives, r.score.false_negatives);
  // Measured (Release): F1 99.37 / 99.38 / 99.23 %, P 99.31 / 99.30 / 99.12 %. The issue's targets,
  // on each scan: F1 >= 99.2 and P >= 98.8 (Patchwork++ reaches F1 98.9-99.1 here).
  EXPECT_GE(r.score.f1(), 0.992);
  EXPECT_GE(r.score.precision(), 0.988);
  EXPECT_GE(r.score.recall(), 0.990);
}

TEST_P(KittiGround, PapersSinglePlaneForComparison) {
  PLANEMAP_REQUIRE_SHARED_DATA("kitti/" + GetParam() + ".label");
  GroundSegmentationSettings s;
  s.method = GroundMethod::kRingPlane;
  const KittiResult r = run_kitti(GetParam(), s);
  ASSERT_TRUE(r.seg.ring_fit.valid);
  std::printf("[ measure  ] KITTI %s paper single plane (eps %.2f m): P %.2f %% R %.2f %% F1 %.2f %%, h %.3f m, "
              "phi0 %.2f deg, theta %.1f deg\n",
              GetParam().c_str(), s.ring_plane_epsilon_m, 100 * r.score.precision(), 100 * r.score.recall(),
              100 * r.score.f1(), r.seg.ring_fit.height_m, r.seg.ring_fit.phi0_rad / kDeg, r.seg.ring_fit.azimuth_rad / kDeg);
  // The sensor is 1.73 m above the road; a single plane is far from the piecewise figures.
  EXPECT_NEAR(r.seg.ring_fit.height_m, 1.73, 0.25);
  EXPECT_GE(r.score.f1(), 0.55);
}

INSTANTIATE_TEST_SUITE_P(Scans, KittiGround, ::testing::Values("000000", "000001", "000002"));

class AirborneGround : public ::testing::TestWithParam<std::string> {};

TEST_P(AirborneGround, GridFallbackOnUtmData) {
  const std::string base = "airborne/" + GetParam();
  PLANEMAP_REQUIRE_SHARED_DATA(base + "-utm-ground.pcd");
  const PointCloud cloud = read_cloud(test::shared_data_dir() / (base + "-utm.pcd"));
  const PointCloud ground = read_cloud(test::shared_data_dir() / (base + "-utm-ground.pcd"));
  ASSERT_GT(std::fabs(cloud.origin.x()) + std::fabs(cloud.origin.y()), 1e4) << "UTM data are re-centred";
  const GroundSegmentation g = segment_ground(cloud, {});
  EXPECT_EQ(g.method, GroundMethod::kGrid) << "ring source " << static_cast<int>(g.ring_source);
  // Truth: the exact subset; match by world position (millimetre keys).
  std::vector<std::array<long long, 3>> keys;
  for (std::size_t i = 0; i < ground.size(); ++i) {
    const Eigen::Vector3d w = ground.world_point(i);
    keys.push_back({std::llround(w.x() * 1000), std::llround(w.y() * 1000), std::llround(w.z() * 1000)});
  }
  std::sort(keys.begin(), keys.end());
  std::size_t tp = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d w = cloud.world_point(i);
    const std::array<long long, 3> k{std::llround(w.x() * 1000), std::llround(w.y() * 1000), std::llround(w.z() * 1000)};
    const bool truth = std::binary_search(keys.begin(), keys.end(), k);
    const bool said = g.is_ground[i] != 0U;
    tp += truth && said ? 1U : 0U;
    fp += !truth && said ? 1U : 0U;
    fn += truth && !said ? 1U : 0U;
  }
  const double p = static_cast<double>(tp) / static_cast<double>(std::max<std::size_t>(1, tp + fp));
  const double r = static_cast<double>(tp) / static_cast<double>(std::max<std::size_t>(1, tp + fn));
  std::printf("[ measure  ] airborne %s grid fallback: P %.2f %% R %.2f %% (%zu points, %zu ground)\n", GetParam().c_str(),
              100 * p, 100 * r, cloud.size(), ground.size());
  // Loose guards (measured P 94.7 / 98.8 / 99.8 %, R 34.6 / 81.3 / 90.7 %): samp11's steep hillside
  // defeats the window-median test.
  EXPECT_GE(p, 0.90);
  EXPECT_GE(r, 0.30);
}

INSTANTIATE_TEST_SUITE_P(Samples, AirborneGround, ::testing::Values("samp11", "samp12", "samp21"));

TEST(GroundSegmentation, EmptyAndDegenerateCloudsAreInputErrors) {
  PointCloud empty;
  EXPECT_THROW((void)segment_ground(empty), InputError);
  PointCloud nans;
  nans.points.assign(10, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  nans.set_unorganized();
  EXPECT_THROW((void)segment_ground(nans), InputError);
}

TEST(GroundSegmentation, AbsurdSettingsAreInvalidArguments) {
  const PointCloud cloud = synthetic_rings(1.73, 0.0, 0.0);
  const auto bad = [&](auto change) {
    GroundSegmentationSettings s;
    change(s);
    EXPECT_THROW((void)segment_ground(cloud, s), InvalidArgument);
  };
  bad([](auto& s) { s.sensor_height_m = -1.0; });
  bad([](auto& s) { s.max_range_m = s.min_range_m; });
  bad([](auto& s) { s.ground_above_m = std::numeric_limits<double>::quiet_NaN(); });
  bad([](auto& s) { s.min_normal_z = 1.5; });
  bad([](auto& s) { s.azimuth_columns = 3; });
  bad([](auto& s) { s.ring_fit_min_rows = 2; });
  bad([](auto& s) { s.grid_cell_m = 0.0; });
  bad([](auto& s) { s.max_sectors = 0; });
  try {
    GroundSegmentationSettings s;
    s.seed_margin_m = 0.0;
    (void)segment_ground(cloud, s);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("seed_margin_m"), std::string::npos) << e.what();
  }
}

TEST(GroundSegmentation, NanPointsAreIgnoredAndNeverGround) {
  PointCloud cloud = synthetic_rings(1.73, 0.0, 0.0);
  const std::size_t n = cloud.size();
  for (std::size_t i = 0; i < n; i += 7) cloud.points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  const GroundSegmentation g = segment_ground(cloud, {});
  ASSERT_EQ(g.is_ground.size(), n);
  std::size_t ground = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 7 == 0) {
      ASSERT_EQ(g.is_ground[i], 0) << i;
    }
    ground += g.is_ground[i];
  }
  EXPECT_EQ(ground, g.ground_indices.size());
  EXPECT_GT(ground, n / 20);  // the ground in the corridor and in front of the walls
}

}  // namespace
}  // namespace planemap
