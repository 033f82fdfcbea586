// Node propagation, Algorithm 1 of "Detecting Usable Planar Regions for Legged Robot Locomotion":
// seeds -> radius neighbours -> additive rule -> PCA -> StdDevThreshold -> EllipsoidalThreshold ->
// MergeRegions, with the paper's incremental update of existing regions.

#include "planemap/region_growing.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <utility>
#include <string>

#include "common/distinct_cells.hpp"
#include "common/flat_table.hpp"
#include "common/smallest_eigenpair.hpp"
#include "regions/neighbour_table.hpp"
#include "planemap/error.hpp"

namespace planemap {
namespace {

constexpr double kPi = 3.14159265358979323846;

using common::pack_key;
using regions_detail::group_by_key_in_parent_runs;
using regions_detail::KeyGroups;
using regions_detail::neighbour_offsets;
using regions_detail::NeighbourTable;

// The largest squared offset [cells^2] of a stencil of @p radius: its offsets are those with
// d2 <= this.
int max_squared_offset(double radius, double resolution) {
  int max_d2 = 0;
  for (const auto& offset : neighbour_offsets(radius, resolution)) max_d2 = std::max(max_d2, offset.squaredNorm());
  return max_d2;
}

// What the index builders and the neighbour loops read of each node, packed: the key, the mean and
// point count (32 bytes a node instead of a whole SurfaceNode's 168, so that a neighbourhood's reads
// stay in cache) and the normal, copied in one pass over the nodes rather than one per reader.
struct PackedNodes {
  std::vector<Eigen::Vector3i> keys;
  std::vector<Eigen::Vector4d> hot;  // mean, point count
  std::vector<Eigen::Vector3d> normals;
  explicit PackedNodes(const std::vector<SurfaceNode>& nodes) : keys(nodes.size()), hot(nodes.size()), normals(nodes.size()) {
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      keys[i] = nodes[i].key;
      hot[i] << nodes[i].mean, static_cast<double>(nodes[i].num_points);
      normals[i] = nodes[i].normal;
    }
  }
};

// Point-weighted first and second moments of node means about a fixed reference point: enough for
// the PCA of any union of nodes, and summable. Doubles keep the cancellation in sum_outer / count -
// mean mean^T below 1e-13 m^2 for maps within kilometres of the reference, far under the 1e-6 m^2
// variances that matter here.
struct Moments {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;  // sum_outer, upper triangle
  double count = 0.0;

  void add(const Eigen::Vector3d& relative_mean, double points) {
    const Eigen::Vector3d w = points * relative_mean;
    sum += w;
    xx += w.x() * relative_mean.x();
    xy += w.x() * relative_mean.y();
    xz += w.x() * relative_mean.z();
    yy += w.y() * relative_mean.y();
    yz += w.y() * relative_mean.z();
    zz += w.z() * relative_mean.z();
    count += points;
  }
  void add(const Moments& other) {
    sum += other.sum;
    xx += other.xx, xy += other.xy, xz += other.xz, yy += other.yy, yz += other.yz, zz += other.zz;
    count += other.count;
  }
  /// Covariance of the weighted means (count > 0).
  [[nodiscard]] Eigen::Matrix3d covariance() const {
    const double inverse_count = 1.0 / count;  // a multiplication per entry, not a division: one per local surface
    const Eigen::Vector3d mean = sum * inverse_count;
    Eigen::Matrix3d c;
    c << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return c * inverse_count - mean * mean.transpose();
  }
};

// Nodes grouped by the cell of twice the node size that holds them. The wide neighbourhood of a
// sparse node (8-12 cm: hundreds of node cells, most of them empty) is visited as 33 of these, and
// each cell keeps the moments of its nodes so that a wide local plane costs 33 additions.
class CoarseCells {
 public:
  // The nodes grouped by coarse cell, each cell's moments, its neighbour list.
  /// @p reach: the sparse stencil's radius in coarse cells.
  CoarseCells(const PackedNodes& nodes, double reach) {
    const std::size_t num_nodes = nodes.keys.size();
    if (num_nodes > 0) reference_ = nodes.hot.front().head<3>();
    std::vector<Eigen::Vector3i> coarse_keys(num_nodes);
    for (std::size_t i = 0; i < num_nodes; ++i) coarse_keys[i] = coarse(nodes.keys[i]);
    // The map lists its nodes block by block, and its 8^3-cell blocks hold 4^3 coarse cells.
    KeyGroups cells = group_by_key_in_parent_runs(coarse_keys, 2);
    moments_.resize(cells.keys.size());
    for (std::size_t i = 0; i < num_nodes; ++i)
      moments_[static_cast<std::size_t>(cells.group_of[i])].add(nodes.hot[i].head<3>() - reference_, nodes.hot[i].w());
    around_.emplace(cells.keys, reach);
    cell_of_ = std::move(cells.group_of);
    begin_ = std::move(cells.first);
    order_ = std::move(cells.order);
  }

  static Eigen::Vector3i coarse(const Eigen::Vector3i& key) { return {key.x() >> 1, key.y() >> 1, key.z() >> 1}; }

  /// Index of the coarse cell holding @p node.
  [[nodiscard]] std::int32_t cell(std::int32_t node) const { return cell_of_[static_cast<std::size_t>(node)]; }
  [[nodiscard]] std::size_t num_cells() const noexcept { return moments_.size(); }
  /// The point the moments are taken about.
  [[nodiscard]] const Eigen::Vector3d& reference() const noexcept { return reference_; }

  /// Calls @p visit with every node in the coarse cell of @p node and the cells within the reach around it.
  template <class Visit>
  void for_each_node(std::int32_t node, Visit&& visit) const {
    for_each_cell(node, [&](std::int32_t c) { for_each_node_of(c, visit); });
  }
  /// Calls @p visit with the coarse cell of @p node and each cell within the reach around it.
  template <class Visit>
  void for_each_cell(std::int32_t node, Visit&& visit) const {
    const std::int32_t centre = cell(node);
    visit(centre);
    around_->for_each(static_cast<std::size_t>(centre), std::numeric_limits<int>::max(), visit);
  }
  /// Calls @p visit with every node of coarse cell @p cell.
  template <class Visit>
  void for_each_node_of(std::int32_t cell, Visit&& visit) const {
    const auto c = static_cast<std::size_t>(cell);
    for (std::int32_t k = begin_[c]; k < begin_[c + 1]; ++k) visit(order_[static_cast<std::size_t>(k)]);
  }

  /// Moments of all nodes in the coarse cell of @p node and the cells within the reach around it.
  [[nodiscard]] Moments moments_around(std::int32_t node) const {
    const std::int32_t centre = cell(node);
    Moments total = moments_[static_cast<std::size_t>(centre)];
    around_->for_each(static_cast<std::size_t>(centre), std::numeric_limits<int>::max(),
                      [&](std::int32_t c) { total.add(moments_[static_cast<std::size_t>(c)]); });
    return total;
  }

 private:
  Eigen::Vector3d reference_ = Eigen::Vector3d::Zero();
  std::vector<std::int32_t> order_;  // node indices sorted by coarse cell
  std::vector<std::int32_t> begin_;  // per coarse cell, its first position in order_
  std::vector<Moments> moments_;     // per coarse cell, of its nodes' means about reference_
  std::vector<std::int32_t> cell_of_;  // per node, its coarse cell
  std::optional<NeighbourTable> around_;  // per coarse cell, the cells within the reach
};

// Sums of the points of many nodes, relative to a reference point for numerical conditioning; the
// symmetric ones kept as their six distinct entries.
struct PlaneSums {
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  Moments means;  // of the node means, point-weighted: their count is the region's points
  std::array<double, 6> covariance{};  // of the points within each node, point-weighted: xx xy xz yy yz zz
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d view_sum = Eigen::Vector3d::Zero();  // point-weighted directions toward the sensor
  int nodes = 0;

