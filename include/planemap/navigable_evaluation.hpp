#pragma once
/// @file navigable_evaluation.hpp
/// @brief Accuracy of navigable space and obstacle meshes against the simulator's ground truth:
/// the figures of the navigable-space issue (coverage of the observed drivable area, patch area on
/// obstacles or over nothing, obstacle points within 2 cm of the mesh).

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "planemap/navigable_space.hpp"
#include "planemap/point_cloud.hpp"
#include "planemap/simulate.hpp"

namespace planemap {

struct NavigableEvaluationSettings {
  double cell = 0.05;               ///< Raster of the observed area and of the patch samples [m].
  double max_height_error = 0.05;   ///< A patch sample is on a face within this height of it [m].
  double object_radius = 0.1;       ///< ... on a non-planar object when one of its points is this close in x-y [m].
  double mesh_distance = 0.02;      ///< Obstacle points this close to the mesh count as meshed [m].
  /// Obstacle points farther than this from their scan's sensor are not scored [m]: set it to the
  /// map's max_range, beyond which the map takes no hits (inf: every point is scored).
  double max_range = std::numeric_limits<double>::infinity();
  /// A mesh triangle bridges two objects when its vertices lie on two of them (the nearest observed
  /// point within mesh_distance) that come no closer than this anywhere, by their observed points
  /// and, for objects made of faces, their true faces [m] (the 10 cm). Drivable faces are
  /// ground, not objects.
  double bridge_gap = 0.1;
};

/// One obstacle (scene object: box, barrel, wall, car ...) and how much of it the mesh holds.
struct ObstacleScore {
  std::string name;                 ///< Object name without the face's words ("box 0", "car north 3", "wall").
  std::size_t points = 0;           ///< Its observed points within max_range of their sensor.
  std::size_t beyond_range = 0;     ///< Its observed points beyond max_range (not scored).
  double within_distance = 0.0;     ///< Fraction of them within mesh_distance of the mesh.
};

/// A mesh triangle whose vertices lie on two objects that are apart (see bridge_gap).
struct BridgingTriangle {
  std::size_t triangle = 0;         ///< Index into the obstacle mesh's triangles.
  std::string first, second;        ///< The two objects (names as in ObstacleScore).
  double gap = 0.0;                 ///< How close they come [m]; infinity where neither has true faces and no points came within bridge_gap.
};

struct NavigableEvaluation {
  std::size_t drivable_cells = 0;   ///< Raster cells holding points of drivable faces (ground, floor, ramp, platform, road, sidewalk).
  double coverage = 0.0;            ///< Of those, the fraction under a navigable patch (within max_height_error).
  double patch_area = 0.0;          ///< [m^2]
  double on_drivable = 0.0;         ///< Fraction of patch area on a drivable face.
  double on_obstacle = 0.0;         ///< ... on another face or near a non-planar object's points.
  double over_nothing = 0.0;        ///< ... on no face and near no object.
  std::vector<ObstacleScore> obstacles;  ///< Objects with at least 50 scored points, by name.
  std::vector<BridgingTriangle> bridging;  ///< Mesh triangles that join two objects farther apart than bridge_gap.
  std::vector<Eigen::Vector3d> over_nothing_samples;  ///< Where the patches are over nothing (to look at).
};

/// Drivable faces: steppable faces of the ground, floor, ramp, platform, road and sidewalks.
[[nodiscard]] bool is_drivable_face(const GroundTruthFace& face);

/// Scores @p result against @p truth and the labelled @p scans (world frame = map frame).
[[nodiscard]] NavigableEvaluation evaluate_navigable(const NavigableSpaceResult& result, const GroundTruth& truth,
                                                     const std::vector<PointCloud>& scans, const NavigableEvaluationSettings& settings = {});

}  // namespace planemap
