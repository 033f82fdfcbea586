#pragma once
/// @file ground_segmentation.hpp
/// @brief Ground points of a LIDAR scan (issue 4, step 1): the paper's single ground plane from the
/// ring geometry (3D City Models, Sec. III-A, Tables I-II), and the default piecewise ground of
/// polar cells around the sensor, with a grid fallback for clouds without rings (airborne data).
///
/// Frames: everything is computed in the sensor frame (PointCloud::sensor_pose applied to the
/// points, z up, sensor at 0); planes are reported in that frame as n.p + d = 0 with n the upward
/// unit normal (d > 0 when the ground is below the sensor). The grid method (no sensor) reports
/// planes in the cloud's own frame, relative to PointCloud::origin (re-centred data stays precise).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "planemap/point_cloud.hpp"
#include "planemap/ring_recovery.hpp"

namespace planemap {

enum class GroundMethod {
  kAuto,       ///< kPiecewise when rings are known or recovered, else kGrid.
  kPiecewise,  ///< Polar cells, each with its own plane, grown outward from the sensor (default).
  kRingPlane,  ///< The paper's single plane from the ring equation (Sec. III-A), epsilon band.
  kGrid,       ///< Square cells in the cloud's frame: lowest-surface planes checked against neighbours.
};

/// Settings of segment_ground(). Lengths in metres, angles in degrees.
/// @note The defaults are tuned on KITTI HDL-64E scans (1.73 m mount) and SemanticKITTI's notion of
///       ground (road, parking, sidewalk, other-ground, lane marking, terrain; see docs/BENCHMARKS.md).
struct GroundSegmentationSettings {
  GroundMethod method = GroundMethod::kAuto;
  RingRecoverySettings rings;        ///< Used when the cloud has no ring field.
  double sensor_height_m = 1.73;     ///< Expected height of the sensor over the ground below it, > 0.
  double min_range_m = 2.7;          ///< Horizontal range of the first polar cell (nearer: no ground test), >= 0.
  double max_range_m = 80.0;         ///< Points farther are never ground, > min_range_m.

  // --- kPiecewise: polar cells (zones grow with range) ---------------------------------------
  double cell_min_length_m = 0.8;    ///< Radial length of a cell near the sensor, > 0.
  double cell_length_fraction = 0.1; ///< ... growing to this fraction of the range, >= 0.
  double cell_min_arc_m = 1.0;       ///< Arc width of a sector near the sensor (also grows with the fraction), > 0.
  int min_sectors = 16;              ///< Sectors per zone, clamped to [min_sectors, max_sectors], >= 1.
  int max_sectors = 128;
  int seed_count = 10;               ///< Lowest points whose mean height seeds a cell's fit, >= 1.
  double seed_margin_m = 0.15;       ///< Seeds: points below that mean + margin, > 0.
  double fit_inlier_m = 0.1;         ///< Refit with points this close to the plane, > 0.
  int fit_iterations = 3;            ///< Refits per cell, >= 1.
  double min_normal_z = 0.94;        ///< A cell plane steeper than acos(this) (0.94: 20 deg) is rejected, in (0, 1].
  double step_tolerance_m = 0.3;     ///< Height a cell may differ from its inner neighbour's border, > 0,
  double step_slope = 0.15;          ///< ... plus this slope times the distance from that border, >= 0.
  double ground_above_m = 0.2;       ///< Ground: at most this far above the cell plane, > 0,
  double ground_below_m = 1.0;       ///< ... and at most this far below it, > 0.
  /// Vertical-structure test (needs rings): a point is not ground when, climbing its azimuth column
  /// ring by ring while each step stays within vertical_max_step_m horizontally, it reaches a point
  /// more than vertical_min_height_m above the ground (walls, cars, trunks standing on the ground).
  bool vertical_check = true;
  double vertical_max_step_m = 0.25;  ///< > 0.
  double vertical_min_height_m = 0.3; ///< > 0.
  int vertical_max_rings = 4;         ///< Rings climbed, >= 1.
  int azimuth_columns = 2048;         ///< Columns of the range image of the test, >= 16.

  // --- kRingPlane: the paper's Table II ------------------------------------------------------
  int ring_fit_azimuth_bins = 360;         ///< theta_j steps over 360 deg, >= 8.
  double ring_fit_max_elevation_deg = -8.0;///< Rows of Eq. (1): lasers at most this high, in [-90, 90].
  int ring_fit_min_rows = 6;               ///< Azimuths with fewer usable lasers are skipped, >= 3.
  int ring_fit_extrapolation_bins = 5;     ///< Azimuths on each side of the minimum used to fit and extrapolate, >= 1.
  double ring_plane_epsilon_m = 0.2;       ///< Table I (ii): ground within epsilon of pi_0, > 0.