  [[nodiscard]] double count() const noexcept { return means.count; }
  void add(const SurfaceNode& node) {
    add_mean(node.mean, node.num_points);
    add_within(node);
  }
  /// The node's mean and point count: all that the plane itself needs.
  void add_mean(const Eigen::Vector3d& mean, double points) {
    if (nodes == 0) reference = mean;
    means.add(mean - reference, points);
    ++nodes;
  }
  /// The rest of add(): the spread within the node and the sensor side. Summed in the same order
  /// as add_mean, later, they are the same sums.
  void add_within(const SurfaceNode& node) {
    const double n = node.num_points;
    const Eigen::Matrix3d& c = node.covariance;
    covariance[0] += n * c(0, 0), covariance[1] += n * c(0, 1), covariance[2] += n * c(0, 2);
    covariance[3] += n * c(1, 1), covariance[4] += n * c(1, 2), covariance[5] += n * c(2, 2);
    if (node.has_normal) normal_sum += node.normal;  // sensor-facing; a node without one has no say
    view_sum += n * node.to_sensor;
  }
  /// The points' spread within their nodes, averaged: sum of n C over the points.
  [[nodiscard]] Eigen::Matrix3d within_nodes() const {
    Eigen::Matrix3d c;
    c << covariance[0], covariance[1], covariance[2], covariance[1], covariance[3], covariance[4], covariance[2], covariance[4], covariance[5];
    return c / means.count;
  }
};

// PCA of the region's points (the paper's "recompute normals and standard deviation vectors").
struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_devs = Eigen::Vector3d::Zero();  // largest first
};

// The plane is the PCA of the point-weighted node means: a mean averages its node's range noise,
// and a node on the region's edge that also holds a few points of the riser or side below moves
// its mean by a fraction of a cell instead of tilting the plane with its whole spread. The spread
// along the normal (the StdDevThreshold's thickness) still counts every point.
PlaneFit fit_plane(const PlaneSums& sums) {
  PlaneFit fit;
  if (sums.count() <= 0.0) return fit;
  const Eigen::Vector3d mean = sums.means.sum / sums.count();
  const Eigen::Matrix3d mean_spread = sums.means.covariance();
  const common::SmallestEigenpair eigen = common::smallest_eigenpair(mean_spread);
  const Eigen::Vector3d eigenvalues = eigen.values.cwiseMax(0.0);  // ascending
  fit.normal = eigen.vector;
  // Orient toward the sensor: by the points' view directions; by the node normals (which face the
  // sensor) where those are unknown. Most nodes of a sparse surface have no normal yet.
  const Eigen::Vector3d& sensor_side = sums.view_sum.squaredNorm() > 0.0 ? sums.view_sum : sums.normal_sum;
  if (fit.normal.dot(sensor_side) < 0.0) fit.normal = -fit.normal;
  fit.centroid = sums.reference + mean;
  fit.offset = fit.normal.dot(fit.centroid);
  const double thickness = fit.normal.dot((mean_spread + sums.within_nodes()) * fit.normal);
  fit.std_devs = {std::sqrt(eigenvalues[2]), std::sqrt(eigenvalues[1]), std::sqrt(std::max(thickness, 0.0))};
  return fit;
}

struct Plane {
  Eigen::Vector3d normal;
  double offset;
};



// The surface around a node: PCA of the means of the node and its radius neighbours, weighted by
// their point counts. With range noise comparable to the cell size (1 cm noise, 2 cm cells) a single
// cell's normal is noise; node means average the noise away, so seeds and the additive rule use this.
struct LocalSurface {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double surface_variance = 1.0;
  bool reliable = false;  // enough points, spread in two directions: a plane is defined
  bool sparse = false;    // the close neighbourhood was too thin: grows over the sparse coarse stencil
  bool flat = false;      // reliable from the close neighbourhood and flat enough to seed: its normal is trusted
};

// The local surface of point-weighted node means with moments @p m: the normal of least spread,
// turned toward @p sensor_side (the centre node's own normal, which faces the sensor).
LocalSurface local_surface(const Moments& m, const Eigen::Vector3d& sensor_side, const RegionGrowingConfig& config) {
  if (m.count < config.min_neighbourhood_points) return {};  // too few points for a plane: no solve
  const double min_spread = 0.4 * config.resolution;
  const Eigen::Matrix3d covariance = m.covariance();
  // A plane needs lambda_1 >= min_spread^2, and then the sum of the principal 2x2 minors
  // (l0 l1 + l0 l2 + l1 l2) is >= l1 l2 >= min_spread^2 trace / 3. Points along a line (one scan line
  // through the neighbourhood, most sparse nodes) fail this without the solve; half the bound leaves
  // room for rounding, so the solve still decides every case near it.
  const double minors = covariance(0, 0) * covariance(1, 1) - covariance(0, 1) * covariance(0, 1) +
                        covariance(0, 0) * covariance(2, 2) - covariance(0, 2) * covariance(0, 2) +
                        covariance(1, 1) * covariance(2, 2) - covariance(1, 2) * covariance(1, 2);
  if (minors < 0.5 * min_spread * min_spread * covariance.trace() / 3.0) return {};  // unreliable: its normal is never used
  const common::SmallestEigenpair eigen = common::smallest_eigenpair(covariance);
  const Eigen::Vector3d eigenvalues = eigen.values.cwiseMax(0.0);
  LocalSurface surface;
  surface.normal = eigen.vector;
  if (surface.normal.dot(sensor_side) < 0.0) surface.normal = -surface.normal;
  const double trace = eigenvalues.sum();
  surface.surface_variance = trace > 0.0 ? eigenvalues[0] / trace : 1.0;
  surface.reliable = eigenvalues[1] >= min_spread * min_spread;
  return surface;
}

// The neighbourhoods of region growing: node cells within the close radius, the search radius and
// the 26 adjacent cells (as squared offsets into the neighbour table, which reaches the widest of
// them), and for sparse nodes the coarse cells within two coarse cells (4 node cells) of the node's own.
struct Stencils {
  int close_d2, search_d2, adjacent_d2 = 3;
  double table_radius;  // [cells]
  double sparse_coarse_reach = 2.0;  // [coarse cells]: 4 node cells
  explicit Stencils(const RegionGrowingConfig& config)
      : close_d2(max_squared_offset(config.neighbourhood_radius, config.resolution)),
        search_d2(max_squared_offset(config.search_radius, config.resolution)),
        table_radius(std::max({config.neighbourhood_radius, config.search_radius, std::sqrt(3.0) * config.resolution}) / config.resolution) {}
};

// Each node's local surface from its close neighbourhood; where that holds too few points or only a
// line of them (far surfaces seen between a spinning LIDAR's scan lines), from the search radius,
// then from the sparse coarse stencil, so that sparse surfaces can still seed and propagate.
std::vector<LocalSurface> local_surfaces(const PackedNodes& nodes, const NeighbourTable& table, const CoarseCells& coarse,
                                         const Stencils& stencils, const RegionGrowingConfig& config) {
  const std::vector<Eigen::Vector4d>& hot = nodes.hot;
  std::vector<LocalSurface> surfaces(hot.size());
  // Moments about the centre node's mean: well conditioned whatever the map's extent.
  const auto within = [&](std::size_t i, int max_d2) {
    const Eigen::Vector3d centre = hot[i].head<3>();
    Moments m;
    m.add(Eigen::Vector3d::Zero(), hot[i].w());
    table.for_each(i, max_d2, [&](std::int32_t j) {
      const Eigen::Vector4d& node = hot[static_cast<std::size_t>(j)];
      m.add(node.head<3>() - centre, node.w());
    });
    return local_surface(m, nodes.normals[i], config);
  };
  // A sparse node's wide plane with a high surface variance holds two surfaces (beside a far tread,
  // its riser or the nosing: such planes lean ~38 deg): refit it from the neighbours within a cell of
  // that plane through the node, at most twice while it stays that poor.
  const auto refit_poor_plane = [&](std::size_t i) {
    for (int pass = 0; pass < 2 && surfaces[i].reliable && surfaces[i].surface_variance > config.sparse_refit_surface_variance; ++pass) {
      const Eigen::Vector3d centre = hot[i].head<3>(), normal = surfaces[i].normal;
      Moments m;
      coarse.for_each_node(static_cast<std::int32_t>(i), [&](std::int32_t j) {
        const Eigen::Vector4d& node = hot[static_cast<std::size_t>(j)];
        if (std::abs(normal.dot(node.head<3>() - centre)) <= config.resolution) m.add(node.head<3>() - centre, node.w());
      });
      const LocalSurface refit = local_surface(m, normal, config);
      if (!refit.reliable) return;
      surfaces[i] = refit;
      surfaces[i].sparse = true;
    }
  };
  // Whether the search radius holds fewer points than a plane needs, counted as `within` counts
  // them: then so does the close radius inside it (point counts are integers, so the sums are
  // exact), and both would be solved in vain. The far ground's lone scan-line nodes are most of
  // the nodes that reach the coarse stencil (35,839 of 36,061 on a head-LIDAR scan). Only lists
  // shorter than that are counted: the map's nodes hold a point each, so a longer list has enough.
  const auto too_few_within_search = [&](std::size_t i) {
    if (table.size(i) >= config.min_neighbourhood_points) return false;
    double count = hot[i].w();
    table.for_each(i, stencils.search_d2, [&](std::int32_t j) { count += hot[static_cast<std::size_t>(j)].w(); });
    return count < config.min_neighbourhood_points;
  };
  // The wide surface is the same for every node of a coarse cell (up to orientation): once per cell.
  std::vector<LocalSurface> wide(coarse.num_cells());
  std::vector<char> wide_done(coarse.num_cells(), 0);
  for (std::size_t i = 0; i < hot.size(); ++i) {
    if (hot[i].w() == 0.0) continue;
    if (!too_few_within_search(i)) {
      surfaces[i] = within(i, stencils.close_d2);
      if (surfaces[i].reliable) {
        surfaces[i].flat = surfaces[i].surface_variance < config.seed_max_surface_variance;
        continue;
      }
      surfaces[i] = within(i, stencils.search_d2);
      if (surfaces[i].reliable) {
        surfaces[i].sparse = true;
        refit_poor_plane(i);
        continue;
      }
    }
    const auto c = static_cast<std::size_t>(coarse.cell(static_cast<std::int32_t>(i)));
    if (!wide_done[c]) {
      wide[c] = local_surface(coarse.moments_around(static_cast<std::int32_t>(i)), Eigen::Vector3d::Zero(), config);
      wide_done[c] = 1;
    }
    surfaces[i] = wide[c];
    if (surfaces[i].normal.dot(nodes.normals[i]) < 0.0) surfaces[i].normal = -surfaces[i].normal;
    surfaces[i].sparse = true;
    if (surfaces[i].reliable) refit_poor_plane(i);
  }
  return surfaces;
}

