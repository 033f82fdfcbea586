#include "planemap/planar_region_pipeline.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>

#include "common/distinct_cells.hpp"
#include "common/flat_table.hpp"
#include "planemap/error.hpp"
#include "planemap/plane_frame.hpp"
#include "planemap/polygon.hpp"
#include "pipeline/shared_edges.hpp"

namespace planemap {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

RegionGrowingConfig growing_config(const PlanarRegionConfig& config) {
  RegionGrowingConfig growing = config.growing;
  growing.resolution = config.map.resolution;
  return growing;
}

// Step 3: what region growing needs from each occupied node with points, into @p nodes. Its memory
// is reused from update to update, with a quarter to spare for the map's growth: a fresh vector of a
// large map's nodes cost a page fault per 4 KB written, 110 of the 135 ms this took for the last
// scan of a 10-scan map.
void surface_nodes(const OccupancyMap& map, std::vector<SurfaceNode>& nodes) {
  nodes.clear();
  if (nodes.capacity() < map.num_surfaces()) nodes.reserve(map.num_surfaces() + map.num_surfaces() / 4);
  // Each record written once, whole: emplace_back() and then the fields wrote most of it twice
  // (its default values first, with a rep stos per node).
  map.for_each_occupied_surface([&](const NodeStatistics& statistics, const std::optional<Eigen::Vector3d>& normal) {
    const bool seen = statistics.view_sum.squaredNorm() > 0.0;
    nodes.push_back(SurfaceNode{.key = statistics.key,
                                .mean = statistics.mean,
                                .covariance = statistics.covariance,
                                .normal = normal.value_or(Eigen::Vector3d::UnitZ()),
                                .num_points = statistics.point_count,
                                .has_normal = normal.has_value(),
                                .to_sensor = seen ? Eigen::Vector3d(statistics.view_sum.normalized()) : Eigen::Vector3d::Zero()});
  });
}

// A node on its region's plane: its mean there, and the node (for its points' extent on the rim).
struct FlatNode {
  Eigen::Vector2d mean;
  const SurfaceNode* node;
};

// The alpha radius for a region's samples on its plane: the configured one, or hull_alpha_spacing_factor
// times their mean spacing where they are sparser (a gap wider than twice the alpha is never
// bridged, and the gaps between a far tread's scan lines are not gaps in the tread). The spacing is
// sqrt(footprint / samples), the footprint counted in cells of four map cells: wide enough to be
// whole across a far tread's scan lines, and it follows an L- or U-shaped region where an ellipse
// would take in what lies between its arms.
double alpha_for(const std::vector<FlatNode>& flat, const PlanarRegionConfig& config) {
  if (config.hull_alpha_spacing_factor <= 0.0 || flat.empty()) return config.hull.alpha_radius;
  const double cell = 4.0 * config.map.resolution, inverse_cell = 1.0 / cell;
  common::DistinctCells cells;
  for (const FlatNode& node : flat) {
    cells.add(static_cast<std::int64_t>(std::floor(node.mean.x() * inverse_cell)), static_cast<std::int64_t>(std::floor(node.mean.y() * inverse_cell)));
  }
  const auto footprint_cells = static_cast<double>(cells.distinct());
  const double spacing = std::sqrt(footprint_cells * cell * cell / static_cast<double>(flat.size()));
  return std::max(config.hull.alpha_radius, config.hull_alpha_spacing_factor * spacing);
}

// How rim nodes give their extent: on the plane of frame, scaled by extent, at most half a cell.
struct RimExtent {
  const geometry::PlaneFrame& frame;
  double extent;
  double resolution;
};

// The half-axes of a node's points on the plane of @p frame: the principal axes of their covariance
// projected on it, each scaled to @p extent sqrt(3 lambda) and to at most half a cell.
std::array<Eigen::Vector2d, 2> in_plane_extent(const SurfaceNode& node, const geometry::PlaneFrame& frame, double extent,
                                                double resolution) {
  if (extent <= 0.0 || node.num_points < 3) return {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  Eigen::Matrix<double, 3, 2> basis;
  basis << frame.u, frame.v;
  const Eigen::Matrix2d covariance = basis.transpose() * node.covariance * basis;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver;
  solver.computeDirect(covariance);
  std::array<Eigen::Vector2d, 2> axes;
  for (int a = 0; a < 2; ++a) {
    const double half = std::min(extent * std::sqrt(3.0 * std::max(solver.eigenvalues()[a], 0.0)), 0.5 * resolution);
    axes[static_cast<std::size_t>(a)] = half * solver.eigenvectors().col(a);
  }
  return axes;
}

// Appends @p node's mean, and on the rim also the four ends of its extent.
void add_samples(const FlatNode& node, bool rim, const RimExtent& rim_extent, std::vector<Eigen::Vector2d>& samples) {
  samples.push_back(node.mean);
  if (!rim) return;
  const auto half_axes = in_plane_extent(*node.node, rim_extent.frame, rim_extent.extent, rim_extent.resolution);
  if (half_axes[0].squaredNorm() + half_axes[1].squaredNorm() == 0.0) return;
  for (const auto& axis : half_axes) {
    samples.push_back(node.mean + axis);
    samples.push_back(node.mean - axis);
  }
}

// The samples of a region's alpha shape: every node's mean, and the ends of its extent for the nodes
// on the rim, next to an empty cell of the region's grid on its plane (cells of the map's
// resolution); every node's when the alpha is under 2.5 cells, the region small or too large for
// the grid. compute_concave_hull triangulates only those its shape needs (most of a dense region's
// interior is left out: the ground's tens of thousands of samples were most of the polygon stage).
std::vector<Eigen::Vector2d> hull_samples(const std::vector<FlatNode>& flat, const RimExtent& rim_extent, double alpha) {
  const double resolution = rim_extent.resolution;
  constexpr std::size_t kMaxGridCells = std::size_t{1} << 24;
  std::vector<Eigen::Vector2d> samples;
  samples.reserve(flat.size() + flat.size() / 2);
  const auto all_rim = [&] {
    for (const FlatNode& node : flat) add_samples(node, true, rim_extent, samples);
    return std::move(samples);
  };
  if (alpha < 2.5 * resolution * (1.0 - 1e-9) || flat.size() < 64) return all_rim();
  Eigen::Vector2d low = flat.front().mean, high = low;
  for (const FlatNode& node : flat) low = low.cwiseMin(node.mean), high = high.cwiseMax(node.mean);
  low.array() -= 2.0 * resolution;
  const auto nx = static_cast<std::size_t>((high.x() - low.x()) / resolution) + 3;
  const auto ny = static_cast<std::size_t>((high.y() - low.y()) / resolution) + 3;
  if (nx * ny > kMaxGridCells) return all_rim();
  const double inverse_resolution = 1.0 / resolution;
  const auto cell_of = [&](const Eigen::Vector2d& q) {  // >= 1 from the grid's edges
    return static_cast<std::size_t>((q.y() - low.y()) * inverse_resolution) * nx + static_cast<std::size_t>((q.x() - low.x()) * inverse_resolution);
  };
  std::vector<char> occupied(nx * ny, 0);
  for (const FlatNode& node : flat) occupied[cell_of(node.mean)] = 1;
  for (const FlatNode& node : flat) {
    const std::size_t c = cell_of(node.mean);
    bool rim = false;
    for (const std::size_t row : {c - nx, c, c + nx}) rim = rim || !(occupied[row - 1] && occupied[row] && occupied[row + 1]);
    add_samples(node, rim, rim_extent, samples);
  }
  return samples;
}

// Step 5a: alpha-shape concave hull of the region's points on its plane; none for too few nodes
// or a degenerate shape.
std::optional<pipeline_detail::FlatPolygon> region_hull(const GrownRegion& region, const std::vector<SurfaceNode>& nodes,
                                                        const PlanarRegionConfig& config) {
  const std::vector<std::int32_t>& members = region.nodes;
  if (static_cast<int>(members.size()) < config.min_hull_points) return std::nullopt;
  const geometry::PlaneFrame frame = geometry::make_plane_frame(region.normal, region.offset, region.centroid);
  std::vector<FlatNode> flat;
  flat.reserve(members.size());
  for (const std::int32_t n : members) {
    const SurfaceNode& node = nodes[static_cast<std::size_t>(n)];
    flat.push_back({frame.to_2d(node.mean), &node});
  }
  geometry::ConcaveHullSettings hull_settings = config.hull;
  hull_settings.alpha_radius = alpha_for(flat, config);
  const RimExtent rim_extent{frame, config.hull_node_extent, config.map.resolution};
  geometry::ConcaveHullResult hull =
      geometry::compute_concave_hull(hull_samples(flat, rim_extent, hull_settings.alpha_radius), hull_settings);
  if (hull.empty()) return std::nullopt;
  return pipeline_detail::FlatPolygon{frame, std::move(hull.components.front())};
}

// Step 5b: the approximate convex decomposition, lifted back to 3D with the boundary.
void add_polygons(PlanarRegion& region, const pipeline_detail::FlatPolygon& flat, const PlanarRegionConfig& config) {
  geometry::PlanePolygons lifted = geometry::lift_with_convex_pieces(flat.frame, flat.polygon, config.decomposition);
  region.area = lifted.area;
  region.boundary = std::move(lifted.polygon.outer);
  region.holes = std::move(lifted.polygon.holes);
  region.convex_polygons = std::move(lifted.convex_pieces);
}

}  // namespace

// Step 1 (Fig. 2's filters): indices of the points that survive NaN, bounding box, self and
// flying-point filters, in input order.
std::vector<std::size_t> planar_region_filter_indices(const PointCloud& cloud, const PlanarRegionConfig& config) {
  std::vector<char> keep(cloud.size(), 0);
  for (const std::size_t i : finite_indices(cloud)) keep[i] = 1;
  const auto intersect = [&](const std::vector<std::size_t>& kept) {
    std::vector<char> mask(cloud.size(), 0);
    for (const std::size_t i : kept) mask[i] = 1;
    for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = static_cast<char>(keep[i] & mask[i]);
  };
  if (config.use_box_filter) intersect(crop_box_indices(cloud, config.box));
  if (!config.self_filter.bodies.empty()) intersect(self_filter_indices(cloud, config.self_filter));
  if (config.use_flying_point_filter && cloud.is_organized()) intersect(flying_point_filter_indices(cloud, config.flying_points));
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) indices.push_back(i);
  return indices;
}

