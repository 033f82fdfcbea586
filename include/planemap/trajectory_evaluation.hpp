#pragma once
/// @file trajectory_evaluation.hpp
/// @brief Accuracy of an estimated trajectory (LIDAR odometry) against ground-truth poses: the KITTI
/// odometry benchmark metric (devkit evaluate_odometry.cpp), relative pose error per consecutive
/// frame and absolute trajectory error.

#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

namespace planemap {

/// How the KITTI segment metric is computed.
struct TrajectoryEvaluationSettings {
  /// Segment lengths along the ground-truth path [m]. The default is KITTI's (100, 200, ..., 800 m);
  /// for sequences shorter than that use segment_lengths_for_path().
  std::vector<double> segment_lengths = {100, 200, 300, 400, 500, 600, 700, 800};
  std::size_t step_frames = 10;  ///< Segments start every this many frames (KITTI: 10).
};

/// The KITTI figures for one segment length.
struct SegmentLengthError {
  double length = 0.0;                    ///< Segment length [m].
  std::size_t segments = 0;               ///< Segments of this length that fit (errors are 0 when none).
  double translation_error_percent = 0.0; ///< Mean ||t(inv(gt_delta) * est_delta)|| / length [%].
  double rotation_error_deg_per_m = 0.0;  ///< Mean angle(inv(gt_delta) * est_delta) / length [deg/m].
};

/// Result of evaluate_trajectory().
struct TrajectoryEvaluation {
  double translation_error_percent = 0.0;  ///< KITTI t_err: mean over all segments of all lengths [%].
  double rotation_error_deg_per_m = 0.0;   ///< KITTI r_err: mean over all segments [deg/m].
  std::size_t num_segments = 0;            ///< Segments scored, all lengths together.
  std::vector<SegmentLengthError> per_length;  ///< One per settings length, in the settings' order.
  double path_length = 0.0;                ///< Length of the ground-truth path [m].
  /// Relative pose error of each consecutive pair (i, i+1): ||t(inv(gt_i^-1 gt_i+1) * est_i^-1 est_i+1)||
  /// [m] and its rotation angle [deg]; size = poses - 1.
  std::vector<double> rpe_translation;
  std::vector<double> rpe_rotation_deg;
  double rpe_translation_rmse = 0.0;       ///< [m]
  double rpe_rotation_rmse_deg = 0.0;      ///< [deg]
  /// Absolute trajectory error: RMSE of the position differences after moving the estimate rigidly so
  /// that its first pose equals the ground truth's (no scale, no least-squares fit) [m].
  double ate_rmse = 0.0;
};

/// Length of the path through the poses' positions [m].
[[nodiscard]] double trajectory_length(const std::vector<Eigen::Isometry3d>& poses);

/// Segment lengths a sequence of @p path_length allows: @p count lengths evenly spaced from
/// @p first_fraction to @p last_fraction of the path (default 10 %, 20 %, ..., 80 %), for sequences
/// shorter than KITTI's 800 m. A segment of length L fits when the path goes on for more than L after
/// its first frame, so the longest must stay below 1.
/// @note Lengths in metres. @throws InvalidArgument when path_length <= 0, count < 1 or the fractions
/// are not 0 < first <= last < 1.
[[nodiscard]] std::vector<double> segment_lengths_for_path(double path_length, int count = 8,
                                                           double first_fraction = 0.1, double last_fraction = 0.8);

/// Scores @p estimate against @p ground_truth (both T_world_sensor, one per frame, in the same order;
/// each trajectory in its own world frame: only relative motion and the first pose matter).
/// @note Translations in metres; the KITTI errors in % and deg/m, RPE in m and deg, ATE in m.
/// @throws InvalidArgument when the sizes differ, there are fewer than 2 poses, a setting is invalid
/// (no lengths, a length <= 0, step 0), or no segment of any length fits (the sequence is too short for
/// the lengths: use segment_lengths_for_path()).
[[nodiscard]] TrajectoryEvaluation evaluate_trajectory(const std::vector<Eigen::Isometry3d>& ground_truth,
                                                       const std::vector<Eigen::Isometry3d>& estimate,
                                                       const TrajectoryEvaluationSettings& settings = {});

}  // namespace planemap
