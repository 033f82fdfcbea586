#include "settings.hpp"

#include <pybind11/stl.h>

#include <functional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "planemap/error.hpp"

namespace planemap::python {
namespace {

std::string normal_mode_name(NormalMode mode) { return mode == NormalMode::kRansac ? "ransac" : "pca"; }
NormalMode normal_mode_parse(const std::string& name, const std::string& where) {
  if (name == "ransac") return NormalMode::kRansac;
  if (name == "pca") return NormalMode::kPca;
  throw py::value_error(where + ": unknown normal mode '" + name + "' (ransac | pca)");
}

std::string kernel_name(MeanShiftKernel kernel) { return kernel == MeanShiftKernel::kGaussian ? "gaussian" : "flat"; }
MeanShiftKernel kernel_parse(const std::string& name, const std::string& where) {
  if (name == "flat") return MeanShiftKernel::kFlat;
  if (name == "gaussian") return MeanShiftKernel::kGaussian;
  throw py::value_error(where + ": unknown Mean Shift kernel '" + name + "' (flat | gaussian)");
}

GroundMethod ground_method_parse(const std::string& name, const std::string& where) {
  for (const GroundMethod m : {GroundMethod::kAuto, GroundMethod::kPiecewise, GroundMethod::kRingPlane, GroundMethod::kGrid})
    if (ground_method_name(m) == name) return m;
  throw py::value_error(where + ": unknown ground method '" + name + "' (auto | piecewise | ring_plane | grid)");
}

std::string type_of(const py::handle& value) { return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>(); }

// Writes every visited member into a nested dict.
class ToDict {
 public:
  explicit ToDict(py::dict& out) : out_(out) {}
  template <typename T>
  void field(const char* name, T& value) {
    if constexpr (std::is_same_v<T, Eigen::Vector3d>) out_[name] = py::make_tuple(value.x(), value.y(), value.z());
    else if constexpr (std::is_same_v<T, NormalMode>) out_[name] = normal_mode_name(value);
    else if constexpr (std::is_same_v<T, GroundMethod>) out_[name] = ground_method_name(value);
    else if constexpr (std::is_same_v<T, MeanShiftKernel>) out_[name] = kernel_name(value);
    else out_[name] = value;
  }
  void section(const char* name, const std::function<void(ToDict&)>& members) {
    py::dict inner;
    ToDict visitor(inner);
    members(visitor);
    out_[name] = inner;
  }

 private:
  py::dict& out_;
};

// Reads the visited members present in a dict, checking types; unknown keys are errors.
class FromDict {
 public:
  FromDict(const py::dict& in, std::string prefix) : in_(in), prefix_(std::move(prefix)) {}
  template <typename T>
  void field(const char* name, T& value) {
    known_.insert(name);
    if (!in_.contains(name)) return;
    const py::handle item = in_[name];
    const std::string where = prefix_ + name;
    const auto wrong = [&](const char* expected) {
      return py::value_error(where + ": expected " + std::string(expected) + ", got " + type_of(item) + " " +
                             py::repr(item).cast<std::string>());
    };
    if constexpr (std::is_same_v<T, bool>) {
      if (!py::isinstance<py::bool_>(item)) throw wrong("a bool");
      value = item.cast<bool>();
    } else if constexpr (std::is_floating_point_v<T>) {
      if (py::isinstance<py::bool_>(item) || !(py::isinstance<py::float_>(item) || py::isinstance<py::int_>(item)))
        throw wrong("a number");
      value = item.cast<T>();
    } else if constexpr (std::is_integral_v<T>) {
      if (py::isinstance<py::bool_>(item) || !py::isinstance<py::int_>(item)) throw wrong("an integer");
      if constexpr (std::is_unsigned_v<T>) {
        if (item.cast<long long>() < 0) throw wrong("a non-negative integer");
      }
      try {
        value = item.cast<T>();
      } catch (const py::cast_error&) {
        throw wrong("an integer in range");
      }
    } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      std::vector<double> v;
      try {
        v = item.cast<std::vector<double>>();
      } catch (const py::cast_error&) {
        throw wrong("3 numbers");
      }
      if (v.size() != 3) throw wrong("3 numbers");
      value = Eigen::Vector3d(v[0], v[1], v[2]);
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      try {
        value = item.cast<std::vector<double>>();
      } catch (const py::cast_error&) {
        throw wrong("a list of numbers");
      }
    } else if constexpr (std::is_same_v<T, NormalMode> || std::is_same_v<T, GroundMethod> ||
                         std::is_same_v<T, MeanShiftKernel>) {
      if (!py::isinstance<py::str>(item)) throw wrong("a name");
      if constexpr (std::is_same_v<T, NormalMode>) value = normal_mode_parse(item.cast<std::string>(), where);
      else if constexpr (std::is_same_v<T, GroundMethod>) value = ground_method_parse(item.cast<std::string>(), where);
      else value = kernel_parse(item.cast<std::string>(), where);
    } else {
      static_assert(!sizeof(T), "FromDict: a member type without a conversion");
    }
  }
  void section(const char* name, const std::function<void(FromDict&)>& members) {
    known_.insert(name);
    py::dict inner;
    if (in_.contains(name)) {
      if (!py::isinstance<py::dict>(in_[name])) throw py::value_error(prefix_ + name + ": expected a dict of parameters");
      inner = in_[name].cast<py::dict>();
    }
    FromDict visitor(inner, prefix_ + name + ".");
    members(visitor);
    visitor.check_unknown();
  }
  void check_unknown() const {
    for (const auto& [key, value] : in_) {
      (void)value;
      const std::string k = py::str(key).cast<std::string>();
      if (!known_.count(k)) throw py::value_error(prefix_ + k + ": unknown parameter");
    }
  }

