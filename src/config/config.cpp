#include "planemap/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "planemap/error.hpp"

namespace planemap {
namespace {

// Each section lists its fields once; the same list drives writing, reading and documentation.
template <typename Visitor>
void visit(Visitor& v, SimulationConfig& c) {
  v.field("scene", c.scene, "default | stairs | cinder | stones | mixed | room | street");
  v.field("sensor", c.sensor, "spinning (head LIDAR) | velodyne (HDL-64E) | depth (640x480 camera)");
  v.field("seed", c.seed, "random seed; the same seed gives the same scans");
  v.field("range_noise_sigma", c.range_noise_sigma, "Gaussian range noise, 1 sigma [m]");
  v.field("flying_point_probability", c.flying_point_probability, "chance of a mixed return at a depth jump [0..1]");
  v.field("dropout_probability", c.dropout_probability, "chance that a return is lost [0..1]");
  v.field("trajectory", c.trajectory, "moving sensor, one scan per pose");
  v.field("num_scans", c.num_scans, "scans: poses along the trajectory, or sweeps from one pose");
  v.field("num_threads", c.num_threads, "ray-casting threads (0: all cores); output is the same");
  v.field("step_m", c.step_m, "distance between poses along the trajectory [m]");
  v.field("points_in_sensor_frame", c.points_in_sensor_frame, "false: points in the world frame, VIEWPOINT = pose");
}

template <typename Visitor>
void visit(Visitor& v, RenderSettings& c) {
  v.field("view_width", c.view_width, "pixels per view (the PNG has a top and a perspective view)");
  v.field("view_height", c.view_height, "pixels");
  v.field("color_by", c.color_by, "label | height");
  v.field("point_radius_px", c.point_radius_px, "points are drawn as (2r+1)^2 pixel squares");
  v.field("draw_convex_polygons", c.draw_convex_polygons, "fill each region's convex polygons");
  v.field("draw_boundaries", c.draw_boundaries, "outline each region's concave boundary and holes");
}

// The planar-region pipeline's parameters, split by stage.
struct FiltersSection { PlanarRegionConfig& c; };
struct MapSection { OccupancyMapConfig& c; };
struct GrowingSection { RegionGrowingConfig& c; };
struct PolygonsSection { PlanarRegionConfig& c; };

template <typename Visitor>
void visit(Visitor& v, FiltersSection& s) {
  v.field("use_box_filter", s.c.use_box_filter, "crop to the box below first");
  v.field("box_min", s.c.box.min_corner, "box corner [m], cloud frame");
  v.field("box_max", s.c.box.max_corner, "box corner [m], cloud frame");
  v.field("use_flying_point_filter", s.c.use_flying_point_filter, "remove mixed returns at depth jumps (organized scans)");
  v.field("flying_max_angle_deg", s.c.flying_points.max_angle_deg, "segment-to-ray angle under which a pair is in line [deg]");
  v.field("flying_min_depth_jump", s.c.flying_points.min_depth_jump, "range difference that makes a jump [m]");
  v.field("flying_min_surface_run", s.c.flying_points.min_surface_run,
          "this many in-line pairs in a row with steady steps are a surface seen at a grazing angle, kept (0: off)");
  v.field("flying_surface_max_step_ratio", s.c.flying_points.surface_max_step_ratio,
          "steady steps: consecutive range steps of such a run differ by at most this factor");
  v.field("flying_keep_continued_surfaces", s.c.flying_points.keep_continued_surfaces,
          "keep the farther point of a jump pair when the surface goes on beyond it (the next point within the jump, or two "
          "steady steps): a true return beside an occluding edge");
  v.field("self_filter_bodies", s.c.self_filter.bodies,
          "robot self-filter: points inside these are removed; a list of {shape: box | sphere | capsule | cylinder, "
          "xyz: [m], rpy_deg: [roll, pitch, yaw], half_extents: [m] (box), radius: m, half_length: m (capsule, cylinder: "
          "along the body's z)}");
  v.field("self_filter_in_sensor_frame", s.c.self_filter.frame_is_sensor, "the bodies are in each scan's sensor frame (false: the cloud frame)");
  v.field("self_filter_padding", s.c.self_filter.padding, "every body is inflated by this [m]");
}

template <typename Visitor>
void visit(Visitor& v, MapSection& s) {
  v.field("resolution", s.c.resolution, "cell size [m] (paper: 0.02)");
  v.field("max_range", s.c.max_range, "farther points are not hits; their rays are cut here [m]");
  v.field("prob_hit", s.c.prob_hit, "P(occupied | hit)");
  v.field("prob_miss", s.c.prob_miss, "P(occupied | miss) along a ray");
  v.field("prob_near_miss", s.c.prob_near_miss, "P(occupied | near miss) for crossed cells near the hit");
  v.field("near_miss_radius", s.c.near_miss_radius, "crossed cells this close to the hit are near misses [m]");
  v.field("clamp_min", s.c.clamp_min, "lower probability clamp");
  v.field("clamp_max", s.c.clamp_max, "upper probability clamp");
  v.field("cast_rays", s.c.cast_rays, "free-space updates along each ray");
  v.field("discretize", s.c.discretize, "one ray per distinct end cell, to its centre (OctoMap's discretize; faster for dense scans)");
  v.field("normal_mode", s.c.normal_mode, "ransac (one iteration per update + least squares) | pca");
  v.field("ransac_inlier_distance", s.c.ransac_inlier_distance, "RANSAC inlier distance [m]");
}

template <typename Visitor>
void visit(Visitor& v, GrowingSection& s) {
  v.field("search_radius", s.c.search_radius, "neighbour radius between node centres [m]");
  v.field("neighbourhood_radius", s.c.neighbourhood_radius, "a node's local plane: PCA of node means within this [m]");
  v.field("max_plane_distance", s.c.max_plane_distance, "additive rule: node mean to region plane [m]");
  v.field("max_normal_angle_deg", s.c.max_normal_angle_deg, "additive rule: node to region normal [deg]");
  v.field("flat_node_max_normal_angle_deg", s.c.flat_node_max_normal_angle_deg,
          "... for a node flat enough to seed [deg] (at most max_normal_angle_deg applies)");
  v.field("sparse_refit_surface_variance", s.c.sparse_refit_surface_variance,
          "a sparse node's plane above this surface variance is refit from the neighbours within a cell of it (1/3: never)");
  v.field("seed_max_surface_variance", s.c.seed_max_surface_variance, "seeds are flatter than this (lambda_min / trace)");
  v.field("min_neighbourhood_points", s.c.min_neighbourhood_points, "points within search_radius a node needs to seed or propagate");
  v.field("min_reliable_node_fraction", s.c.min_reliable_node_fraction, "regions mostly of sparse nodes are clutter");
  v.field("min_region_nodes", s.c.min_region_nodes, "smaller regions are dropped (paper: 50-100)");
  v.field("max_thickness_std", s.c.max_thickness_std, "std of the points along the normal [m]");
  v.field("min_ellipse_coverage", s.c.min_ellipse_coverage, "node area / 2-sigma ellipse area");
  v.field("max_curvature", s.c.max_curvature, "regions bending more than this are dropped [1/m]; 0: no test");
  v.field("scan_line_join_distance", s.c.scan_line_join_distance, "coplanar regions, one a strip, this close join [m]; 0: off");
  v.field("scan_line_max_width_std", s.c.scan_line_max_width_std, "a strip: std of its node means across it at most this [m]");
  v.field("line_node_attach_distance", s.c.line_node_attach_distance,
          "nodes on a lone scan line join the coplanar region this close (grid cells) [m]; 0: off");
  v.field("merge_max_angle_deg", s.c.merge_max_angle_deg, "touching regions closer than this merge [deg]");
  v.field("merge_max_distance", s.c.merge_max_distance, "... if each centroid is this close to the other plane [m]");
  v.field("border_refinement_passes", s.c.border_refinement_passes,
          "border nodes move to the touching region whose plane they lie closer to, this many passes; 0: off");
}

template <typename Visitor>
void visit(Visitor& v, PolygonsSection& s) {
  v.field("alpha_radius", s.c.hull.alpha_radius, "alpha-shape radius of the concave hull [m] (2.5 cells)");
  v.field("simplify_tolerance", s.c.hull.simplify_tolerance, "Douglas-Peucker tolerance of the hull [m] (0: off)");
  v.field("concavity_tolerance", s.c.decomposition.concavity_tolerance, "Lien-Amato tau: notches shallower are kept [m]");
  v.field("min_hull_points", s.c.min_hull_points, "regions with fewer node samples get no polygon");
  v.field("alpha_spacing_factor", s.c.hull_alpha_spacing_factor,
          "sparse regions: alpha = this x the mean spacing of their samples, when wider (0: fixed alpha)");
  v.field("node_extent", s.c.hull_node_extent,
          "rim nodes add their points' extent to the hull: x sqrt(3 lambda), <= half a cell, in [0, 1] (0: means only)");
  v.field("shared_edges", s.c.shared_edges.enabled,
          "move boundary vertices of neighbouring regions onto their planes' intersection (off by default)");
  v.field("shared_edge_max_distance", s.c.shared_edges.max_distance,
          "... vertices within this of the line, and within twice it of the neighbour's boundary [m]");
  v.field("shared_edge_min_angle_deg", s.c.shared_edges.min_angle_deg, "... only between planes at least this far apart [deg]");
}

// The city map (`planemap city`): the parameters one tunes per data set; the rest keep the
// library's defaults (city_map.hpp).
template <typename Visitor>
void visit(Visitor& v, CityMapConfig& c) {
  v.field("sensor_height_m", c.ground.sensor_height_m, "sensor height over the ground below it [m]");
  v.field("ground_max_range_m", c.ground.max_range_m, "points farther are never ground [m]");
  v.field("plane_inlier_distance", c.planes.inlier_distance, "epsilon of the random plane extraction [m]");
  v.field("plane_min_inliers", c.planes.min_inliers, "N: a plane needs more inliers than this");
  v.field("plane_seed", c.planes.seed, "seed of the random plane extraction");
  v.field("plane_max_failures", c.planes.max_consecutive_failures, "plane extraction stops after this many failed tries in a row");
  v.field("mean_shift_bandwidth", c.segments.mean_shift.bandwidth, "Mean Shift bandwidth: gaps wider split a plane [m]");
  v.field("min_segment_points", c.segments.min_segment_points, "smaller Mean Shift segments are dropped");
  v.field("ground_plane_inlier_distance", c.ground_planes.inlier_distance, "epsilon of the ground's planes (road vs sidewalk) [m]");
  v.field("ground_bandwidth", c.ground_segments.mean_shift.bandwidth, "Mean Shift bandwidth of the ground [m]");
  v.field("ground_sample_stride", c.ground_sample_stride, "ground planes are found on every n-th ground point");
  v.field("segment_cell_m", c.outline.segment_cell_m, "outline cell on plane segments [m]");
  v.field("ground_cell_m", c.outline.ground_cell_m, "outline cell on the ground [m]");
  v.field("alpha_cells", c.outline.alpha_cells, "concave-hull alpha radius in cells (> 0.71)");
  v.field("concavity_tolerance_m", c.outline.concavity_tolerance_m, "Lien-Amato tau of the convex pieces [m]");
  v.field("merge_max_angle_deg", c.merge.max_angle_deg, "global merge: largest angle between normals [deg]");
  v.field("merge_max_offset_m", c.merge.max_offset_m, "global merge: centroid to plane distance [m]");
  v.field("merge_max_gap_m", c.merge.max_gap_m, "global merge: outlines this close merge [m]");
  v.field("num_threads", c.num_threads, "threads of one scan's update (0: all cores); output is the same");
}

// Navigable space (`planemap navigable`): a wheeled robot's limits and the leaf tests.
template <typename Visitor>
void visit(Visitor& v, NavigableSpaceConfig& c) {
  v.field("resolution", c.map.resolution, "map cell = finest leaf [m]");
  v.field("max_range", c.map.max_range, "farther points are not hits [m]");
  v.field("use_flying_point_filter", c.use_flying_point_filter, "remove mixed returns at depth jumps (organized scans)");
  v.field("flying_max_angle_deg", c.flying_points.max_angle_deg, "segment-to-ray angle under which a pair is in line [deg]");
  v.field("flying_min_depth_jump", c.flying_points.min_depth_jump, "range difference that makes a jump [m]");
  v.field("flying_keep_continued_surfaces", c.flying_points.keep_continued_surfaces,
          "keep the farther point of a jump pair when the surface goes on beyond it (the next point within the jump, or two "
          "steady steps): a true return beside an occluding edge");
  v.field("leaf_levels", c.leaf_levels, "top leaves are 2^leaf_levels cells wide");
  v.field("max_plane_mse", c.max_plane_mse, "sigma of eq. 3: planar leaves have a smaller MSE [m^2]");
  v.field("max_cell_distance", c.max_cell_distance, "planar leaves also have every cell mean this close to the plane [m]");
  v.field("min_leaf_points", c.min_leaf_points, "fewer points: the leaf is sparse");
  v.field("min_leaf_spread", c.min_leaf_spread, "second-direction spread / leaf edge below which a leaf is a line");
  v.field("max_slope_deg", c.max_slope_deg, "steepest drivable surface [deg]");
  v.field("max_step_height", c.max_step_height, "highest step between neighbouring leaves [m]");
  v.field("face_tolerance", c.face_tolerance, "cut polygons meet when they reach the shared face within this [m]");
  v.field("min_space_area", c.min_space_area, "smaller flat spaces are obstacle tops [m^2]");
  v.field("sparse_obstacle_height", c.sparse_obstacle_height, "sparse leaves reaching this high are obstacles [m]");
  v.field("mesh_max_edge", c.mesh_max_edge, "obstacle-mesh triangles with longer edges are dropped [m]");
  v.field("mesh_sparse_max_edge", c.mesh_sparse_max_edge, "points no such triangle holds (far scan lines) are meshed with edges up to this [m]");
  v.field("mesh_sparse_spacing_ratio", c.mesh_sparse_spacing_ratio, "... each edge at most this many times the points' spacing");
  v.field("mesh_min_angle_deg", c.mesh_min_angle_deg, "obstacle-mesh triangles with a smaller angle are dropped [deg]");
  v.field("mesh_boundary_extension", c.mesh_boundary_extension, "the mesh's boundary edges are extended outward by this many cells, lone scan lines get strips as wide");
  v.field("alpha_radius", c.hull.alpha_radius, "alpha radius of each space's boundary [m]");
  v.field("concavity_tolerance", c.decomposition.concavity_tolerance, "Lien-Amato tau of the convex pieces [m]");
  v.field("grid_resolution", c.grid_resolution, "traversability grid cell [m]");
  v.field("robot_height", c.robot_height, "obstacles higher above the ground do not block the grid [m]");
}

// Odometry (`planemap odometry`): the map, the paper's descriptor stage and the ICP refinement.
template <typename Visitor>
void visit(Visitor& v, OdometryConfig& c) {
  v.field("voxel_size", c.voxel_size_m, "map voxel [m] (KISS-ICP: max range / 100; indoors 0.25-0.5)");
  v.field("min_range", c.min_range_m, "nearer points (the vehicle) are dropped [m]");
  v.field("max_range", c.max_range_m, "farther points are dropped [m]");
  v.field("max_points_per_voxel", c.max_points_per_voxel, "bound on the map's points per voxel");
  v.field("frame_cell_ratio", c.frame_cell_ratio, "the scan joins the map downsampled to this fraction of a voxel");
  v.field("source_cell_ratio", c.source_cell_ratio, "ICP registers the scan downsampled to this many voxels");
  v.field("local_map_radius", c.local_map_radius_m, "voxels farther from the sensor are forgotten [m]");
  v.field("max_plane_rms", c.geometry.max_plane_rms_m, "planar voxels: RMS distance to their plane below this [m] (eq. 3)");
  v.field("histogram_bins", c.geometry.histogram_bins, "bins of the normal-pair histogram descriptor (the paper: 1000)");
  v.field("use_descriptors", c.use_descriptors, "run the paper's descriptor matching + RANSAC before ICP");
  v.field("search_radius", c.matching.search_radius_m, "descriptor matches are sought this far from the prediction [m]");
  v.field("max_bhattacharyya", c.matching.max_distance, "largest Bhattacharyya distance of a match (eq. 4)");
  v.field("ratio_test", c.matching.ratio, "best < ratio x second best (1: off)");
  v.field("ransac_inlier_threshold", c.ransac.inlier_threshold_m, "matched centroids closer than this agree [m]");
  v.field("ransac_min_inliers", c.ransac.min_inliers, "fewer inliers: no descriptor correction");
  v.field("point_to_plane", c.icp.point_to_plane, "point-to-plane on planar voxels (false: point-to-point, KISS-ICP)");
  v.field("icp_max_iterations", c.icp.max_iterations, "Gauss-Newton iterations at most per scan");
  v.field("initial_threshold", c.initial_threshold_m, "correspondence sigma before any motion is seen [m]");
  v.field("global_map_cell", c.global_map_cell_m, "cell of the --map-out cloud, one mean point each [m]; 0: none");
  v.field("scan_period", c.scan_period_s, "time between scans, for TUM timestamps [s]");
}

template <typename Visitor>
void visit_sections(Visitor& v, PlanemapConfig& c) {
  v.section("simulation", c.simulation);
  FiltersSection filters{c.regions};
  MapSection map{c.regions.map};
  GrowingSection growing{c.regions.growing};
  PolygonsSection polygons{c.regions};
  v.section("filters", filters);
  v.section("map", map);
  v.section("growing", growing);
  v.section("polygons", polygons);
  v.section("render", c.render);
  v.section("city", c.city);
  v.section("navigable", c.navigable);
  v.section("odometry", c.odometry);
}

// ---- enum <-> text ----
std::string enum_text(SceneKind value) { return std::string(to_string(value)); }
std::string enum_text(SensorKind value) { return std::string(to_string(value)); }
std::string enum_text(ColorBy value) { return value == ColorBy::kLabel ? "label" : "height"; }
std::string enum_text(NormalMode value) { return value == NormalMode::kRansac ? "ransac" : "pca"; }
void enum_parse(const std::string& text, NormalMode& value) {
  if (text == "ransac") value = NormalMode::kRansac;
  else if (text == "pca") value = NormalMode::kPca;
  else throw InvalidArgument("unknown normal_mode '" + text + "' (ransac | pca)");
}
void enum_parse(const std::string& text, SceneKind& value) { value = scene_from_string(text); }
void enum_parse(const std::string& text, SensorKind& value) { value = sensor_from_string(text); }
void enum_parse(const std::string& text, ColorBy& value) {
  if (text == "label") value = ColorBy::kLabel;
  else if (text == "height") value = ColorBy::kHeight;
  else throw InvalidArgument("unknown color_by '" + text + "' (label | height)");
}

template <typename T>
constexpr bool is_enum_v = std::is_enum_v<T>;

// ---- self-filter bodies <-> YAML: {shape, xyz, rpy_deg, half_extents, radius, half_length} ----
constexpr double kDegree = 3.14159265358979323846 / 180.0;

const char* shape_text(ConvexBody::Shape shape) {
  switch (shape) {
    case ConvexBody::Shape::kBox: return "box";
    case ConvexBody::Shape::kSphere: return "sphere";
    case ConvexBody::Shape::kCapsule: return "capsule";
    case ConvexBody::Shape::kCylinder: return "cylinder";
  }
  return "sphere";
}

ConvexBody::Shape shape_parse(const std::string& text) {
  for (const auto shape : {ConvexBody::Shape::kBox, ConvexBody::Shape::kSphere, ConvexBody::Shape::kCapsule, ConvexBody::Shape::kCylinder})
    if (text == shape_text(shape)) return shape;
  throw InvalidArgument("unknown shape '" + text + "' (box | sphere | capsule | cylinder)");
}

Eigen::Vector3d vector3(const YAML::Node& node, const char* key) {
  const YAML::Node value = node[key];
  if (!value) return Eigen::Vector3d::Zero();
  if (!value.IsSequence() || value.size() != 3) throw InvalidArgument(std::string(key) + ": expected a list of 3 numbers");
  return {value[0].as<double>(), value[1].as<double>(), value[2].as<double>()};
}

ConvexBody body_from_yaml(const YAML::Node& node) {
  if (!node.IsMap()) throw InvalidArgument("expected {shape: ..., xyz: [...], ...}");
  for (const auto& entry : node) {
    static const std::set<std::string> keys{"shape", "xyz", "rpy_deg", "half_extents", "radius", "half_length"};
    if (!keys.count(entry.first.as<std::string>())) throw InvalidArgument("unknown key '" + entry.first.as<std::string>() + "'");
  }
  if (!node["shape"]) throw InvalidArgument("shape is missing");
  ConvexBody body;
  body.shape = shape_parse(node["shape"].as<std::string>());
  const Eigen::Vector3d rpy = vector3(node, "rpy_deg") * kDegree;
  body.T_frame_body = Eigen::Translation3d(vector3(node, "xyz")) * Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());
  body.half_extents = vector3(node, "half_extents");
  body.radius = node["radius"] ? node["radius"].as<double>() : 0.0;
  body.half_length = node["half_length"] ? node["half_length"].as<double>() : 0.0;
  return body;
}

std::string number(double value);

std::string body_to_yaml(const ConvexBody& body) {
  const auto list = [](const Eigen::Vector3d& v) { return "[" + number(v.x()) + ", " + number(v.y()) + ", " + number(v.z()) + "]"; };
  const Eigen::Vector3d ypr = body.T_frame_body.rotation().eulerAngles(2, 1, 0) / kDegree;
  return std::string("{shape: ") + shape_text(body.shape) + ", xyz: " + list(body.T_frame_body.translation()) +
         ", rpy_deg: " + list({ypr[2], ypr[1], ypr[0]}) + ", half_extents: " + list(body.half_extents) +
         ", radius: " + number(body.radius) + ", half_length: " + number(body.half_length) + "}";
}

// YAML spells infinity .inf and NaN .nan (yaml-cpp reads neither "inf" nor "nan" as a number); a
// double prints with 10 significant digits.
std::string number(double value) {
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  if (std::isnan(value)) return ".nan";
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

class YamlWriter {
 public:
  template <typename Section>
  void section(const char* name, Section& s) {
    out_ << name << ":\n";
    visit(*this, s);
  }
  template <typename T>
  void field(const char* name, T& value, const char* doc) {
    std::ostringstream text;
    if constexpr (is_enum_v<T>) text << enum_text(value);
    else if constexpr (std::is_same_v<T, Eigen::Vector3d>) text << "[" << number(value.x()) << ", " << number(value.y()) << ", " << number(value.z()) << "]";
    else if constexpr (std::is_same_v<T, std::vector<ConvexBody>>) {
      text << "[";
      for (std::size_t i = 0; i < value.size(); ++i) text << (i ? ", " : "") << body_to_yaml(value[i]);
      text << "]";
    } else if constexpr (std::is_floating_point_v<T>) text << number(value);
    else if constexpr (std::is_same_v<T, bool>) text << (value ? "true" : "false");
    else text << value;
    out_ << "  " << name << ": " << text.str() << "  # " << doc << "\n";
  }
  [[nodiscard]] std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

class YamlReader {
 public:
  YamlReader(const YAML::Node& root, std::string source) : root_(root), source_(std::move(source)) {}

  template <typename Section>
  void section(const char* name, Section& s) {
    known_sections_.insert(name);
    const YAML::Node node = root_[name];
    if (!node) return;
    if (!node.IsMap()) fail(std::string(name) + ": expected a mapping of parameters");
    section_ = name;
    known_keys_.clear();
    visit(*this, s);
    for (const auto& entry : node) {
      const auto key = key_text(entry.first, section_ + ".");
      if (!known_keys_.count(key)) fail(section_ + "." + key + ": unknown parameter (see `planemap config`)");
    }
  }

  template <typename T>
  void field(const char* name, T& value, const char*) {
    known_keys_.insert(name);
    const YAML::Node node = root_[section_][name];
    if (!node) return;
    const std::string where = section_ + "." + name;
    try {
      if constexpr (is_enum_v<T>) enum_parse(node.as<std::string>(), value);
      else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
        if (!node.IsSequence() || node.size() != 3) throw InvalidArgument("expected a list of 3 numbers");
        for (int i = 0; i < 3; ++i) value[i] = node[static_cast<std::size_t>(i)].as<double>();
      } else if constexpr (std::is_same_v<T, std::vector<ConvexBody>>) {
        if (!node.IsSequence()) throw InvalidArgument("expected a list of bodies");
        value.clear();
        for (std::size_t i = 0; i < node.size(); ++i) {
          try {
            value.push_back(body_from_yaml(node[i]));
          } catch (const InvalidArgument& e) {
            throw InvalidArgument("body " + std::to_string(i) + ": " + e.what());
          }
        }
      } else value = node.as<T>();
    } catch (const YAML::Exception&) {
      fail(where + ": expected " + type_name<T>() + ", got '" + (node.IsScalar() ? node.Scalar() : "a non-scalar") + "'");
    } catch (const InvalidArgument& e) {
      fail(where + ": " + e.what());
    }
  }

  void check_sections() const {
    for (const auto& entry : root_) {
      const auto key = key_text(entry.first, "");
      if (!known_sections_.count(key)) fail(key + ": unknown section (see `planemap config`)");
    }
  }

 private:
  template <typename T>
  static std::string type_name() {
    if constexpr (std::is_same_v<T, bool>) return "true or false";
    else if constexpr (std::is_floating_point_v<T>) return "a number";
    else if constexpr (std::is_unsigned_v<T>) return "an unsigned integer";
    else if constexpr (std::is_integral_v<T>) return "an integer";
    else if constexpr (is_enum_v<T>) return "a name";
    else if constexpr (std::is_same_v<T, Eigen::Vector3d>) return "a list of 3 numbers";
    else if constexpr (std::is_same_v<T, std::vector<ConvexBody>>) return "a list of bodies";
    else return "a string";
  }
  [[noreturn]] void fail(const std::string& what) const { throw InputError(source_, what); }

  // A mapping key as text. YAML allows any node as a key (`? [a, b]`, `~`); yaml-cpp's as<string>()
  // then throws its own BadConversion, which is not a planemap error: say what is wrong instead.
  std::string key_text(const YAML::Node& key, const std::string& where) const {
    if (!key.IsScalar()) {
      fail(where + "the key at line " + std::to_string(key.Mark().line + 1) +
           " is not a name (a list, a mapping or null; see `planemap config`)");
    }
    return key.Scalar();
  }

  YAML::Node root_;
  std::string source_;
  std::string section_;
  std::set<std::string> known_sections_;
  std::set<std::string> known_keys_;
};

}  // namespace

std::string to_yaml(const PlanemapConfig& config) {
  YamlWriter writer;
  PlanemapConfig copy = config;
  visit_sections(writer, copy);
  return "# planemap configuration: every parameter with its default. Pass with --config FILE.yaml;\n"
         "# keys left out keep their defaults.\n" + writer.str();
}

PlanemapConfig config_from_yaml(const std::string& text, const std::string& source, const PlanemapConfig& base) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source, std::string("not valid YAML: ") + e.what());
  }
  PlanemapConfig config = base;
  if (!root || root.IsNull()) return config;
  if (!root.IsMap()) throw InputError(source, "expected a mapping of sections (see `planemap config`)");
  YamlReader reader(root, source);
  visit_sections(reader, config);
  reader.check_sections();
  return config;
}

PlanemapConfig load_config(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open config file");
  std::ostringstream text;
  text << in.rdbuf();
  return config_from_yaml(text.str(), file.string());
}

}  // namespace planemap
