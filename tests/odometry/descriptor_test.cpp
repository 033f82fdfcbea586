// The descriptor (normal-pair histogram), its distance (eq. 4) and voxel matching.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planemap/descriptor_matching.hpp"
#include "planemap/error.hpp"
#include "planemap/normal_histogram.hpp"
#include "planemap/voxel_map.hpp"

namespace planemap {
namespace {

TEST(NormalHistogram, ParallelNormalsFillTheLastBin) {
  const std::vector<Eigen::Vector3f> normals(5, Eigen::Vector3f::UnitZ());
  const std::vector<float> h = normal_dot_histogram(normals, 10);
  ASSERT_EQ(h.size(), 10U);
  EXPECT_FLOAT_EQ(h[9], 1.0F);
  for (int i = 0; i < 9; ++i) EXPECT_FLOAT_EQ(h[static_cast<std::size_t>(i)], 0.0F);
}

TEST(NormalHistogram, TwoOrthogonalFamiliesSplitByPairCounts) {
  // 3 normals along x (one flipped: the sign must not matter) and 2 along z: pairs within a family
  // (3 + 1 = 4) have |dot| 1, pairs across (6) have dot 0; 10 pairs in all.
  const std::vector<Eigen::Vector3f> normals{Eigen::Vector3f::UnitX(), -Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitX(),
                                             Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitZ()};
  const std::vector<float> h = normal_dot_histogram(normals, 4);
  EXPECT_FLOAT_EQ(h[0], 0.6F);
  EXPECT_FLOAT_EQ(h[3], 0.4F);
  EXPECT_FLOAT_EQ(h[1] + h[2], 0.0F);
}

TEST(NormalHistogram, A45DegreePairLandsInItsBin) {
  const Eigen::Vector3f a = Eigen::Vector3f::UnitX();
  const Eigen::Vector3f b = Eigen::Vector3f(1.0F, 1.0F, 0.0F).normalized();  // |dot| = 0.7071
  const std::vector<float> h = normal_dot_histogram(std::vector<Eigen::Vector3f>{a, b}, 10);
  EXPECT_FLOAT_EQ(h[7], 1.0F);
}

TEST(NormalHistogram, FewerThanTwoNormalsGiveZerosAndBadInputThrows) {
  const std::vector<float> h = normal_dot_histogram(std::vector<Eigen::Vector3f>{Eigen::Vector3f::UnitX()}, 3);
  EXPECT_EQ(h, std::vector<float>(3, 0.0F));
  EXPECT_THROW((void)normal_dot_histogram({}, 0), InvalidArgument);
  const std::vector<Eigen::Vector3f> nan{Eigen::Vector3f::UnitX(), Eigen::Vector3f::Constant(std::nanf(""))};
  EXPECT_THROW((void)normal_dot_histogram(nan, 8), InvalidArgument);
}

TEST(Bhattacharyya, KnownHistograms) {
  const std::vector<float> q{0.5F, 0.5F, 0.0F}, v{1.0F, 0.0F, 0.0F}, w{0.0F, 0.0F, 1.0F};
  EXPECT_NEAR(bhattacharyya_distance(q, q), 0.0, 1e-7);
  EXPECT_NEAR(bhattacharyya_distance(q, v), 1.0 - std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(bhattacharyya_distance(v, w), 1.0, 1e-7);
  EXPECT_DOUBLE_EQ(bhattacharyya_distance(q, v), bhattacharyya_distance(v, q));
  EXPECT_THROW((void)bhattacharyya_distance(q, std::vector<float>{1.0F}), InvalidArgument);
  EXPECT_THROW((void)bhattacharyya_distance({}, {}), InvalidArgument);
}

// Points on four objects whose normals are distributed differently, one per voxel: a sphere, a
// cylinder, a two-wall corner and a three-face corner (the descriptor ignores size and orientation,
// so two spheres would look alike).
std::vector<Eigen::Vector3d> curved_scene(std::mt19937& random) {
  std::vector<Eigen::Vector3d> points;
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto sphere = [&](const Eigen::Vector3d& c, double r, int n) {
    for (int i = 0; i < n; ++i) points.push_back(c + r * Eigen::Vector3d(gauss(random), gauss(random), gauss(random)).normalized());
  };
  const auto cylinder = [&](const Eigen::Vector3d& c, double r, int n) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * M_PI * u(random);
      points.push_back(c + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.9 * u(random)));
    }
  };
  const auto corner = [&](const Eigen::Vector3d& origin, int faces, int n) {
    std::uniform_real_distribution<double> u(0.05, 0.95);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d p(u(random), u(random), u(random));
      p(i % faces) = 0.05;  // on face x = 0.05, y = 0.05 or z = 0.05 of the corner
      points.push_back(origin + p);
    }
  };
  sphere({0.5, 0.5, 0.5}, 0.4, 400);
  cylinder({3.5, 0.5, 0.05}, 0.3, 400);
  corner({6.0, 0.0, 0.0}, 2, 400);
  corner({9.0, 0.0, 0.0}, 3, 400);
  return points;
}

TEST(DescriptorMatching, ShiftedCopyMatchesItsOwnVoxels) {
  std::mt19937 random(3);
  const std::vector<Eigen::Vector3d> scene = curved_scene(random);
  VoxelMap target(1.0, 100), source(1.0, 100);
  target.add_points(scene);
  std::vector<Eigen::Vector3d> shifted;
  for (const Eigen::Vector3d& p : curved_scene(random)) shifted.push_back(p + Eigen::Vector3d(0.02, -0.01, 0.0));  // a new sampling
  source.add_points(shifted);
  const VoxelGeometrySettings geometry;
  target.update_geometry(geometry);
  source.update_geometry(geometry);
  DescriptorMatchSettings settings;
  settings.search_radius_m = 3.0;  // every object is a candidate of every other
  const std::vector<VoxelMatch> matches = match_voxel_descriptors(source, target, settings);
  ASSERT_GE(matches.size(), 3U);
  for (const VoxelMatch& m : matches) {
    EXPECT_EQ(m.source_key, m.target_key) << "a voxel matched another object's voxel";
    EXPECT_LT((m.source_centroid - m.target_centroid).norm(), 0.1);
    EXPECT_LE(m.distance, settings.max_distance);
  }
}

TEST(DescriptorMatching, SettingsAndVoxelSizesAreChecked) {
  VoxelMap a(1.0, 10), b(0.5, 10);
  EXPECT_THROW((void)match_voxel_descriptors(a, b), InvalidArgument);
  DescriptorMatchSettings bad;
  bad.ratio = 0.0;
  EXPECT_THROW((void)match_voxel_descriptors(a, a, bad), InvalidArgument);
  EXPECT_TRUE(match_voxel_descriptors(a, a).empty());  // empty maps: no match, no error
}

}  // namespace
}  // namespace planemap
