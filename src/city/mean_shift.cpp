// Mean Shift segments of the extracted planes: Section IV of "3D City Models: Mapping Approach using
// LIDAR technology" (Mean Shift as in its reference [14], Comaniciu and Meer).
#include "planemap/mean_shift.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>

#include <Eigen/Eigenvalues>

#include "common/parallel.hpp"
#include "planemap/error.hpp"
#include "planemap/plane_frame.hpp"

namespace planemap {
namespace {

/// The points binned into a dense grid: each occupied cell has a point count and a centroid.
struct CellGrid {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  double cell = 1.0;
  std::int64_t nx = 0;
  std::int64_t ny = 0;
  std::vector<std::int32_t> occupied_at;   ///< nx * ny: occupied cell id or -1.
  std::vector<Eigen::Vector2d> centroid;   ///< Per occupied cell.
  std::vector<double> count;               ///< Per occupied cell.
  std::vector<std::int32_t> point_cell;    ///< Per input point, -1 when not finite.

  [[nodiscard]] std::int64_t column(double x) const { return static_cast<std::int64_t>(std::floor((x - min.x()) / cell)); }
  [[nodiscard]] std::int64_t row(double y) const { return static_cast<std::int64_t>(std::floor((y - min.y()) / cell)); }
  /// Occupied cell holding @p p, or -1.
  [[nodiscard]] std::int32_t occupied(const Eigen::Vector2d& p) const {
    const std::int64_t i = column(p.x());
    const std::int64_t j = row(p.y());
    if (i < 0 || j < 0 || i >= nx || j >= ny) return -1;
    return occupied_at[static_cast<std::size_t>(j * nx + i)];
  }
};

// Grid size: bandwidth / 3 (flat) or / 2 (Gaussian) cells, coarser when the extent needs too many.
void size_grid(const std::vector<Eigen::Vector2d>& points, const MeanShiftSettings& s, CellGrid& grid) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  grid.min = lo;
  grid.cell = s.bandwidth * (s.kernel == MeanShiftKernel::kFlat ? 1.0 / 3.0 : 0.5);
  const Eigen::Vector2d extent = hi - lo;
  const double cells = (extent.x() / grid.cell + 1.0) * (extent.y() / grid.cell + 1.0);
  if (cells > static_cast<double>(s.max_cells)) grid.cell *= std::sqrt(cells / static_cast<double>(s.max_cells)) * 1.01;
  grid.nx = static_cast<std::int64_t>(std::floor(extent.x() / grid.cell)) + 1;
  grid.ny = static_cast<std::int64_t>(std::floor(extent.y() / grid.cell)) + 1;
}

// Bins the points: a count and a centroid per occupied cell (the kernel sums run over cells).
CellGrid bin_points(const std::vector<Eigen::Vector2d>& points, const MeanShiftSettings& s) {
  CellGrid grid;
  size_grid(points, s, grid);
  grid.occupied_at.assign(static_cast<std::size_t>(grid.nx * grid.ny), -1);
  grid.point_cell.assign(points.size(), -1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    const std::int64_t ix = std::min(grid.column(points[i].x()), grid.nx - 1);
    const std::int64_t iy = std::min(grid.row(points[i].y()), grid.ny - 1);
    std::int32_t& slot = grid.occupied_at[static_cast<std::size_t>(iy * grid.nx + ix)];
    if (slot < 0) {
      slot = static_cast<std::int32_t>(grid.centroid.size());
      grid.centroid.emplace_back(Eigen::Vector2d::Zero());
      grid.count.push_back(0.0);
    }
    grid.centroid[static_cast<std::size_t>(slot)] += points[i];
    grid.count[static_cast<std::size_t>(slot)] += 1.0;
    grid.point_cell[i] = slot;
  }
  for (std::size_t c = 0; c < grid.centroid.size(); ++c) grid.centroid[c] /= grid.count[c];
  return grid;
}

/// A kernel sum at x: the shifted mean and the total weight (the unnormalized density at x).
struct KernelSum {
  Eigen::Vector2d mean;
  double weight;
};

// One Mean Shift step: m(x) = sum K(c - x) w_c c / sum K(c - x) w_c over the cells near x.
KernelSum shifted_mean(const CellGrid& grid, const Eigen::Vector2d& x, const MeanShiftSettings& s) {
  const bool flat = s.kernel == MeanShiftKernel::kFlat;
  const double reach = flat ? s.bandwidth : 3.0 * s.bandwidth;
  const double reach_sq = reach * reach;
  const double inv_two_sigma_sq = 1.0 / (2.0 * s.bandwidth * s.bandwidth);
  const std::int64_t i0 = std::max<std::int64_t>(grid.column(x.x() - reach), 0);
  const std::int64_t i1 = std::min<std::int64_t>(grid.column(x.x() + reach), grid.nx - 1);
  const std::int64_t j0 = std::max<std::int64_t>(grid.row(x.y() - reach), 0);
  const std::int64_t j1 = std::min<std::int64_t>(grid.row(x.y() + reach), grid.ny - 1);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double weight = 0.0;
  for (std::int64_t j = j0; j <= j1; ++j) {
    for (std::int64_t i = i0; i <= i1; ++i) {
      const std::int32_t c = grid.occupied_at[static_cast<std::size_t>(j * grid.nx + i)];
      if (c < 0) continue;
      const auto k = static_cast<std::size_t>(c);
      const double d_sq = (grid.centroid[k] - x).squaredNorm();
      if (d_sq > reach_sq) continue;
      const double w = flat ? grid.count[k] : grid.count[k] * std::exp(-d_sq * inv_two_sigma_sq);
      sum += w * grid.centroid[k];
      weight += w;
    }
  }
  return {weight > 0.0 ? Eigen::Vector2d(sum / weight) : x, weight};
}

/// Raw modes (before merging) and the raw mode of each occupied cell.
struct Climbs {
  std::vector<Eigen::Vector2d> modes;
  std::vector<double> mode_points;
  std::vector<double> mode_density;  ///< Kernel weight at the mode.
  std::vector<std::int32_t> cell_mode;
  /// The density (kernel weight) at each cell's centroid, where a climb from that cell computed it
  /// (its first step); the persistence merge needs it at every cell. Negative: not computed.
  std::vector<double> cell_density;
};

// One climb from a seed cell, until it converges or enters a cell whose mode is known.
void climb(const CellGrid& grid, std::size_t seed, const MeanShiftSettings& s, Climbs& climbs,
           std::vector<std::int32_t>& path) {
  const double tolerance = s.convergence_fraction * s.bandwidth;
  Eigen::Vector2d x = grid.centroid[seed];
  std::int32_t mode = -1;
  path.assign(1, static_cast<std::int32_t>(seed));
  for (int it = 0; it < s.max_iterations && mode < 0; ++it) {
    const KernelSum sum = shifted_mean(grid, x, s);
    if (it == 0) climbs.cell_density[seed] = sum.weight;
    const Eigen::Vector2d next = sum.mean;
    const bool converged = (next - x).norm() < tolerance;
    x = next;
    const std::int32_t c = grid.occupied(x);
    if (c >= 0 && climbs.cell_mode[static_cast<std::size_t>(c)] >= 0) {
      mode = climbs.cell_mode[static_cast<std::size_t>(c)];  // the basin-of-attraction shortcut
    } else if (c >= 0) {
      path.push_back(c);
    }
    if (converged) break;
  }
  if (mode < 0) {
    mode = static_cast<std::int32_t>(climbs.modes.size());
    climbs.modes.push_back(x);
    climbs.mode_points.push_back(0.0);
    climbs.mode_density.push_back(shifted_mean(grid, x, s).weight);
  }
  for (const std::int32_t c : path) {
    if (climbs.cell_mode[static_cast<std::size_t>(c)] < 0) climbs.cell_mode[static_cast<std::size_t>(c)] = mode;
  }
}

std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

// Modes within merge_fraction x bandwidth of each other are one cluster (union-find over a hash
// grid of that size). Returns the root of each raw mode.
std::vector<std::int32_t> merge_modes(const std::vector<Eigen::Vector2d>& modes, double radius) {
  std::vector<std::int32_t> parent(modes.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto key = [&](std::int64_t i, std::int64_t j) { return (i << 32) ^ (j & 0xffffffff); };
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> buckets;
  for (std::size_t m = 0; m < modes.size(); ++m) {
    const auto i = static_cast<std::int64_t>(std::floor(modes[m].x() / radius));
    const auto j = static_cast<std::int64_t>(std::floor(modes[m].y() / radius));
    for (std::int64_t di = -1; di <= 1; ++di) {
      for (std::int64_t dj = -1; dj <= 1; ++dj) {
        const auto it = buckets.find(key(i + di, j + dj));
        if (it == buckets.end()) continue;
        for (const std::int32_t o : it->second) {
          if ((modes[static_cast<std::size_t>(o)] - modes[m]).norm() > radius) continue;
          parent[static_cast<std::size_t>(find_root(parent, o))] = find_root(parent, static_cast<std::int32_t>(m));
        }
      }
    }
    buckets[key(i, j)].push_back(static_cast<std::int32_t>(m));
  }
  for (std::size_t m = 0; m < modes.size(); ++m) parent[m] = find_root(parent, static_cast<std::int32_t>(m));
  return parent;
}

// Persistence merge (as ToMATo, Chazal et al. 2013): two clusters whose cells come within the
// kernel reach of each other are merged when the density on their best connection (the lower of
// the two cells' densities, the highest such pair) is at least min_saddle_ratio of the lower of
// their peaks. A dip in density (a gap, a thinly scanned strip) splits; noise on a plateau does not.
using Saddles = std::unordered_map<std::uint64_t, double>;  ///< Cluster pair -> best connection density.

// The best connection of every pair of clusters with cells within one bandwidth of each other.
Saddles connection_saddles(const CellGrid& grid, const Climbs& climbs, const MeanShiftSettings& s,
                           const std::vector<std::int32_t>& root) {
  std::vector<double> density(grid.centroid.size());
  for (std::size_t c = 0; c < density.size(); ++c) {
    density[c] = climbs.cell_density[c] >= 0.0 ? climbs.cell_density[c] : shifted_mean(grid, grid.centroid[c], s).weight;
  }
  const auto cluster_of = [&](std::size_t c) { return root[static_cast<std::size_t>(climbs.cell_mode[c])]; };
  Saddles saddles;
  const double reach_sq = s.bandwidth * s.bandwidth;
  const auto span = static_cast<std::int64_t>(std::ceil(s.bandwidth / grid.cell));
  for (std::size_t c = 0; c < grid.centroid.size(); ++c) {
    const std::int64_t ci = grid.column(grid.centroid[c].x()), cj = grid.row(grid.centroid[c].y());
    for (std::int64_t j = std::max<std::int64_t>(cj - span, 0); j <= std::min(cj + span, grid.ny - 1); ++j) {
      for (std::int64_t i = std::max<std::int64_t>(ci - span, 0); i <= std::min(ci + span, grid.nx - 1); ++i) {
        const std::int32_t d = grid.occupied_at[static_cast<std::size_t>(j * grid.nx + i)];
        if (d < 0 || static_cast<std::size_t>(d) <= c) continue;
        const auto a = cluster_of(c), b = cluster_of(static_cast<std::size_t>(d));
        if (a == b || (grid.centroid[c] - grid.centroid[static_cast<std::size_t>(d)]).squaredNorm() > reach_sq) continue;
        const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
        double& best = saddles[key];
        best = std::max(best, std::min(density[c], density[static_cast<std::size_t>(d)]));
      }
    }
  }
  return saddles;
}

// Highest connections first, a pair merges when its saddle is at least min_saddle_ratio of the
// lower of the two clusters' peaks (the merged cluster keeps the higher peak).
void merge_by_saddles(const CellGrid& grid, const Climbs& climbs, const MeanShiftSettings& s,
                      std::vector<std::int32_t>& root) {
  const Saddles saddles = connection_saddles(grid, climbs, s, root);
  std::vector<std::pair<double, std::uint64_t>> order;
  for (const auto& [key, saddle] : saddles) order.emplace_back(saddle, key);
  std::sort(order.begin(), order.end(), [](const auto& x, const auto& y) { return x.first != y.first ? x.first > y.first : x.second < y.second; });
  std::vector<double> peak(root.size(), 0.0);
  for (std::size_t m = 0; m < root.size(); ++m) {
    peak[static_cast<std::size_t>(root[m])] = std::max(peak[static_cast<std::size_t>(root[m])], climbs.mode_density[m]);
  }
  std::vector<std::int32_t> parent(root.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& [saddle, key] : order) {
    const std::int32_t a = find_root(parent, static_cast<std::int32_t>(key >> 32));
    const std::int32_t b = find_root(parent, static_cast<std::int32_t>(key & 0xffffffffU));
    if (a == b || saddle < s.min_saddle_ratio * std::min(peak[static_cast<std::size_t>(a)], peak[static_cast<std::size_t>(b)])) continue;
    const std::int32_t keep = peak[static_cast<std::size_t>(a)] >= peak[static_cast<std::size_t>(b)] ? a : b;
    parent[static_cast<std::size_t>(a == keep ? b : a)] = keep;
  }
  for (auto& r : root) r = find_root(parent, r);
}

// Clusters from the merged modes: the point-weighted mean mode, sizes, largest first.
MeanShiftResult make_clusters(const CellGrid& grid, const Climbs& climbs, const std::vector<std::int32_t>& root) {
  std::vector<std::int32_t> raw_cluster(root.size(), -1);
  std::vector<Eigen::Vector2d> sums;
  std::vector<double> weights;
  for (std::size_t m = 0; m < root.size(); ++m) {
    const auto r = static_cast<std::size_t>(root[m]);
    if (raw_cluster[r] < 0) {
      raw_cluster[r] = static_cast<std::int32_t>(sums.size());
      sums.emplace_back(Eigen::Vector2d::Zero());
      weights.push_back(0.0);
    }
    raw_cluster[m] = raw_cluster[r];
    sums[static_cast<std::size_t>(raw_cluster[m])] += climbs.mode_points[m] * climbs.modes[m];
    weights[static_cast<std::size_t>(raw_cluster[m])] += climbs.mode_points[m];
  }
  std::vector<std::size_t> order(sums.size());
  std::iota(order.begin(), order.end(), 0);
  const auto mode_of = [&](std::size_t c) { return Eigen::Vector2d(sums[c] / weights[c]); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (weights[a] != weights[b]) return weights[a] > weights[b];
    const Eigen::Vector2d ma = mode_of(a), mb = mode_of(b);
    return ma.x() != mb.x() ? ma.x() < mb.x() : ma.y() < mb.y();
  });
  std::vector<std::int32_t> rank(order.size());
  MeanShiftResult result;
  for (std::size_t k = 0; k < order.size(); ++k) {
    rank[order[k]] = static_cast<std::int32_t>(k);
    result.modes.push_back(mode_of(order[k]));
    result.cluster_sizes.push_back(static_cast<std::size_t>(weights[order[k]]));
  }
  result.labels.assign(grid.point_cell.size(), -1);
  for (std::size_t i = 0; i < grid.point_cell.size(); ++i) {
    if (grid.point_cell[i] < 0) continue;
    const auto raw = climbs.cell_mode[static_cast<std::size_t>(grid.point_cell[i])];
    result.labels[i] = rank[static_cast<std::size_t>(raw_cluster[static_cast<std::size_t>(raw)])];
  }
  return result;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument(what);
}

// A segment's own plane: PCA of its points (Eq. 3 on the segment), oriented as its plane.
void fit_segment(const std::vector<Eigen::Vector3f>& points, const ExtractedPlane& plane, PlaneSegment& segment) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const std::size_t i : segment.indices) sum += points[i].cast<double>();
  const double n = static_cast<double>(segment.indices.size());
  segment.centroid = sum / n;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const std::size_t i : segment.indices) {
    const Eigen::Vector3d d = points[i].cast<double>() - segment.centroid;
    scatter.noalias() += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter / n);
  Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();
  if (normal.dot(plane.normal) < 0.0) normal = -normal;
  segment.normal = normal;
  segment.offset = normal.dot(segment.centroid);
  segment.rms = std::sqrt(std::max(solver.eigenvalues()(0), 0.0));
}

