// Node propagation, Algorithm 1 of "Detecting Usable Planar Regions for Legged Robot Locomotion":
// seeds -> radius neighbours -> additive rule -> PCA -> StdDevThreshold -> EllipsoidalThreshold ->
// MergeRegions, with the paper's incremental update of existing regions.

#include "planemap/region_growing.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <utility>
#include <string>

#include "planemap/error.hpp"

namespace planemap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Integer cell coordinates packed into 63 bits (21 per axis, +-2^20 cells: +-21 km at 2 cm).
std::uint64_t pack_key(const Eigen::Vector3i& key) {
  const auto field = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFFU; };
  return field(key.x()) | (field(key.y()) << 21) | (field(key.z()) << 42);
}

// Numbers distinct packed keys 0, 1, 2, ... in the order they are first inserted: open addressing
// with linear probing, kept at most half full. Building with it costs one probe per key, where
// sorting the keys to find the distinct ones cost more than the searches it served.
class KeyNumbering {
 public:
  [[nodiscard]] std::int32_t find(std::uint64_t packed) const {
    for (std::size_t slot = hash(packed) & mask_;; slot = (slot + 1) & mask_) {
      if (slots_[slot].number < 0) return -1;
      if (slots_[slot].packed == packed) return slots_[slot].number;
    }
  }
  std::int32_t insert(std::uint64_t packed) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    std::size_t slot = hash(packed) & mask_;
    for (; slots_[slot].number >= 0; slot = (slot + 1) & mask_) {
      if (slots_[slot].packed == packed) return slots_[slot].number;
    }
    slots_[slot] = {packed, static_cast<std::int32_t>(size_)};
    return static_cast<std::int32_t>(size_++);
  }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }

 private:
  struct Slot {
    std::uint64_t packed = 0;
    std::int32_t number = -1;
  };
  static std::size_t hash(std::uint64_t key) {
    key ^= key >> 33;
    key *= 0xff51afd7ed558ccdULL;
    key ^= key >> 33;
    return static_cast<std::size_t>(key);
  }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(std::max<std::size_t>(16, 2 * old.size()), Slot{});
    mask_ = slots_.size() - 1;
    for (const Slot& entry : old) {
      if (entry.number < 0) continue;
      std::size_t slot = hash(entry.packed) & mask_;
      while (slots_[slot].number >= 0) slot = (slot + 1) & mask_;
      slots_[slot] = entry;
    }
  }
  std::vector<Slot> slots_ = std::vector<Slot>(16);
  std::size_t mask_ = 15;
  std::size_t size_ = 0;
};

// From a cell key to a node index: the neighbour searches do ~100 lookups per node, so this is the
// hot loop of region growing. Two levels, like the map: a table of 4^3-cell bricks (small enough to
// stay in cache), then the brick's dense array of node indices, so that the neighbours of a node
// are a few cache lines away from each other instead of anywhere in one big hash table. 4^3 rather
// than 8^3: the far, sparse surfaces fill few cells of a brick, and the 8^3 arrays of a 120k scan took
// 35 MB (4^3: a sixth of the memory of a whole `planemap regions` run less, 3.5 % more instructions).
class KeyIndex {
 public:
  explicit KeyIndex(const std::vector<SurfaceNode>& nodes) {
    std::vector<Eigen::Vector3i> keys;
    keys.reserve(nodes.size());
    for (const auto& node : nodes) keys.push_back(node.key);
    build(keys);
  }
  /// @p keys must be distinct; find() returns positions in it.
  explicit KeyIndex(const std::vector<Eigen::Vector3i>& keys) { build(keys); }

  /// Node index at @p key, -1 for none. Remembers the last brick it found, since the neighbours of
  /// one node mostly share its brick: not thread-safe (one index per update, one thread).
  [[nodiscard]] std::int32_t find(const Eigen::Vector3i& key) const {
    const std::uint64_t packed = pack_key(brick_of(key));
    if (packed != cached_packed_) {
      cached_packed_ = packed;
      cached_brick_ = bricks_.find(packed);
    }
    return cached_brick_ < 0 ? -1 : cells_[static_cast<std::size_t>(cached_brick_) * kBrickCells + cell_in_brick(key)];
  }