 private:
  const py::dict& in_;
  std::string prefix_;
  std::set<std::string> known_;
};

// The occupancy map's members (a section of both pipelines' configs).
template <typename V>
void visit_map(V& s, OccupancyMapConfig& m) {
  s.field("resolution", m.resolution);
  s.field("max_range", m.max_range);
  s.field("prob_hit", m.prob_hit);
  s.field("prob_miss", m.prob_miss);
  s.field("prob_near_miss", m.prob_near_miss);
  s.field("near_miss_radius", m.near_miss_radius);
  s.field("clamp_min", m.clamp_min);
  s.field("clamp_max", m.clamp_max);
  s.field("occupancy_threshold", m.occupancy_threshold);
  s.field("cast_rays", m.cast_rays);
  s.field("discretize", m.discretize);
  s.field("normal_mode", m.normal_mode);
  s.field("ransac_inlier_distance", m.ransac_inlier_distance);
  s.field("reservoir_size", m.reservoir_size);
  s.field("seed", m.seed);
}

// The flying-point filter's members (a section of both pipelines' configs).
template <typename V>
void visit_flying_points(V& s, FlyingPointFilterConfig& f) {
  s.field("max_angle_deg", f.max_angle_deg);
  s.field("min_depth_jump", f.min_depth_jump);
  s.field("use_columns", f.use_columns);
  s.field("max_neighbors", f.max_neighbors);
  s.field("max_neighbor_angle_deg", f.max_neighbor_angle_deg);
  s.field("min_surface_run", f.min_surface_run);
  s.field("surface_max_step_ratio", f.surface_max_step_ratio);
  s.field("keep_continued_surfaces", f.keep_continued_surfaces);
}

// The polygon settings (sections of both pipelines' configs).
template <typename V>
void visit_hull(V& s, geometry::ConcaveHullSettings& h) {
  s.field("alpha_radius", h.alpha_radius);
  s.field("simplify_tolerance", h.simplify_tolerance);
  s.field("min_component_area", h.min_component_area);
}

template <typename V>
void visit_decomposition(V& s, geometry::ConvexDecompositionSettings& d) {
  s.field("concavity_tolerance", d.concavity_tolerance);
  s.field("concavity_weight", d.concavity_weight);
  s.field("distance_weight", d.distance_weight);
}

// The members exposed to Python, in the C++ structs' order and names.
template <typename V>
void visit(V& v, PlanarRegionConfig& c) {
  v.field("use_box_filter", c.use_box_filter);
  v.section("box", [&](V& s) {
    s.field("min_corner", c.box.min_corner);
    s.field("max_corner", c.box.max_corner);
    s.field("keep_inside", c.box.keep_inside);
  });
  v.field("use_flying_point_filter", c.use_flying_point_filter);
  v.section("flying_points", [&](V& s) { visit_flying_points(s, c.flying_points); });
  v.section("map", [&](V& s) { visit_map(s, c.map); });
  v.section("growing", [&](V& s) {
    auto& g = c.growing;
    s.field("search_radius", g.search_radius);
    s.field("neighbourhood_radius", g.neighbourhood_radius);
    s.field("max_plane_distance", g.max_plane_distance);
    s.field("max_normal_angle_deg", g.max_normal_angle_deg);
    s.field("flat_node_max_normal_angle_deg", g.flat_node_max_normal_angle_deg);
    s.field("sparse_refit_surface_variance", g.sparse_refit_surface_variance);
    s.field("seed_max_surface_variance", g.seed_max_surface_variance);
    s.field("min_neighbourhood_points", g.min_neighbourhood_points);
    s.field("min_reliable_node_fraction", g.min_reliable_node_fraction);
    s.field("min_region_nodes", g.min_region_nodes);
    s.field("max_thickness_std", g.max_thickness_std);
    s.field("min_ellipse_coverage", g.min_ellipse_coverage);
    s.field("max_curvature", g.max_curvature);
    s.field("scan_line_join_distance", g.scan_line_join_distance);
    s.field("scan_line_max_width_std", g.scan_line_max_width_std);
    s.field("line_node_attach_distance", g.line_node_attach_distance);
    s.field("merge_max_angle_deg", g.merge_max_angle_deg);
    s.field("merge_max_distance", g.merge_max_distance);
    s.field("refit_interval", g.refit_interval);
    s.field("border_refinement_passes", g.border_refinement_passes);
  });
  v.section("hull", [&](V& s) { visit_hull(s, c.hull); });
  v.section("decomposition", [&](V& s) { visit_decomposition(s, c.decomposition); });
  v.field("min_hull_points", c.min_hull_points);
  v.field("hull_alpha_spacing_factor", c.hull_alpha_spacing_factor);
  v.field("hull_node_extent", c.hull_node_extent);
  v.section("shared_edges", [&](V& s) {
    s.field("enabled", c.shared_edges.enabled);
    s.field("max_distance", c.shared_edges.max_distance);
    s.field("min_angle_deg", c.shared_edges.min_angle_deg);
  });
}

template <typename V>
void visit(V& v, NavigableSpaceConfig& c) {
  v.section("map", [&](V& s) { visit_map(s, c.map); });
  v.field("use_flying_point_filter", c.use_flying_point_filter);
  v.section("flying_points", [&](V& s) { visit_flying_points(s, c.flying_points); });
  v.field("leaf_levels", c.leaf_levels);
  v.field("max_plane_mse", c.max_plane_mse);
  v.field("max_cell_distance", c.max_cell_distance);
  v.field("min_leaf_points", c.min_leaf_points);
  v.field("min_leaf_spread", c.min_leaf_spread);
  v.field("max_slope_deg", c.max_slope_deg);
  v.field("max_step_height", c.max_step_height);
  v.field("face_tolerance", c.face_tolerance);
  v.field("min_space_area", c.min_space_area);
  v.field("sparse_obstacle_height", c.sparse_obstacle_height);
  v.field("mesh_max_edge", c.mesh_max_edge);
  v.field("mesh_sparse_max_edge", c.mesh_sparse_max_edge);
  v.field("mesh_sparse_spacing_ratio", c.mesh_sparse_spacing_ratio);
  v.field("mesh_min_angle_deg", c.mesh_min_angle_deg);
  v.field("mesh_boundary_extension", c.mesh_boundary_extension);
  v.section("hull", [&](V& s) { visit_hull(s, c.hull); });
  v.section("decomposition", [&](V& s) { visit_decomposition(s, c.decomposition); });
  v.field("grid_resolution", c.grid_resolution);
  v.field("robot_height", c.robot_height);
}

template <typename V>
void visit(V& v, OdometryConfig& c) {
  v.field("voxel_size_m", c.voxel_size_m);
  v.field("min_range_m", c.min_range_m);
  v.field("max_range_m", c.max_range_m);
  v.field("max_points_per_voxel", c.max_points_per_voxel);
  v.field("frame_cell_ratio", c.frame_cell_ratio);
  v.field("source_cell_ratio", c.source_cell_ratio);
  v.field("local_map_radius_m", c.local_map_radius_m);
  v.section("geometry", [&](V& s) {
    s.field("min_points", c.geometry.min_points);
    s.field("max_plane_rms_m", c.geometry.max_plane_rms_m);
    s.field("histogram_bins", c.geometry.histogram_bins);
    s.field("normal_neighbors", c.geometry.normal_neighbors);
  });
  v.field("use_descriptors", c.use_descriptors);
  v.section("matching", [&](V& s) {
    s.field("search_radius_m", c.matching.search_radius_m);
    s.field("max_distance", c.matching.max_distance);
    s.field("ratio", c.matching.ratio);
    s.field("mutual", c.matching.mutual);
  });
  v.section("ransac", [&](V& s) {
    s.field("max_iterations", c.ransac.max_iterations);
    s.field("inlier_threshold_m", c.ransac.inlier_threshold_m);
    s.field("min_inliers", c.ransac.min_inliers);
    s.field("confidence", c.ransac.confidence);
    s.field("seed", c.ransac.seed);
  });
  v.field("max_descriptor_correction_m", c.max_descriptor_correction_m);
  v.section("icp", [&](V& s) {
    s.field("max_iterations", c.icp.max_iterations);
    s.field("convergence_step", c.icp.convergence_step);
    s.field("point_to_plane", c.icp.point_to_plane);
  });
  v.field("initial_threshold_m", c.initial_threshold_m);
  v.field("min_motion_m", c.min_motion_m);
  v.field("global_map_cell_m", c.global_map_cell_m);
  v.field("scan_period_s", c.scan_period_s);
}

template <typename V>
void visit(V& v, GroundSegmentationSettings& c) {
  v.field("method", c.method);
  v.section("rings", [&](V& s) {
    s.field("elevations_deg", c.rings.elevations_deg);
    s.field("elevation_tolerance_deg", c.rings.elevation_tolerance_deg);
    s.field("min_matched_fraction", c.rings.min_matched_fraction);
    s.field("wrap_min_jump_deg", c.rings.wrap_min_jump_deg);
  });
  v.field("sensor_height_m", c.sensor_height_m);
  v.field("min_range_m", c.min_range_m);
  v.field("max_range_m", c.max_range_m);
  v.field("cell_min_length_m", c.cell_min_length_m);
  v.field("cell_length_fraction", c.cell_length_fraction);
  v.field("cell_min_arc_m", c.cell_min_arc_m);
  v.field("min_sectors", c.min_sectors);
  v.field("max_sectors", c.max_sectors);
  v.field("seed_count", c.seed_count);
  v.field("seed_margin_m", c.seed_margin_m);
  v.field("fit_inlier_m", c.fit_inlier_m);
  v.field("fit_iterations", c.fit_iterations);
  v.field("min_normal_z", c.min_normal_z);
  v.field("step_tolerance_m", c.step_tolerance_m);
  v.field("step_slope", c.step_slope);
  v.field("ground_above_m", c.ground_above_m);
  v.field("ground_below_m", c.ground_below_m);
  v.field("vertical_check", c.vertical_check);
  v.field("vertical_max_step_m", c.vertical_max_step_m);
  v.field("vertical_min_height_m", c.vertical_min_height_m);
  v.field("vertical_max_rings", c.vertical_max_rings);
  v.field("azimuth_columns", c.azimuth_columns);
  v.field("ring_fit_azimuth_bins", c.ring_fit_azimuth_bins);
  v.field("ring_fit_max_elevation_deg", c.ring_fit_max_elevation_deg);
  v.field("ring_fit_min_rows", c.ring_fit_min_rows);
  v.field("ring_fit_extrapolation_bins", c.ring_fit_extrapolation_bins);
  v.field("ring_plane_epsilon_m", c.ring_plane_epsilon_m);
  v.field("grid_cell_m", c.grid_cell_m);
  v.field("grid_window", c.grid_window);
  v.field("grid_step_tolerance_m", c.grid_step_tolerance_m);
  v.field("grid_ground_above_m", c.grid_ground_above_m);
}

template <typename V>
void visit(V& v, PlaneExtractionSettings& c) {
  v.field("num_neighbors", c.num_neighbors);
  v.field("inlier_distance", c.inlier_distance);
  v.field("min_inliers", c.min_inliers);
  v.field("min_remaining", c.min_remaining);
  v.field("max_consecutive_failures", c.max_consecutive_failures);
  v.field("max_seed_rms", c.max_seed_rms);
  v.field("refine_iterations", c.refine_iterations);
  v.field("seed", c.seed);
}

template <typename V>
void visit(V& v, MeanShiftSettings& c) {
  v.field("bandwidth", c.bandwidth);
  v.field("kernel", c.kernel);
  v.field("merge_fraction", c.merge_fraction);
  v.field("min_saddle_ratio", c.min_saddle_ratio);
  v.field("convergence_fraction", c.convergence_fraction);
  v.field("max_iterations", c.max_iterations);
  v.field("max_cells", c.max_cells);
}

template <typename V>
void visit(V& v, SegmentationSettings& c) {
  v.section("mean_shift", [&](V& s) { visit(s, c.mean_shift); });
  v.field("min_segment_points", c.min_segment_points);
}

template <typename V>
void visit(V& v, CityMapConfig& c) {
  v.section("ground", [&](V& s) { visit(s, c.ground); });
  v.section("planes", [&](V& s) { visit(s, c.planes); });
  v.section("segments", [&](V& s) { visit(s, c.segments); });
  v.section("ground_planes", [&](V& s) { visit(s, c.ground_planes); });
  v.section("ground_segments", [&](V& s) { visit(s, c.ground_segments); });
  v.field("ground_sample_stride", c.ground_sample_stride);
  v.field("num_threads", c.num_threads);
  v.section("outline", [&](V& s) {
    s.field("segment_cell_m", c.outline.segment_cell_m);
    s.field("ground_cell_m", c.outline.ground_cell_m);
    s.field("alpha_cells", c.outline.alpha_cells);
    s.field("simplify_cells", c.outline.simplify_cells);
    s.field("concavity_tolerance_m", c.outline.concavity_tolerance_m);
    s.field("min_cells", c.outline.min_cells);
  });
  v.section("merge", [&](V& s) {
    s.field("max_angle_deg", c.merge.max_angle_deg);
    s.field("max_offset_m", c.merge.max_offset_m);
    s.field("max_gap_m", c.merge.max_gap_m);
  });
}

template <typename Config>
py::dict to_dict(Config config) {
  py::dict out;
  ToDict visitor(out);
  visit(visitor, config);
  return out;
}

template <typename Config>
Config from_dict(const py::dict& values) {
  Config config;
  FromDict visitor(values, "");
  visit(visitor, config);
  visitor.check_unknown();
  return config;
}

}  // namespace

