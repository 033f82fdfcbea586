#pragma once
/// @file ring_recovery.hpp
/// @brief Laser (ring) index of every point of a spinning multi-beam LIDAR scan that was stored
/// without a ring field (KITTI .bin), from the scan order or from the laser elevation table.

#include <cstdint>
#include <vector>

#include "planemap/point_cloud.hpp"

namespace planemap {

/// Ring value of a point that has none (NaN point, or a point no laser explains).
inline constexpr std::uint16_t kNoRing = 0xFFFF;

/// Nominal Velodyne HDL-64E elevation table [deg], ring 0 uppermost (+2.0) to ring 63 lowest
/// (-24.8): upper block at 1/3 deg, lower block -8.83 .. -24.8 at equal steps. The same table as
/// the simulator's hdl64_elevations_deg() (the city layer does not depend on the simulator).
[[nodiscard]] const std::vector<double>& hdl64e_elevations_deg();

/// How recover_rings() found the rings.
enum class RingSource {
  kField,           ///< The cloud has a ring field; it was used as it is.
  kOrganizedRows,   ///< Organized cloud with one row per laser: ring = row.
  kScanOrder,       ///< Points stored ring after ring (KITTI): a new ring starts where the azimuth
                    ///< wraps past the start direction (forward, +x) of the sweep.
  kElevationTable,  ///< Each point's elevation seen from the sensor matched to the nearest laser.
  kNone,            ///< Nothing fits (e.g. airborne data): every ring is kNoRing.
};

struct RingRecoverySettings {
  /// Laser elevations [deg], ring order (index = ring). Must be strictly decreasing or increasing.
  std::vector<double> elevations_deg = hdl64e_elevations_deg();
  /// kElevationTable: a point farther than this from its nearest laser [deg] gets kNoRing. > 0.
  double elevation_tolerance_deg = 0.05;
  /// kElevationTable is accepted when at least this fraction of the finite points is within the
  /// tolerance and no laser holds more than half of them, otherwise the result is kNone. In (0, 1].
  double min_matched_fraction = 0.9;
  /// kScanOrder: azimuth drop (in the sweep direction) that marks a new ring [deg]. In (0, 360).
  double wrap_min_jump_deg = 180.0;
};

struct RingRecovery {
  std::vector<std::uint16_t> ring;  ///< One per point; kNoRing for NaN points.
  int num_rings = 0;                ///< Number of lasers the rings index (elevations_deg.size()).
  RingSource source = RingSource::kNone;
};

/// Finds the ring of every point, trying in order: the ring field, organized rows (height equal to
/// the number of lasers), the scan order (exactly as many sweeps as lasers, with the mean elevation
/// of each sweep monotone in the table's direction), then the elevation table. Elevations are seen
/// from the sensor (PointCloud::sensor_pose), so a cloud in a world frame works too.
/// @note The scan order recovers KITTI's real calibration (which differs from the nominal table by
///       up to ~0.6 deg); the elevation table is exact for the simulator and nominal sensors.
/// @throws InvalidArgument for an empty or non-monotone table or out-of-range settings.
[[nodiscard]] RingRecovery recover_rings(const PointCloud& cloud, const RingRecoverySettings& settings = {});

}  // namespace planemap
