// segment_ground(): settings checks, ring recovery and the choice of method (issue 4, step 1).
#include "planemap/ground_segmentation.hpp"

#include <cmath>
#include <cstddef>
#include <string>

#include "city_detail.hpp"
#include "ground_methods.hpp"
#include "planemap/error.hpp"

namespace planemap {
namespace {

void require(bool ok, const char* setting, const char* rule) {
  if (!ok) throw InvalidArgument(std::string("segment_ground: ") + setting + " must be " + rule);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

void check_settings(const GroundSegmentationSettings& s) {
  require(positive(s.sensor_height_m), "sensor_height_m", "> 0");
  require(non_negative(s.min_range_m), "min_range_m", ">= 0");
  require(std::isfinite(s.max_range_m) && s.max_range_m > s.min_range_m && s.max_range_m <= 1e4, "max_range_m",
          "> min_range_m and <= 1e4");
  require(positive(s.cell_min_length_m), "cell_min_length_m", "> 0");
  require(non_negative(s.cell_length_fraction) && s.cell_length_fraction <= 1.0, "cell_length_fraction", "in [0, 1]");
  require(positive(s.cell_min_arc_m), "cell_min_arc_m", "> 0");
  require(s.min_sectors >= 1 && s.max_sectors >= s.min_sectors && s.max_sectors <= 4096, "min_sectors/max_sectors",
          "1 <= min_sectors <= max_sectors <= 4096");
  require(s.seed_count >= 1, "seed_count", ">= 1");
  require(positive(s.seed_margin_m), "seed_margin_m", "> 0");
  require(positive(s.fit_inlier_m), "fit_inlier_m", "> 0");
  require(s.fit_iterations >= 1 && s.fit_iterations <= 100, "fit_iterations", "in [1, 100]");
  require(std::isfinite(s.min_normal_z) && s.min_normal_z > 0.0 && s.min_normal_z <= 1.0, "min_normal_z", "in (0, 1]");
  require(positive(s.step_tolerance_m), "step_tolerance_m", "> 0");
  require(non_negative(s.step_slope), "step_slope", ">= 0");
  require(positive(s.ground_above_m), "ground_above_m", "> 0");
  require(positive(s.ground_below_m), "ground_below_m", "> 0");
  require(positive(s.vertical_max_step_m), "vertical_max_step_m", "> 0");
  require(positive(s.vertical_min_height_m), "vertical_min_height_m", "> 0");
  require(s.vertical_max_rings >= 1, "vertical_max_rings", ">= 1");
  require(s.azimuth_columns >= 16 && s.azimuth_columns <= 65536, "azimuth_columns", "in [16, 65536]");
  require(s.ring_fit_azimuth_bins >= 8 && s.ring_fit_azimuth_bins <= 36000, "ring_fit_azimuth_bins", "in [8, 36000]");
  require(std::isfinite(s.ring_fit_max_elevation_deg) && std::fabs(s.ring_fit_max_elevation_deg) <= 90.0,
          "ring_fit_max_elevation_deg", "in [-90, 90]");
  require(s.ring_fit_min_rows >= 3, "ring_fit_min_rows", ">= 3");
  require(s.ring_fit_extrapolation_bins >= 1, "ring_fit_extrapolation_bins", ">= 1");
  require(positive(s.ring_plane_epsilon_m), "ring_plane_epsilon_m", "> 0");
  require(positive(s.grid_cell_m), "grid_cell_m", "> 0");
  require(s.grid_window >= 1 && s.grid_window <= 100, "grid_window", "in [1, 100]");
  require(positive(s.grid_step_tolerance_m), "grid_step_tolerance_m", "> 0");
  require(positive(s.grid_ground_above_m), "grid_ground_above_m", "> 0");
}

// Table I (ii): ground = within epsilon of pi_0 (its complement S0 goes on to plane extraction).
void label_ring_plane(const std::vector<Eigen::Vector3f>& p, const GroundSegmentationSettings& s,
                      GroundSegmentation& out) {
  if (!out.ring_fit.valid) return;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p[i].allFinite()) continue;
    const double d = out.ring_fit.plane.signed_distance(p[i].cast<double>());
    out.is_ground[i] = std::fabs(d) <= s.ring_plane_epsilon_m && std::hypot(p[i].x(), p[i].y()) <= s.max_range_m ? 1 : 0;
  }
}

}  // namespace

void GroundSegmentationSettings::validate() const { check_settings(*this); }

GroundSegmentation segment_ground(const PointCloud& cloud, const GroundSegmentationSettings& settings) {
  check_settings(settings);
  if (cloud.empty()) throw InputError("segment_ground: the cloud is empty");
  if (cloud.count_finite() < 3) {
    throw InputError("segment_ground: the cloud has " + std::to_string(cloud.count_finite()) +
                     " finite points (at least 3 are needed)");
  }
  GroundSegmentation out;
  out.is_ground.assign(cloud.size(), 0);
  // 1. Rings: the field, organized rows, the scan order or the elevation table (ring_recovery.hpp).
  RingRecovery rings;
  if (settings.method != GroundMethod::kGrid) rings = recover_rings(cloud, settings.rings);
  out.ring_source = rings.source;
  const bool have_rings = rings.source != RingSource::kNone;
  out.method = settings.method == GroundMethod::kAuto ? (have_rings ? GroundMethod::kPiecewise : GroundMethod::kGrid)
                                                      : settings.method;
  if (out.method == GroundMethod::kRingPlane && !have_rings) {
    throw InvalidArgument("segment_ground: kRingPlane needs rings, and none could be recovered (no ring field, "
                          "no scan order, elevations off the laser table)");
  }
  // 2. The method, on points in the sensor frame (kGrid: the cloud's own frame).
  if (out.method == GroundMethod::kGrid) {
    city_detail::segment_grid(cloud.points, settings, out);
  } else {
    const std::vector<Eigen::Vector3f> p = city_detail::to_sensor_frame(cloud);
    const auto& e = settings.rings.elevations_deg;
    const bool top_down = e.size() < 2 || e[1] < e[0];
    if (out.method == GroundMethod::kRingPlane) {
      out.ring_fit = fit_ring_plane(p, rings.ring, rings.num_rings, settings);
      label_ring_plane(p, settings, out);
    } else {
      city_detail::segment_piecewise(p, have_rings ? rings.ring : std::vector<std::uint16_t>{}, rings.num_rings,
                                     top_down, settings, out);
    }
  }
  // 3. NaN points are never ground; the indices follow the flags.
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (out.is_ground[i] != 0U && cloud.points[i].allFinite()) out.ground_indices.push_back(static_cast<std::uint32_t>(i));
    else out.is_ground[i] = 0;
  }
  return out;
}

}  // namespace planemap
