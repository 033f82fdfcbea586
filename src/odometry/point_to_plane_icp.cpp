// Scan-to-map ICP: point-to-plane on the map's planar voxels, point-to-point elsewhere, solved by
// Gauss-Newton with a Geman-McClure kernel (KISS-ICP's robust estimator).
#include "planemap/point_to_plane_icp.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "planemap/error.hpp"

namespace planemap {
namespace {

void check_settings(const IcpSettings& s) {
  if (s.max_iterations < 1) throw InvalidArgument("IcpSettings::max_iterations must be >= 1");
  const auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!positive(s.max_correspondence_m)) throw InvalidArgument("IcpSettings::max_correspondence_m must be > 0 and finite");
  if (!positive(s.kernel_scale_m)) throw InvalidArgument("IcpSettings::kernel_scale_m must be > 0 and finite");
  if (!positive(s.convergence_step)) throw InvalidArgument("IcpSettings::convergence_step must be > 0 and finite");
}

// The 27 voxels around a point's voxel: itself and its 6 face neighbours first (the plane search),
// then the rest (the nearest-point search).
constexpr int kFaceCount = 7;
const std::array<VoxelKey, 27> kNeighborhood = [] {
  std::array<VoxelKey, 27> offsets;
  offsets[0] = VoxelKey(0, 0, 0);
  int n = 1;
  for (int axis = 0; axis < 3; ++axis) {
    for (const int sign : {1, -1}) offsets[static_cast<std::size_t>(n++)] = VoxelKey::Unit(axis) * sign;
  }
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        if (std::abs(dx) + std::abs(dy) + std::abs(dz) >= 2) offsets[static_cast<std::size_t>(n++)] = VoxelKey(dx, dy, dz);
      }
    }
  }
  return offsets;
}();

// The voxels around one source point, looked up again only when the point changes voxel (between
// iterations it rarely does): the hash lookups are most of ICP's time otherwise.
struct Neighborhood {
  VoxelKey key = VoxelKey::Constant(std::numeric_limits<int>::min());
  std::array<const Voxel*, 27> voxels{};

  void update(const VoxelKey& new_key, const VoxelMap& map) {
    if (new_key == key) return;
    key = new_key;
    for (std::size_t i = 0; i < voxels.size(); ++i) voxels[i] = map.find(key + kNeighborhood[i]);
  }
};

using Hessian = Eigen::Matrix<double, 6, 6>;
using Gradient = Eigen::Matrix<double, 6, 1>;

struct NormalEquations {
  Hessian H = Hessian::Zero();
  Gradient g = Gradient::Zero();
  double sse = 0.0;
  std::size_t pairs = 0;
  std::size_t plane_pairs = 0;

  // One residual row r with Jacobian J (d r / d [rotation, translation]) and robust weight.
  void add(const Gradient& J, double r, double kernel2) {
    const double w = std::pow(kernel2 / (kernel2 + r * r), 2);
    H.noalias() += w * J * J.transpose();
    g.noalias() += w * J * r;
    sse += r * r;
  }
};

// The planar voxel near q whose plane passes closest to it: a point-to-plane pair.
bool add_plane_pair(const Eigen::Vector3d& q, const Neighborhood& around, double voxel_size, double bound, double kernel2,
                    NormalEquations& eq) {
  const Voxel* best = nullptr;
  double best_r = bound;
  for (int i = 0; i < kFaceCount; ++i) {
    const Voxel* v = around.voxels[static_cast<std::size_t>(i)];
    if (v == nullptr || !v->planar) continue;
    const Eigen::Vector3d d = q - v->centroid;
    const double r = v->normal.dot(d);
    // The plane is a patch of about one voxel: q must lie over it, not over its extension.
    if (std::abs(r) < std::abs(best_r) && (d - r * v->normal).squaredNorm() < voxel_size * voxel_size) {
      best = v;
      best_r = r;
    }
  }
  if (best == nullptr) return false;
  Gradient J;
  J << q.cross(best->normal), best->normal;  // d(n.(w x q + v))/d(w, v)
  eq.add(J, best_r, kernel2);
  ++eq.plane_pairs;
  ++eq.pairs;
  return true;
}