  /// Calls @p visit(node index) for each offset from @p key that holds a node, in offset order.
  /// Offsets that stay inside the key's brick (most of them) skip the brick lookup entirely.
  template <class Visit>
  void for_each(const Eigen::Vector3i& key, const std::vector<Eigen::Vector3i>& offsets, Visit&& visit) const {
    const Around centre = around(key);
    for (const auto& offset : offsets) {
      if (const std::int32_t node = find_near(centre, key, offset); node >= 0) visit(node);
    }
  }

  /// Calls @p visit(node index) for each key of the box [@p low, @p high] that holds a node.
  template <class Visit>
  void for_each_in_box(const Eigen::Vector3i& low, const Eigen::Vector3i& high, Visit&& visit) const {
    const Around corner = around(low);
    for (int dz = 0; dz <= high.z() - low.z(); ++dz)
      for (int dy = 0; dy <= high.y() - low.y(); ++dy)
        for (int dx = 0; dx <= high.x() - low.x(); ++dx) {
          if (const std::int32_t node = find_near(corner, low, Eigen::Vector3i(dx, dy, dz)); node >= 0) visit(node);
        }
  }

 private:
  static constexpr int kBrickShift = 2;
  static constexpr int kMask = (1 << kBrickShift) - 1;
  static constexpr std::size_t kBrickCells = std::size_t{1} << (3 * kBrickShift);
  // The brick of a key and the key's place in it, for lookups of the keys around it.
  struct Around {
    const std::int32_t* cells;  // the brick's array, nullptr when it holds no node
    int x, y, z;
  };
  [[nodiscard]] Around around(const Eigen::Vector3i& key) const {
    const std::int32_t brick = bricks_.find(pack_key(brick_of(key)));
    return {brick < 0 ? nullptr : cells_.data() + static_cast<std::size_t>(brick) * kBrickCells, key.x() & kMask,
            key.y() & kMask, key.z() & kMask};
  }
  // The node at key + offset: read from the key's brick when it lies inside it, else found.
  [[nodiscard]] std::int32_t find_near(const Around& a, const Eigen::Vector3i& key, const Eigen::Vector3i& offset) const {
    const int x = a.x + offset.x(), y = a.y + offset.y(), z = a.z + offset.z();
    if (((x | y | z) & ~kMask) != 0) return find(key + offset);
    return a.cells == nullptr ? -1 : a.cells[x | (y << kBrickShift) | (z << (2 * kBrickShift))];
  }
  static Eigen::Vector3i brick_of(const Eigen::Vector3i& key) {
    return {key.x() >> kBrickShift, key.y() >> kBrickShift, key.z() >> kBrickShift};
  }
  static std::size_t cell_in_brick(const Eigen::Vector3i& key) {
    return static_cast<std::size_t>((key.x() & kMask) | ((key.y() & kMask) << kBrickShift) | ((key.z() & kMask) << (2 * kBrickShift)));
  }
  // Two passes: number the bricks, then fill their cells, so the dense arrays are allocated once.
  void build(const std::vector<Eigen::Vector3i>& keys) {
    std::vector<std::int32_t> brick(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i) brick[i] = bricks_.insert(pack_key(brick_of(keys[i])));
    cells_.assign(bricks_.size() * kBrickCells, -1);
    for (std::size_t i = 0; i < keys.size(); ++i) {
      cells_[static_cast<std::size_t>(brick[i]) * kBrickCells + cell_in_brick(keys[i])] = static_cast<std::int32_t>(i);
    }
  }
  KeyNumbering bricks_;
  std::vector<std::int32_t> cells_;  // per brick, kBrickCells node indices (-1: none)
  mutable std::uint64_t cached_packed_ = ~std::uint64_t{0};  // no brick packs to this (63-bit keys)
  mutable std::int32_t cached_brick_ = -1;
};

// All cell offsets whose centres lie within the search radius: the radius search visits only these,
// never the whole map (the paper prunes octants; a hashed grid needs no pruning at all).
std::vector<Eigen::Vector3i> neighbour_offsets(double radius, double resolution) {
  const int reach = static_cast<int>(std::floor(radius / resolution + 1e-9));
  std::vector<Eigen::Vector3i> offsets;
  for (int dz = -reach; dz <= reach; ++dz)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx) {
        if ((dx || dy || dz) && std::sqrt(dx * dx + dy * dy + dz * dz) * resolution <= radius + 1e-9) offsets.emplace_back(dx, dy, dz);
      }
  return offsets;
}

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
    const Eigen::Vector3d mean = sum / count;
    Eigen::Matrix3d c;
    c << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return c / count - mean * mean.transpose();
  }
};

