#pragma once
// The ground methods behind segment_ground() (internal to the city layer).

#include <cstdint>
#include <vector>

#include "planemap/ground_segmentation.hpp"

namespace planemap::city_detail {

/// kPiecewise on sensor-frame points; ring may be empty (no vertical test). Sets is_ground, cells.
void segment_piecewise(const std::vector<Eigen::Vector3f>& p, const std::vector<std::uint16_t>& ring,
                       int num_rings, bool rings_top_down, const GroundSegmentationSettings& s,
                       GroundSegmentation& out);

/// kGrid on the cloud's own points (relative to its origin). Sets is_ground, cells.
void segment_grid(const std::vector<Eigen::Vector3f>& p, const GroundSegmentationSettings& s, GroundSegmentation& out);

}  // namespace planemap::city_detail
