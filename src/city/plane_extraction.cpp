// Random plane extraction: Section III-B, Table III and Eq. 3 of "3D City Models: Mapping Approach
// using LIDAR technology".
#include "planemap/plane_extraction.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>

#include "planemap/error.hpp"

namespace planemap {
namespace {

/// nanoflann's view of the considered points.
struct PointsAdaptor {
  const std::vector<Eigen::Vector3f>& points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points.size(); }
  [[nodiscard]] float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][static_cast<int>(dim)]; }
  template <typename Box>
  bool kdtree_get_bbox(Box& /*box*/) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>, PointsAdaptor,
                                                   3, std::uint32_t>;

/// A plane fitted to a point set, with the spread of the set along the plane's axes.
struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double sigma_min = 0.0;  ///< RMS distance of the points from the plane [m].
  double sigma_mid = 0.0;  ///< RMS spread along the second principal axis [m].
};

/// The points the extraction works on: the finite, distinct considered points, compacted.
struct WorkSet {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::size_t> original;  ///< Index in the caller's points, ascending.
};

WorkSet make_work_set(const std::vector<Eigen::Vector3f>& points, const std::vector<std::size_t>& indices) {
  std::vector<std::size_t> sorted = indices;
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  if (!sorted.empty() && sorted.back() >= points.size()) {
    throw InvalidArgument("extract_planes: index " + std::to_string(sorted.back()) + " is out of range (" +
                          std::to_string(points.size()) + " points)");
  }
  WorkSet set;
  set.points.reserve(sorted.size());
  set.original.reserve(sorted.size());
  for (const std::size_t i : sorted) {
    if (!points[i].allFinite()) continue;
    set.points.push_back(points[i]);
    set.original.push_back(i);
  }
  return set;
}

// Eq. 3: the plane B x + C y + D z + E = 0 through the points is the singular vector of the
// smallest singular value of A. On centred points that is the eigenvector of the smallest
// eigenvalue of their covariance (the same total-least-squares plane, better conditioned).
PlaneFit fit_plane(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& ids) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const std::uint32_t i : ids) sum += points[i].cast<double>();
  const double n = static_cast<double>(ids.size());
  PlaneFit fit;
  fit.centroid = sum / n;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const std::uint32_t i : ids) {
    const Eigen::Vector3d d = points[i].cast<double>() - fit.centroid;
    scatter.noalias() += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter / n);
  fit.normal = solver.eigenvectors().col(0).normalized();  // eigenvalues ascending
  fit.sigma_min = std::sqrt(std::max(solver.eigenvalues()(0), 0.0));
  fit.sigma_mid = std::sqrt(std::max(solver.eigenvalues()(1), 0.0));
  return fit;
}

// Step (i): the seed and its nearest remaining neighbours (up to k of the 2k nearest points).
void seed_neighbourhood(const KdTree& tree, const WorkSet& set, const std::vector<char>& removed, std::uint32_t seed,
                        int k, std::vector<std::uint32_t>& out) {
  const std::size_t query = std::min<std::size_t>(2 * static_cast<std::size_t>(k), set.points.size());
  std::vector<std::uint32_t> ids(query);
  std::vector<float> distances(query);
  const std::size_t found = tree.knnSearch(set.points[seed].data(), query, ids.data(), distances.data());
  out.clear();
  for (std::size_t j = 0; j < found && out.size() < static_cast<std::size_t>(k); ++j) {
    if (!removed[ids[j]]) out.push_back(ids[j]);
  }
}

/// The remaining points, ascending (so the draws stay repeatable), with their coordinates in three
/// arrays in the same order: the inlier pass over them is a plain loop the compiler vectorizes.
struct Pool {
  std::vector<std::uint32_t> ids;
  std::vector<float> x, y, z;

  [[nodiscard]] std::size_t size() const noexcept { return ids.size(); }
  void assign(const WorkSet& set) {
    const std::size_t n = set.points.size();
    ids.resize(n);
    x.resize(n), y.resize(n), z.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      ids[i] = static_cast<std::uint32_t>(i);
      x[i] = set.points[i].x(), y[i] = set.points[i].y(), z[i] = set.points[i].z();
    }
  }
  // Keeps the entries whose point is not removed, in order.
  void compact(const std::vector<char>& removed) {
    std::size_t kept = 0;
    for (std::size_t j = 0; j < ids.size(); ++j) {
      if (removed[ids[j]] != 0) continue;
      ids[kept] = ids[j], x[kept] = x[j], y[kept] = y[j], z[kept] = z[j];
      ++kept;
    }
    ids.resize(kept), x.resize(kept), y.resize(kept), z.resize(kept);
  }
};