// Nodes grouped by the cell of twice the node size that holds them. The wide neighbourhood of a
// sparse node (8-12 cm: hundreds of node cells, most of them empty) is visited as 33 of these, and
// each cell keeps the moments of its nodes so that a wide local plane costs 33 additions.
class CoarseCells {
 public:
  // Number the coarse cells in the order nodes first reach them, then sort the nodes by cell with
  // a counting sort.
  explicit CoarseCells(const std::vector<SurfaceNode>& nodes) : order_(nodes.size()) {
    if (!nodes.empty()) reference_ = nodes.front().mean;
    KeyNumbering numbering;
    std::vector<std::int32_t> cell_of(nodes.size());
    std::vector<Eigen::Vector3i> keys;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const Eigen::Vector3i key = coarse(nodes[i].key);
      cell_of[i] = numbering.insert(pack_key(key));
      if (static_cast<std::size_t>(cell_of[i]) == keys.size()) keys.push_back(key);
    }
    begin_.assign(keys.size() + 1, 0);
    for (const std::int32_t c : cell_of) ++begin_[static_cast<std::size_t>(c) + 1];
    std::partial_sum(begin_.begin(), begin_.end(), begin_.begin());
    std::vector<std::int32_t> next(begin_.begin(), begin_.end() - 1);
    moments_.resize(keys.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const auto c = static_cast<std::size_t>(cell_of[i]);
      order_[static_cast<std::size_t>(next[c]++)] = static_cast<std::int32_t>(i);
      moments_[c].add(nodes[i].mean - reference_, nodes[i].num_points);
    }
    index_ = std::make_unique<KeyIndex>(keys);
  }

  static Eigen::Vector3i coarse(const Eigen::Vector3i& key) { return {key.x() >> 1, key.y() >> 1, key.z() >> 1}; }

  /// Index of the coarse cell holding the node at @p key (which must exist).
  [[nodiscard]] std::int32_t cell(const Eigen::Vector3i& key) const { return index_->find(coarse(key)); }
  [[nodiscard]] std::size_t num_cells() const noexcept { return moments_.size(); }
  /// The point the moments are taken about.
  [[nodiscard]] const Eigen::Vector3d& reference() const noexcept { return reference_; }

  /// Calls @p visit with every node in the coarse cells at @p offsets (and the cell itself) around
  /// the coarse cell of @p key.
  template <class Visit>
  void for_each_node(const Eigen::Vector3i& key, const std::vector<Eigen::Vector3i>& offsets, Visit&& visit) const {
    const Eigen::Vector3i centre = coarse(key);
    const auto visit_cell = [&](std::int32_t c) { visit_nodes_of(c, visit); };
    if (const std::int32_t c = index_->find(centre); c >= 0) visit_cell(c);
    index_->for_each(centre, offsets, visit_cell);
  }

  /// Calls @p visit with every node in the coarse cells that overlap the node cells within @p reach
  /// cells of @p key along each axis (a superset of those cells: the caller filters by distance).
  template <class Visit>
  void for_each_node_near(const Eigen::Vector3i& key, int reach, Visit&& visit) const {
    index_->for_each_in_box(coarse(key - Eigen::Vector3i::Constant(reach)), coarse(key + Eigen::Vector3i::Constant(reach)),
                            [&](std::int32_t c) { visit_nodes_of(c, visit); });
  }

  /// Moments of all nodes in the coarse cells at @p offsets (and the cell itself) around @p key's.
  [[nodiscard]] Moments moments_around(const Eigen::Vector3i& key, const std::vector<Eigen::Vector3i>& offsets) const {
    const Eigen::Vector3i centre = coarse(key);
    Moments total;
    const auto add = [&](std::int32_t c) { total.add(moments_[static_cast<std::size_t>(c)]); };
    if (const std::int32_t c = index_->find(centre); c >= 0) add(c);
    index_->for_each(centre, offsets, add);
    return total;
  }

 private:
  template <class Visit>
  void visit_nodes_of(std::int32_t cell, Visit& visit) const {
    const auto c = static_cast<std::size_t>(cell);
    for (std::int32_t k = begin_[c]; k < begin_[c + 1]; ++k) visit(order_[static_cast<std::size_t>(k)]);
  }
  Eigen::Vector3d reference_ = Eigen::Vector3d::Zero();
  std::vector<std::int32_t> order_;  // node indices sorted by coarse cell
  std::vector<std::int32_t> begin_;  // per coarse cell, its first position in order_
  std::vector<Moments> moments_;     // per coarse cell, of its nodes' means about reference_
  std::unique_ptr<KeyIndex> index_;
};