// Cosines of the additive rule's angles: for any reliable node, and for a flat one.
struct NormalLimits {
  double min_cos, flat_min_cos;
  explicit NormalLimits(const RegionGrowingConfig& config)
      : min_cos(std::cos(config.max_normal_angle_deg * kPi / 180.0)),
        flat_min_cos(std::cos(std::min(config.flat_node_max_normal_angle_deg, config.max_normal_angle_deg) * kPi / 180.0)) {}
};

// The additive rule: orthogonal distance of the node's mean to the region plane, then the angle
// between the node's normal and the plane's. A node with too few points for a trustworthy normal
// joins on distance alone (its few points still belong to the surface) but does not propagate. A
// flat node's normal is good to a few degrees, so it must agree more closely: the top of a block
// tilted 15 deg crosses its flat neighbour's plane within max_plane_distance over an 11 cm band,
// and its nodes' normals pass 20 deg.
bool passes_additive_rule(const Eigen::Vector3d& mean, const LocalSurface& surface, const Plane& plane, double max_distance,
                          const NormalLimits& limits) {
  if (std::abs(plane.normal.dot(mean) - plane.offset) > max_distance) return false;
  return !surface.reliable || std::abs(surface.normal.dot(plane.normal)) >= (surface.flat ? limits.flat_min_cos : limits.min_cos);
}

// A region while it grows: its nodes, the running sums and the plane the additive rule tests against.
struct WorkingRegion {
  std::int32_t id = -1;  // -1 until a new region survives and is numbered
  std::vector<std::int32_t> nodes;
  PlaneSums sums;
  Plane plane{Eigen::Vector3d::UnitZ(), 0.0};
  PlaneFit fit;
  bool merged = false;  // took in another region after its thresholds: its interior fit is stale
  double line_spacing = 0.0;  // joined from scan-line strips up to this far apart [m]: its footprint's scale
};

// State of one update: the node index, the neighbour stencil and the region of each node.
class Growth {
 public:
  Growth(const std::vector<SurfaceNode>& nodes, const RegionGrowingConfig& config)
      : nodes_(nodes), config_(config), stencils_(config), packed_(nodes), coarse_(packed_, stencils_.sparse_coarse_reach),
        neighbours_(packed_.keys, stencils_.table_radius), normal_limits_(config), label_(nodes.size(), -1),
        surfaces_(local_surfaces(packed_, neighbours_, coarse_, stencils_, config)) {
    // Only the local surfaces read the normals; the keys stay for the regions' key lists (12 bytes a
    // node there instead of a SurfaceNode's 168).
    std::vector<Eigen::Vector3d>().swap(packed_.normals);
  }

  std::vector<WorkingRegion> regions;

  /// Adds @p node to @p region while regions grow: its mean and count from the packed copy, which the
  /// additive rule has just read; the rest of its sums waits for finish_growth(). Growth's plane
  /// needs only the means (its normal's sign, which the rest would fix, is not used while growing),
  /// and reading each joining node's whole SurfaceNode here was a cache miss in the loop's chain.
  void add(int region, std::int32_t node) {
    label_[static_cast<std::size_t>(node)] = region;
    WorkingRegion& r = regions[static_cast<std::size_t>(region)];
    r.nodes.push_back(node);
    const Eigen::Vector4d& hot = packed_.hot[static_cast<std::size_t>(node)];
    r.sums.add_mean(hot.head<3>(), hot.w());
  }
  /// Completes the sums of every region after growing, over its nodes in the order they joined:
  /// before anything reads a fit's normal sign or thickness (joining, thresholds, merging).
  void finish_growth() {
    // The nodes joined in growth order, scattered over the node array: each one's record (its
    // covariance, normal and view direction: three cache lines) is fetched a few nodes ahead.
    constexpr std::size_t kAhead = 8;
    for (WorkingRegion& r : regions) {
      const std::size_t n = r.nodes.size();
      for (std::size_t k = 0; k < n; ++k) {
        if (k + kAhead < n) {
          const auto* ahead = reinterpret_cast<const char*>(&nodes_[static_cast<std::size_t>(r.nodes[k + kAhead])]);
          for (std::size_t line = 0; line < sizeof(SurfaceNode); line += 64) __builtin_prefetch(ahead + line);
          __builtin_prefetch(ahead + sizeof(SurfaceNode) - 1);  // the record's last line, when it straddles one more
        }
        r.sums.add_within(nodes_[static_cast<std::size_t>(r.nodes[k])]);
      }
    }
  }

  /// Makes @p node a member of @p region that shapes its polygons and labels but not its plane (no
  /// sums), and is not kept for the next update.
  void attach(int region, std::int32_t node) {
    if (attached_.empty()) attached_.assign(label_.size(), 0);
    attached_[static_cast<std::size_t>(node)] = 1;
    label_[static_cast<std::size_t>(node)] = region;
    regions[static_cast<std::size_t>(region)].nodes.push_back(node);
  }
  [[nodiscard]] bool attached(std::int32_t node) const { return !attached_.empty() && attached_[static_cast<std::size_t>(node)] != 0; }
  /// Neighbours of @p node within the search radius whose means lie within max_plane_distance of @p plane.
  [[nodiscard]] int neighbours_on(const Plane& plane, std::int32_t node) const {
    int on = 0;
    neighbours_.for_each(static_cast<std::size_t>(node), stencils_.search_d2, [&](std::int32_t j) {
      on += std::abs(plane.normal.dot(packed_.hot[static_cast<std::size_t>(j)].head<3>()) - plane.offset) <= config_.max_plane_distance ? 1 : 0;
    });
    return on;
  }
  [[nodiscard]] const Eigen::Vector3i& key(std::int32_t node) const { return packed_.keys[static_cast<std::size_t>(node)]; }
  [[nodiscard]] bool has_points(std::int32_t node) const { return packed_.hot[static_cast<std::size_t>(node)].w() > 0.0; }
  [[nodiscard]] bool free(std::int32_t node) const { return label_[static_cast<std::size_t>(node)] < 0; }
  [[nodiscard]] bool accepts(const Plane& plane, std::int32_t node) const {
    return passes_additive_rule(packed_.hot[static_cast<std::size_t>(node)].head<3>(), surfaces_[static_cast<std::size_t>(node)], plane,
                                config_.max_plane_distance, normal_limits_);
  }
  [[nodiscard]] bool reliable(std::int32_t node) const { return surfaces_[static_cast<std::size_t>(node)].reliable; }
  [[nodiscard]] std::size_t count_reliable(const std::vector<std::int32_t>& members) const {
    std::size_t n = 0;
    for (const std::int32_t node : members) n += reliable(node) ? 1U : 0U;
    return n;
  }
  [[nodiscard]] bool can_seed(std::int32_t node) const {
    return reliable(node) && surfaces_[static_cast<std::size_t>(node)].surface_variance < config_.seed_max_surface_variance;
  }
  /// Node at @p key, -1 for none (only the incremental update asks: the index is built then).
  [[nodiscard]] std::int32_t find(const Eigen::Vector3i& key) {
    if (index_.empty() && !nodes_.empty()) {
      index_.reset(nodes_.size());
      for (std::size_t i = 0; i < nodes_.size(); ++i) (void)index_.try_emplace(pack_key(nodes_[i].key), static_cast<std::int32_t>(i));
    }
    const std::int32_t* node = index_.find(pack_key(key));
    return node == nullptr ? -1 : *node;
  }
  [[nodiscard]] double flatness(std::int32_t node) const { return surfaces_[static_cast<std::size_t>(node)].surface_variance; }
  [[nodiscard]] const std::vector<std::int32_t>& labels() const { return label_; }

