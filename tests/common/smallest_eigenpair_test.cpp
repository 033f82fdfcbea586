// common::smallest_eigenpair against Eigen's SelfAdjointEigenSolver (the iterative QR solver, not
// the closed form it replaces) on covariances of planes, lines, blobs and degenerate ones.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>

#include "../../src/common/smallest_eigenpair.hpp"

namespace planemap {
namespace {

Eigen::Matrix3d rotated(const Eigen::Vector3d& eigenvalues, std::mt19937_64& random) {
  std::normal_distribution<double> normal;
  const Eigen::Quaterniond q(normal(random), normal(random), normal(random), normal(random));
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  return r * eigenvalues.asDiagonal() * r.transpose();
}

// The eigenvalues agree with the reference to @p tolerance of the largest; where the smallest is
// separated from the next by more than 1e-3 of the largest, the vectors to 1e-6 / (relative gap) rad.
void expect_agrees(const Eigen::Matrix3d& a, const std::string& what, double tolerance = 1e-10) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> reference(a);
  const common::SmallestEigenpair ours = common::smallest_eigenpair(a);
  const Eigen::Vector3d& values = reference.eigenvalues();
  const double scale = std::max(values.cwiseAbs().maxCoeff(), 1e-300);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ours.values[i], values[i], tolerance * scale) << what << ", eigenvalue " << i;
  EXPECT_NEAR(ours.vector.norm(), 1.0, 1e-12) << what;
  const double gap = (values[1] - values[0]) / scale;
  if (gap > 1e-3) {
    const double sine = ours.vector.cross(reference.eigenvectors().col(0)).norm();
    EXPECT_LT(sine, 1e-6 / gap) << what << ", relative gap " << gap;
  }
  // Whatever the gap, the vector is one of the smallest eigenvalue's: |a v - l0 v| is at most the
  // rounding of a's entries and the gap.
  EXPECT_LE((a * ours.vector - ours.values[0] * ours.vector).norm(), 1e-8 * scale + (values[1] - values[0])) << what;
}

TEST(SmallestEigenpair, AgreesWithEigenOnPlanesLinesAndBlobs) {
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    // Planes (a flat neighbourhood: l0 ~ 1e-6 of l2), lines (l0 ~ l1 << l2), blobs (all alike).
    const double l2 = 1e-4 * (0.5 + unit(random));
    expect_agrees(rotated({1e-6 * l2 * unit(random), l2 * (0.1 + 0.9 * unit(random)), l2}, random), "plane");
    expect_agrees(rotated({0.01 * l2 * unit(random), 0.3 * l2 * unit(random) + 0.01 * l2, l2}, random), "thick plane");
    expect_agrees(rotated({0.001 * l2, 0.001 * l2 * (1.0 + unit(random)), l2}, random), "line");
    // Three close roots: Newton converges linearly there, and the quadratic's discriminant is small.
    expect_agrees(rotated({l2 * (0.8 + 0.2 * unit(random)), l2 * (0.9 + 0.1 * unit(random)), l2}, random), "blob", 1e-8);
  }
}

TEST(SmallestEigenpair, AnAxisAlignedPlaneHasItsAxisAsTheVector) {
  Eigen::Matrix3d a = Eigen::Vector3d(4e-4, 1e-4, 1e-8).asDiagonal();
  const common::SmallestEigenpair ours = common::smallest_eigenpair(a);
  EXPECT_NEAR(std::abs(ours.vector.z()), 1.0, 1e-12);
  EXPECT_NEAR(ours.values[0], 1e-8, 1e-20);
  EXPECT_NEAR(ours.values[1], 1e-4, 1e-16);
  EXPECT_NEAR(ours.values[2], 4e-4, 1e-16);
}

TEST(SmallestEigenpair, DegenerateMatricesGetTheClosedFormsAnswer) {
  std::mt19937_64 random(3);
  // Zero (one point), rank one (points on a line), a repeated smallest eigenvalue, a multiple of the
  // identity, and an indefinite matrix (rounding in a running sum).
  const Eigen::Matrix3d cases[] = {
      Eigen::Matrix3d::Zero(),
      rotated({0.0, 0.0, 1e-4}, random),
      rotated({1e-5, 1e-5, 1e-4}, random),
      Eigen::Matrix3d::Identity() * 2e-4,
      rotated({-1e-12, 1e-5, 1e-4}, random),
  };
  for (const Eigen::Matrix3d& a : cases) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> closed_form;
    closed_form.computeDirect(a);
    const common::SmallestEigenpair ours = common::smallest_eigenpair(a);
    EXPECT_TRUE(ours.values.allFinite() && ours.vector.allFinite()) << a;
    EXPECT_NEAR(ours.vector.norm(), 1.0, 1e-12) << a;
    EXPECT_TRUE(ours.values.isApprox(closed_form.eigenvalues(), 1e-9) || ours.values.isZero(1e-20)) << a;
  }
}

TEST(SmallestEigenpair, ReadsTheLowerTriangleOnly) {
  Eigen::Matrix3d a;
  a << 3e-4, 99.0, 99.0,  //
      1e-5, 2e-4, 99.0,   //
      2e-6, 3e-6, 1e-6;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> reference(Eigen::Matrix3d(a.selfadjointView<Eigen::Lower>()));
  const common::SmallestEigenpair ours = common::smallest_eigenpair(a);
  EXPECT_NEAR(ours.values[0], reference.eigenvalues()[0], 1e-15);
  EXPECT_NEAR(std::abs(ours.vector.dot(reference.eigenvectors().col(0))), 1.0, 1e-9);
}

}  // namespace
}  // namespace planemap
