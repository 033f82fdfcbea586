#pragma once
// Per-node surface statistics and normals: the paper's extension of OctoMap (Sec. III-B, last two
// paragraphs): point statistics per node, a normal from ONE RANSAC iteration per update refined by
// least squares on the inliers, and a PCA alternative.

#include <array>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "planemap/occupancy_map.hpp"

namespace planemap::map_internal {

/// Running sums of points relative to the cell centre. |d| <= resolution, so the sums in double are
/// well conditioned (no catastrophic cancellation in sum_sq / n - mean mean^T).
struct Moments {
  std::uint32_t count = 0;
  std::array<double, 3> sum{};
  std::array<double, 6> sum_sq{};  // xx xy xz yy yz zz

  void add(const Eigen::Vector3d& d) noexcept;
  void clear() noexcept { *this = Moments{}; }
  // Both multiply by 1 / count instead of dividing each sum: every update reads every node's.
  [[nodiscard]] Eigen::Vector3d mean() const noexcept {
    if (count == 0) return Eigen::Vector3d::Zero();
    return Eigen::Vector3d(sum[0], sum[1], sum[2]) * (1.0 / static_cast<double>(count));
  }
  /// Population (1/n); zero when count == 0.
  [[nodiscard]] Eigen::Matrix3d covariance() const noexcept {
    if (count == 0) return Eigen::Matrix3d::Zero();
    // E[x x^T] - E[x] E[x]^T, its 6 distinct entries once each.
    const double inv = 1.0 / static_cast<double>(count);
    const double mx = sum[0] * inv, my = sum[1] * inv, mz = sum[2] * inv;
    const double xx = sum_sq[0] * inv - mx * mx, xy = sum_sq[1] * inv - mx * my, xz = sum_sq[2] * inv - mx * mz;
    const double yy = sum_sq[3] * inv - my * my, yz = sum_sq[4] * inv - my * mz, zz = sum_sq[5] * inv - mz * mz;
    Eigen::Matrix3d covariance;
    covariance << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return covariance;
  }
};

/// Surface record of one node. Points are stored relative to the cell centre.
struct Surface {
  Moments all;                                         // every point since the node was created
  Eigen::Vector3f view_sum = Eigen::Vector3f::Zero();  // sum of unit vectors point -> sensor (beside `all`: read together)
  Moments inliers;  // points within the inlier distance of the current plane: its least-squares support
  Eigen::Vector3f plane_normal = Eigen::Vector3f::Zero();  // unit, oriented toward view_sum
  float plane_offset = 0.0F;                               // plane: normal . d = offset
  std::uint16_t plane_inliers = 0;
  bool has_plane = false;
  std::uint8_t ring_head = 0;  // next slot to overwrite
  std::uint8_t ring_size = 0;
  // Reservoir of the most recent points, quantized to int16 over [-resolution/2, resolution/2]
  // (resolution / 65534 steps: 0.3 um at 2 cm). Only its first ring_size slots are ever read: a
  // default-initialised record (the map's pool) leaves it unwritten, a third of the record.
  std::array<std::array<std::int16_t, 3>, OccupancyMapConfig::kMaxReservoir> ring;
};

/// Constants of the surface updates, derived from the map config.
struct SurfaceParams {
  double resolution = 0.02;
  double inlier_distance = 0.005;
  int reservoir = 16;
  NormalMode mode = NormalMode::kRansac;
  double quantize = 1.0;    // metres -> int16 steps
  double dequantize = 1.0;  // int16 steps -> metres

  [[nodiscard]] static SurfaceParams from(const OccupancyMapConfig& config) noexcept;
};

/// splitmix64: small, fast, deterministic.
struct Rng {
  std::uint64_t state = 0;
  std::uint64_t next() noexcept;
  /// Uniform in [0, n), n > 0.
  std::uint32_t below(std::uint32_t n) noexcept;
};

/// Adds one point (relative to the cell centre) seen along unit vector @p to_sensor (point -> sensor).
void add_point(Surface& surface, const Eigen::Vector3d& d, const Eigen::Vector3f& to_sensor,
               const SurfaceParams& params) noexcept;

/// One RANSAC iteration on the reservoir: a candidate plane through 3 random points replaces the
/// node's plane when it has more inliers; then the plane is refined by least squares on its inliers
/// and oriented toward the sensor (Sec. III-B: "we only require a single RANSAC iteration ... per update").
void ransac_update(Surface& surface, const SurfaceParams& params, Rng& rng) noexcept;

/// The node's unit normal in the configured mode, oriented toward the sensors; empty when undefined.
[[nodiscard]] std::optional<Eigen::Vector3d> node_normal(const Surface& surface, NormalMode mode);

/// Smallest eigenvalue / trace of the covariance of all points; NaN when fewer than 3 points.
[[nodiscard]] double surface_variance(const Surface& surface);

}  // namespace planemap::map_internal
