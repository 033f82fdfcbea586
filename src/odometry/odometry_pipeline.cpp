// The odometry pipeline (6D-SLAM paper, Section VI): propagation (prediction, descriptor matching)
// and correction (rigid transform, eqs. 5-7) per scan, refined by point-to-plane ICP.
#include "planemap/odometry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "planemap/error.hpp"
#include "voxel_key.hpp"

namespace planemap {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument("OdometryConfig: " + what);
}

bool finite_positive(double v) { return v > 0.0 && std::isfinite(v); }

// The scan's finite points within the range limits (sensor frame).
std::vector<Eigen::Vector3d> crop_to_range(std::span<const Eigen::Vector3d> points, const OdometryConfig& config) {
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(points.size());
  const double min2 = config.min_range_m * config.min_range_m, max2 = config.max_range_m * config.max_range_m;
  for (const Eigen::Vector3d& p : points) {
    const double r2 = p.squaredNorm();
    if (p.allFinite() && r2 >= min2 && r2 <= max2) kept.push_back(p);
  }
  return kept;
}

std::vector<Eigen::Vector3d> transformed(const Eigen::Isometry3d& T, std::span<const Eigen::Vector3d> points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const Eigen::Vector3d& p : points) out.push_back(T * p);
  return out;
}

// Rounding in products of poses drifts the rotation off SO(3), and a constant-velocity chain
// amplifies it scan after scan: every pose is projected back through its quaternion.
Eigen::Isometry3d orthonormalized(const Eigen::Isometry3d& T) {
  Eigen::Isometry3d R = T;
  R.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
  return R;
}

// KISS-ICP's model error: how far the prediction's error moves a point at max range [m].
double model_error(const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& estimated, double max_range) {
  const Eigen::Isometry3d deviation = predicted.inverse() * estimated;
  const double angle = Eigen::AngleAxisd(deviation.linear()).angle();
  return deviation.translation().norm() + 2.0 * max_range * std::sin(angle / 2.0);
}

}  // namespace

void validate(const OdometryConfig& c) {
  require(finite_positive(c.voxel_size_m), "voxel_size_m must be > 0 and finite");
  require(c.min_range_m >= 0.0 && std::isfinite(c.max_range_m) && c.max_range_m > c.min_range_m,
          "ranges need 0 <= min_range_m < max_range_m (finite)");
  require(c.max_points_per_voxel >= 1, "max_points_per_voxel must be >= 1");
  require(c.frame_cell_ratio > 0.0 && c.frame_cell_ratio <= 1.0, "frame_cell_ratio must lie in (0, 1]");
  require(finite_positive(c.source_cell_ratio), "source_cell_ratio must be > 0 and finite");
  require(finite_positive(c.local_map_radius_m), "local_map_radius_m must be > 0 and finite");
  require(c.max_descriptor_correction_m >= 0.0, "max_descriptor_correction_m must be >= 0");
  require(finite_positive(c.initial_threshold_m), "initial_threshold_m must be > 0 and finite");
  require(c.min_motion_m >= 0.0 && std::isfinite(c.min_motion_m), "min_motion_m must be >= 0 and finite");
  require(c.global_map_cell_m >= 0.0 && std::isfinite(c.global_map_cell_m), "global_map_cell_m must be >= 0 and finite");
  require(finite_positive(c.scan_period_s), "scan_period_s must be > 0 and finite");
  // The nested settings check themselves; a dry run here reports them before the first scan.
  VoxelMap probe(c.voxel_size_m, c.max_points_per_voxel);
  probe.update_geometry(c.geometry);
  (void)match_voxel_descriptors(probe, probe, c.matching);
  (void)ransac_rigid_transform({}, {}, c.ransac);
  (void)align_to_voxel_map({}, probe, Eigen::Isometry3d::Identity(), c.icp);
}

OdometryPipeline::OdometryPipeline(const OdometryConfig& config)
    : config_(config), map_(config.voxel_size_m > 0.0 ? config.voxel_size_m : 1.0, std::max(config.max_points_per_voxel, 1)) {
  validate(config_);
}

