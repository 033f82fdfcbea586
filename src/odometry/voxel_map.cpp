// The odometry's local map: bounded points per voxel, least-squares planes (eq. 2-3 of the 6D-SLAM
// paper: plane fit and MSE planarity) and normal-pair descriptors of the non-planar voxels.
#include "planemap/voxel_map.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>

#include <Eigen/Eigenvalues>

#include "planemap/error.hpp"
#include "planemap/normal_histogram.hpp"
#include "voxel_key.hpp"

namespace planemap {
namespace {

using namespace odometry_internal;

bool key_in_range(const VoxelKey& key) noexcept {
  return (key.array().cast<std::int64_t>() >= -kKeyOffset).all() && (key.array().cast<std::int64_t>() < kKeyOffset).all();
}

// Least-squares plane of @p points: centroid, normal (smallest eigenvector) and RMS distance.
void fit_plane(std::span<const Eigen::Vector3d> points, Eigen::Vector3d& centroid, Eigen::Vector3d& normal, double& rms) {
  centroid.setZero();
  for (const Eigen::Vector3d& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) covariance += (p - centroid) * (p - centroid).transpose();
  covariance /= static_cast<double>(points.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(covariance);
  normal = eigen.eigenvectors().col(0);
  rms = std::sqrt(std::max(eigen.eigenvalues()(0), 0.0));
}

// Local normal of every point: the plane through it and its nearest neighbours in the voxel.
std::vector<Eigen::Vector3f> local_normals(std::span<const Eigen::Vector3d> points, int neighbors) {
  const std::size_t k = std::min(points.size(), static_cast<std::size_t>(neighbors));
  std::vector<Eigen::Vector3f> normals;
  normals.reserve(points.size());
  std::vector<std::pair<double, std::size_t>> by_distance(points.size());
  std::vector<Eigen::Vector3d> nearest(k);
  for (const Eigen::Vector3d& p : points) {
    for (std::size_t j = 0; j < points.size(); ++j) by_distance[j] = {(points[j] - p).squaredNorm(), j};
    std::nth_element(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(k - 1), by_distance.end());
    for (std::size_t j = 0; j < k; ++j) nearest[j] = points[by_distance[j].second];
    Eigen::Vector3d centroid, normal;
    double rms = 0.0;
    fit_plane(nearest, centroid, normal, rms);
    normals.push_back(normal.cast<float>());
  }
  return normals;
}

}  // namespace

VoxelMap::VoxelMap(double voxel_size_m, int max_points_per_voxel) : voxel_size_(voxel_size_m), max_points_(max_points_per_voxel) {
  if (!(voxel_size_m > 0.0) || !std::isfinite(voxel_size_m)) {
    throw InvalidArgument("VoxelMap: voxel size must be > 0 and finite, got " + std::to_string(voxel_size_m));
  }
  if (max_points_per_voxel < 1) throw InvalidArgument("VoxelMap: max points per voxel must be >= 1");
}

std::uint64_t VoxelMap::encode(const VoxelKey& key) noexcept {
  return encode_key(key.x(), key.y(), key.z());
}

VoxelKey VoxelMap::decode(std::uint64_t code) noexcept {
  return decode_key(code);
}

VoxelKey VoxelMap::key_of(const Eigen::Vector3d& point) const noexcept {
  return (point / voxel_size_).array().floor().cast<int>();
}

const Voxel* VoxelMap::find(const VoxelKey& key) const noexcept {
  if (!key_in_range(key)) return nullptr;
  const auto it = voxels_.find(encode(key));
  return it == voxels_.end() ? nullptr : &it->second;
}

std::size_t VoxelMap::num_points() const noexcept {
  std::size_t n = 0;
  for (const auto& [code, voxel] : voxels_) n += voxel.points.size();
  return n;
}

std::vector<Eigen::Vector3d> VoxelMap::points() const {
  std::vector<Eigen::Vector3d> all;
  all.reserve(num_points());
  for (const auto& [code, voxel] : voxels_) all.insert(all.end(), voxel.points.begin(), voxel.points.end());
  return all;
}

void VoxelMap::add_points(std::span<const Eigen::Vector3d> points) {
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) throw InvalidArgument("VoxelMap::add_points: a point is not finite");
    std::uint64_t code = 0;
    if (!cell_code(p, 1.0 / voxel_size_, code)) {
      throw InvalidArgument("VoxelMap::add_points: a point lies beyond the map's key range (+-2^20 voxels)");
    }
    // A full voxel keeps its points: the map stays bounded and its old geometry stable.
    Voxel& voxel = voxels_[code];
    if (voxel.points.size() >= static_cast<std::size_t>(max_points_)) continue;
    if (voxel.points.empty()) voxel.points.reserve(static_cast<std::size_t>(max_points_));
    voxel.points.push_back(p);
    const std::size_t n = voxel.points.size();
    if (voxel.dirty || (n < 2 * std::size_t{voxel.fitted_points} && n < static_cast<std::size_t>(max_points_))) continue;
    voxel.dirty = true;
    dirty_.push_back(code);
  }
}

