// Closed-form rigid transform (eq. 5 of the 6D-SLAM paper, Umeyama 1991) and RANSAC over matches.
#include "planemap/rigid_transform.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <Eigen/SVD>

#include "planemap/error.hpp"

namespace planemap {
namespace {

void check_pairs(std::span<const Eigen::Vector3d> source, std::span<const Eigen::Vector3d> target, const char* where) {
  if (source.size() != target.size()) {
    throw InvalidArgument(std::string(where) + ": " + std::to_string(source.size()) + " source and " +
                          std::to_string(target.size()) + " target points: they must pair up");
  }
}

void check_settings(const RansacSettings& s) {
  if (s.max_iterations < 1) throw InvalidArgument("RansacSettings::max_iterations must be >= 1");
  if (!(s.inlier_threshold_m > 0.0) || !std::isfinite(s.inlier_threshold_m)) {
    throw InvalidArgument("RansacSettings::inlier_threshold_m must be > 0 and finite");
  }
  if (s.min_inliers < 3) throw InvalidArgument("RansacSettings::min_inliers must be >= 3");
  if (!(s.confidence > 0.0 && s.confidence < 1.0)) throw InvalidArgument("RansacSettings::confidence must lie in (0, 1)");
}

// Indices of the pairs within the threshold under T.
std::vector<std::size_t> inliers_of(const Eigen::Isometry3d& T, std::span<const Eigen::Vector3d> source,
                                    std::span<const Eigen::Vector3d> target, double threshold) {
  std::vector<std::size_t> inliers;
  const double threshold2 = threshold * threshold;
  for (std::size_t i = 0; i < source.size(); ++i) {
    if ((T * source[i] - target[i]).squaredNorm() < threshold2) inliers.push_back(i);
  }
  return inliers;
}

// The transform of the pairs picked by @p indices; false when they are degenerate.
bool fit_subset(std::span<const Eigen::Vector3d> source, std::span<const Eigen::Vector3d> target,
                const std::vector<std::size_t>& indices, Eigen::Isometry3d& T) {
  std::vector<Eigen::Vector3d> s, t;
  s.reserve(indices.size());
  t.reserve(indices.size());
  for (const std::size_t i : indices) {
    s.push_back(source[i]);
    t.push_back(target[i]);
  }
  try {
    T = estimate_rigid_transform(s, t);
  } catch (const InvalidArgument&) {
    return false;
  }
  return true;
}

}  // namespace

Eigen::Isometry3d estimate_rigid_transform(std::span<const Eigen::Vector3d> source, std::span<const Eigen::Vector3d> target,
                                           std::span<const double> weights) {
  check_pairs(source, target, "estimate_rigid_transform");
  if (source.size() < 3) throw InvalidArgument("estimate_rigid_transform: needs >= 3 pairs, got " + std::to_string(source.size()));
  if (!weights.empty() && weights.size() != source.size()) throw InvalidArgument("estimate_rigid_transform: one weight per pair");
  // Weighted centroids.
  double total = 0.0;
  Eigen::Vector3d mean_s = Eigen::Vector3d::Zero(), mean_t = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!(w >= 0.0) || !std::isfinite(w)) throw InvalidArgument("estimate_rigid_transform: weights must be finite and >= 0");
    if (!source[i].allFinite() || !target[i].allFinite()) throw InvalidArgument("estimate_rigid_transform: a point is not finite");
    total += w;
    mean_s += w * source[i];
    mean_t += w * target[i];
  }
  if (!(total > 0.0)) throw InvalidArgument("estimate_rigid_transform: all weights are zero");
  mean_s /= total;
  mean_t /= total;
  // Cross-covariance, its SVD, and the rotation with the reflection removed (Umeyama eq. 39-40).
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    cross += w * (target[i] - mean_t) * (source[i] - mean_s).transpose();
    spread += w * (source[i] - mean_s) * (source[i] - mean_s).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> spread_svd(spread);
  const Eigen::Vector3d sv = spread_svd.singularValues();
  if (!(sv(1) > 1e-12 * std::max(1.0, sv(0)))) {
    throw InvalidArgument("estimate_rigid_transform: the source points are collinear or coincident");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixU() * D * svd.matrixV().transpose();
  T.translation() = mean_t - T.linear() * mean_s;
  return T;
}

RansacResult ransac_rigid_transform(std::span<const Eigen::Vector3d> source, std::span<const Eigen::Vector3d> target,
                                    const RansacSettings& settings) {
  check_pairs(source, target, "ransac_rigid_transform");
  check_settings(settings);
  RansacResult result;
  if (source.size() < static_cast<std::size_t>(settings.min_inliers)) return result;
  // Hypotheses from 3 distinct pairs; the one with most inliers wins; stop at the confidence bound.
  // (A modulo draw, not a std distribution: their output differs between standard libraries.)
  std::mt19937_64 random(settings.seed);
  const auto pick = [&random, n = source.size()] { return static_cast<std::size_t>(random() % n); };
  std::vector<std::size_t> best;
  Eigen::Isometry3d T;
  double needed = static_cast<double>(settings.max_iterations);
  for (int it = 0; it < settings.max_iterations && it < needed; ++it) {
    result.iterations = it + 1;
    const std::size_t a = pick(), b = pick(), c = pick();
    if (a == b || b == c || a == c || !fit_subset(source, target, {a, b, c}, T)) continue;
    std::vector<std::size_t> inliers = inliers_of(T, source, target, settings.inlier_threshold_m);
    if (inliers.size() <= best.size()) continue;
    best = std::move(inliers);
    const double ratio = static_cast<double>(best.size()) / static_cast<double>(source.size());
    needed = ratio >= 1.0 ? 0.0 : std::log(1.0 - settings.confidence) / std::log(1.0 - ratio * ratio * ratio);
  }
  if (best.size() < static_cast<std::size_t>(settings.min_inliers)) return result;
  // Refinement: least squares over the inliers, re-collected, until the set is stable.
  for (int round = 0; round < 10; ++round) {
    if (!fit_subset(source, target, best, T)) return result;
    std::vector<std::size_t> inliers = inliers_of(T, source, target, settings.inlier_threshold_m);
    const bool stable = inliers == best;
    if (inliers.size() < static_cast<std::size_t>(settings.min_inliers)) return result;
    best = std::move(inliers);
    if (stable) break;
  }
  double sse = 0.0;
  for (const std::size_t i : best) sse += (T * source[i] - target[i]).squaredNorm();
  result.T_target_source = T;
  result.inliers = std::move(best);
  result.found = true;
  result.inlier_rmse_m = std::sqrt(sse / static_cast<double>(result.inliers.size()));
  return result;
}

}  // namespace planemap
