// Per-node surface statistics, RANSAC and PCA normals (Sec. III-B, the paragraph after Fig. 6).
#include "map/surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "common/smallest_eigenpair.hpp"

namespace planemap::map_internal {
namespace {

// A candidate with a triangle thinner than this (|cross| relative to resolution^2) is rejected:
// three points of one scan line are nearly collinear and leave the plane's roll undetermined.
constexpr double kMinTriangle = 0.02;
// The least-squares refinement needs a planar support: second eigenvalue >= this x the smallest.
constexpr double kMinPlanarity = 4.0;

// Reservoir points in float relative to the cell centre (|d| <= resolution: float is exact enough).
using Reservoir = std::array<Eigen::Vector3f, OccupancyMapConfig::kMaxReservoir>;

int decode_reservoir(const Surface& surface, const SurfaceParams& params, Reservoir& points) noexcept {
  const auto scale = static_cast<float>(params.dequantize);
  for (int i = 0; i < surface.ring_size; ++i) {
    const auto& q = surface.ring[static_cast<std::size_t>(i)];
    points[static_cast<std::size_t>(i)] = Eigen::Vector3f(q[0], q[1], q[2]) * scale;
  }
  return surface.ring_size;
}

struct PlaneD {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double offset = 0.0;
};

int count_inliers(const Reservoir& points, int n, const PlaneD& plane, double distance) noexcept {
  const Eigen::Vector3f normal = plane.normal.cast<float>();
  const auto offset = static_cast<float>(plane.offset);
  const auto limit = static_cast<float>(distance);
  int inliers = 0;
  for (int i = 0; i < n; ++i) {
    inliers += std::abs(normal.dot(points[static_cast<std::size_t>(i)]) - offset) <= limit ? 1 : 0;
  }
  return inliers;
}

// RANSAC hypothesis: the plane through 3 distinct random reservoir points.
std::optional<PlaneD> sample_plane(const Reservoir& points, int n, const SurfaceParams& params, Rng& rng) noexcept {
  const auto count = static_cast<std::uint32_t>(n);
  const std::uint32_t a = rng.below(count);
  std::uint32_t b = rng.below(count - 1);
  b += b >= a ? 1U : 0U;
  std::uint32_t c = rng.below(count - 2);
  c += c >= std::min(a, b) ? 1U : 0U;
  c += c >= std::max(a, b) ? 1U : 0U;
  const Eigen::Vector3d pa = points[a].cast<double>();
  const Eigen::Vector3d cross = (points[b].cast<double>() - pa).cross(points[c].cast<double>() - pa);
  const double norm = cross.norm();
  if (norm < kMinTriangle * params.resolution * params.resolution) return std::nullopt;
  PlaneD plane;
  plane.normal = cross / norm;
  plane.offset = plane.normal.dot(pa);
  return plane;
}

Moments inlier_moments(const Reservoir& points, int n, const PlaneD& plane, double distance) noexcept {
  Moments moments;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = points[static_cast<std::size_t>(i)].cast<double>();
    if (std::abs(plane.normal.dot(p) - plane.offset) <= distance) moments.add(p);
  }
  return moments;
}

// Mean squared distance of a support (given by its moments) to a plane: n^T C n + (n . mean - d)^2.
// When a new RANSAC plane wins on the few reservoir points, a support that lies within its inlier
// band (RMS distance <= inlier_distance) is the same surface seen with noise: the support is kept and
// the least squares below pulls the plane back onto all of it. Otherwise (another surface, or the
// object moved) the support restarts from the candidate's reservoir inliers.
bool support_fits(const Moments& support, const PlaneD& plane, double distance) noexcept {
  if (support.count < 3) return false;
  const double offset = plane.normal.dot(support.mean()) - plane.offset;
  const double msd = plane.normal.dot(support.covariance() * plane.normal) + offset * offset;
  return msd <= distance * distance;
}

// Least squares (total least squares) plane of the inlier support: centroid and smallest eigenvector.
// Keeps @p plane when the support is not planar enough to define the plane.
PlaneD refine(const Moments& inliers, const PlaneD& plane) noexcept {
  if (inliers.count < 3) return plane;
  const common::SmallestEigenpair eigen = common::smallest_eigenpair(inliers.covariance());
  const Eigen::Vector3d& values = eigen.values;  // ascending
  if (!(values[1] >= kMinPlanarity * std::max(values[0], 0.0)) || values[1] <= 0.0) return plane;
  PlaneD refined;
  refined.normal = eigen.vector;
  if (refined.normal.dot(plane.normal) < 0.0) refined.normal = -refined.normal;
  refined.offset = refined.normal.dot(inliers.mean());
  return refined;
}

void store_plane(Surface& surface, PlaneD plane) noexcept {
  if (plane.normal.dot(surface.view_sum.cast<double>()) < 0.0) {  // orient toward the sensor(s)
    plane.normal = -plane.normal;
    plane.offset = -plane.offset;
  }
  surface.plane_normal = plane.normal.cast<float>();
  surface.plane_offset = static_cast<float>(plane.offset);
  surface.has_plane = true;
}

PlaneD stored_plane(const Surface& surface) noexcept {
  return PlaneD{surface.plane_normal.cast<double>(), static_cast<double>(surface.plane_offset)};
}

std::int16_t quantize(double value, double scale) noexcept {
  const double q = std::clamp(value * scale, -32767.0, 32767.0);
  return static_cast<std::int16_t>(q >= 0.0 ? q + 0.5 : q - 0.5);  // round half away from zero
}

}  // namespace

