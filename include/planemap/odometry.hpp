#pragma once
/// @file odometry.hpp
/// @brief LIDAR odometry / 6-DoF SLAM from the 6D-SLAM paper (Section VI): per scan, a propagation
/// stage (constant-velocity prediction, the scan's non-planar voxels matched to the map by their
/// descriptors) and a correction stage (RANSAC + least-squares rigid transform over the matched
/// centroids, eqs. 5-7), refined by point-to-plane ICP against the map's planar voxels; then the scan
/// joins the map.
///
/// Frames: scans are given in the sensor frame (a cloud whose sensor_pose is not the identity is
/// first brought into it); poses are T_map_sensor, the map frame being the first scan's sensor frame.
/// Units: metres, radians.
///
/// Thread rules: one OdometryPipeline per sequence; its methods must not be called concurrently.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "planemap/descriptor_matching.hpp"
#include "planemap/point_cloud.hpp"
#include "planemap/point_to_plane_icp.hpp"
#include "planemap/rigid_transform.hpp"
#include "planemap/voxel_map.hpp"

namespace planemap {

/// All parameters of the odometry. Defaults suit a car-mounted 64-ring LIDAR (KITTI); for indoor
/// scans use a smaller voxel (0.25-0.5 m) and max range.
struct OdometryConfig {
  double voxel_size_m = 1.0;            ///< Map voxel (KISS-ICP: max range / 100) [m], > 0.
  double min_range_m = 2.5;             ///< Nearer points (the vehicle itself) are dropped [m], >= 0.
  double max_range_m = 100.0;           ///< Farther points are dropped [m], > min_range_m.
  int max_points_per_voxel = 20;        ///< Bound on the map's points per voxel, >= 1.
  /// The scan joins the map downsampled to cells of this fraction of a voxel (0.25: up to 64 points
  /// offered per voxel, enough for the descriptors' local normals), in (0, 1].
  double frame_cell_ratio = 0.25;
  /// ICP registers the scan downsampled to cells of this many voxels (KISS-ICP: 1.5), > 0.
  double source_cell_ratio = 1.5;
  double local_map_radius_m = 100.0;    ///< Voxels farther from the sensor are forgotten [m], > 0.
  VoxelGeometrySettings geometry;       ///< Planes and descriptors of the voxels.
  bool use_descriptors = true;          ///< Run the paper's descriptor matching before ICP.
  DescriptorMatchSettings matching;
  RansacSettings ransac;
  /// A descriptor correction moving the prediction more than this is refused (a wrong consensus);
  /// ICP then starts from the prediction [m].
  double max_descriptor_correction_m = 2.0;
  IcpSettings icp;                      ///< max_correspondence_m / kernel_scale_m are adapted per scan.
  double initial_threshold_m = 2.0;     ///< Correspondence bound before any motion is seen [m], > 0.
  double min_motion_m = 0.1;            ///< Model errors below this do not adapt the bound [m], >= 0.
  /// Cell of the global map written by --map-out: one point (the mean) per cell [m]; 0 = no global map.
  double global_map_cell_m = 0.2;
  double scan_period_s = 0.1;           ///< Between scans, for TUM timestamps [s], > 0.
};

/// Checks every field. @throws InvalidArgument naming the field and its range.
void validate(const OdometryConfig& config);

/// Milliseconds spent in each stage of one scan.
struct OdometryTimings {
  double preprocess_ms = 0.0;    ///< Range crop and voxel downsampling.
  double descriptors_ms = 0.0;   ///< The scan's voxels, planes and descriptors under the prediction.
  double matching_ms = 0.0;      ///< Bhattacharyya matching against the map.
  double ransac_ms = 0.0;        ///< Rigid transform over the matches.
  double icp_ms = 0.0;
  double map_update_ms = 0.0;    ///< Points added, far voxels dropped, geometry updated.
  [[nodiscard]] double total_ms() const noexcept {
    return preprocess_ms + descriptors_ms + matching_ms + ransac_ms + icp_ms + map_update_ms;
  }
};

/// What one scan did.
struct OdometryStep {
  Eigen::Isometry3d T_map_sensor = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_map_sensor_predicted = Eigen::Isometry3d::Identity();
  std::size_t num_points_used = 0;       ///< After cropping and downsampling.
  std::size_t num_descriptor_voxels = 0; ///< Of the scan.
  std::size_t num_matches = 0;
  std::size_t num_match_inliers = 0;
  bool descriptor_correction_applied = false;
  RegistrationResult icp;
  double correspondence_bound_m = 0.0;   ///< The adaptive ICP bound used.
  OdometryTimings timings;
};

/// Scan-after-scan odometry.
class OdometryPipeline {
 public:
  /// @throws InvalidArgument (validate()).
  explicit OdometryPipeline(const OdometryConfig& config);
  OdometryPipeline(const OdometryPipeline&) = delete;
  OdometryPipeline& operator=(const OdometryPipeline&) = delete;
  OdometryPipeline(OdometryPipeline&&) noexcept = default;
  OdometryPipeline& operator=(OdometryPipeline&&) noexcept = default;

