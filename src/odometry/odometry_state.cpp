// Saving and restoring an odometry run, so that a long sequence can be stopped and resumed.
// Format (little endian): "planemap-odometry-state\n", version u32, the configuration fingerprint
// (6 f64), model-error sse f64 and samples u64, poses (u64 count, 12 f64 each: row-major 3x4),
// local map (u64 voxels; per voxel u32 count, u32 points its geometry was fitted to, 3 f64 per point), global map (u64 cells; per cell u64
// key, 3 f64 sum, u32 count), then "end\n".
#include <array>
#include <fstream>
#include <string>

#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"
#include "planemap/odometry.hpp"
#include "planemap/state_file.hpp"

namespace planemap {
namespace {

constexpr char kMagic[] = "planemap-odometry-state\n";
constexpr std::uint32_t kVersion = 2;
constexpr char kEnd[] = "end\n";

// The settings a saved map depends on: resuming with others would mix two maps.
std::array<double, 6> fingerprint(const OdometryConfig& c) {
  return {c.voxel_size_m, static_cast<double>(c.max_points_per_voxel), c.frame_cell_ratio, c.min_range_m, c.max_range_m,
          c.global_map_cell_m};
}

}  // namespace

void OdometryPipeline::save_state(const std::filesystem::path& file) const {
  write_file_atomically(file, [this](std::ostream& stream) {
    StateWriter out(stream);
    out.put_text(kMagic);
    out.put(kVersion);
    for (const double v : fingerprint(config_)) out.put(v);
    out.put(model_error_sse_);
    out.put(static_cast<std::uint64_t>(model_error_samples_));
    out.put(static_cast<std::uint64_t>(poses_.size()));
    for (const Eigen::Isometry3d& T : poses_) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) out.put(T.matrix()(r, c));
      }
    }
    out.put(static_cast<std::uint64_t>(map_.num_voxels()));
    map_.for_each([&out](const VoxelKey&, const Voxel& voxel) {
      out.put(static_cast<std::uint32_t>(voxel.points.size()));
      out.put(voxel.fitted_points);
      for (const Eigen::Vector3d& p : voxel.points) out.put_vector(p);
    });
    out.put(static_cast<std::uint64_t>(global_map_.size()));
    for (const auto& [code, cell] : global_map_) {
      out.put(code);
      out.put_vector(cell.sum);
      out.put(cell.count);
    }
    out.put_text(kEnd);
  });
}

void OdometryPipeline::load_state(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open the odometry state");
  StateReader reader(in, file, "odometry state");
  // Header: magic, version, and the configuration the state was written with.
  reader.expect(kMagic, "header");
  if (const auto version = reader.get<std::uint32_t>("version"); version != kVersion) {
    throw InputError(file, "odometry state version " + std::to_string(version) + ", this build reads " + std::to_string(kVersion));
  }
  for (const double expected : fingerprint(config_)) {
    if (reader.get<double>("configuration") != expected) {
      throw InputError(file, "written with another odometry configuration (voxel size, points per voxel, ranges or map cell)");
    }
  }
  const auto sse = reader.get<double>("model error");
  const auto samples = reader.get<std::uint64_t>("model error");
  // Poses, then the local map voxel by voxel, then the global map's cells.
  // Counts are not trusted for allocation: a corrupt count fails on the missing records instead.
  std::vector<Eigen::Isometry3d> poses;
  const std::uint64_t num_poses = reader.get_count("poses", 100'000'000);
  for (std::uint64_t k = 0; k < num_poses; ++k) {
    Eigen::Isometry3d& T = poses.emplace_back(Eigen::Isometry3d::Identity());
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) T.matrix()(r, c) = reader.get<double>("poses");
    }
    if (!T.matrix().allFinite()) throw InputError(file, "non-finite pose");
  }
  VoxelMap map(config_.voxel_size_m, config_.max_points_per_voxel);
  const std::uint64_t voxels = reader.get_count("local map", 1'000'000'000);
  std::vector<Eigen::Vector3d> points;
  for (std::uint64_t v = 0; v < voxels; ++v) {
    points.resize(reader.get<std::uint32_t>("local map"));
    const auto fitted = reader.get<std::uint32_t>("local map");
    if (points.empty() || points.size() > static_cast<std::size_t>(config_.max_points_per_voxel) || fitted > points.size()) {
      throw InputError(file, "a voxel of the local map has an impossible number of points");
    }
    for (Eigen::Vector3d& p : points) p = reader.get_vector("local map");
    try {
      map.restore_voxel(points, fitted, config_.geometry);
    } catch (const InvalidArgument& e) {
      throw InputError(file, e.what());
    }
  }
  std::unordered_map<std::uint64_t, GlobalCell> global;
  const std::uint64_t cells = reader.get_count("global map", 1'000'000'000);
  for (std::uint64_t c = 0; c < cells; ++c) {
    const auto code = reader.get<std::uint64_t>("global map");
    GlobalCell cell{reader.get_vector("global map"), reader.get<std::uint32_t>("global map")};
    global.emplace(code, cell);
  }
  reader.expect(kEnd, "end marker");
  // Only a complete, valid file replaces the current state.
  model_error_sse_ = sse;
  model_error_samples_ = samples;
  poses_ = std::move(poses);
  map_ = std::move(map);
  global_map_ = std::move(global);
}

}  // namespace planemap