double OdometryPipeline::adaptive_sigma() const noexcept {
  if (model_error_samples_ == 0) return config_.initial_threshold_m;
  return std::sqrt(model_error_sse_ / static_cast<double>(model_error_samples_));
}

void OdometryPipeline::adapt_sigma(const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& estimated) {
  const double error = model_error(predicted, estimated, config_.max_range_m);
  if (error <= config_.min_motion_m) return;
  model_error_sse_ += error * error;
  ++model_error_samples_;
}

bool OdometryPipeline::apply_descriptor_correction(std::span<const Eigen::Vector3d> frame,
                                                   std::span<const Eigen::Vector3d> source_points, Eigen::Isometry3d& T_map_sensor,
                                                   OdometryStep& step) {
  // Propagation: the scan's own voxels under the prediction, their planes and descriptors.
  Clock::time_point start = Clock::now();
  VoxelMap scan_voxels(config_.voxel_size_m, config_.max_points_per_voxel);
  scan_voxels.add_points(transformed(T_map_sensor, frame));
  scan_voxels.update_geometry(config_.geometry);
  scan_voxels.for_each([&](const VoxelKey&, const Voxel& v) { step.num_descriptor_voxels += v.descriptor.empty() ? 0 : 1; });
  step.timings.descriptors_ms = ms_since(start);
  // Matching couples by the Bhattacharyya distance (eq. 4).
  start = Clock::now();
  const std::vector<VoxelMatch> matches = match_voxel_descriptors(scan_voxels, map_, config_.matching);
  step.num_matches = matches.size();
  step.timings.matching_ms = ms_since(start);
  // Correction: the rigid transform of the matched centroids (eq. 5), RANSAC against wrong matches.
  start = Clock::now();
  std::vector<Eigen::Vector3d> source, target;
  for (const VoxelMatch& m : matches) {
    source.push_back(m.source_centroid);
    target.push_back(m.target_centroid);
  }
  const RansacResult ransac = ransac_rigid_transform(source, target, config_.ransac);
  step.num_match_inliers = ransac.inliers.size();
  step.timings.ransac_ms = ms_since(start);
  if (!ransac.found || ransac.T_target_source.translation().norm() > config_.max_descriptor_correction_m) return false;
  // Eq. 6, kept only when more of the scan then lies on the map than under the prediction: a
  // consensus of a few wrong matches must not throw ICP out of its basin.
  const Eigen::Isometry3d corrected = ransac.T_target_source * T_map_sensor;
  const double bound = 0.5 * config_.voxel_size_m;
  if (count_supported_points(source_points, map_, corrected, bound) <= count_supported_points(source_points, map_, T_map_sensor, bound)) {
    return false;
  }
  T_map_sensor = corrected;
  return true;
}

OdometryStep OdometryPipeline::register_scan(const PointCloud& scan, const std::optional<Eigen::Isometry3d>& T_map_sensor_guess) {
  // Points in the sensor frame: a cloud stored in another frame says where its sensor was.
  const Eigen::Isometry3d T_sensor_cloud = scan.sensor_pose.inverse() * Eigen::Translation3d(scan.origin);
  std::vector<Eigen::Vector3d> points;
  points.reserve(scan.size());
  for (const Eigen::Vector3f& p : scan.points) {
    if (p.allFinite()) points.push_back(T_sensor_cloud * p.cast<double>());
  }
  return register_points(points, T_map_sensor_guess);
}

Eigen::Isometry3d OdometryPipeline::predict(const std::optional<Eigen::Isometry3d>& T_map_sensor_guess) const {
  // The caller's guess, or constant velocity from the last two poses; the first scan defines the
  // map frame.
  const std::size_t n = poses_.size();
  if (n > 0 && T_map_sensor_guess) return *T_map_sensor_guess;
  if (n >= 2) return orthonormalized(poses_[n - 1] * (poses_[n - 2].inverse() * poses_[n - 1]));
  return n == 1 ? poses_[0] : Eigen::Isometry3d::Identity();
}