// Section IV: one plane's inliers in its 2D frame, Mean Shift, one segment per cluster.
void segment_one_plane(const std::vector<Eigen::Vector3f>& points, const PlaneExtractionResult& planes,
                       std::size_t p, const SegmentationSettings& s, PlaneSegmentation& out) {
  const ExtractedPlane& plane = planes.planes[p];
  const geometry::PlaneFrame frame = geometry::make_plane_frame(plane.normal, plane.offset, plane.centroid);
  std::vector<Eigen::Vector2d> flat(plane.inliers.size());
  for (std::size_t k = 0; k < plane.inliers.size(); ++k) {
    if (plane.inliers[k] >= points.size()) {  // the message only when it is needed: this loop is hot
      throw InvalidArgument("segment_planes: inlier index " + std::to_string(plane.inliers[k]) + " is out of range (" +
                            std::to_string(points.size()) + " points)");
    }
    flat[k] = frame.to_2d(points[plane.inliers[k]].cast<double>());
  }
  const MeanShiftResult clusters = mean_shift(flat, s.mean_shift);
  std::vector<PlaneSegment> segments(clusters.modes.size());
  for (std::size_t k = 0; k < plane.inliers.size(); ++k) {
    if (clusters.labels[k] >= 0) segments[static_cast<std::size_t>(clusters.labels[k])].indices.push_back(plane.inliers[k]);
  }
  for (std::size_t c = 0; c < segments.size(); ++c) {
    PlaneSegment& segment = segments[c];
    if (segment.indices.size() < s.min_segment_points) {
      out.unsegmented.insert(out.unsegmented.end(), segment.indices.begin(), segment.indices.end());
      continue;
    }
    segment.plane = p;
    segment.mode = frame.to_3d(clusters.modes[c]);
    fit_segment(points, plane, segment);
    out.segments.push_back(std::move(segment));
  }
}

}  // namespace

