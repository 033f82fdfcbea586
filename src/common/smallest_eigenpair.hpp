#pragma once
// The eigenvalues of a 3x3 covariance and the eigenvector of its smallest one: a surface's normal
// and its spread. Region growing solves ~70,000 of these per head-LIDAR scan and the map one per
// surface node; Eigen's closed form spends much of its ~100 ns in atan2, sin and cos, where Newton's
// method on the characteristic cubic from a lower bound needs 4-5 steps (~45 ns; bench/eigen_bench.cpp).

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace planemap::common {

struct SmallestEigenpair {
  Eigen::Vector3d values;  ///< ascending
  Eigen::Vector3d vector;  ///< unit eigenvector of values[0]
};

/// Eigen decomposition of a symmetric positive semi-definite 3x3 matrix (a covariance), read from
/// its lower triangle as Eigen's SelfAdjointEigenSolver does.
/// @note Agrees with Eigen's solvers to 1e-10 of the largest eigenvalue (1e-8 where all three are
/// within 20 % of each other) and to 1e-6 / (relative gap between the two smallest) rad in the vector
/// (tests/common/smallest_eigenpair_test.cpp). Where the smallest eigenvalue is repeated (a gap
/// under 1e-6 of the trace) its eigenvector is not defined by the matrix; there, and for a zero or
/// indefinite matrix, the answer is computeDirect's.
[[nodiscard]] inline SmallestEigenpair smallest_eigenpair(const Eigen::Matrix3d& a) {
  const double xx = a(0, 0), yy = a(1, 1), zz = a(2, 2), xy = a(1, 0), xz = a(2, 0), yz = a(2, 1);
  // The characteristic polynomial x^3 - c2 x^2 + c1 x - c0, roots l0 <= l1 <= l2.
  const double c2 = xx + yy + zz;
  const double c1 = xx * yy - xy * xy + xx * zz - xz * xz + yy * zz - yz * yz;
  const double c0 = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
  const auto fallback = [&] {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    solver.computeDirect(a);
    return SmallestEigenpair{solver.eigenvalues(), solver.eigenvectors().col(0).normalized()};
  };
  if (!(c2 > 0.0 && c1 > 0.0 && c0 >= 0.0)) return fallback();
  // Newton from c0 / c1 = l0 l1 l2 / (l0 l1 + l0 l2 + l1 l2) <= l0: the cubic is increasing and
  // concave on [0, l0] (its inflection is at c2 / 3 >= l0), so each step stays below l0 and the
  // steps shrink; with l0 << l1 (a plane) the start is already within l0 / l1 of it.
  double x = c0 / c1;
  for (int step = 0; step < 64; ++step) {
    const double f = ((x - c2) * x + c1) * x - c0;
    const double slope = (3.0 * x - 2.0 * c2) * x + c1;
    if (!(slope > 0.0)) break;
    const double next = x - f / slope;
    if (!(next > x)) break;
    const bool converged = next - x <= 1e-15 * c2;
    x = next;
    if (converged) break;
  }
  // The other two from the deflated quadratic x^2 - s x + p = (cubic) / (x - l0).
  const double s = c2 - x, p = c1 - x * s;
  const double half_gap = std::sqrt(std::max(0.25 * s * s - p, 0.0));
  SmallestEigenpair out;
  out.values << x, 0.5 * s - half_gap, 0.5 * s + half_gap;
  if (out.values[1] - out.values[0] <= 1e-6 * c2) return fallback();  // a repeated l0: no one vector
  // The kernel of a - l0 I: the longest cross product of two of its rows.
  const Eigen::Vector3d r0(xx - x, xy, xz), r1(xy, yy - x, yz), r2(xz, yz, zz - x);
  const Eigen::Vector3d k01 = r0.cross(r1), k02 = r0.cross(r2), k12 = r1.cross(r2);
  const double n01 = k01.squaredNorm(), n02 = k02.squaredNorm(), n12 = k12.squaredNorm();
  if (n01 >= n02 && n01 >= n12) {
    out.vector = k01 / std::sqrt(n01);
  } else if (n02 >= n12) {
    out.vector = k02 / std::sqrt(n02);
  } else {
    out.vector = k12 / std::sqrt(n12);
  }
  return out;
}

}  // namespace planemap::common