void SharedEdgeSettings::validate() const {
  if (!(max_distance > 0.0 && max_distance <= 1.0)) {
    throw InvalidArgument("planar regions: shared_edges.max_distance must be in (0, 1] m, got " + std::to_string(max_distance));
  }
  if (!(min_angle_deg > 0.0 && min_angle_deg <= 90.0)) {
    throw InvalidArgument("planar regions: shared_edges.min_angle_deg must be in (0, 90] deg, got " + std::to_string(min_angle_deg));
  }
}

void PlanarRegionConfig::validate() const {
  if (use_box_filter) box.validate();
  self_filter.validate();
  flying_points.validate();
  map.validate();
  growing_config(*this).validate();
  if (hull.alpha_radius <= 0.0 || !std::isfinite(hull.alpha_radius)) {
    throw InvalidArgument("planar regions: hull.alpha_radius must be > 0 m, got " + std::to_string(hull.alpha_radius));
  }
  if (min_hull_points < 3) throw InvalidArgument("planar regions: min_hull_points must be >= 3");
  if (!(hull_alpha_spacing_factor >= 0.0) || !std::isfinite(hull_alpha_spacing_factor)) {
    throw InvalidArgument("planar regions: hull_alpha_spacing_factor must be finite and >= 0, got " +
                          std::to_string(hull_alpha_spacing_factor));
  }
  if (!(hull_node_extent >= 0.0 && hull_node_extent <= 1.0)) {
    throw InvalidArgument("planar regions: hull_node_extent must be in [0, 1], got " + std::to_string(hull_node_extent));
  }
  shared_edges.validate();
}