// Step (iii): the remaining points within epsilon of the plane (float, as the points are). First a
// byte per point (a loop the compiler vectorizes), then the few inliers picked out eight bytes at a
// time.
void collect_inliers(const Pool& pool, const PlaneFit& fit, double epsilon, std::vector<std::uint8_t>& hit,
                     std::vector<std::uint32_t>& out) {
  const auto nx = static_cast<float>(fit.normal.x()), ny = static_cast<float>(fit.normal.y()),
             nz = static_cast<float>(fit.normal.z());
  const auto cx = static_cast<float>(fit.centroid.x()), cy = static_cast<float>(fit.centroid.y()),
             cz = static_cast<float>(fit.centroid.z());
  const auto eps = static_cast<float>(epsilon);
  const std::size_t n = pool.size();
  hit.resize((n + 7) / 8 * 8);
  std::fill(hit.begin() + static_cast<std::ptrdiff_t>(n), hit.end(), std::uint8_t{0});  // the last word's tail
  const float* x = pool.x.data();
  const float* y = pool.y.data();
  const float* z = pool.z.data();
  std::uint8_t* h = hit.data();
  for (std::size_t j = 0; j < n; ++j) {
    h[j] = std::abs(nx * (x[j] - cx) + ny * (y[j] - cy) + nz * (z[j] - cz)) <= eps ? 1 : 0;
  }
  out.clear();
  for (std::size_t j = 0; j < n; j += 8) {
    std::uint64_t word = 0;
    std::memcpy(&word, h + j, sizeof(word));
    if (word == 0) continue;
    for (std::size_t k = 0; k < 8; ++k)
      if (h[j + k] != 0) out.push_back(pool.ids[j + k]);
  }
}

// Steps (iv)-(vi): refit on the inliers and collect again; the final model is fitted to S_j.
PlaneFit refine_plane(const WorkSet& set, const Pool& pool, PlaneFit fit, const PlaneExtractionSettings& s,
                      std::vector<std::uint8_t>& hit, std::vector<std::uint32_t>& inliers) {
  for (int r = 0; r < s.refine_iterations && inliers.size() > s.min_inliers; ++r) {
    fit = fit_plane(set.points, inliers);
    collect_inliers(pool, fit, s.inlier_distance, hit, inliers);
  }
  if (inliers.size() > s.min_inliers) fit = fit_plane(set.points, inliers);
  return fit;
}

ExtractedPlane make_plane(const WorkSet& set, const PlaneFit& fit, const std::vector<std::uint32_t>& inliers,
                          const Eigen::Vector3d& viewpoint) {
  ExtractedPlane plane;
  plane.normal = fit.normal.dot(viewpoint - fit.centroid) < 0.0 ? Eigen::Vector3d(-fit.normal) : fit.normal;
  plane.centroid = fit.centroid;
  plane.offset = plane.normal.dot(fit.centroid);
  plane.inliers.reserve(inliers.size());
  double sum_sq = 0.0;
  for (const std::uint32_t i : inliers) {
    plane.inliers.push_back(set.original[i]);
    const double d = plane.normal.dot(set.points[i].cast<double>()) - plane.offset;
    sum_sq += d * d;
  }
  plane.rms = inliers.empty() ? 0.0 : std::sqrt(sum_sq / static_cast<double>(inliers.size()));
  return plane;
}

// Step (vii): S <- S \ S_j.
void remove_inliers(const std::vector<std::uint32_t>& inliers, std::vector<char>& removed, Pool& pool) {
  for (const std::uint32_t i : inliers) removed[i] = 1;
  pool.compact(removed);
}

/// The state of one extraction: the points, their KD-tree, what remains.
struct Search {
  const WorkSet& set;
  const KdTree& tree;
  const PlaneExtractionSettings& settings;
  const Eigen::Vector3d& viewpoint;
  Pool pool;
  std::vector<char> removed;
  std::vector<std::uint32_t> neighbours;
  std::vector<std::uint32_t> inliers;
  std::vector<std::uint8_t> hit;
};

