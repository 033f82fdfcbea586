#include "planemap/trajectory_evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "planemap/error.hpp"

namespace planemap {
namespace {

using Trajectory = std::vector<Eigen::Isometry3d>;

constexpr double kSpacing = 0.25;  // [m] between frames

// A straight drive along x of @p frames frames, kSpacing apart.
Trajectory straight(std::size_t frames) {
  Trajectory poses;
  for (std::size_t i = 0; i < frames; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(kSpacing * static_cast<double>(i), 0.0, 0.0);
    poses.push_back(pose);
  }
  return poses;
}

// A winding drive: turning, climbing and rolling, so that nothing is trivially axis-aligned.
Trajectory winding(std::size_t frames) {
  Trajectory poses{Eigen::Isometry3d::Identity()};
  for (std::size_t i = 1; i < frames; ++i) {
    const double t = static_cast<double>(i);
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = (Eigen::AngleAxisd(0.01 * std::sin(0.05 * t), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(0.002 * std::cos(0.03 * t), Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    step.translation() = Eigen::Vector3d(1.0, 0.02 * std::sin(0.1 * t), 0.01);
    poses.push_back(poses.back() * step);
  }
  return poses;
}

TEST(TrajectoryEvaluation, IdenticalTrajectoriesHaveZeroError) {
  const Trajectory gt = winding(1000);
  const TrajectoryEvaluation result = evaluate_trajectory(gt, gt);
  EXPECT_GT(result.num_segments, 0U);
  ASSERT_EQ(result.per_length.size(), 8U);
  EXPECT_NEAR(result.translation_error_percent, 0.0, 1e-9);
  EXPECT_NEAR(result.rotation_error_deg_per_m, 0.0, 1e-5);  // acos near 1 amplifies rounding
  EXPECT_NEAR(result.rpe_translation_rmse, 0.0, 1e-9);
  EXPECT_NEAR(result.ate_rmse, 0.0, 1e-9);
  EXPECT_EQ(result.rpe_translation.size(), gt.size() - 1);
}

TEST(TrajectoryEvaluation, EstimateInAnotherWorldFrameHasZeroError) {
  const Trajectory gt = winding(400);
  Eigen::Isometry3d other_world = Eigen::Isometry3d::Identity();
  other_world.linear() = Eigen::AngleAxisd(1.2, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  other_world.translation() = Eigen::Vector3d(100, -50, 7);
  Trajectory est;
  for (const auto& pose : gt) est.push_back(other_world * pose);
  const TrajectoryEvaluation result = evaluate_trajectory(gt, est);
  EXPECT_NEAR(result.translation_error_percent, 0.0, 1e-7);
  EXPECT_NEAR(result.ate_rmse, 0.0, 1e-7);
}

TEST(TrajectoryEvaluation, ConstantScaleDriftIsOnePercent) {
  const Trajectory gt = straight(3600);  // 900 m: every KITTI length fits
  Trajectory est = gt;
  for (auto& pose : est) pose.translation() *= 1.01;
  const TrajectoryEvaluation result = evaluate_trajectory(gt, est);
  // A segment ends at the first frame past its length, at most kSpacing later: <= 0.25 % of 1 % more.
  EXPECT_NEAR(result.translation_error_percent, 1.0, 0.003);
  EXPECT_NEAR(result.rotation_error_deg_per_m, 0.0, 1e-5);
  std::size_t total = 0;
  for (const auto& per : result.per_length) {
    EXPECT_GT(per.segments, 0U) << per.length << " m";
    EXPECT_NEAR(per.translation_error_percent, 1.0, 0.003) << per.length << " m";
    total += per.segments;
  }
  EXPECT_EQ(total, result.num_segments);
  EXPECT_NEAR(result.rpe_translation_rmse, 0.01 * kSpacing, 1e-9);
  double sum = 0.0;  // ATE: frame i is off by 1 % of its distance from the start
  for (std::size_t i = 0; i < gt.size(); ++i) sum += std::pow(0.01 * kSpacing * static_cast<double>(i), 2);
  EXPECT_NEAR(result.ate_rmse, std::sqrt(sum / static_cast<double>(gt.size())), 1e-9);
}

TEST(TrajectoryEvaluation, YawDriftGivesItsDegreesPerMetre) {
  const Trajectory gt = straight(3600);
  constexpr double kDriftDegPerM = 0.02;
  const Eigen::Isometry3d yaw(Eigen::AngleAxisd(kDriftDegPerM * kSpacing * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()));
  Trajectory est{gt.front()};  // each step's true motion, with a little extra yaw
  for (std::size_t i = 1; i < gt.size(); ++i) est.push_back(est.back() * yaw * (gt[i - 1].inverse() * gt[i]));
  const TrajectoryEvaluation result = evaluate_trajectory(gt, est);
  EXPECT_NEAR(result.rotation_error_deg_per_m, kDriftDegPerM, kDriftDegPerM * 0.003);
  EXPECT_GT(result.translation_error_percent, 0.1);  // the arc leaves the line
  EXPECT_NEAR(result.rpe_rotation_rmse_deg, kDriftDegPerM * kSpacing, 1e-6);
}

TEST(TrajectoryEvaluation, ShortSequenceNeedsLengthsItAllows) {
  const Trajectory gt = straight(201);  // 50 m
  Trajectory est = gt;
  for (auto& pose : est) pose.translation() *= 1.01;
  EXPECT_THROW((void)evaluate_trajectory(gt, est), InvalidArgument);
  const std::vector<double> lengths = segment_lengths_for_path(trajectory_length(gt));
  ASSERT_EQ(lengths.size(), 8U);
  EXPECT_NEAR(lengths.front(), 5.0, 1e-12);
  EXPECT_NEAR(lengths.back(), 40.0, 1e-12);
  TrajectoryEvaluationSettings settings;
  settings.segment_lengths = lengths;
  const TrajectoryEvaluation result = evaluate_trajectory(gt, est, settings);
  EXPECT_NEAR(result.path_length, 50.0, 1e-9);
  for (const auto& per : result.per_length) EXPECT_GT(per.segments, 0U) << per.length << " m";
  EXPECT_NEAR(result.translation_error_percent, 1.0, 0.06);  // 0.25 m past a 5 m segment: 5 %
}

TEST(TrajectoryEvaluation, BadInputThrows) {
  const Trajectory gt = straight(500);
  EXPECT_THROW((void)evaluate_trajectory(gt, straight(499)), InvalidArgument);
  EXPECT_THROW((void)evaluate_trajectory({}, {}), InvalidArgument);
  EXPECT_THROW((void)evaluate_trajectory(straight(1), straight(1)), InvalidArgument);
  TrajectoryEvaluationSettings no_lengths;
  no_lengths.segment_lengths.clear();
  EXPECT_THROW((void)evaluate_trajectory(gt, gt, no_lengths), InvalidArgument);
  TrajectoryEvaluationSettings zero_step;
  zero_step.step_frames = 0;
  EXPECT_THROW((void)evaluate_trajectory(gt, gt, zero_step), InvalidArgument);
  EXPECT_THROW((void)segment_lengths_for_path(0.0), InvalidArgument);
  EXPECT_THROW((void)segment_lengths_for_path(100.0, 0), InvalidArgument);
  EXPECT_THROW((void)segment_lengths_for_path(100.0, 8, 0.1, 1.0), InvalidArgument);
}

TEST(TrajectoryEvaluation, MismatchMessageNamesBothSizes) {
  try {
    (void)evaluate_trajectory(straight(10), straight(9));
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("10 ground-truth poses but 9 estimated"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace planemap
