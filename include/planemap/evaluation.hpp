#pragma once
/// @file evaluation.hpp
/// @brief Accuracy of planar regions against ground truth: the figures the planar-regions issue
/// asks for (area on true faces, area over nothing, coverage of steppable faces, normal errors,
/// regions spanning two faces, faces split in two), measured the same way for planemap and peers.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "planemap/point_cloud.hpp"
#include "planemap/regions.hpp"
#include "planemap/simulate.hpp"

namespace planemap {

struct RegionEvaluationSettings {
  double sample_spacing = 0.01;     ///< Grid step of the area samples on polygons and faces [m].
  double max_face_distance = 0.03;  ///< A polygon sample is on a face within this of its plane [m].
  double outline_tolerance = 0.01;  ///< ... and within this of its outline [m].
  std::int32_t ground_id = 0;       ///< The ground face: excluded from the off-ground figures.
  int min_face_points = 100;        ///< Faces with fewer observed points are not scored for coverage/splits.
  double min_majority = 0.8;        ///< A region spans two faces when its top face (or non-planar object) holds less than this.
  /// ... unless its two top faces are one continuous surface (coplanar within this angle [deg] and
  /// joined_face_distance, outlines within joined_face_distance of each other: two faces of one wall)
  /// and hold min_majority together: no sensor can tell them apart.
  double joined_face_angle_deg = 1.0;
  double joined_face_distance = 0.01;  ///< [m]
  /// Where the pipeline was asked to map (its bounding-box filter): only face points inside count as
  /// observed, for coverage and for min_face_points. Empty (the default) = everywhere.
  Eigen::AlignedBox3d observed_region;
};

/// Coverage of one scored steppable face.
struct FaceScore {
  std::int32_t face_id = -1;
  std::size_t observed_points = 0;   ///< Labelled points of the face over all clouds.
  double observed_area = 0.0;        ///< Alpha hull (5 cm) area of those points [m^2].
  double coverage = 0.0;             ///< Fraction of the observed area under a convex polygon.
  int regions = 0;                   ///< Regions whose majority face this is.
};

/// How many of a region's labelled points carry one ground-truth label (-1: no face, a mixed return).
struct LabelShare {
  std::int32_t label = -1;
  std::size_t points = 0;
};

/// A region whose majority face holds less than min_majority, with its two largest labels.
struct SpanningRegion {
  std::int32_t region_id = -1;
  std::array<LabelShare, 2> largest{};
};

/// Figures for one result. Areas in m^2, fractions in [0, 1], angles in degrees.
struct RegionEvaluation {
  double polygon_area = 0.0;                ///< Convex polygon area of all regions.
  double off_ground_area = 0.0;             ///< ... of regions not matched to the ground.
  double off_ground_on_true_face = 0.0;     ///< Fraction of off_ground_area on a true face.
  double over_nothing = 0.0;                ///< Fraction of polygon_area near no face and no non-planar object's points
                                            ///< (within max_face_distance): where a foot would fall.
  double mean_steppable_coverage = 0.0;     ///< Mean over scored steppable faces of covered observed area.
  int scored_steppable_faces = 0;
  double median_normal_error_deg = 0.0;     ///< Off-ground regions vs their majority face.
  int regions_spanning_two_faces = 0;       ///< Majority face holds < min_majority of the labelled points (two faces apart).
  int regions_on_joined_faces = 0;          ///< ... but with the second face it holds min_majority, and they join (one surface).
  int faces_split = 0;                      ///< Scored steppable faces that are the majority face of >= 2 regions.
  int num_regions = 0;
  std::vector<FaceScore> faces;             ///< One per scored steppable face, in ground-truth order.
  std::vector<SpanningRegion> spanning;     ///< The regions counted in regions_spanning_two_faces.
  std::vector<SpanningRegion> on_joined_faces;  ///< The regions counted in regions_on_joined_faces.
};

/// Scores @p regions (in the world frame) found in @p clouds with per-point @p labels (the region id
/// per point of all clouds, concatenated; the clouds' own labels are the ground-truth ids).
/// @note "Observed area" of a face is the alpha hull (5 cm) of its labelled points.
[[nodiscard]] RegionEvaluation evaluate_regions(const RegionsDocument& regions, const std::vector<PointCloud>& clouds,
                                                const std::vector<std::int32_t>& labels, const GroundTruth& truth,
                                                const RegionEvaluationSettings& settings = {});

}  // namespace planemap