// ---- Moments ------------------------------------------------------------------------------
void Moments::add(const Eigen::Vector3d& d) noexcept {
  ++count;
  for (int i = 0; i < 3; ++i) sum[static_cast<std::size_t>(i)] += d[i];
  sum_sq[0] += d.x() * d.x();
  sum_sq[1] += d.x() * d.y();
  sum_sq[2] += d.x() * d.z();
  sum_sq[3] += d.y() * d.y();
  sum_sq[4] += d.y() * d.z();
  sum_sq[5] += d.z() * d.z();
}

// ---- params, rng ----------------------------------------------------------------------------
SurfaceParams SurfaceParams::from(const OccupancyMapConfig& config) noexcept {
  SurfaceParams params;
  params.resolution = config.resolution;
  params.inlier_distance = config.ransac_inlier_distance;
  params.reservoir = config.reservoir_size;
  params.mode = config.normal_mode;
  params.quantize = 32767.0 / (0.5 * config.resolution);
  params.dequantize = 1.0 / params.quantize;
  return params;
}

std::uint64_t Rng::next() noexcept {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

std::uint32_t Rng::below(std::uint32_t n) noexcept {
  return static_cast<std::uint32_t>(((next() >> 32U) * n) >> 32U);  // Lemire's multiply-shift
}

// ---- updates --------------------------------------------------------------------------------
// Point statistics of the node (count, mean, covariance) and the reservoir of recent points.
void add_point(Surface& surface, const Eigen::Vector3d& d, const Eigen::Vector3f& to_sensor,
               const SurfaceParams& params) noexcept {
  surface.all.add(d);
  surface.view_sum += to_sensor;
  if (params.mode != NormalMode::kRansac) return;
  // points on the current plane extend its least-squares support ("all the points within a certain
  // distance to the plane found by RANSAC")
  if (surface.has_plane && std::abs(stored_plane(surface).normal.dot(d) - surface.plane_offset) <= params.inlier_distance) {
    surface.inliers.add(d);
  }
  auto& slot = surface.ring[surface.ring_head];
  for (int i = 0; i < 3; ++i) slot[static_cast<std::size_t>(i)] = quantize(d[i], params.quantize);
  const int next = surface.ring_head + 1;  // wraps without a division: one point is one update
  surface.ring_head = static_cast<std::uint8_t>(next == params.reservoir ? 0 : next);
  surface.ring_size = static_cast<std::uint8_t>(std::min<int>(surface.ring_size + 1, params.reservoir));
}

void ransac_update(Surface& surface, const SurfaceParams& params, Rng& rng) noexcept {
  if (surface.ring_size < 3) return;
  Reservoir points;
  const int n = decode_reservoir(surface, params, points);
  const int current = surface.has_plane ? count_inliers(points, n, stored_plane(surface), params.inlier_distance) : 0;
  // the single RANSAC iteration of this update
  if (const auto candidate = sample_plane(points, n, params, rng)) {
    if (count_inliers(points, n, *candidate, params.inlier_distance) > current) {
      if (!support_fits(surface.inliers, *candidate, params.inlier_distance)) {
        surface.inliers = inlier_moments(points, n, *candidate, params.inlier_distance);
      }
      store_plane(surface, *candidate);
    }
  }
  if (!surface.has_plane) return;
  // least-squares refinement on the inliers, then orientation toward the sensor
  const PlaneD refined = refine(surface.inliers, stored_plane(surface));
  store_plane(surface, refined);
  surface.plane_inliers = static_cast<std::uint16_t>(count_inliers(points, n, stored_plane(surface), params.inlier_distance));
}

std::optional<Eigen::Vector3d> node_normal(const Surface& surface, NormalMode mode) {
  if (mode == NormalMode::kRansac) {
    if (!surface.has_plane) return std::nullopt;
    return surface.plane_normal.cast<double>().normalized();
  }
  if (surface.all.count < 3) return std::nullopt;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(surface.all.covariance());
  Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();
  if (normal.dot(surface.view_sum.cast<double>()) < 0.0) normal = -normal;
  return normal;
}

double surface_variance(const Surface& surface) {
  if (surface.all.count < 3) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix3d covariance = surface.all.covariance();
  const double trace = covariance.trace();
  if (!(trace > 0.0)) return 0.0;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(covariance, Eigen::EigenvaluesOnly);  // closed form: a 3x3 needs no iterations
  return std::max(solver.eigenvalues()[0], 0.0) / trace;
}

}  // namespace planemap::map_internal