// Sums of the points of many nodes, relative to a reference point for numerical conditioning.
struct PlaneSums {
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();       // of the node means
  Eigen::Matrix3d sum_covariance = Eigen::Matrix3d::Zero();  // of the points within each node
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d view_sum = Eigen::Vector3d::Zero();  // point-weighted directions toward the sensor
  double count = 0.0;
  int nodes = 0;

  void add(const SurfaceNode& node) {
    if (nodes == 0) reference = node.mean;
    const double n = node.num_points;
    const Eigen::Vector3d m = node.mean - reference;
    sum += n * m;
    sum_outer += n * m * m.transpose();
    sum_covariance += n * node.covariance;
    if (node.has_normal) normal_sum += node.normal;  // sensor-facing; a node without one has no say
    view_sum += n * node.to_sensor;
    count += n;
    ++nodes;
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
  if (sums.count <= 0.0) return fit;
  const Eigen::Vector3d mean = sums.sum / sums.count;
  const Eigen::Matrix3d mean_spread = sums.sum_outer / sums.count - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(mean_spread);
  const Eigen::Vector3d eigenvalues = solver.eigenvalues().cwiseMax(0.0);  // ascending
  fit.normal = solver.eigenvectors().col(0).normalized();
  // Orient toward the sensor: by the points' view directions; by the node normals (which face the
  // sensor) where those are unknown. Most nodes of a sparse surface have no normal yet.
  const Eigen::Vector3d& sensor_side = sums.view_sum.squaredNorm() > 0.0 ? sums.view_sum : sums.normal_sum;
  if (fit.normal.dot(sensor_side) < 0.0) fit.normal = -fit.normal;
  fit.centroid = sums.reference + mean;
  fit.offset = fit.normal.dot(fit.centroid);
  const double thickness = fit.normal.dot((mean_spread + sums.sum_covariance / sums.count) * fit.normal);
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
};

// The local surface of point-weighted node means with moments @p m: the normal of least spread,
// turned toward @p sensor_side (the centre node's own normal, which faces the sensor).
LocalSurface local_surface(const Moments& m, const Eigen::Vector3d& sensor_side, const RegionGrowingConfig& config,
                           Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>& solver) {
  if (m.count < config.min_neighbourhood_points) return {};  // too few points for a plane: no solve
  const double min_spread = 0.4 * config.resolution;
  solver.computeDirect(m.covariance());
  const Eigen::Vector3d eigenvalues = solver.eigenvalues().cwiseMax(0.0);
  LocalSurface surface;
  surface.normal = solver.eigenvectors().col(0).normalized();
  if (surface.normal.dot(sensor_side) < 0.0) surface.normal = -surface.normal;
  const double trace = eigenvalues.sum();
  surface.surface_variance = trace > 0.0 ? eigenvalues[0] / trace : 1.0;
  surface.reliable = eigenvalues[1] >= min_spread * min_spread;
  return surface;
}

// The neighbour stencils of region growing: node cells within the close and the search radius, and
// for sparse nodes the coarse cells within two coarse cells (4 node cells) of the node's own.
struct Stencils {
  std::vector<Eigen::Vector3i> close, search, sparse_coarse;
  explicit Stencils(const RegionGrowingConfig& config)
      : close(neighbour_offsets(config.neighbourhood_radius, config.resolution)),
        search(neighbour_offsets(config.search_radius, config.resolution)),
        sparse_coarse(neighbour_offsets(4.0 * config.resolution, 2.0 * config.resolution)) {}
};

// Each node's local surface from its close neighbourhood; where that holds too few points or only a
// line of them (far surfaces seen between a spinning LIDAR's scan lines), from the search radius,
// then from the sparse coarse stencil, so that sparse surfaces can still seed and propagate.
std::vector<LocalSurface> local_surfaces(const std::vector<SurfaceNode>& nodes, const KeyIndex& index, const CoarseCells& coarse,
                                         const Stencils& stencils, const RegionGrowingConfig& config) {
  std::vector<LocalSurface> surfaces(nodes.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  // Moments about the centre node's mean: well conditioned whatever the map's extent.
  const auto over_cells = [&](std::size_t i, const std::vector<Eigen::Vector3i>& offsets) {
    const SurfaceNode& centre = nodes[i];
    Moments m;
    m.add(Eigen::Vector3d::Zero(), centre.num_points);
    index.for_each(centre.key, offsets, [&](std::int32_t j) {
      m.add(nodes[static_cast<std::size_t>(j)].mean - centre.mean, nodes[static_cast<std::size_t>(j)].num_points);
    });
    return local_surface(m, centre.normal, config, solver);
  };
  // The search radius through the coarse cells: a sparse neighbourhood is a few nodes in 27 cells
  // rather than ~80 mostly empty node cells. Same neighbours as the search stencil.
  int search_reach = 0, search_max_d2 = 0;
  for (const auto& offset : stencils.search) {
    search_reach = std::max(search_reach, offset.cwiseAbs().maxCoeff());
    search_max_d2 = std::max(search_max_d2, offset.squaredNorm());
  }
  const auto over_search = [&](std::size_t i) {
    const SurfaceNode& centre = nodes[i];
    Moments m;
    coarse.for_each_node_near(centre.key, search_reach, [&](std::int32_t j) {
      const SurfaceNode& node = nodes[static_cast<std::size_t>(j)];
      if ((node.key - centre.key).squaredNorm() <= search_max_d2) m.add(node.mean - centre.mean, node.num_points);
    });
    return local_surface(m, centre.normal, config, solver);
  };
  // The wide surface is the same for every node of a coarse cell (up to orientation): once per cell.
  std::vector<LocalSurface> wide(coarse.num_cells());
  std::vector<char> wide_done(coarse.num_cells(), 0);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].num_points == 0) continue;
    surfaces[i] = over_cells(i, stencils.close);
    if (surfaces[i].reliable) continue;
    surfaces[i] = over_search(i);
    surfaces[i].sparse = true;
    if (surfaces[i].reliable) continue;
    const auto c = static_cast<std::size_t>(coarse.cell(nodes[i].key));
    if (!wide_done[c]) {
      wide[c] = local_surface(coarse.moments_around(nodes[i].key, stencils.sparse_coarse), Eigen::Vector3d::Zero(), config, solver);
      wide_done[c] = 1;
    }
    surfaces[i] = wide[c];
    if (surfaces[i].normal.dot(nodes[i].normal) < 0.0) surfaces[i].normal = -surfaces[i].normal;
    surfaces[i].sparse = true;
  }
  return surfaces;
}

