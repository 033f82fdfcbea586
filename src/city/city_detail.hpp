#pragma once
// Internals shared by the city layer's ground segmentation sources (not installed).

#include <Eigen/Core>
#include <algorithm>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "planemap/point_cloud.hpp"

namespace planemap::city_detail {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegToRad = kPi / 180.0;

/// atan2 in (-pi, pi] to about 1e-5 rad (a minimax polynomial of atan on [0, 1]); 4-5x faster than
/// std::atan2, which matters at 124k points per scan.
inline float fast_atan2(float y, float x) noexcept {
  const float ax = std::fabs(x);
  const float ay = std::fabs(y);
  const float mx = ax > ay ? ax : ay;
  if (mx == 0.0F) return 0.0F;
  const float a = (ax > ay ? ay : ax) / mx;
  const float s = a * a;
  float r = ((((-0.0117212F * s + 0.05265332F) * s - 0.11643287F) * s + 0.19354346F) * s - 0.33262347F) * s;
  r = (r + 0.99997726F) * a;
  if (ay > ax) r = 1.57079637F - r;
  if (x < 0.0F) r = 3.14159274F - r;
  return y < 0.0F ? -r : r;
}

/// Points of the cloud in the sensor frame (float, like the cloud), NaN kept in place.
inline std::vector<Eigen::Vector3f> to_sensor_frame(const PointCloud& cloud) {
  const Eigen::Isometry3d sensor_from_cloud = cloud.sensor_pose.inverse();
  const Eigen::Matrix3f R = sensor_from_cloud.linear().cast<float>();
  const Eigen::Vector3f t = sensor_from_cloud.translation().cast<float>();
  std::vector<Eigen::Vector3f> out(cloud.size());
  if (cloud.sensor_pose.isApprox(Eigen::Isometry3d::Identity())) {
    out = cloud.points;
  } else {
    for (std::size_t i = 0; i < cloud.size(); ++i) out[i] = R * cloud.points[i] + t;
  }
  return out;
}

/// Least-squares plane of points (accumulated sums): upward unit normal n and offset d with
/// n.p + d = 0, and the smallest eigenvalue of the covariance (the mean squared residual).
struct PlaneSums {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  std::size_t count = 0;
  void add(const Eigen::Vector3f& p) {
    const Eigen::Vector3d q = p.cast<double>();
    sum += q;
    outer.noalias() += q * q.transpose();
    ++count;
  }
};

struct FittedPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double residual = 0.0;  ///< Smallest covariance eigenvalue [m^2].
  bool valid = false;
};

inline FittedPlane fit_plane(const PlaneSums& s) {
  FittedPlane f;
  if (s.count < 3) return f;
  const double n = static_cast<double>(s.count);
  f.centroid = s.sum / n;
  const Eigen::Matrix3d cov = s.outer / n - f.centroid * f.centroid.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  f.normal = eig.eigenvectors().col(0).normalized();
  if (f.normal.z() < 0.0) f.normal = -f.normal;
  f.offset = -f.normal.dot(f.centroid);
  f.residual = std::max(0.0, eig.eigenvalues()(0));
  f.valid = f.normal.allFinite();
  return f;
}

}  // namespace planemap::city_detail