  // FindNeighborNodes + GrowRegion: breadth-first over radius neighbours that pass the additive
  // rule, refitting the plane as the region grows so that it follows the whole surface.
  void grow(int region) {
    refit(region);
    WorkingRegion& r = regions[static_cast<std::size_t>(region)];
    std::vector<std::int32_t> frontier = r.nodes;
    int added = 0;
    for (std::size_t next = 0; next < frontier.size(); ++next) {
      const std::int32_t from = frontier[next];
      const auto visit = [&](std::int32_t j) {
        const int other = label_[static_cast<std::size_t>(j)];
        if (other >= 0) {
          // For MergeRegions; a frontier usually meets the same neighbour many times in a row.
          const std::pair<int, int> contact = std::minmax(region, other);
          if (other != region && (contacts_.empty() || contacts_.back() != contact)) contacts_.push_back(contact);
          return;
        }
        if (!accepts(regions[static_cast<std::size_t>(region)].plane, j)) return;
        add(region, j);
        if (reliable(j)) frontier.push_back(j);
        if (++added % config_.refit_interval == 0) refit(region);
      };
      if (surfaces_[static_cast<std::size_t>(from)].sparse) {
        // A sparse surface: its scan lines lie further apart than the search radius. Every node of
        // a coarse cell has the same coarse neighbours, so the region visits them once per cell.
        int& expanded_by = expanded_by_[static_cast<std::size_t>(coarse_.cell(from))];
        if (expanded_by == region) continue;
        expanded_by = region;
        // A cell whose nodes all joined this region has nothing left to add or to meet (while
        // regions grow, a node's label only goes from free to a region): it is not visited again.
        coarse_.for_each_cell(from, [&](std::int32_t c) {
          int& settled_by = settled_by_[static_cast<std::size_t>(c)];
          if (settled_by == region) return;
          bool all_in = true;
          coarse_.for_each_node_of(c, [&](std::int32_t j) {
            visit(j);
            all_in = all_in && label_[static_cast<std::size_t>(j)] == region;
          });
          if (all_in) settled_by = region;
        });
        continue;
      }
      // Only the neighbours not yet in this region are visited (three in four are in it): only a
      // visit changes a label, and only the visited node's.
      neighbours_.for_each_kept(
          static_cast<std::size_t>(from),
          [&](std::int32_t j, int d2) { return static_cast<bool>(static_cast<int>(label_[static_cast<std::size_t>(j)] != region) & static_cast<int>(d2 <= stencils_.search_d2)); },
          visit);
    }
    refit(region);
  }

  // The region's own PCA plane, once its points define one; until then (a seed of a few sparse
  // points) the plane stays the seed's local surface.
  void refit(int region) {
    WorkingRegion& r = regions[static_cast<std::size_t>(region)];
    r.fit = fit_plane(r.sums);
    const double min_spread = 0.4 * config_.resolution;
    if (r.sums.count() >= config_.min_neighbourhood_points && r.fit.std_devs[1] >= min_spread) r.plane = {r.fit.normal, r.fit.offset};
  }

  /// Starts a region at @p seed with the seed's local surface as its plane.
  void seed(int region, std::int32_t node) {
    add(region, node);
    const LocalSurface& surface = surfaces_[static_cast<std::size_t>(node)];
    regions[static_cast<std::size_t>(region)].plane = {surface.normal, surface.normal.dot(nodes_[static_cast<std::size_t>(node)].mean)};
  }

  void release(int region) {
    for (const std::int32_t node : regions[static_cast<std::size_t>(region)].nodes) label_[static_cast<std::size_t>(node)] = -1;
    regions[static_cast<std::size_t>(region)].nodes.clear();
    regions[static_cast<std::size_t>(region)].sums = PlaneSums{};
  }

  /// Area the region's nodes cover on its plane, counted on a grid of twice the node size: a surface
  /// seen between a spinning LIDAR's scan lines fills only some of its nodes, but its footprint at
  /// the scale of the growth stencil is whole.
  [[nodiscard]] double footprint_area(const WorkingRegion& region) const {
    const Eigen::Vector3d& n = region.fit.normal;
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    const double cell = std::max(2.0 * config_.resolution, 0.5 * region.line_spacing), inverse_cell = 1.0 / cell;
    common::DistinctCells& cells = footprint_cells_;
    cells.clear();
    for (const std::int32_t node : region.nodes) {
      const Eigen::Vector3d p = packed_.hot[static_cast<std::size_t>(node)].head<3>() - region.fit.centroid;
      cells.add(static_cast<std::int64_t>(std::floor(p.dot(u) * inverse_cell)), static_cast<std::int64_t>(std::floor(p.dot(v) * inverse_cell)));
    }
    return static_cast<double>(cells.distinct()) * cell * cell;
  }

  /// The region's plane from its interior nodes (those with at least 7 of their 26 neighbours in the
  /// region): a node on the rim also holds points of the riser, side or mixed returns beside it.
  /// Regions too sparse to have an interior keep the fit over all their nodes.
  [[nodiscard]] PlaneFit interior_fit(int region) const {
    const WorkingRegion& r = regions[static_cast<std::size_t>(region)];
    PlaneSums interior;
    for (const std::int32_t node : r.nodes) {
      if (attached(node)) continue;  // no say in the plane
      if (adjacent_in(node, region) >= 7) interior.add(nodes_[static_cast<std::size_t>(node)]);
    }
    const bool enough = interior.nodes >= 10 && 3 * interior.nodes >= static_cast<int>(r.nodes.size());
    return fit_plane(enough ? interior : r.sums);
  }

  /// The largest principal curvature [1/m] of the quadric h = a u^2 + b uv + c v^2 + d u + e v + f
  /// fitted (least squares, one equation per node) to the heights of the region's node means over
  /// its plane: ~0 for a plane whatever its rims hold, 1/R across a cylinder's mantle.
  [[nodiscard]] double max_curvature(const WorkingRegion& region) const {
    const Eigen::Vector3d& n = region.fit.normal;
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    for (const std::int32_t node : region.nodes) {
      const Eigen::Vector3d p = packed_.hot[static_cast<std::size_t>(node)].head<3>() - region.fit.centroid;
      const double x = p.dot(u), y = p.dot(v), h = p.dot(n);
      Eigen::Matrix<double, 6, 1> row;
      row << x * x, x * y, y * y, x, y, 1.0;
      ata += row * row.transpose();
      atb += row * h;
    }
    const Eigen::Matrix<double, 6, 1> q = ata.ldlt().solve(atb);
    Eigen::Matrix2d hessian;
    hessian << 2.0 * q[0], q[1], q[1], 2.0 * q[2];
    return hessian.selfadjointView<Eigen::Lower>().eigenvalues().cwiseAbs().maxCoeff();
  }

  /// Pairs of regions whose nodes came within the search radius of each other while growing, sorted
  /// and distinct.
  [[nodiscard]] const std::vector<std::pair<int, int>>& contacts() {
    std::sort(contacts_.begin(), contacts_.end());
    contacts_.erase(std::unique(contacts_.begin(), contacts_.end()), contacts_.end());
    return contacts_;
  }

