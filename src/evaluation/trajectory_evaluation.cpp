// Trajectory accuracy: the KITTI odometry metric (devkit evaluate_odometry.cpp), RPE and ATE.

#include "planemap/trajectory_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "planemap/error.hpp"

namespace planemap {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// Rotation angle of a pose error [rad], as the devkit: acos of (trace - 1) / 2, clamped.
double rotation_angle(const Eigen::Isometry3d& error) {
  const double d = 0.5 * (error.linear().trace() - 1.0);
  return std::acos(std::clamp(d, -1.0, 1.0));
}

// Cumulative path length at each frame (devkit trajectoryDistances).
std::vector<double> trajectory_distances(const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<double> distances(poses.size(), 0.0);
  for (std::size_t i = 1; i < poses.size(); ++i) {
    distances[i] = distances[i - 1] + (poses[i].translation() - poses[i - 1].translation()).norm();
  }
  return distances;
}

// First frame more than @p length along the path after @p first, or 0 when the path ends before
// (devkit lastFrameFromSegmentLength; frame 0 is never a last frame).
std::size_t last_frame(const std::vector<double>& distances, std::size_t first, double length) {
  for (std::size_t i = first; i < distances.size(); ++i) {
    if (distances[i] > distances[first] + length) return i;
  }
  return 0;
}

// inv(gt_a^-1 gt_b) * (est_a^-1 est_b): the error of the estimated motion from a to b.
Eigen::Isometry3d motion_error(const std::vector<Eigen::Isometry3d>& gt, const std::vector<Eigen::Isometry3d>& est,
                               std::size_t a, std::size_t b) {
  const Eigen::Isometry3d gt_delta = gt[a].inverse() * gt[b];
  const Eigen::Isometry3d est_delta = est[a].inverse() * est[b];
  return gt_delta.inverse() * est_delta;
}

void check_inputs(const std::vector<Eigen::Isometry3d>& gt, const std::vector<Eigen::Isometry3d>& est,
                  const TrajectoryEvaluationSettings& settings) {
  if (gt.size() != est.size()) {
    throw InvalidArgument("evaluate_trajectory: " + std::to_string(gt.size()) + " ground-truth poses but " +
                          std::to_string(est.size()) + " estimated poses");
  }
  if (gt.size() < 2) throw InvalidArgument("evaluate_trajectory: needs at least 2 poses, got " + std::to_string(gt.size()));
  if (settings.segment_lengths.empty()) throw InvalidArgument("evaluate_trajectory: no segment lengths");
  for (const double length : settings.segment_lengths) {
    if (!(length > 0.0) || !std::isfinite(length)) {
      throw InvalidArgument("evaluate_trajectory: segment length " + std::to_string(length) + " m is not > 0");
    }
  }
  if (settings.step_frames == 0) throw InvalidArgument("evaluate_trajectory: step_frames must be >= 1");
}

// The KITTI segment errors, per length and over all segments.
void kitti_errors(const std::vector<Eigen::Isometry3d>& gt, const std::vector<Eigen::Isometry3d>& est,
                  const TrajectoryEvaluationSettings& settings, TrajectoryEvaluation& result) {
  const std::vector<double> distances = trajectory_distances(gt);
  result.path_length = distances.back();
  double t_sum = 0.0, r_sum = 0.0;
  for (const double length : settings.segment_lengths) {
    SegmentLengthError per{length, 0, 0.0, 0.0};
    for (std::size_t first = 0; first < gt.size(); first += settings.step_frames) {
      const std::size_t last = last_frame(distances, first, length);
      if (last == 0) continue;
      const Eigen::Isometry3d error = motion_error(gt, est, first, last);
      per.translation_error_percent += 100.0 * error.translation().norm() / length;
      per.rotation_error_deg_per_m += kDegPerRad * rotation_angle(error) / length;
      ++per.segments;
    }
    t_sum += per.translation_error_percent;
    r_sum += per.rotation_error_deg_per_m;
    result.num_segments += per.segments;
    if (per.segments > 0) {
      per.translation_error_percent /= static_cast<double>(per.segments);
      per.rotation_error_deg_per_m /= static_cast<double>(per.segments);
    }
    result.per_length.push_back(per);
  }
  if (result.num_segments == 0) return;
  result.translation_error_percent = t_sum / static_cast<double>(result.num_segments);
  result.rotation_error_deg_per_m = r_sum / static_cast<double>(result.num_segments);
}

double rmse(const std::vector<double>& values) {
  double sum = 0.0;
  for (const double v : values) sum += v * v;
  return values.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(values.size()));
}

void relative_and_absolute_errors(const std::vector<Eigen::Isometry3d>& gt, const std::vector<Eigen::Isometry3d>& est,
                                  TrajectoryEvaluation& result) {
  for (std::size_t i = 0; i + 1 < gt.size(); ++i) {
    const Eigen::Isometry3d error = motion_error(gt, est, i, i + 1);
    result.rpe_translation.push_back(error.translation().norm());
    result.rpe_rotation_deg.push_back(kDegPerRad * rotation_angle(error));
  }
  result.rpe_translation_rmse = rmse(result.rpe_translation);
  result.rpe_rotation_rmse_deg = rmse(result.rpe_rotation_deg);
  const Eigen::Isometry3d align = gt.front() * est.front().inverse();
  std::vector<double> position_errors;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    position_errors.push_back((gt[i].translation() - (align * est[i]).translation()).norm());
  }
  result.ate_rmse = rmse(position_errors);
}

}  // namespace

double trajectory_length(const std::vector<Eigen::Isometry3d>& poses) {
  return poses.empty() ? 0.0 : trajectory_distances(poses).back();
}

std::vector<double> segment_lengths_for_path(double path_length, int count, double first_fraction, double last_fraction) {
  if (!(path_length > 0.0) || !std::isfinite(path_length)) {
    throw InvalidArgument("segment_lengths_for_path: path length " + std::to_string(path_length) + " m is not > 0");
  }
  if (count < 1) throw InvalidArgument("segment_lengths_for_path: count " + std::to_string(count) + " is not >= 1");
  if (!(first_fraction > 0.0 && first_fraction <= last_fraction && last_fraction < 1.0)) {
    throw InvalidArgument("segment_lengths_for_path: fractions " + std::to_string(first_fraction) + ", " +
                          std::to_string(last_fraction) + " are not 0 < first <= last < 1");
  }
  std::vector<double> lengths;
  for (int i = 0; i < count; ++i) {
    const double t = count == 1 ? 0.0 : static_cast<double>(i) / (count - 1);
    lengths.push_back(path_length * (first_fraction + t * (last_fraction - first_fraction)));
  }
  return lengths;
}

TrajectoryEvaluation evaluate_trajectory(const std::vector<Eigen::Isometry3d>& ground_truth,
                                         const std::vector<Eigen::Isometry3d>& estimate,
                                         const TrajectoryEvaluationSettings& settings) {
  check_inputs(ground_truth, estimate, settings);
  TrajectoryEvaluation result;
  kitti_errors(ground_truth, estimate, settings, result);
  if (result.num_segments == 0) {
    throw InvalidArgument("evaluate_trajectory: the ground-truth path of " + std::to_string(result.path_length) +
                          " m is too short for any segment (shortest " +
                          std::to_string(*std::min_element(settings.segment_lengths.begin(), settings.segment_lengths.end())) +
                          " m); pick lengths with segment_lengths_for_path()");
  }
  relative_and_absolute_errors(ground_truth, estimate, result);
  return result;
}

}  // namespace planemap
