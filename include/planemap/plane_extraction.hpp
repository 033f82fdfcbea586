#pragma once
/// @file plane_extraction.hpp
/// @brief Random plane extraction (Section III-B and Table III of "3D City Models: Mapping Approach
/// using LIDAR technology"): planes of the non-ground points of a scan, one after the other.
///
/// Each try (Table III): (i) draw a random remaining point and take its k nearest neighbours
/// (KD-tree, nanoflann); (ii) fit the plane B x + C y + D z + E = 0 to them by SVD (Eq. 3; solved
/// on centred points, which gives the same total-least-squares plane and is better conditioned);
/// (iii) the inliers are the remaining points within epsilon of that plane; if there are more than
/// N, (iv-vi) the plane is refitted by least squares on its inliers (Eq. 3 again) and (vii) they
/// are removed. Tries repeat until fewer than M points remain, or a bounded number of tries in a
/// row has failed (not in the paper: clutter such as trees never drops below M).
///
/// Two additions to the paper, both cheap and documented in PlaneExtractionSettings: a seed whose
/// neighbourhood is not planar (a tree, a car, the neighbours of one scan line) is rejected before
/// the O(n) inlier count, and the refined plane collects its inliers again (a seed plane a little
/// off the true one would otherwise keep only a band of it).
///
/// Deterministic: the same points, indices and seed give the same planes on every platform (the
/// draws use std::mt19937_64 directly, no std distribution).

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "planemap/point_cloud.hpp"

namespace planemap {

/// Parameters of Table III. The paper names N, epsilon and M but gives no values; the defaults
/// below are ours, for HDL-64E scans of streets (a few cm of range noise, facades of 10-200 m).
struct PlaneExtractionSettings {
  /// Points of the seed neighbourhood, the seed included (the "neighbors s" of step (i)); >= 3.
  int num_neighbors = 20;
  /// epsilon: largest distance of an inlier from the plane [m]; > 0. 10 cm keeps the recessed
  /// windows and doors of a facade (25-40 cm behind it) out of its plane.
  /// @note Units: metres.
  double inlier_distance = 0.10;
  /// N: a plane is accepted with more than this many inliers; >= 3.
  std::size_t min_inliers = 100;
  /// M: extraction stops when fewer than this many points remain.
  std::size_t min_remaining = 100;
  /// Extraction also stops after this many failed tries in a row (a seed that is not planar or a
  /// plane with too few inliers); >= 1.
  int max_consecutive_failures = 100;
  /// Seed check (not in the paper): the RMS distance of the neighbourhood from its own plane must
  /// be at most this [m], and the neighbourhood must spread in two directions (its second singular
  /// value at least 3 times the smallest and at least inlier_distance / 10, so that duplicate or
  /// collinear points fix no plane), else the try fails before counting inliers; > 0.
  /// @note Units: metres.
  double max_seed_rms = 0.03;
  /// Refinements (vi): refit on the inliers, collect the inliers of the refitted plane again; >= 1.
  int refine_iterations = 2;
  /// Seed of the random draws.
  std::uint64_t seed = 0;

  /// @throws InvalidArgument naming the first out-of-range parameter.
  void validate() const;
};

/// One plane (Pi_j, S_j): normal . p = offset for the points p of the cloud's frame.
struct ExtractedPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< Unit; oriented toward the viewpoint.
  double offset = 0.0;                                ///< [m], relative to PointCloud::origin.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero(); ///< Of the inliers [m].
  std::vector<std::size_t> inliers;                   ///< Point indices, ascending.
  double rms = 0.0;                                   ///< RMS distance of the inliers to the plane [m].
};

struct PlaneExtractionResult {
  std::vector<ExtractedPlane> planes;    ///< In the order they were found (largest usually first).
  std::vector<std::size_t> remaining;    ///< Considered finite points in no plane, ascending.
  std::size_t tries = 0;                 ///< Seeds drawn.
  std::size_t failed_tries = 0;          ///< Of which did not give a plane.
};

/// Extracts planes from points[indices] (Table III).
///
/// Non-finite points among @p indices are skipped (in no plane and not remaining); duplicate
/// indices count once. Empty or all-non-finite input gives an empty result.
/// @param viewpoint every plane normal is oriented toward it (e.g. the sensor origin) [m].
/// @throws InvalidArgument for bad settings or an index out of range.
/// @note Units: metres; the planes are in the frame of @p points.
[[nodiscard]] PlaneExtractionResult extract_planes(const std::vector<Eigen::Vector3f>& points,
                                                   const std::vector<std::size_t>& indices,
                                                   const PlaneExtractionSettings& settings = {},
                                                   const Eigen::Vector3d& viewpoint = Eigen::Vector3d::Zero());

/// As above on a cloud's points (relative to PointCloud::origin), normals oriented toward its
/// sensor origin.
[[nodiscard]] PlaneExtractionResult extract_planes(const PointCloud& cloud, const std::vector<std::size_t>& indices,
                                                   const PlaneExtractionSettings& settings = {});


}  // namespace planemap