  [[nodiscard]] Eigen::Vector3d mean(std::int32_t node) const { return packed_.hot[static_cast<std::size_t>(node)].head<3>(); }

  /// The region other than its own that @p node touches (a node within adjacency) and whose plane
  /// its mean lies closest to, if closer than its own region's plane by @p margin and that region
  /// accepts it; -1 for none. @p on_border: whether any adjacent node is in another region.
  [[nodiscard]] int closer_touching_region(std::int32_t node, const std::vector<Plane>& planes, double margin, bool& on_border) const {
    const int own = label_[static_cast<std::size_t>(node)];
    const Eigen::Vector3d m = mean(node);
    const auto distance = [&](int r) { return std::abs(planes[static_cast<std::size_t>(r)].normal.dot(m) - planes[static_cast<std::size_t>(r)].offset); };
    double best_distance = 0.0;  // own distance - margin, once a foreign neighbour is met
    int best = -1;
    on_border = false;
    for_each_adjacent(node, [&](std::int32_t j) {
      const int other = label_[static_cast<std::size_t>(j)];
      if (other < 0 || other == own || other == best) return;
      if (!on_border) best_distance = distance(own) - margin, on_border = true;
      const double d = distance(other);
      if (d < best_distance && accepts(planes[static_cast<std::size_t>(other)], node)) best_distance = d, best = other;
    });
    return best;
  }

  /// How many nodes adjacent to @p node (26-neighbourhood) are in @p region. Counted over the whole
  /// neighbour list without a branch: whether a listed neighbour is adjacent is a coin flip for the
  /// branch predictor.
  [[nodiscard]] int adjacent_in(std::int32_t node, int region) const {
    int members = 0;
    neighbours_.for_each_with_offset(static_cast<std::size_t>(node), [&](std::int32_t j, int d2) {
      members += static_cast<int>(d2 <= stencils_.adjacent_d2) & static_cast<int>(label_[static_cast<std::size_t>(j)] == region);
    });
    return members;
  }
  /// Whether a node adjacent to @p node is in a region other than its own (without a branch per
  /// neighbour, as adjacent_in).
  [[nodiscard]] bool on_border(std::int32_t node) const {
    const int own = label_[static_cast<std::size_t>(node)];
    int foreign = 0;
    neighbours_.for_each_with_offset(static_cast<std::size_t>(node), [&](std::int32_t j, int d2) {
      const int other = label_[static_cast<std::size_t>(j)];
      foreign |= static_cast<int>(d2 <= stencils_.adjacent_d2) & static_cast<int>(other >= 0) & static_cast<int>(other != own);
    });
    return foreign != 0;
  }
  /// Calls @p visit(j) for each node j adjacent to @p node (26-neighbourhood).
  template <class Visit>
  void for_each_adjacent(std::int32_t node, Visit&& visit) const {
    neighbours_.for_each(static_cast<std::size_t>(node), stencils_.adjacent_d2, visit);
  }

  /// Moves @p node into region @p to; the regions' node lists and sums are brought up to date by
  /// finish_moves().
  void move_node(std::int32_t node, int to) {
    if (moved_from_.empty()) moved_from_.assign(regions.size(), 0);
    moved_from_[static_cast<std::size_t>(label_[static_cast<std::size_t>(node)])] = 1;
    moved_from_[static_cast<std::size_t>(to)] = 1;
    label_[static_cast<std::size_t>(node)] = to;
    regions[static_cast<std::size_t>(to)].nodes.push_back(node);
  }
  /// The regions that gave or took nodes drop the ones they gave and get their sums from their
  /// nodes; their fits are stale (merged).
  void finish_moves() {
    for (int r = 0; r < static_cast<int>(moved_from_.size()); ++r) {
      if (moved_from_[static_cast<std::size_t>(r)] == 0) continue;
      WorkingRegion& region = regions[static_cast<std::size_t>(r)];
      std::erase_if(region.nodes, [&](std::int32_t node) { return label_[static_cast<std::size_t>(node)] != r; });
      region.sums = PlaneSums{};
      for (const std::int32_t node : region.nodes) region.sums.add(nodes_[static_cast<std::size_t>(node)]);
      region.merged = true;
    }
    moved_from_.clear();
  }

  /// Puts every region's node list in ascending order: one pass over the labels (each node is in
  /// at most one region), instead of a sort per region.
  void sort_region_nodes() {
    for (WorkingRegion& region : regions) region.nodes.clear();
    for (std::size_t node = 0; node < label_.size(); ++node)
      if (label_[node] >= 0) regions[static_cast<std::size_t>(label_[node])].nodes.push_back(static_cast<std::int32_t>(node));
  }

  void relabel(int from, int to) {
    regions[static_cast<std::size_t>(to)].merged = true;
    for (const std::int32_t node : regions[static_cast<std::size_t>(from)].nodes) {
      label_[static_cast<std::size_t>(node)] = to;
      regions[static_cast<std::size_t>(to)].sums.add(nodes_[static_cast<std::size_t>(node)]);
    }
    auto& target = regions[static_cast<std::size_t>(to)].nodes;
    target.insert(target.end(), regions[static_cast<std::size_t>(from)].nodes.begin(), regions[static_cast<std::size_t>(from)].nodes.end());
    regions[static_cast<std::size_t>(from)].nodes.clear();
    regions[static_cast<std::size_t>(from)].sums = PlaneSums{};
  }

 private:
  const std::vector<SurfaceNode>& nodes_;
  const RegionGrowingConfig& config_;
  Stencils stencils_;
  PackedNodes packed_;
  CoarseCells coarse_;
  NeighbourTable neighbours_;
  common::FlatTable<std::int32_t> index_;  // packed key -> node
  NormalLimits normal_limits_;
  std::vector<std::int32_t> label_;
  std::vector<LocalSurface> surfaces_;
  std::vector<int> expanded_by_ = std::vector<int>(coarse_.num_cells(), -1);  // per coarse cell, the last region grown over it
  std::vector<int> settled_by_ = std::vector<int>(coarse_.num_cells(), -1);  // per coarse cell, the region all its nodes joined
  std::vector<std::pair<int, int>> contacts_;
  std::vector<char> attached_;  // per node, joined by attach_line_nodes (empty until one is)
  std::vector<char> moved_from_;  // per region, gave or took a node since the last finish_moves (empty: none)
  mutable common::DistinctCells footprint_cells_;  // footprint_area()'s buffers
};

// The paper's incremental update: nodes of an existing region that still pass its additive rule
// stay in it; regions left empty are dropped (a region keeps its id while any node remains).
void restore_regions(Growth& growth, const std::vector<GrownRegion>& previous,
                     const std::vector<std::vector<Eigen::Vector3i>>& previous_keys) {
  for (std::size_t r = 0; r < previous.size(); ++r) {
    const Plane plane{previous[r].normal, previous[r].offset};
    WorkingRegion region;
    region.id = previous[r].id;
    region.plane = plane;
    growth.regions.push_back(region);
    const int slot = static_cast<int>(growth.regions.size()) - 1;
    for (const auto& key : previous_keys[r]) {
      const std::int32_t node = growth.find(key);
      if (node >= 0 && growth.free(node) && growth.accepts(plane, node)) growth.add(slot, node);
    }
    if (growth.regions.back().nodes.empty()) growth.regions.pop_back();
  }
}

// Lines 1-10 of Algorithm 1: every flat node not yet in a region seeds one, flattest first.
void grow_from_seeds(Growth& growth, std::size_t num_nodes) {
  // (flatness, node), sorted: flattest first, ties in node order (as a stable sort of the nodes by
  // flatness, without its indirect loads).
  std::vector<std::pair<double, std::int32_t>> seeds;
  for (std::size_t i = 0; i < num_nodes; ++i) {
    const auto node = static_cast<std::int32_t>(i);
    if (growth.free(node) && growth.can_seed(node)) seeds.emplace_back(growth.flatness(node), node);
  }
  std::sort(seeds.begin(), seeds.end());
  for (const auto& [flatness, seed] : seeds) {
    if (!growth.free(seed)) continue;
    growth.regions.emplace_back();
    const int slot = static_cast<int>(growth.regions.size()) - 1;
    growth.seed(slot, seed);
    growth.grow(slot);
  }
}

