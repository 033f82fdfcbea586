#pragma once
// Internal: the polygon stage's optional shared-edge refinement (PlanarRegionConfig::shared_edges).

#include <cstddef>
#include <vector>

#include "planemap/plane_frame.hpp"
#include "planemap/planar_region_pipeline.hpp"
#include "planemap/polygon.hpp"

namespace planemap::pipeline_detail {

/// A region's concave hull on its plane, before its convex decomposition.
struct FlatPolygon {
  geometry::PlaneFrame frame;
  geometry::Polygon2 polygon;
};

/// Moves every boundary vertex of each polygon that lies within settings.max_distance of the line
/// where its plane meets a neighbouring region's plane (at least settings.min_angle_deg apart), and
/// within twice that of the neighbour's boundary, onto that line; a vertex near two such lines goes
/// to their crossing. A polygon the moves would make invalid (geometry::is_valid) keeps its
/// vertices. Returns the number of vertices moved.
std::size_t refine_shared_edges(std::vector<FlatPolygon>& polygons, const SharedEdgeSettings& settings);

}  // namespace planemap::pipeline_detail