void VoxelMap::remove_far_from(const Eigen::Vector3d& center, double radius_m) {
  const double radius2 = radius_m * radius_m;
  std::erase_if(voxels_, [&](const auto& entry) {
    const Voxel& v = entry.second;
    return !v.points.empty() && (v.points.front() - center).squaredNorm() > radius2;
  });
}

namespace {

void check_geometry_settings(const VoxelGeometrySettings& settings) {
  if (settings.min_points < 3 || !(settings.max_plane_rms_m > 0.0) || settings.histogram_bins < 1 || settings.normal_neighbors < 3) {
    throw InvalidArgument("VoxelGeometrySettings: min_points >= 3, max_plane_rms_m > 0, histogram_bins >= 1 and normal_neighbors >= 3");
  }
}

// The plane and planarity of the voxel's first @p count points (eqs. 2-3), then the descriptor if
// it is not planar.
void compute_geometry(Voxel& voxel, std::size_t count, const VoxelGeometrySettings& settings) {
  voxel.dirty = false;
  voxel.fitted_points = static_cast<std::uint32_t>(count);
  voxel.has_plane = count >= static_cast<std::size_t>(settings.min_points);
  voxel.planar = false;
  voxel.descriptor.clear();
  if (!voxel.has_plane) return;
  const std::span<const Eigen::Vector3d> points(voxel.points.data(), count);
  fit_plane(points, voxel.centroid, voxel.normal, voxel.plane_rms_m);
  voxel.planar = voxel.plane_rms_m < settings.max_plane_rms_m;
  if (!voxel.planar) voxel.descriptor = normal_dot_histogram(local_normals(points, settings.normal_neighbors), settings.histogram_bins);
}

}  // namespace

void VoxelMap::update_geometry(const VoxelGeometrySettings& settings) {
  check_geometry_settings(settings);
  // Each dirty voxel once, over all its points.
  std::sort(dirty_.begin(), dirty_.end());
  dirty_.erase(std::unique(dirty_.begin(), dirty_.end()), dirty_.end());
  for (const std::uint64_t code : dirty_) {
    const auto it = voxels_.find(code);
    if (it != voxels_.end()) compute_geometry(it->second, it->second.points.size(), settings);
  }
  dirty_.clear();
}

void VoxelMap::restore_voxel(std::span<const Eigen::Vector3d> points, std::size_t fitted_points, const VoxelGeometrySettings& settings) {
  check_geometry_settings(settings);
  if (points.empty() || points.size() > static_cast<std::size_t>(max_points_) || fitted_points > points.size()) {
    throw InvalidArgument("VoxelMap::restore_voxel: 1 to max_points_per_voxel points, fitted_points <= their number");
  }
  std::uint64_t code = 0;
  if (!std::all_of(points.begin(), points.end(), [](const Eigen::Vector3d& p) { return p.allFinite(); }) ||
      !cell_code(points.front(), 1.0 / voxel_size_, code)) {
    throw InvalidArgument("VoxelMap::restore_voxel: a point is not finite or beyond the key range");
  }
  Voxel& voxel = voxels_[code];
  voxel = Voxel{};
  voxel.points.assign(points.begin(), points.end());
  compute_geometry(voxel, fitted_points, settings);
}

std::vector<Eigen::Vector3d> voxel_downsample(std::span<const Eigen::Vector3d> points, double cell_m) {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m)) throw InvalidArgument("voxel_downsample: cell must be > 0 and finite");
  std::vector<Eigen::Vector3d> kept;
  std::unordered_set<std::uint64_t> occupied;
  occupied.reserve(points.size());
  const double inverse = 1.0 / cell_m;
  for (const Eigen::Vector3d& p : points) {
    std::uint64_t code = 0;
    if (cell_code(p, inverse, code) && occupied.insert(code).second) kept.push_back(p);
  }
  return kept;
}

}  // namespace planemap