PlanarRegionPipeline::PlanarRegionPipeline(const PlanarRegionConfig& config)
    : config_((config.validate(), config)), map_(config.map), grower_(growing_config(config)) {}

PlanarRegionResult PlanarRegionPipeline::update(const PointCloud& cloud, const Eigen::Isometry3d& T_map_cloud) {
  cloud.check_consistent();
  PlanarRegionResult result;
  result.document.frame = "map";
  result.labels.assign(cloud.size(), -1);
  const auto start = Clock::now();
  auto& timings = result.document.timings_ms;

  // 1. Filters.
  auto stage = Clock::now();
  const std::vector<std::size_t> kept = planar_region_filter_indices(cloud, config_);
  timings["filter"] = ms_since(stage);

  // 2. Occupancy map: hits, misses and near misses along each ray from the sensor.
  stage = Clock::now();
  const MapFrameScan scan = to_map_frame(cloud, kept, T_map_cloud, config_.map.resolution, "planar regions");
  const std::vector<Eigen::Vector3f>& points_map = scan.points;
  if (!points_map.empty()) (void)map_.insert(points_map, scan.sensor.cast<float>());
  timings["map"] = ms_since(stage);

  // 3. Surface per node (the map keeps RANSAC / PCA normals up to date as it inserts).
  stage = Clock::now();
  surface_nodes(map_, surface_nodes_);
  const std::vector<SurfaceNode>& nodes = surface_nodes_;
  timings["normals"] = ms_since(stage);

  // 4. Node propagation (Algorithm 1), incremental.
  stage = Clock::now();
  const std::vector<GrownRegion>& grown = grower_.update(nodes);
  timings["segment"] = ms_since(stage);

  // 5. Polygons from the node means (and the rim nodes' extents): inside the observed surface, and
  //    the same whether the cells were filled by this scan or by earlier ones; optionally the edges
  //    neighbours share refined onto their planes' intersection, then the convex pieces.
  stage = Clock::now();
  std::vector<const GrownRegion*> hulled;
  std::vector<pipeline_detail::FlatPolygon> hulls;
  for (const GrownRegion& grown_region : grown) {
    if (auto hull = region_hull(grown_region, nodes, config_)) hulled.push_back(&grown_region), hulls.push_back(std::move(*hull));
  }
  (void)pipeline_detail::refine_shared_edges(hulls, config_.shared_edges);
  common::FlatTable<std::int32_t> region_of_key;  // the cells of the regions that got a polygon
  region_of_key.reset(nodes.size());
  for (std::size_t h = 0; h < hulls.size(); ++h) {
    const GrownRegion& grown_region = *hulled[h];
    PlanarRegion region;
    region.id = grown_region.id;
    region.normal = grown_region.normal;
    region.offset = grown_region.offset;
    region.centroid = grown_region.centroid;
    region.num_points = grown_region.num_points;
    add_polygons(region, hulls[h], config_);
    if (region.boundary.empty()) continue;
    for (const std::int32_t n : grown_region.nodes) (void)region_of_key.try_emplace(common::pack_key(nodes[static_cast<std::size_t>(n)].key), region.id);
    result.document.regions.push_back(std::move(region));
  }
  timings["polygons"] = ms_since(stage);

  // Labels: each kept point takes the region of its cell, if that region made it into the output.
  // Successive points of a scan line mostly share a cell: one lookup per run.
  std::uint64_t last_key = ~std::uint64_t{0};
  std::int32_t last_label = -1;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const std::uint64_t key = common::pack_key(map_.key_at(points_map[k].cast<double>()));
    if (key != last_key) {
      const std::int32_t* label = region_of_key.find(key);
      last_key = key;
      last_label = label == nullptr ? -1 : *label;
    }
    result.labels[kept[k]] = last_label;
  }
  timings["total"] = ms_since(start);
  return result;
}

PlanarRegionSequenceResult update_sequence(PlanarRegionPipeline& pipeline, const std::vector<PointCloud>& clouds,
                                           const std::vector<Eigen::Isometry3d>& T_map_clouds,
                                           const std::function<void()>& after_each) {
  if (!T_map_clouds.empty() && T_map_clouds.size() != clouds.size()) {
    throw InvalidArgument("planar regions: " + std::to_string(T_map_clouds.size()) + " poses for " +
                          std::to_string(clouds.size()) + " clouds (give one per cloud, or none)");
  }
  PlanarRegionSequenceResult sequence;
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    sequence.last = pipeline.update(clouds[i], T_map_clouds.empty() ? Eigen::Isometry3d::Identity() : T_map_clouds[i]);
    sequence.labels.insert(sequence.labels.end(), sequence.last.labels.begin(), sequence.last.labels.end());
    if (after_each) after_each();
  }
  return sequence;
}

}  // namespace planemap