// Lines 11-12: StdDevThreshold (thickness along the normal), EllipsoidalThreshold (how much of the
// region's 2-sigma ellipse its nodes cover), and the minimum size in nodes; then our curvature test:
// a strip grown along a barrel's mantle passes the additive rule node by node (each step turns a few
// degrees) and stays thin, but bends as a whole.
void apply_thresholds(Growth& growth, const RegionGrowingConfig& config) {
  growth.sort_region_nodes();  // from here on the regions' nodes are read in memory order
  for (int r = 0; r < static_cast<int>(growth.regions.size()); ++r) {
    WorkingRegion& region = growth.regions[static_cast<std::size_t>(r)];
    if (region.nodes.empty()) continue;
    if (static_cast<int>(region.nodes.size()) < config.min_region_nodes) {  // most seeds: no plane fit needed
      growth.release(r);
      continue;
    }
    region.fit = growth.interior_fit(r);
    region.merged = false;  // the fit is fresh: later steps refit only if they change the region
    const double ellipse_area = kPi * 2.0 * region.fit.std_devs[0] * 2.0 * region.fit.std_devs[1];
    const double coverage = ellipse_area > 0.0 ? growth.footprint_area(region) / ellipse_area : 0.0;
    // A surface is mostly cells with enough points to fix a plane; clutter is mostly stray points.
    const bool mostly_sparse = static_cast<double>(growth.count_reliable(region.nodes)) <
                               config.min_reliable_node_fraction * static_cast<double>(region.nodes.size());
    if (mostly_sparse || region.fit.std_devs[2] > config.max_thickness_std || coverage < config.min_ellipse_coverage ||
        (config.max_curvature > 0.0 && growth.max_curvature(region) > config.max_curvature)) {
      growth.release(r);
    }
  }
}

// Which owners (regions, candidates) have nodes in the cells of a grid: entries (packed cell, owner),
// sorted and distinct, and each cell's first entry, so that the owners in a cell and the 26 around
// it are found with 27 probes; and a bit per cell of their box telling whether any owner is that
// near, so that a cell with none around (most lone-line nodes far from any region) needs no probe.
class GridCells {
 public:
  explicit GridCells(std::vector<std::pair<std::uint64_t, int>> entries) : entries_(std::move(entries)) {
    std::sort(entries_.begin(), entries_.end());
    entries_.erase(std::unique(entries_.begin(), entries_.end()), entries_.end());
    first_of_cell_.reset(entries_.size());
    for (std::size_t k = 0; k < entries_.size(); ++k) (void)first_of_cell_.try_emplace(entries_[k].first, static_cast<std::int32_t>(k));
    mark_near_cells();
  }
  [[nodiscard]] const std::vector<std::pair<std::uint64_t, int>>& entries() const noexcept { return entries_; }
  /// Calls @p visit(owner) for each entry in @p cell and the 26 cells around it.
  template <class Visit>
  void for_each_around(const Eigen::Vector3i& cell, Visit&& visit) const {
    if (!maybe_near(cell)) return;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::uint64_t other = pack_key(cell + Eigen::Vector3i(dx, dy, dz));
          const std::int32_t* first = first_of_cell_.find(other);
          if (first == nullptr) continue;
          for (auto k = static_cast<std::size_t>(*first); k < entries_.size() && entries_[k].first == other; ++k) visit(entries_[k].second);
        }
  }

 private:
  // The near bits: the entries' box grown by a cell, if it has at most 2^24 cells (2 MB).
  void mark_near_cells() {
    if (entries_.empty()) return;
    low_ = high_ = common::unpack_key(entries_.front().first);
    for (const auto& entry : entries_) {
      const Eigen::Vector3i cell = common::unpack_key(entry.first);
      low_ = low_.cwiseMin(cell), high_ = high_.cwiseMax(cell);
    }
    low_.array() -= 1, high_.array() += 1;
    size_ = high_ - low_ + Eigen::Vector3i::Ones();
    if (static_cast<double>(size_.x()) * size_.y() * size_.z() > static_cast<double>(1 << 24)) return;
    near_.assign((static_cast<std::size_t>(size_.x()) * size_.y() * size_.z() + 63) / 64, 0);
    for (std::size_t k = 0; k < entries_.size(); ++k) {
      if (k > 0 && entries_[k].first == entries_[k - 1].first) continue;
      const Eigen::Vector3i cell = common::unpack_key(entries_[k].first);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const std::size_t bit = near_bit(cell + Eigen::Vector3i(dx, dy, dz));
            near_[bit / 64] |= std::uint64_t{1} << (bit % 64);
          }
    }
  }
  [[nodiscard]] std::size_t near_bit(const Eigen::Vector3i& cell) const {
    const Eigen::Vector3i d = cell - low_;
    return static_cast<std::size_t>(d.x()) + static_cast<std::size_t>(size_.x()) * (static_cast<std::size_t>(d.y()) + static_cast<std::size_t>(size_.y()) * static_cast<std::size_t>(d.z()));
  }
  /// False when no entry lies in @p cell or the 26 around it; true when one may.
  [[nodiscard]] bool maybe_near(const Eigen::Vector3i& cell) const {
    if (near_.empty()) return !entries_.empty();
    if ((cell.array() < low_.array()).any() || (cell.array() > high_.array()).any()) return false;
    const std::size_t bit = near_bit(cell);
    return ((near_[bit / 64] >> (bit % 64)) & 1U) != 0U;
  }

  std::vector<std::pair<std::uint64_t, int>> entries_;
  common::FlatTable<std::int32_t> first_of_cell_;  // cell -> its first entry
  Eigen::Vector3i low_ = Eigen::Vector3i::Zero(), high_ = Eigen::Vector3i::Zero(), size_ = Eigen::Vector3i::Zero();  // the near bits' box
  std::vector<std::uint64_t> near_;  // per cell of the box: an entry in it or one of the 26 around
};

// The cell of a grid of cells 1 / @p inverse_cell_size [m] wide that @p node's mean falls in: a
// multiplication per coordinate, not a division (the join and the attachment list every region
// node's cell).
Eigen::Vector3i grid_cell(const Growth& growth, std::int32_t node, double inverse_cell_size) {
  return (growth.mean(node) * inverse_cell_size).array().floor().cast<int>().matrix();
}

// (cell, owner) for each cell of a grid of @p cell_size that the means of a region's nodes fall in,
// the owner @p owner_of_region[region] (-1: none), mostly once (GridCells drops repeats). The nodes
// are read in memory order, by their labels: GridCells keeps a sorted set, whatever the order, and
// each region's own order (as it grew) missed the cache on most nodes' means. Repeats are caught by
// a small direct-mapped memo of the pairs listed last, not a hash table of them all: the nodes of a
// cell come close together in memory order, and a repeat that slips through costs only its sort.
std::vector<std::pair<std::uint64_t, int>> list_cells(const Growth& growth, const std::vector<int>& owner_of_region, double cell_size) {
  constexpr std::size_t kMemoSize = 256;
  std::vector<std::pair<std::uint64_t, int>> entries;
  std::array<std::pair<std::uint64_t, int>, kMemoSize> memo;
  memo.fill({~std::uint64_t{0}, -1});
  const double inverse_cell_size = 1.0 / cell_size;
  const std::vector<std::int32_t>& labels = growth.labels();
  for (std::size_t node = 0; node < labels.size(); ++node) {
    const int region = labels[node];
    if (region < 0) continue;
    const int owner = owner_of_region[static_cast<std::size_t>(region)];
    if (owner < 0) continue;
    const Eigen::Vector3i cell = grid_cell(growth, static_cast<std::int32_t>(node), inverse_cell_size);
    const std::pair<std::uint64_t, int> entry(pack_key(cell), owner);
    auto& slot = memo[static_cast<std::size_t>(cell.x() + 7 * cell.y() + 13 * cell.z() + 31 * owner) % kMemoSize];
    if (slot == entry) continue;
    slot = entry;
    entries.push_back(entry);
  }
  return entries;
}

struct JoinCandidates {
  std::vector<int> regions;
  std::vector<PlaneFit> fits;
  std::optional<GridCells> cells;  // owners: indices into regions
};
// The regions that may join (>= 8 nodes: fewer is noise), their planes and the cells of a grid of
// @p cell_size that their nodes occupy, each (cell, region) once.
JoinCandidates join_candidates(const Growth& growth, double cell_size) {
  constexpr std::size_t kMinStripNodes = 8;
  JoinCandidates out;
  std::vector<int> candidate_of(growth.regions.size(), -1);
  for (int r = 0; r < static_cast<int>(growth.regions.size()); ++r) {
    const WorkingRegion& region = growth.regions[static_cast<std::size_t>(r)];
    if (region.nodes.size() < kMinStripNodes) continue;
    candidate_of[static_cast<std::size_t>(r)] = static_cast<int>(out.regions.size());
    out.regions.push_back(r);
    out.fits.push_back(fit_plane(region.sums));
  }
  out.cells.emplace(list_cells(growth, candidate_of, cell_size));
  return out;
}

