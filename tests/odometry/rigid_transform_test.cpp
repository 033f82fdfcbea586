// Umeyama / Kabsch against known transforms, and RANSAC with outliers.
#include <gtest/gtest.h>

#include <random>

#include "planemap/error.hpp"
#include "planemap/rigid_transform.hpp"

namespace planemap {
namespace {

Eigen::Isometry3d known_transform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX())).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.5, -0.7, 0.3);
  return T;
}

std::vector<Eigen::Vector3d> random_points(std::mt19937& random, int n, double extent) {
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) points.emplace_back(u(random), u(random), u(random));
  return points;
}

double rotation_error_rad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

TEST(RigidTransform, RecoversAKnownTransformExactly) {
  std::mt19937 random(1);
  const Eigen::Isometry3d T = known_transform();
  const std::vector<Eigen::Vector3d> source = random_points(random, 50, 5.0);
  std::vector<Eigen::Vector3d> target;
  for (const auto& p : source) target.push_back(T * p);
  const Eigen::Isometry3d found = estimate_rigid_transform(source, target);
  EXPECT_LT((found.translation() - T.translation()).norm(), 1e-9);
  EXPECT_LT(rotation_error_rad(found, T), 1e-9);
  EXPECT_NEAR(found.linear().determinant(), 1.0, 1e-12);  // a rotation, never a reflection
}

TEST(RigidTransform, NoisyPairsGiveTheLeastSquaresAnswerAndWeightsCount) {
  std::mt19937 random(2);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Eigen::Isometry3d T = known_transform();
  const std::vector<Eigen::Vector3d> source = random_points(random, 400, 10.0);
  std::vector<Eigen::Vector3d> target;
  for (const auto& p : source) target.push_back(T * p + Eigen::Vector3d(noise(random), noise(random), noise(random)));
  const Eigen::Isometry3d found = estimate_rigid_transform(source, target);
  EXPECT_LT((found.translation() - T.translation()).norm(), 0.005);
  EXPECT_LT(rotation_error_rad(found, T), 0.001);
  // One wrong pair with weight zero changes nothing.
  std::vector<Eigen::Vector3d> s = source, t = target;
  s.emplace_back(0.0, 0.0, 0.0);
  t.emplace_back(100.0, 100.0, 100.0);
  std::vector<double> w(s.size(), 1.0);
  w.back() = 0.0;
  const Eigen::Isometry3d weighted = estimate_rigid_transform(s, t, w);
  EXPECT_LT((weighted.translation() - found.translation()).norm(), 1e-9);
}

TEST(RigidTransform, DegenerateInputThrows) {
  const std::vector<Eigen::Vector3d> line{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  EXPECT_THROW((void)estimate_rigid_transform(line, line), InvalidArgument);
  const std::vector<Eigen::Vector3d> two{{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW((void)estimate_rigid_transform(two, two), InvalidArgument);
  const std::vector<Eigen::Vector3d> three{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW((void)estimate_rigid_transform(three, two), InvalidArgument);
  EXPECT_THROW((void)estimate_rigid_transform(three, three, std::vector<double>{1.0, -1.0, 1.0}), InvalidArgument);
  EXPECT_NO_THROW((void)estimate_rigid_transform(three, three));  // 3 points not on a line suffice
}

TEST(Ransac, FortyPercentOutliersAreRejected) {
  std::mt19937 random(4);
  const Eigen::Isometry3d T = known_transform();
  const std::vector<Eigen::Vector3d> source = random_points(random, 100, 20.0);
  std::vector<Eigen::Vector3d> target;
  std::uniform_real_distribution<double> junk(-20.0, 20.0);
  for (std::size_t i = 0; i < source.size(); ++i) {
    target.push_back(i % 5 < 2 ? Eigen::Vector3d(junk(random), junk(random), junk(random)) : T * source[i]);
  }
  const RansacResult result = ransac_rigid_transform(source, target);
  ASSERT_TRUE(result.found);
  EXPECT_EQ(result.inliers.size(), 60U);
  for (const std::size_t i : result.inliers) EXPECT_GE(i % 5, 2U);
  EXPECT_LT((result.T_target_source.translation() - T.translation()).norm(), 1e-6);
  EXPECT_LT(rotation_error_rad(result.T_target_source, T), 1e-6);
  EXPECT_LT(result.inlier_rmse_m, 1e-6);
  // Same seed, same answer.
  const RansacResult again = ransac_rigid_transform(source, target);
  EXPECT_EQ(again.iterations, result.iterations);
  EXPECT_TRUE(again.T_target_source.isApprox(result.T_target_source));
}

TEST(Ransac, TooFewPairsOrNoConsensusFindNothing) {
  std::mt19937 random(5);
  const std::vector<Eigen::Vector3d> few = random_points(random, 4, 1.0);
  EXPECT_FALSE(ransac_rigid_transform(few, few).found);
  const std::vector<Eigen::Vector3d> a = random_points(random, 30, 20.0), b = random_points(random, 30, 20.0);
  EXPECT_FALSE(ransac_rigid_transform(a, b).found);  // random pairs: no 6 agree within 0.3 m
  RansacSettings bad;
  bad.inlier_threshold_m = 0.0;
  EXPECT_THROW((void)ransac_rigid_transform(a, b, bad), InvalidArgument);
  EXPECT_THROW((void)ransac_rigid_transform(a, few), InvalidArgument);
}

}  // namespace
}  // namespace planemap