  // --- kGrid: clouds without a sensor geometry ------------------------------------------------
  double grid_cell_m = 10.0;               ///< Square cell side, > 0.
  int grid_window = 3;                     ///< Neighbour window radius in cells for the check, >= 1.
  double grid_step_tolerance_m = 1.0;      ///< Cell lowest surface at most this above the window's median, > 0.
  double grid_ground_above_m = 0.5;        ///< Ground: at most this far above the cell plane, > 0.

  /// @throws InvalidArgument naming the first out-of-range setting (as segment_ground() does).
  void validate() const;
};

/// A plane n.p + d = 0 (n upward unit normal).
struct GroundPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  [[nodiscard]] double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

/// One cell of kPiecewise (polar, in the sensor frame) or kGrid (square, in the cloud frame).
struct GroundCell {
  double r0 = 0.0, r1 = 0.0;          ///< kPiecewise: horizontal range [m]; kGrid: x extent.
  double a0 = 0.0, a1 = 0.0;          ///< kPiecewise: azimuth [rad, 0 .. 2 pi); kGrid: y extent.
  GroundPlane plane;
  bool fitted = false;                ///< true: its own points; false: inherited from a neighbour.
  std::uint32_t num_points = 0;
};

/// One azimuth theta_j of the paper's Table II: the solution of Eq. (1) there.
struct RingFitSample {
  double azimuth_rad = 0.0;  ///< theta_j.
  double phi0_rad = 0.0;     ///< Tilt of the ground normal from the vertical, in the theta_j plane.
  double height_m = 0.0;     ///< h.
  double sigma = 0.0;        ///< Smallest singular value of A.
  int rows = 0;              ///< Lasers in A.
};

/// The paper's principal plane pi_0 and how it was found.
struct RingPlaneFit {
  std::vector<RingFitSample> samples;  ///< The set T, one per solved azimuth.
  double azimuth_rad = 0.0;   ///< theta_k, refined by the parabolic fit of sigma.
  double phi0_rad = 0.0;      ///< phi_0 extrapolated to sigma = 0.
  double height_m = 0.0;      ///< h extrapolated to sigma = 0.
  double sigma = 0.0;         ///< Smallest sigma in T.
  GroundPlane plane;          ///< pi_0 = (A0, B0, C0, D0), upward normal.
  bool valid = false;         ///< false when no azimuth had ring_fit_min_rows lasers.
};

struct GroundSegmentation {
  std::vector<std::uint8_t> is_ground;       ///< One per point: 1 ground, 0 not (NaN points: 0).
  std::vector<std::uint32_t> ground_indices; ///< Ascending.
  GroundMethod method = GroundMethod::kPiecewise;  ///< The method that ran (never kAuto).
  RingSource ring_source = RingSource::kNone;
  std::vector<GroundCell> cells;             ///< kPiecewise / kGrid cells with points or planes.
  RingPlaneFit ring_fit;                     ///< Filled by kRingPlane.
};

/// Segments the ground of a scan.
/// @throws InvalidArgument for out-of-range settings (the message names the setting), or
///         kPiecewise / kRingPlane asked for a cloud whose rings cannot be recovered.
/// @throws InputError for an empty cloud or one without finite points.
[[nodiscard]] GroundSegmentation segment_ground(const PointCloud& cloud,
                                                const GroundSegmentationSettings& settings = {});

/// The paper's Table II on points already in the sensor frame with their rings (kNoRing skipped):
/// per azimuth bin, Eq. (1) -h + r_i cos(phi_i) cos(phi_0) + r_i sin(phi_i) sin(phi_0) = 0 over the
/// lasers below ring_fit_max_elevation_deg, solved by SVD; pi_0 from the azimuth of smallest sigma.
/// phi_i is measured from the downward vertical and is each laser's median over the scan.
/// @note Eq. (1) constrains the tilt only in the theta_k plane: a tilt across it is not seen.
[[nodiscard]] RingPlaneFit fit_ring_plane(const std::vector<Eigen::Vector3f>& sensor_points,
                                          const std::vector<std::uint16_t>& ring, int num_rings,
                                          const GroundSegmentationSettings& settings);

}  // namespace planemap
