#pragma once
// Distances between the simulator's true faces (convex planar polygons) and points, shared by the
// region and navigable-space evaluations.

#include <vector>

#include <Eigen/Core>

#include "planemap/simulate.hpp"

namespace planemap::evaluation_detail {

/// Distance from @p p to @p face (its convex outline in order, either orientation) [m].
[[nodiscard]] double point_polygon_distance(const Eigen::Vector3d& p, const GroundTruthFace& face);

/// Points every @p step [m] (or closer) along the outline of @p face, appended to @p out.
void outline_samples(const GroundTruthFace& face, double step, std::vector<Eigen::Vector3d>& out);

/// The closest distance between two convex faces that do not cross (closest at an outline point
/// of one of them): their outlines sampled every @p step [m] against the other face; stops as soon
/// as it is at most @p enough [m].
[[nodiscard]] double face_distance(const GroundTruthFace& a, const GroundTruthFace& b, double step, double enough);

/// Whether two faces are one continuous surface: their planes agree (normals within
/// @p max_angle_deg either way round, offsets within @p max_distance) and their outlines come within
/// @p max_distance of each other (the ramp's side and the platform's side of one wall).
[[nodiscard]] bool faces_join(const GroundTruthFace& a, const GroundTruthFace& b, double max_angle_deg, double max_distance);

}  // namespace planemap::evaluation_detail