std::string ground_method_name(GroundMethod method) {
  switch (method) {
    case GroundMethod::kAuto: return "auto";
    case GroundMethod::kPiecewise: return "piecewise";
    case GroundMethod::kRingPlane: return "ring_plane";
    case GroundMethod::kGrid: return "grid";
  }
  return "auto";
}
py::dict region_config_to_dict(const PlanarRegionConfig& config) { return to_dict(config); }

PlanarRegionConfig region_config_from_dict(const py::dict& values) {
  PlanarRegionConfig config = from_dict<PlanarRegionConfig>(values);
  config.validate();
  return config;
}

py::dict ground_settings_to_dict(const GroundSegmentationSettings& settings) { return to_dict(settings); }

GroundSegmentationSettings ground_settings_from_dict(const py::dict& values) {
  return from_dict<GroundSegmentationSettings>(values);
}

py::dict navigable_config_to_dict(const NavigableSpaceConfig& config) { return to_dict(config); }

NavigableSpaceConfig navigable_config_from_dict(const py::dict& values) {
  NavigableSpaceConfig config = from_dict<NavigableSpaceConfig>(values);
  config.validate();
  return config;
}

py::dict odometry_config_to_dict(const OdometryConfig& config) { return to_dict(config); }

OdometryConfig odometry_config_from_dict(const py::dict& values) {
  OdometryConfig config = from_dict<OdometryConfig>(values);
  validate(config);
  return config;
}

py::dict plane_settings_to_dict(const PlaneExtractionSettings& settings) { return to_dict(settings); }

PlaneExtractionSettings plane_settings_from_dict(const py::dict& values) {
  return from_dict<PlaneExtractionSettings>(values);
}

py::dict mean_shift_settings_to_dict(const MeanShiftSettings& settings) { return to_dict(settings); }

MeanShiftSettings mean_shift_settings_from_dict(const py::dict& values) {
  MeanShiftSettings settings = from_dict<MeanShiftSettings>(values);
  settings.validate();
  return settings;
}

py::dict city_config_to_dict(const CityMapConfig& config) { return to_dict(config); }

CityMapConfig city_config_from_dict(const py::dict& values) {
  CityMapConfig config = from_dict<CityMapConfig>(values);
  config.validate();
  return config;
}

}  // namespace planemap::python
