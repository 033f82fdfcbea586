#pragma once
/// @file voxel_map.hpp
/// @brief The local map of the odometry: a sparse grid of voxels, each keeping a bounded number of
/// points, its plane (least squares, MSE planarity) and, when it is not planar, the paper's
/// normal-pair histogram descriptor.
///
/// Thread rules: a VoxelMap is not synchronised; reading it from several threads is safe while
/// nobody writes it.

#include <cstddef>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace planemap {

/// Integer coordinates of a voxel: floor(p / voxel_size) per axis.
using VoxelKey = Eigen::Vector3i;

/// How each voxel's plane and descriptor are computed (VoxelMap::update_geometry()).
struct VoxelGeometrySettings {
  int min_points = 5;                 ///< Fewer points: no plane, no descriptor, >= 3.
  /// A voxel is planar when the RMS distance of its points to their least-squares plane is below
  /// this [m] (the paper's MSE test, eq. 3, as a distance), > 0.
  double max_plane_rms_m = 0.04;
  int histogram_bins = 32;            ///< Bins of the descriptor (the paper: 1000), >= 1.
  int normal_neighbors = 6;           ///< Points (the point included) behind each local normal, >= 3.
};

struct Voxel {
  std::vector<Eigen::Vector3d> points;      ///< At most max_points_per_voxel, map frame [m].
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< Of the least-squares plane (sign arbitrary).
  double plane_rms_m = 0.0;
  bool has_plane = false;                   ///< Enough points for a plane (planar or not).
  bool planar = false;
  std::vector<float> descriptor;            ///< Non-planar voxels only: normal_dot_histogram().
  /// The plane and descriptor are out of date: the points doubled (or filled the voxel) since they
  /// were last computed. Refitting on every new point would cost most of a scan's map update for
  /// planes that barely move.
  bool dirty = false;
  std::uint32_t fitted_points = 0;          ///< Points when the geometry was last computed.
};

/// Sparse voxel map with a bounded number of points per voxel (KISS-ICP's local map, with the
/// planes and descriptors of the 6D-SLAM paper).
class VoxelMap {
 public:
  /// @throws InvalidArgument when voxel_size_m <= 0 or max_points_per_voxel < 1.
  VoxelMap(double voxel_size_m, int max_points_per_voxel);
  VoxelMap(const VoxelMap&) = delete;
  VoxelMap& operator=(const VoxelMap&) = delete;
  VoxelMap(VoxelMap&&) noexcept = default;
  VoxelMap& operator=(VoxelMap&&) noexcept = default;

  /// Adds points (map frame) to their voxels; a full voxel ignores further points.
  /// @throws InvalidArgument for a non-finite point or one beyond the key range (+-2^20 voxels).
  void add_points(std::span<const Eigen::Vector3d> points);
  /// Drops the voxels whose centroid is farther than @p radius_m from @p center.
  void remove_far_from(const Eigen::Vector3d& center, double radius_m);
  /// Recomputes the plane and descriptor of every dirty voxel.
  void update_geometry(const VoxelGeometrySettings& settings);
  /// Puts back one voxel as it was saved: its points (in order), and its geometry computed from the
  /// first @p fitted_points of them, as update_geometry() did when they were all it had. Replaces a
  /// voxel already there. @throws InvalidArgument for no or too many points, fitted_points beyond
  /// them, or a point that is not finite.
  void restore_voxel(std::span<const Eigen::Vector3d> points, std::size_t fitted_points, const VoxelGeometrySettings& settings);
  void clear() noexcept { voxels_.clear(); }

  [[nodiscard]] VoxelKey key_of(const Eigen::Vector3d& point) const noexcept;
  /// The voxel at @p key, or nullptr.
  [[nodiscard]] const Voxel* find(const VoxelKey& key) const noexcept;
  [[nodiscard]] double voxel_size() const noexcept { return voxel_size_; }
  [[nodiscard]] int max_points_per_voxel() const noexcept { return max_points_; }
  [[nodiscard]] std::size_t num_voxels() const noexcept { return voxels_.size(); }
  [[nodiscard]] std::size_t num_points() const noexcept;
  [[nodiscard]] bool empty() const noexcept { return voxels_.empty(); }
  /// Every stored point, voxel by voxel.
  [[nodiscard]] std::vector<Eigen::Vector3d> points() const;

  /// Calls f(key, voxel) for every voxel (unspecified order).
  template <typename F>
  void for_each(F&& f) const {
    for (const auto& [code, voxel] : voxels_) f(decode(code), voxel);
  }

 private:
  [[nodiscard]] static std::uint64_t encode(const VoxelKey& key) noexcept;
  [[nodiscard]] static VoxelKey decode(std::uint64_t code) noexcept;

  double voxel_size_;
  int max_points_;
  std::unordered_map<std::uint64_t, Voxel> voxels_;
  std::vector<std::uint64_t> dirty_;  // voxels changed since update_geometry()
};

/// Keeps the first point of every cube of @p cell_m (KISS-ICP's voxel downsampling: no averaging, so
/// the kept points are measured ones).
/// @throws InvalidArgument when cell_m <= 0.
[[nodiscard]] std::vector<Eigen::Vector3d> voxel_downsample(std::span<const Eigen::Vector3d> points, double cell_m);

}  // namespace planemap