  /// Registers the next scan and adds it to the map. @p T_map_sensor_guess replaces the
  /// constant-velocity prediction (e.g. from wheel odometry); the first scan's pose is the identity.
  /// @throws InputError when the scan has no finite point within the range limits.
  OdometryStep register_scan(const PointCloud& scan, const std::optional<Eigen::Isometry3d>& T_map_sensor_guess = std::nullopt);
  /// The same, for points already in the sensor frame.
  OdometryStep register_points(std::span<const Eigen::Vector3d> points_sensor,
                               const std::optional<Eigen::Isometry3d>& T_map_sensor_guess = std::nullopt);

  [[nodiscard]] const std::vector<Eigen::Isometry3d>& poses() const noexcept { return poses_; }
  [[nodiscard]] const VoxelMap& local_map() const noexcept { return map_; }
  [[nodiscard]] const OdometryConfig& config() const noexcept { return config_; }
  /// The global map: the mean of every global_map_cell_m cell of all registered scans (map frame).
  [[nodiscard]] PointCloud global_map() const;

  /// Writes everything needed to go on later (poses, velocity, adaptive bound, local and global
  /// maps) atomically to @p file. @throws OutputError.
  void save_state(const std::filesystem::path& file) const;
  /// Restores a save_state() file written with the same configuration.
  /// @throws InputError naming the file when it is truncated, malformed or from another configuration.
  void load_state(const std::filesystem::path& file);

 private:
  struct GlobalCell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::uint32_t count = 0;
  };
  [[nodiscard]] double adaptive_sigma() const noexcept;
  void adapt_sigma(const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& estimated);
  [[nodiscard]] Eigen::Isometry3d predict(const std::optional<Eigen::Isometry3d>& T_map_sensor_guess) const;
  void refine(std::span<const Eigen::Vector3d> source, Eigen::Isometry3d& T_map_sensor, OdometryStep& step);
  void update_map(std::span<const Eigen::Vector3d> frame, const Eigen::Isometry3d& T_map_sensor, OdometryStep& step);
  bool apply_descriptor_correction(std::span<const Eigen::Vector3d> frame, std::span<const Eigen::Vector3d> source_points,
                                   Eigen::Isometry3d& T_map_sensor, OdometryStep& step);
  void add_to_global_map(std::span<const Eigen::Vector3d> points_map);

  OdometryConfig config_;
  VoxelMap map_;
  std::vector<Eigen::Isometry3d> poses_;
  double model_error_sse_ = 0.0;
  std::size_t model_error_samples_ = 0;
  std::unordered_map<std::uint64_t, GlobalCell> global_map_;
};

/// Aligns two scans: the transform T_target_source (p_target = T p_source) from an initial guess,
/// through the same stages as one step of the pipeline (the target scan is the map).
/// @throws InputError when either scan has no usable point.
[[nodiscard]] OdometryStep align_scans(const PointCloud& source, const PointCloud& target,
                                       const OdometryConfig& config = {},
                                       const Eigen::Isometry3d& initial_T_target_source = Eigen::Isometry3d::Identity());

}  // namespace planemap