void OdometryPipeline::refine(std::span<const Eigen::Vector3d> source, Eigen::Isometry3d& T_map_sensor, OdometryStep& step) {
  // ICP against the map within the adaptive bound (KISS-ICP: 3 sigma, kernel sigma / 3), then the
  // bound learns from how far the prediction was off.
  const Clock::time_point start = Clock::now();
  const double sigma = adaptive_sigma();
  IcpSettings icp = config_.icp;
  icp.max_correspondence_m = 3.0 * sigma;
  icp.kernel_scale_m = sigma / 3.0;
  step.correspondence_bound_m = icp.max_correspondence_m;
  step.icp = align_to_voxel_map(source, map_, T_map_sensor, icp);
  T_map_sensor = orthonormalized(step.icp.T_target_source);
  adapt_sigma(step.T_map_sensor_predicted, T_map_sensor);
  step.timings.icp_ms = ms_since(start);
}

void OdometryPipeline::update_map(std::span<const Eigen::Vector3d> frame, const Eigen::Isometry3d& T_map_sensor, OdometryStep& step) {
  // Eq. 7: the frame, moved into the map frame, joins the map; far voxels are forgotten.
  const Clock::time_point start = Clock::now();
  const std::vector<Eigen::Vector3d> frame_map = transformed(T_map_sensor, frame);
  map_.add_points(frame_map);
  map_.remove_far_from(T_map_sensor.translation(), config_.local_map_radius_m);
  map_.update_geometry(config_.geometry);
  add_to_global_map(frame_map);
  step.timings.map_update_ms = ms_since(start);
}

OdometryStep OdometryPipeline::register_points(std::span<const Eigen::Vector3d> points_sensor,
                                               const std::optional<Eigen::Isometry3d>& T_map_sensor_guess) {
  OdometryStep step;
  // Preprocessing: range crop, the frame that joins the map, the coarser ICP source.
  const Clock::time_point start = Clock::now();
  const std::vector<Eigen::Vector3d> cropped = crop_to_range(points_sensor, config_);
  if (cropped.empty()) {
    throw InputError("scan " + std::to_string(poses_.size()) + ": no finite point between " + std::to_string(config_.min_range_m) +
                     " and " + std::to_string(config_.max_range_m) + " m");
  }
  const std::vector<Eigen::Vector3d> frame = voxel_downsample(cropped, config_.frame_cell_ratio * config_.voxel_size_m);
  const std::vector<Eigen::Vector3d> source = voxel_downsample(frame, config_.source_cell_ratio * config_.voxel_size_m);
  step.num_points_used = source.size();
  step.timings.preprocess_ms = ms_since(start);
  // Propagation and correction (the paper's two stages), then the ICP refinement and the map.
  Eigen::Isometry3d T = predict(T_map_sensor_guess);
  step.T_map_sensor_predicted = T;
  if (!poses_.empty()) {
    if (config_.use_descriptors) step.descriptor_correction_applied = apply_descriptor_correction(frame, source, T, step);
    refine(source, T, step);
  }
  update_map(frame, T, step);
  step.T_map_sensor = T;
  poses_.push_back(T);
  return step;
}

void OdometryPipeline::add_to_global_map(std::span<const Eigen::Vector3d> points_map) {
  if (config_.global_map_cell_m <= 0.0) return;
  const double inverse = 1.0 / config_.global_map_cell_m;
  for (const Eigen::Vector3d& p : points_map) {
    std::uint64_t code = 0;
    if (!odometry_internal::cell_code(p, inverse, code)) continue;
    GlobalCell& cell = global_map_[code];
    cell.sum += p;
    ++cell.count;
  }
}

PointCloud OdometryPipeline::global_map() const {
  PointCloud cloud;
  cloud.points.reserve(global_map_.size());
  for (const auto& [code, cell] : global_map_) cloud.points.push_back((cell.sum / cell.count).cast<float>());
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  return cloud;
}

OdometryStep align_scans(const PointCloud& source, const PointCloud& target, const OdometryConfig& config,
                         const Eigen::Isometry3d& initial_T_target_source) {
  // The target is the first scan of a pipeline (its frame is the map frame); the source is the
  // second, predicted at the guess.
  OdometryConfig pair = config;
  pair.global_map_cell_m = 0.0;
  OdometryPipeline pipeline(pair);
  (void)pipeline.register_scan(target);
  return pipeline.register_scan(source, initial_T_target_source);
}

}  // namespace planemap