// One try of Table III from @p seed; true when it found a plane (added to @p result).
bool try_plane(Search& s, std::uint32_t seed, PlaneExtractionResult& result) {
  // (i) the seed and its neighbours.
  seed_neighbourhood(s.tree, s.set, s.removed, seed, s.settings.num_neighbors, s.neighbours);
  if (s.neighbours.size() < std::max<std::size_t>(3, static_cast<std::size_t>(s.settings.num_neighbors) / 2)) {
    return false;
  }
  // (ii) the model plane of the neighbourhood (Eq. 3), if it is a plane at all.
  const PlaneFit seed_fit = fit_plane(s.set.points, s.neighbours);
  // Spread in two directions, also in absolute terms: duplicate or collinear points (all sigmas 0)
  // fix no plane.
  if (seed_fit.sigma_min > s.settings.max_seed_rms || seed_fit.sigma_mid < 3.0 * seed_fit.sigma_min ||
      seed_fit.sigma_mid < 0.1 * s.settings.inlier_distance) {
    return false;
  }
  // (iii) its inliers among the remaining points; accept when more than N.
  collect_inliers(s.pool, seed_fit, s.settings.inlier_distance, s.hit, s.inliers);
  if (s.inliers.size() <= s.settings.min_inliers) return false;
  // (iv)-(vi) the final model from the inliers; (vii) remove them.
  const PlaneFit fit = refine_plane(s.set, s.pool, seed_fit, s.settings, s.hit, s.inliers);
  if (s.inliers.size() <= s.settings.min_inliers) return false;
  result.planes.push_back(make_plane(s.set, fit, s.inliers, s.viewpoint));
  remove_inliers(s.inliers, s.removed, s.pool);
  return true;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument("PlaneExtractionSettings: " + what);
}

}  // namespace

void PlaneExtractionSettings::validate() const {
  require(num_neighbors >= 3, "num_neighbors must be >= 3, got " + std::to_string(num_neighbors));
  require(std::isfinite(inlier_distance) && inlier_distance > 0.0,
          "inlier_distance must be finite and > 0 [m], got " + std::to_string(inlier_distance));
  require(min_inliers >= 3, "min_inliers must be >= 3, got " + std::to_string(min_inliers));
  require(max_consecutive_failures >= 1,
          "max_consecutive_failures must be >= 1, got " + std::to_string(max_consecutive_failures));
  require(!std::isnan(max_seed_rms) && max_seed_rms > 0.0,
          "max_seed_rms must be > 0 [m] (infinity disables the check), got " + std::to_string(max_seed_rms));
  require(refine_iterations >= 1, "refine_iterations must be >= 1, got " + std::to_string(refine_iterations));
}

PlaneExtractionResult extract_planes(const std::vector<Eigen::Vector3f>& points, const std::vector<std::size_t>& indices,
                                     const PlaneExtractionSettings& settings, const Eigen::Vector3d& viewpoint) {
  settings.validate();
  if (!viewpoint.allFinite()) throw InvalidArgument("extract_planes: the viewpoint is not finite");
  const WorkSet set = make_work_set(points, indices);
  PlaneExtractionResult result;
  if (set.points.empty()) return result;
  if (set.points.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidArgument("extract_planes: more than 2^32 points");
  }
  const PointsAdaptor adaptor{set.points};
  const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(32));  // 32: faster to build, queries as fast (measured on KITTI)
  Search search{set, tree, settings, viewpoint, {}, std::vector<char>(set.points.size(), 0), {}, {}, {}};
  search.pool.assign(set);
  std::mt19937_64 rng(settings.seed);
  int failures = 0;
  // Table III: "Do ... until (C < M)", with a bound on failed tries in a row.
  while (search.pool.size() >= std::max<std::size_t>(settings.min_remaining, 3) &&
         failures < settings.max_consecutive_failures) {
    ++result.tries;
    const std::uint32_t seed = search.pool.ids[static_cast<std::size_t>(rng() % search.pool.size())];
    if (try_plane(search, seed, result)) {
      failures = 0;
    } else {
      ++failures;
      ++result.failed_tries;
    }
  }
  const std::vector<std::uint32_t>& pool = search.pool.ids;
  result.remaining.reserve(pool.size());
  for (const std::uint32_t i : pool) result.remaining.push_back(set.original[i]);
  return result;
}

PlaneExtractionResult extract_planes(const PointCloud& cloud, const std::vector<std::size_t>& indices,
                                     const PlaneExtractionSettings& settings) {
  return extract_planes(cloud.points, indices, settings, cloud.sensor_origin());
}


}  // namespace planemap