// The nearest stored point around q (27 voxels, KISS-ICP's search): a point-to-point pair.
void add_point_pair(const Eigen::Vector3d& q, const Neighborhood& around, double bound, double kernel2, NormalEquations& eq) {
  double best2 = bound * bound;
  const Eigen::Vector3d* nearest = nullptr;
  for (const Voxel* v : around.voxels) {
    if (v == nullptr) continue;
    for (const Eigen::Vector3d& m : v->points) {
      const double d2 = (q - m).squaredNorm();
      if (d2 < best2) {
        best2 = d2;
        nearest = &m;
      }
    }
  }
  if (nearest == nullptr) return;
  const Eigen::Vector3d r = q - *nearest;
  for (int axis = 0; axis < 3; ++axis) {
    Gradient J;
    J << q.cross(Eigen::Vector3d::Unit(axis)), Eigen::Vector3d::Unit(axis);
    eq.add(J, r(axis), kernel2);
  }
  ++eq.pairs;
}

// Exp of the update (rotation vector, translation), applied on the left of T.
Eigen::Isometry3d exp_update(const Gradient& delta) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = delta.head<3>();
  if (w.norm() > 0.0) D.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  D.translation() = delta.tail<3>();
  return D;
}

}  // namespace

RegistrationResult align_to_voxel_map(std::span<const Eigen::Vector3d> source, const VoxelMap& target,
                                      const Eigen::Isometry3d& initial_T_target_source, const IcpSettings& settings) {
  check_settings(settings);
  RegistrationResult result;
  result.T_target_source = initial_T_target_source;
  if (source.empty() || target.empty()) return result;
  const double kernel2 = settings.kernel_scale_m * settings.kernel_scale_m;
  double previous_rmse = std::numeric_limits<double>::infinity();
  std::vector<Neighborhood> around(source.size());
  for (int it = 0; it < settings.max_iterations; ++it) {
    // Correspondences under the current estimate, and the normal equations of their residuals.
    NormalEquations eq;
    for (std::size_t i = 0; i < source.size(); ++i) {
      const Eigen::Vector3d q = result.T_target_source * source[i];
      around[i].update(target.key_of(q), target);
      if (settings.point_to_plane && add_plane_pair(q, around[i], target.voxel_size(), settings.max_correspondence_m, kernel2, eq)) continue;
      add_point_pair(q, around[i], settings.max_correspondence_m, kernel2, eq);
    }
    result.iterations = it + 1;
    result.num_correspondences = eq.pairs;
    result.num_plane_correspondences = eq.plane_pairs;
    result.rmse_m = eq.pairs == 0 ? 0.0 : std::sqrt(eq.sse / static_cast<double>(eq.pairs));
    if (eq.pairs < 6) return result;
    // Gauss-Newton step: H delta = -g; a rank-deficient H (a corridor, one plane) gives no step.
    const Eigen::LDLT<Hessian> ldlt(eq.H);
    if (ldlt.info() != Eigen::Success) return result;
    const Gradient delta = ldlt.solve(-eq.g);
    if (!delta.allFinite() || delta.head<3>().norm() > 0.5 || delta.tail<3>().norm() > 2.0 * settings.max_correspondence_m) {
      return result;
    }
    result.T_target_source = exp_update(delta) * result.T_target_source;
    // Converged: a step below the bound, or a small step that no longer lowers the error (the
    // correspondences flip between two sets and the pose between two poses this close).
    const bool stalled = delta.norm() < 10.0 * settings.convergence_step && result.rmse_m >= previous_rmse;
    previous_rmse = result.rmse_m;
    if (delta.norm() < settings.convergence_step || stalled) {
      result.converged = true;
      return result;
    }
  }
  return result;
}

std::size_t count_supported_points(std::span<const Eigen::Vector3d> source, const VoxelMap& target,
                                   const Eigen::Isometry3d& T_target_source, double max_distance_m) {
  // The same correspondences as one ICP iteration, counted instead of solved.
  NormalEquations eq;
  Neighborhood around;
  for (const Eigen::Vector3d& p : source) {
    const Eigen::Vector3d q = T_target_source * p;
    around.update(target.key_of(q), target);
    if (!add_plane_pair(q, around, target.voxel_size(), max_distance_m, 1.0, eq)) add_point_pair(q, around, max_distance_m, 1.0, eq);
  }
  return eq.pairs;
}

}  // namespace planemap