// The additive rule: orthogonal distance of the node's mean to the region plane, then the angle
// between the node's normal and the plane's. A node with too few points for a trustworthy normal
// joins on distance alone (its few points still belong to the surface) but does not propagate.
bool passes_additive_rule(const SurfaceNode& node, const LocalSurface& surface, const Plane& plane, double max_distance,
                          double min_cos) {
  if (std::abs(plane.normal.dot(node.mean) - plane.offset) > max_distance) return false;
  return !surface.reliable || std::abs(surface.normal.dot(plane.normal)) >= min_cos;
}

// A region while it grows: its nodes, the running sums and the plane the additive rule tests against.
struct WorkingRegion {
  std::int32_t id = -1;  // -1 until a new region survives and is numbered
  std::vector<std::int32_t> nodes;
  PlaneSums sums;
  Plane plane{Eigen::Vector3d::UnitZ(), 0.0};
  PlaneFit fit;
  bool merged = false;  // took in another region after its thresholds: its interior fit is stale
};

// State of one update: the node index, the neighbour stencil and the region of each node.
class Growth {
 public:
  Growth(const std::vector<SurfaceNode>& nodes, const RegionGrowingConfig& config)
      : nodes_(nodes), config_(config), index_(nodes), coarse_(nodes), stencils_(config),
        min_cos_(std::cos(config.max_normal_angle_deg * kPi / 180.0)), label_(nodes.size(), -1),
        surfaces_(local_surfaces(nodes, index_, coarse_, stencils_, config)) {}

  std::vector<WorkingRegion> regions;

  void add(int region, std::int32_t node) {
    label_[static_cast<std::size_t>(node)] = region;
    regions[static_cast<std::size_t>(region)].nodes.push_back(node);
    regions[static_cast<std::size_t>(region)].sums.add(nodes_[static_cast<std::size_t>(node)]);
  }