void MeanShiftSettings::validate() const {
  require(std::isfinite(bandwidth) && bandwidth > 0.0,
          "MeanShiftSettings: bandwidth must be finite and > 0 [m], got " + std::to_string(bandwidth));
  require(merge_fraction > 0.0 && merge_fraction <= 2.0,
          "MeanShiftSettings: merge_fraction must be in (0, 2], got " + std::to_string(merge_fraction));
  require(convergence_fraction > 0.0 && convergence_fraction < 1.0,
          "MeanShiftSettings: convergence_fraction must be in (0, 1), got " + std::to_string(convergence_fraction));
  require(min_saddle_ratio >= 0.0 && min_saddle_ratio <= 1.0,
          "MeanShiftSettings: min_saddle_ratio must be in [0, 1], got " + std::to_string(min_saddle_ratio));
  require(max_iterations >= 1, "MeanShiftSettings: max_iterations must be >= 1, got " + std::to_string(max_iterations));
  require(max_cells >= 1, "MeanShiftSettings: max_cells must be >= 1");
}

void SegmentationSettings::validate() const {
  mean_shift.validate();
  require(min_segment_points >= 1, "SegmentationSettings: min_segment_points must be >= 1");
}

MeanShiftResult mean_shift(const std::vector<Eigen::Vector2d>& points, const MeanShiftSettings& settings) {
  settings.validate();
  const bool any_finite = std::any_of(points.begin(), points.end(), [](const Eigen::Vector2d& p) { return p.allFinite(); });
  if (!any_finite) return MeanShiftResult{{}, {}, std::vector<std::int32_t>(points.size(), -1)};
  // Bin the points, then climb from every occupied cell whose mode is not known yet.
  const CellGrid grid = bin_points(points, settings);
  Climbs climbs;
  climbs.cell_mode.assign(grid.centroid.size(), -1);
  climbs.cell_density.assign(grid.centroid.size(), -1.0);
  std::vector<std::int32_t> path;
  for (std::size_t c = 0; c < grid.centroid.size(); ++c) {
    if (climbs.cell_mode[c] < 0) climb(grid, c, settings, climbs, path);
  }
  for (std::size_t c = 0; c < grid.centroid.size(); ++c) {
    climbs.mode_points[static_cast<std::size_t>(climbs.cell_mode[c])] += grid.count[c];
  }
  // Merge modes within a fraction of the bandwidth; the points follow their cell's mode.
  std::vector<std::int32_t> root = merge_modes(climbs.modes, settings.merge_fraction * settings.bandwidth);
  // Merge clusters whose density does not dip between them (persistence).
  merge_by_saddles(grid, climbs, settings, root);
  return make_clusters(grid, climbs, root);
}

PlaneSegmentation segment_planes(const std::vector<Eigen::Vector3f>& points, const PlaneExtractionResult& planes,
                                 const SegmentationSettings& settings, int num_threads) {
  settings.validate();
  if (num_threads < 0) throw InvalidArgument("segment_planes: num_threads must be >= 0, got " + std::to_string(num_threads));
  // Plane by plane into its own slot, then joined in plane order: the same for any thread count.
  std::vector<PlaneSegmentation> per_plane(planes.planes.size());
  parallel::for_each_index(per_plane.size(), parallel::thread_count(num_threads),
                           [&](std::size_t p) { segment_one_plane(points, planes, p, settings, per_plane[p]); });
  PlaneSegmentation out;
  for (PlaneSegmentation& part : per_plane) {
    std::move(part.segments.begin(), part.segments.end(), std::back_inserter(out.segments));
    out.unsegmented.insert(out.unsegmented.end(), part.unsegmented.begin(), part.unsegmented.end());
  }
  std::sort(out.unsegmented.begin(), out.unsegmented.end());
  return out;
}

}  // namespace planemap
