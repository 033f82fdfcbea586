// The 3x3 eigen solve of every surface normal (region growing's ~70,000 local planes per head-LIDAR
// scan, the map's least-squares refinement per node): common::smallest_eigenpair against Eigen's
// closed form SelfAdjointEigenSolver::computeDirect, which it replaces, on the same covariances.
#include <benchmark/benchmark.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "common/smallest_eigenpair.hpp"

namespace {

// Covariances of planar neighbourhoods as a head-LIDAR scan has them: the smallest eigenvalue 1e-4
// to 0.1 of the next (range noise across a 2 cm node), every tenth thicker, random orientations.
std::vector<Eigen::Matrix3d> plane_covariances() {
  std::mt19937_64 random(5);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Matrix3d> out;
  for (int i = 0; i < 4096; ++i) {
    const Eigen::Matrix3d r = Eigen::Quaterniond(normal(random), normal(random), normal(random), normal(random)).normalized().toRotationMatrix();
    const double l2 = 1e-4 * (0.5 + unit(random)), l1 = l2 * (0.2 + 0.8 * unit(random));
    const double l0 = l1 * (i % 10 == 0 ? 0.3 : 1e-4 + 0.1 * unit(random));
    out.push_back(r * Eigen::Vector3d(l0, l1, l2).asDiagonal() * r.transpose());
  }
  return out;
}

void BM_eigen_compute_direct(benchmark::State& state) {
  const auto covariances = plane_covariances();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  for (auto _ : state) {
    for (const Eigen::Matrix3d& c : covariances) {
      solver.computeDirect(c);
      benchmark::DoNotOptimize(solver.eigenvalues());
      benchmark::DoNotOptimize(solver.eigenvectors());
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(covariances.size()));
}
BENCHMARK(BM_eigen_compute_direct);

void BM_smallest_eigenpair(benchmark::State& state) {
  const auto covariances = plane_covariances();
  for (auto _ : state) {
    for (const Eigen::Matrix3d& c : covariances) {
      const planemap::common::SmallestEigenpair eigen = planemap::common::smallest_eigenpair(c);
      benchmark::DoNotOptimize(eigen);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(covariances.size()));
}
BENCHMARK(BM_smallest_eigenpair);

}  // namespace

BENCHMARK_MAIN();