  [[nodiscard]] bool free(std::int32_t node) const { return label_[static_cast<std::size_t>(node)] < 0; }
  [[nodiscard]] bool accepts(const Plane& plane, std::int32_t node) const {
    return passes_additive_rule(nodes_[static_cast<std::size_t>(node)], surfaces_[static_cast<std::size_t>(node)], plane,
                                config_.max_plane_distance, min_cos_);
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
  [[nodiscard]] std::int32_t find(const Eigen::Vector3i& key) const { return index_.find(key); }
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
      const Eigen::Vector3i key = nodes_[static_cast<std::size_t>(from)].key;
      if (surfaces_[static_cast<std::size_t>(from)].sparse) {
        // A sparse surface: its scan lines lie further apart than the search radius. Every node of
        // a coarse cell has the same coarse neighbours, so the region visits them once per cell.
        int& expanded_by = expanded_by_[static_cast<std::size_t>(coarse_.cell(key))];
        if (expanded_by == region) continue;
        expanded_by = region;
        coarse_.for_each_node(key, stencils_.sparse_coarse, visit);
        continue;
      }
      index_.for_each(key, stencils_.search, visit);
    }
    refit(region);
  }

  // The region's own PCA plane, once its points define one; until then (a seed of a few sparse
  // points) the plane stays the seed's local surface.
  void refit(int region) {
    WorkingRegion& r = regions[static_cast<std::size_t>(region)];
    r.fit = fit_plane(r.sums);
    const double min_spread = 0.4 * config_.resolution;
    if (r.sums.count >= config_.min_neighbourhood_points && r.fit.std_devs[1] >= min_spread) r.plane = {r.fit.normal, r.fit.offset};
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
    const double cell = 2.0 * config_.resolution;
    std::vector<std::uint64_t> cells;
    cells.reserve(region.nodes.size());
    for (const std::int32_t node : region.nodes) {
      const Eigen::Vector3d p = nodes_[static_cast<std::size_t>(node)].mean - region.fit.centroid;
      const auto a = static_cast<std::int64_t>(std::floor(p.dot(u) / cell)) + (1 << 20);
      const auto b = static_cast<std::int64_t>(std::floor(p.dot(v) / cell)) + (1 << 20);
      cells.push_back((static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b));
    }
    std::sort(cells.begin(), cells.end());
    const auto distinct = std::unique(cells.begin(), cells.end()) - cells.begin();
    return static_cast<double>(distinct) * cell * cell;
  }

  /// The region's plane from its interior nodes (those with at least 7 of their 26 neighbours in the
  /// region): a node on the rim also holds points of the riser, side or mixed returns beside it.
  /// Regions too sparse to have an interior keep the fit over all their nodes.
  [[nodiscard]] PlaneFit interior_fit(int region) const {
    const WorkingRegion& r = regions[static_cast<std::size_t>(region)];
    PlaneSums interior;
    for (const std::int32_t node : r.nodes) {
      const Eigen::Vector3i& key = nodes_[static_cast<std::size_t>(node)].key;
      int members = 0;
      index_.for_each(key, adjacent_offsets_, [&](std::int32_t j) { members += label_[static_cast<std::size_t>(j)] == region ? 1 : 0; });
      if (members >= 7) interior.add(nodes_[static_cast<std::size_t>(node)]);
    }
    const bool enough = interior.nodes >= 10 && 3 * interior.nodes >= static_cast<int>(r.nodes.size());
    return fit_plane(enough ? interior : r.sums);
  }

  /// Pairs of regions whose nodes came within the search radius of each other while growing, sorted
  /// and distinct.
  [[nodiscard]] const std::vector<std::pair<int, int>>& contacts() {
    std::sort(contacts_.begin(), contacts_.end());
    contacts_.erase(std::unique(contacts_.begin(), contacts_.end()), contacts_.end());
    return contacts_;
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
  KeyIndex index_;
  CoarseCells coarse_;
  Stencils stencils_;
  double min_cos_;
  std::vector<std::int32_t> label_;
  std::vector<Eigen::Vector3i> adjacent_offsets_ = neighbour_offsets(std::sqrt(3.0) * config_.resolution, config_.resolution);
  std::vector<LocalSurface> surfaces_;
  std::vector<int> expanded_by_ = std::vector<int>(coarse_.num_cells(), -1);  // per coarse cell, the last region grown over it
  std::vector<std::pair<int, int>> contacts_;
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
  std::vector<std::int32_t> seeds;
  for (std::size_t i = 0; i < num_nodes; ++i)
    if (growth.free(static_cast<std::int32_t>(i)) && growth.can_seed(static_cast<std::int32_t>(i))) seeds.push_back(static_cast<std::int32_t>(i));
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](std::int32_t a, std::int32_t b) { return growth.flatness(a) < growth.flatness(b); });
  for (const std::int32_t seed : seeds) {
    if (!growth.free(seed)) continue;
    growth.regions.emplace_back();
    const int slot = static_cast<int>(growth.regions.size()) - 1;
    growth.seed(slot, seed);
    growth.grow(slot);
  }
}