// Pairs (a < b) of candidates with cells in the same or neighbouring grid cells, distinct.
std::vector<std::pair<int, int>> neighbouring_pairs(const GridCells& cells) {
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [packed, a] : cells.entries()) {
    cells.for_each_around(common::unpack_key(packed), [&, a = a](int b) {
      if (b > a) pairs.emplace_back(a, b);
    });
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

// Far surfaces seen at a grazing angle are crossed by scan lines further apart than any growth
// stencil (17-20 cm on the stairs' landing): each line grows into a strip of its own, too small or
// too sparse for the thresholds. Before them, coplanar regions (as MergeRegions tests it) join when
// one of the two is a strip (minor-axis std <= scan_line_max_width_std) and their nodes lie in the
// same or neighbouring cells of a grid of scan_line_join_distance. Two wide surfaces never join
// this way (two coplanar barrel lids 11 cm apart stay two regions).
void join_scan_lines(Growth& growth, const RegionGrowingConfig& config) {
  const double reach = config.scan_line_join_distance;
  if (reach <= 0.0) return;
  const JoinCandidates candidates = join_candidates(growth, reach);
  std::vector<int> parent(candidates.regions.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  };
  const auto size_of = [&](int i) { return growth.regions[static_cast<std::size_t>(candidates.regions[static_cast<std::size_t>(i)])].nodes.size(); };
  const double min_cos = std::cos(config.merge_max_angle_deg * kPi / 180.0);
  for (const auto& [a, b] : neighbouring_pairs(*candidates.cells)) {
    const PlaneFit &fa = candidates.fits[static_cast<std::size_t>(a)], &fb = candidates.fits[static_cast<std::size_t>(b)];
    if (std::min(fa.std_devs[1], fb.std_devs[1]) > config.scan_line_max_width_std) continue;
    if (std::abs(fa.normal.dot(fb.normal)) < min_cos) continue;
    if (std::abs(fa.normal.dot(fb.centroid) - fa.offset) > config.merge_max_distance ||
        std::abs(fb.normal.dot(fa.centroid) - fb.offset) > config.merge_max_distance) continue;
    const int ra = root(a), rb = root(b);
    if (ra == rb) continue;
    const bool keep_a = size_of(ra) >= size_of(rb);  // the larger stays the root: the smaller are relabelled into it
    parent[static_cast<std::size_t>(keep_a ? rb : ra)] = keep_a ? ra : rb;
  }
  for (std::size_t i = 0; i < candidates.regions.size(); ++i) {
    const int r = root(static_cast<int>(i));
    if (r == static_cast<int>(i)) continue;
    const int into = candidates.regions[static_cast<std::size_t>(r)];
    growth.relabel(candidates.regions[i], into);
    growth.regions[static_cast<std::size_t>(into)].line_spacing = reach;
  }
}

// After MergeRegions: a scan line across a far surface that no other line comes within the coarse
// reach of (the landing's lines lie 17-20 cm apart) has nodes on a line only, with no plane of their
// own: they never seed, grow or join. Each such free node joins the region whose plane it lies on
// (within max_plane_distance; the closest plane) among those with nodes in the same or neighbouring
// cells of a grid of line_node_attach_distance, when at least two of its neighbours within the search
// radius lie on that plane too (a run of a scan line, not a mixed return on its own beside an edge).
// It shapes the region's polygons and labels, not its plane, and is not kept for the next update.
void attach_line_nodes(Growth& growth, const RegionGrowingConfig& config) {
  constexpr int kMinNeighboursOnPlane = 2;
  const double cell_size = config.line_node_attach_distance;
  if (cell_size <= 0.0) return;
  std::vector<Plane> planes(growth.regions.size(), Plane{Eigen::Vector3d::UnitZ(), 0.0});
  std::vector<int> owner(growth.regions.size(), -1);  // every region with nodes owns its cells
  for (int r = 0; r < static_cast<int>(growth.regions.size()); ++r) {
    const WorkingRegion& region = growth.regions[static_cast<std::size_t>(r)];
    if (region.nodes.empty()) continue;
    const PlaneFit fit = fit_plane(region.sums);
    planes[static_cast<std::size_t>(r)] = {fit.normal, fit.offset};
    owner[static_cast<std::size_t>(r)] = r;
  }
  const GridCells cells(list_cells(growth, owner, cell_size));
  const double inverse_cell_size = 1.0 / cell_size;
  const auto num_nodes = static_cast<std::int32_t>(growth.labels().size());
  for (std::int32_t node = 0; node < num_nodes; ++node) {
    if (!growth.free(node) || growth.reliable(node) || !growth.has_points(node)) continue;
    int best = -1;
    double best_distance = config.max_plane_distance;
    cells.for_each_around(grid_cell(growth, node, inverse_cell_size), [&](int r) {
      const Plane& plane = planes[static_cast<std::size_t>(r)];
      const double distance = std::abs(plane.normal.dot(growth.mean(node)) - plane.offset);
      if (distance <= best_distance) best_distance = distance, best = r;
    });
    if (best >= 0 && growth.neighbours_on(planes[static_cast<std::size_t>(best)], node) >= kMinNeighboursOnPlane) growth.attach(best, node);
  }
}

// Line 13: MergeRegions: touching regions with close normals whose centroids lie on each other's
// plane become one; the older id survives. Contacts were recorded while growing, so no second
// neighbour search is needed.
void merge_regions(Growth& growth, const RegionGrowingConfig& config) {
  const double min_cos = std::cos(config.merge_max_angle_deg * kPi / 180.0);
  std::vector<int> parent(growth.regions.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&](int r) {
    while (parent[static_cast<std::size_t>(r)] != r) r = parent[static_cast<std::size_t>(r)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(r)])];
    return r;
  };
  const auto older = [&](int a, int b) {
    const std::int32_t ia = growth.regions[static_cast<std::size_t>(a)].id, ib = growth.regions[static_cast<std::size_t>(b)].id;
    if (ia >= 0 && ib >= 0) return ia < ib;
    if (ia >= 0 || ib >= 0) return ia >= 0;
    return a < b;
  };
  for (const auto& [first, second] : growth.contacts()) {
    const int a = root(first), b = root(second);
    if (a == b || growth.regions[static_cast<std::size_t>(a)].nodes.empty() || growth.regions[static_cast<std::size_t>(b)].nodes.empty()) continue;
    const PlaneFit fa = fit_plane(growth.regions[static_cast<std::size_t>(a)].sums);
    const PlaneFit fb = fit_plane(growth.regions[static_cast<std::size_t>(b)].sums);
    if (fa.normal.dot(fb.normal) < min_cos) continue;
    if (std::abs(fa.normal.dot(fb.centroid) - fa.offset) > config.merge_max_distance ||
        std::abs(fb.normal.dot(fa.centroid) - fb.offset) > config.merge_max_distance) continue;
    const int keep = older(a, b) ? a : b, drop = keep == a ? b : a;
    growth.relabel(drop, keep);
    parent[static_cast<std::size_t>(drop)] = keep;
  }
}

