#pragma once
/// @file mean_shift.hpp
/// @brief Mean Shift segments of planes (Section IV of "3D City Models: Mapping Approach using
/// LIDAR technology"): the inliers of one plane (walls with doors, facades split by a street) are
/// split into contiguous segments by Mean Shift in the plane's 2D coordinates.
///
/// Mean Shift (Comaniciu and Meer, the paper's [14]) moves a point x to the kernel-weighted mean of
/// the points around it, m(x) = sum_i K(x_i - x) x_i / sum_i K(x_i - x), until it stops moving: it
/// climbs the density of the points to a mode. Points whose climbs end at the same mode are one
/// segment.
///
/// Acceleration (so that a scan's tens of thousands of plane points take milliseconds): the points
/// are binned into a 2D grid of cells of bandwidth / 3 (flat kernel) or bandwidth / 2 (Gaussian);
/// each occupied cell is one seed, starting at its centroid, and every kernel sum runs over the
/// cells near x, each cell weighted by its point count at its centroid. A climb that enters a cell
/// already visited by a finished climb stops there and takes that climb's mode (the basin-of-
/// attraction shortcut). The points of a cell take its seed's mode.
///
/// Mode merging, in two steps. (1) Modes closer than merge_fraction x bandwidth are merged,
/// transitively. (2) Mean Shift finds density maxima, not connected pieces: on a flat stretch of
/// density (a long, uniformly scanned wall) noise alone makes modes about a bandwidth apart. So
/// clusters are then merged by persistence (as ToMATo, Chazal et al. 2013): two clusters with
/// cells within one bandwidth of each other merge when the density on their best connection (the
/// lower density of such a cell pair, the highest pair) is at least min_saddle_ratio x the lower
/// of their two peak densities. A gap wider than the bandwidth always splits (no cells within
/// reach); a narrower dip splits when it is deep enough; noise on a plateau does not split.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "planemap/plane_extraction.hpp"

namespace planemap {

enum class MeanShiftKernel {
  kFlat,      ///< K(d) = 1 for |d| <= bandwidth, else 0 (the shadow of the Epanechnikov kernel).
  kGaussian,  ///< K(d) = exp(-|d|^2 / (2 bandwidth^2)), truncated at 3 bandwidths.
};

struct MeanShiftSettings {
  /// Kernel radius (flat) or standard deviation (Gaussian) [m]; finite and > 0. Gaps in a plane
  /// wider than about this split it into segments.
  /// @note Units: metres.
  double bandwidth = 1.0;
  MeanShiftKernel kernel = MeanShiftKernel::kFlat;
  /// Modes closer than this fraction of the bandwidth are merged (transitively); in (0, 2].
  double merge_fraction = 0.5;
  /// Persistence merge: clusters within reach merge when the density between them stays at least
  /// this fraction of the lower peak; in [0, 1]. 0 merges every pair within one bandwidth (the
  /// connected pieces at that radius), 1 merges none.
  double min_saddle_ratio = 0.5;
  /// A climb stops when it moves less than this fraction of the bandwidth; in (0, 1).
  double convergence_fraction = 0.01;
  /// Most steps of one climb; >= 1.
  int max_iterations = 100;
  /// Grid cells are bandwidth / 3 (flat) or / 2 (Gaussian), larger when the points' extent would
  /// need more cells than this; >= 1.
  std::size_t max_cells = 4'000'000;

  /// @throws InvalidArgument naming the first out-of-range parameter.
  void validate() const;
};

struct MeanShiftResult {
  std::vector<Eigen::Vector2d> modes;      ///< One per cluster [m]: the point-weighted mean of its merged modes.
  std::vector<std::size_t> cluster_sizes;  ///< Points per cluster, parallel to modes.
  std::vector<std::int32_t> labels;        ///< Cluster per input point; -1 for a non-finite point.
};

/// Mean Shift clustering of 2D points. Clusters are ordered by size, largest first (ties by mode
/// x then y). Empty input gives an empty result.
/// @throws InvalidArgument for bad settings.
/// @note Units: metres.
[[nodiscard]] MeanShiftResult mean_shift(const std::vector<Eigen::Vector2d>& points,
                                         const MeanShiftSettings& settings = {});

/// One contiguous piece of an extracted plane.
struct PlaneSegment {
  std::size_t plane = 0;                              ///< Index into PlaneExtractionResult::planes.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< Refitted to the segment's points, oriented as the plane's.
  double offset = 0.0;                                ///< normal . p = offset [m].
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero(); ///< Of its points [m].
  Eigen::Vector3d mode = Eigen::Vector3d::Zero();     ///< Its Mean Shift mode, on the plane [m].
  double rms = 0.0;                                   ///< RMS distance of its points to its plane [m].
  std::vector<std::size_t> indices;                   ///< Point indices, ascending.
};

struct SegmentationSettings {
  MeanShiftSettings mean_shift;
  /// Segments with fewer points are dropped (their points go to PlaneSegmentation::unsegmented); >= 1.
  std::size_t min_segment_points = 30;
  /// @throws InvalidArgument naming the first out-of-range parameter.
  void validate() const;
};

struct PlaneSegmentation {
  std::vector<PlaneSegment> segments;      ///< Plane by plane, each plane's largest segment first.
  std::vector<std::size_t> unsegmented;    ///< Plane inliers in segments that were too small, ascending.
};

/// Splits every plane of @p planes into Mean Shift segments in the plane's 2D frame
/// (geometry::make_plane_frame anchored at the plane's centroid).
/// @param points the points @p planes was extracted from.
/// @param num_threads planes are segmented on up to this many threads (0: all cores); the result
///        is the same for every value.
/// @throws InvalidArgument for bad settings, an inlier index out of range or num_threads < 0.
/// @note Units: metres.
[[nodiscard]] PlaneSegmentation segment_planes(const std::vector<Eigen::Vector3f>& points,
                                               const PlaneExtractionResult& planes,
                                               const SegmentationSettings& settings = {}, int num_threads = 1);

}  // namespace planemap