// Lines 11-12: StdDevThreshold (thickness along the normal), EllipsoidalThreshold (how much of the
// region's 2-sigma ellipse its nodes cover), and the minimum size in nodes.
void apply_thresholds(Growth& growth, const RegionGrowingConfig& config) {
  for (int r = 0; r < static_cast<int>(growth.regions.size()); ++r) {
    WorkingRegion& region = growth.regions[static_cast<std::size_t>(r)];
    if (region.nodes.empty()) continue;
    if (static_cast<int>(region.nodes.size()) < config.min_region_nodes) {  // most seeds: no plane fit needed
      growth.release(r);
      continue;
    }
    region.fit = growth.interior_fit(r);
    const double ellipse_area = kPi * 2.0 * region.fit.std_devs[0] * 2.0 * region.fit.std_devs[1];
    const double coverage = ellipse_area > 0.0 ? growth.footprint_area(region) / ellipse_area : 0.0;
    // A surface is mostly cells with enough points to fix a plane; clutter is mostly stray points.
    const bool mostly_sparse = static_cast<double>(growth.count_reliable(region.nodes)) <
                               config.min_reliable_node_fraction * static_cast<double>(region.nodes.size());
    if (mostly_sparse || region.fit.std_devs[2] > config.max_thickness_std || coverage < config.min_ellipse_coverage) {
      growth.release(r);
    }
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
  require(seed_max_surface_variance > 0.0 && seed_max_surface_variance <= 1.0 / 3.0,
          "seed_max_surface_variance must be in (0, 1/3]");
  require(min_region_nodes >= 1, "min_region_nodes must be >= 1");
  require(max_thickness_std > 0.0, "max_thickness_std must be > 0 m");
  require(min_ellipse_coverage >= 0.0 && min_ellipse_coverage < 2.0, "min_ellipse_coverage must be in [0, 2)");
  require(merge_max_angle_deg >= 0.0 && merge_max_angle_deg < 90.0, "merge_max_angle_deg must be in [0, 90)");
  require(merge_max_distance >= 0.0, "merge_max_distance must be >= 0 m");
  require(min_reliable_node_fraction >= 0.0 && min_reliable_node_fraction <= 1.0, "min_reliable_node_fraction must be in [0, 1]");
  require(refit_interval >= 1, "refit_interval must be >= 1");
}

RegionGrower::RegionGrower(const RegionGrowingConfig& config) : config_(config) { config_.validate(); }

const std::vector<GrownRegion>& RegionGrower::update(const std::vector<SurfaceNode>& nodes) {
  Growth growth(nodes, config_);
  restore_regions(growth, regions_, region_keys_);
  for (int r = 0; r < static_cast<int>(growth.regions.size()); ++r) growth.grow(r);
  grow_from_seeds(growth, nodes.size());
  apply_thresholds(growth, config_);
  merge_regions(growth, config_);
  // Survivors keep their ids; new regions are numbered in the order they were seeded.
  regions_.clear();
  region_keys_.clear();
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
    region.num_points = static_cast<std::int64_t>(std::llround(working.sums.count));
    region.nodes = std::move(working.nodes);
    std::sort(region.nodes.begin(), region.nodes.end());
    regions_.push_back(std::move(region));
  }
  std::sort(regions_.begin(), regions_.end(), [](const GrownRegion& a, const GrownRegion& b) { return a.id < b.id; });
  node_labels_.assign(nodes.size(), -1);
  for (const auto& region : regions_) {
    std::vector<Eigen::Vector3i> keys;
    keys.reserve(region.nodes.size());
    for (const std::int32_t node : region.nodes) {
      node_labels_[static_cast<std::size_t>(node)] = region.id;
      keys.push_back(nodes[static_cast<std::size_t>(node)].key);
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