// After MergeRegions: a node on the border of two regions went to the one that reached it first,
// which may not be the surface it lies on: the rim of a block top was taken by its 15 deg tilted
// neighbour, whose plane crosses it within max_plane_distance (its rim nodes' neighbourhoods hold
// both tops, so they are not flat and pass 20 deg). Each border node moves to the touching region
// whose plane its mean lies closer to, by a quarter of max_plane_distance, when that region's
// additive rule accepts it; planes (interior fits) are fixed within a pass, and each pass reaches
// one node deeper.
void refine_borders(Growth& growth, const RegionGrowingConfig& config) {
  if (config.border_refinement_passes == 0) return;
  const double margin = 0.25 * config.max_plane_distance;  // 4 mm at 1.5 cm: well above a node mean's noise
  std::vector<Plane> planes(growth.regions.size(), Plane{Eigen::Vector3d::UnitZ(), 0.0});
  const auto refit_stale = [&] {  // the regions that merged or traded nodes
    for (int r = 0; r < static_cast<int>(growth.regions.size()); ++r) {
      WorkingRegion& region = growth.regions[static_cast<std::size_t>(r)];
      if (region.nodes.empty() || !region.merged) continue;
      region.fit = growth.interior_fit(r);
      region.merged = false;
      planes[static_cast<std::size_t>(r)] = {region.fit.normal, region.fit.offset};
    }
  };
  std::vector<std::int32_t> candidates;  // the first pass: every node in a region
  for (int r = 0; r < static_cast<int>(growth.regions.size()); ++r) {
    const WorkingRegion& region = growth.regions[static_cast<std::size_t>(r)];
    planes[static_cast<std::size_t>(r)] = {region.fit.normal, region.fit.offset};
    candidates.insert(candidates.end(), region.nodes.begin(), region.nodes.end());
  }
  refit_stale();
  std::vector<int> queued_in(growth.labels().size(), -1);  // per node, the last pass it was queued for
  std::vector<std::pair<std::int32_t, int>> moves;
  std::vector<std::int32_t> next;
  for (int pass = 0; pass < config.border_refinement_passes && !candidates.empty(); ++pass) {
    // Moves of one pass are decided against the same labels and planes. Only a border node can
    // move, and a node becomes one only when a neighbour moves: the next pass checks this pass's
    // border nodes and the region nodes around those that moved, as a pass over all nodes would.
    moves.clear();
    next.clear();
    const auto queue = [&](std::int32_t j) {
      if (growth.free(j) || queued_in[static_cast<std::size_t>(j)] == pass) return;
      queued_in[static_cast<std::size_t>(j)] = pass;
      next.push_back(j);
    };
    for (const std::int32_t node : candidates) {
      if (!growth.on_border(node)) continue;  // most of the first pass: nothing to move to, nothing to queue
      bool on_border = false;
      if (const int to = growth.closer_touching_region(node, planes, margin, on_border); to >= 0) moves.emplace_back(node, to);
      if (on_border) queue(node);
    }
    for (const auto& [node, to] : moves) {
      growth.move_node(node, to);
      growth.for_each_adjacent(node, queue);
    }
    if (moves.empty()) break;
    growth.finish_moves();
    refit_stale();
    candidates.swap(next);
  }
  // A region that gave away so much that it is under the minimum size goes, as in the thresholds.
  for (int r = 0; r < static_cast<int>(growth.regions.size()); ++r) {
    const auto size = growth.regions[static_cast<std::size_t>(r)].nodes.size();
    if (size > 0 && static_cast<int>(size) < config.min_region_nodes) growth.release(r);
  }
}

}  // namespace

void RegionGrowingConfig::validate() const {
  const auto require = [](bool ok, const std::string& what) {
    if (!ok) throw InvalidArgument("region growing: " + what);
  };
  require(resolution > 0.0 && std::isfinite(resolution), "resolution must be > 0 m, got " + std::to_string(resolution));
  require(search_radius >= resolution && search_radius <= 10.0 * resolution,
          "search_radius must be between resolution and 10 x resolution, got " + std::to_string(search_radius));
  require(neighbourhood_radius >= resolution && neighbourhood_radius <= 5.0 * resolution,
          "neighbourhood_radius must be between resolution and 5 x resolution, got " + std::to_string(neighbourhood_radius));
  require(max_plane_distance > 0.0, "max_plane_distance must be > 0 m");
  require(max_normal_angle_deg > 0.0 && max_normal_angle_deg < 90.0, "max_normal_angle_deg must be in (0, 90)");
  require(flat_node_max_normal_angle_deg > 0.0 && flat_node_max_normal_angle_deg < 90.0,
          "flat_node_max_normal_angle_deg must be in (0, 90), got " + std::to_string(flat_node_max_normal_angle_deg));
  require(sparse_refit_surface_variance >= 0.0 && std::isfinite(sparse_refit_surface_variance),
          "sparse_refit_surface_variance must be finite and >= 0 (1/3 or more: no refit), got " + std::to_string(sparse_refit_surface_variance));
  require(seed_max_surface_variance > 0.0 && seed_max_surface_variance <= 1.0 / 3.0,
          "seed_max_surface_variance must be in (0, 1/3]");
  require(min_region_nodes >= 1, "min_region_nodes must be >= 1");
  require(max_thickness_std > 0.0, "max_thickness_std must be > 0 m");
  require(min_ellipse_coverage >= 0.0 && min_ellipse_coverage < 2.0, "min_ellipse_coverage must be in [0, 2)");
  require(merge_max_angle_deg >= 0.0 && merge_max_angle_deg < 90.0, "merge_max_angle_deg must be in [0, 90)");
  require(merge_max_distance >= 0.0, "merge_max_distance must be >= 0 m");
  require(min_reliable_node_fraction >= 0.0 && min_reliable_node_fraction <= 1.0, "min_reliable_node_fraction must be in [0, 1]");
  require(refit_interval >= 1, "refit_interval must be >= 1");
  require(border_refinement_passes >= 0 && border_refinement_passes <= 16,
          "border_refinement_passes must be in [0, 16], got " + std::to_string(border_refinement_passes));
  require(scan_line_join_distance == 0.0 || (scan_line_join_distance >= resolution && scan_line_join_distance <= 2.0),
          "scan_line_join_distance must be 0 (no joining) or in [resolution, 2] m, got " + std::to_string(scan_line_join_distance));
  require(line_node_attach_distance == 0.0 || (line_node_attach_distance >= resolution && line_node_attach_distance <= 2.0),
          "line_node_attach_distance must be 0 (no attaching) or in [resolution, 2] m, got " + std::to_string(line_node_attach_distance));
  require(scan_line_max_width_std > 0.0 && std::isfinite(scan_line_max_width_std),
          "scan_line_max_width_std must be finite and > 0 m, got " + std::to_string(scan_line_max_width_std));
  require(max_curvature >= 0.0 && std::isfinite(max_curvature), "max_curvature must be finite and >= 0 (0: no test), got " + std::to_string(max_curvature));
}

RegionGrower::RegionGrower(const RegionGrowingConfig& config) : config_(config) { config_.validate(); }

const std::vector<GrownRegion>& RegionGrower::update(const std::vector<SurfaceNode>& nodes) {
  Growth growth(nodes, config_);
  restore_regions(growth, regions_, region_keys_);
  for (int r = 0; r < static_cast<int>(growth.regions.size()); ++r) growth.grow(r);
  grow_from_seeds(growth, nodes.size());
  growth.finish_growth();
  join_scan_lines(growth, config_);
  apply_thresholds(growth, config_);
  merge_regions(growth, config_);
  refine_borders(growth, config_);
  attach_line_nodes(growth, config_);
  // Survivors keep their ids; new regions are numbered in the order they were seeded.
  regions_.clear();
  region_keys_.clear();
  growth.sort_region_nodes();
  for (int r = 0; r < static_cast<int>(growth.regions.size()); ++r) {
    WorkingRegion& working = growth.regions[static_cast<std::size_t>(r)];
    if (working.nodes.empty()) continue;
    if (working.id < 0) working.id = next_id_++;
    const PlaneFit fit = working.merged ? growth.interior_fit(r) : working.fit;  // the thresholds' fit
    GrownRegion region;
    region.id = working.id;
    region.normal = fit.normal;
    region.offset = fit.offset;
    region.centroid = fit.centroid;
    region.std_devs = fit.std_devs;
    region.num_points = static_cast<std::int64_t>(std::llround(working.sums.count()));
    region.nodes = std::move(working.nodes);
    regions_.push_back(std::move(region));
  }
  std::sort(regions_.begin(), regions_.end(), [](const GrownRegion& a, const GrownRegion& b) { return a.id < b.id; });
  node_labels_.assign(nodes.size(), -1);
  for (const auto& region : regions_) {
    std::vector<Eigen::Vector3i> keys;
    keys.reserve(region.nodes.size());
    for (const std::int32_t node : region.nodes) {
      node_labels_[static_cast<std::size_t>(node)] = region.id;
      if (!growth.attached(node)) keys.push_back(growth.key(node));
    }
    region_keys_.push_back(std::move(keys));
  }
  return regions_;
}

void RegionGrower::reset() {
  regions_.clear();
  region_keys_.clear();
  node_labels_.clear();
  next_id_ = 0;
}

}  // namespace planemap
