// Saving and restoring an odometry run, so that a long sequence can be stopped and resumed.
// Format (little endian): "planemap-odometry-state\n", version u32, the configuration fingerprint
// (6 f64), model-error sse f64 and samples u64, poses (u64 count, 12 f64 each: row-major 3x4),
// local map (u64 voxels; per voxel u32 count, u32 points its geometry was fitted to, 3 f64 per point), global map (u64 cells; per cell u64
// key, 3 f64 sum, u32 count), then "end\n".
#include <array>
#include <cstring>
#include <fstream>
#include <istream>
#include <ostream>
#include <string>

#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"
#include "planemap/odometry.hpp"

namespace planemap {
namespace {

constexpr char kMagic[] = "planemap-odometry-state\n";
constexpr std::uint32_t kVersion = 2;
constexpr char kEnd[] = "end\n";

template <typename T>
void put(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

void put_vector(std::ostream& out, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) put(out, v(i));
}

// The settings a saved map depends on: resuming with others would mix two maps.
std::array<double, 6> fingerprint(const OdometryConfig& c) {
  return {c.voxel_size_m, static_cast<double>(c.max_points_per_voxel), c.frame_cell_ratio, c.min_range_m, c.max_range_m,
          c.global_map_cell_m};
}

class Reader {
 public:
  Reader(std::istream& in, const std::filesystem::path& file) : in_(in), file_(file) {}
  template <typename T>
  T get(const char* what) {
    T value{};
    if (!in_.read(reinterpret_cast<char*>(&value), sizeof(T))) throw InputError(file_, std::string("truncated in ") + what);
    return value;
  }
  Eigen::Vector3d get_vector(const char* what) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v(i) = get<double>(what);
    if (!v.allFinite()) throw InputError(file_, std::string("non-finite value in ") + what);
    return v;
  }
  std::uint64_t get_count(const char* what, std::uint64_t limit) {
    const auto n = get<std::uint64_t>(what);
    if (n > limit) throw InputError(file_, std::string("implausible count in ") + what + ": " + std::to_string(n));
    return n;
  }
  void expect(const char* text, const char* what) {
    std::string got(std::strlen(text), '\0');
    if (!in_.read(got.data(), static_cast<std::streamsize>(got.size())) || got != text) {
      throw InputError(file_, std::string("not a planemap odometry state (") + what + " missing)");
    }
  }
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  std::istream& in_;
  const std::filesystem::path& file_;
};

}  // namespace

void OdometryPipeline::save_state(const std::filesystem::path& file) const {
  write_file_atomically(file, [this](std::ostream& out) {
    out.write(kMagic, sizeof(kMagic) - 1);
    put(out, kVersion);
    for (const double v : fingerprint(config_)) put(out, v);
    put(out, model_error_sse_);
    put(out, static_cast<std::uint64_t>(model_error_samples_));
    put(out, static_cast<std::uint64_t>(poses_.size()));
    for (const Eigen::Isometry3d& T : poses_) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) put(out, T.matrix()(r, c));
      }
    }
    put(out, static_cast<std::uint64_t>(map_.num_voxels()));
    map_.for_each([&out](const VoxelKey&, const Voxel& voxel) {
      put(out, static_cast<std::uint32_t>(voxel.points.size()));
      put(out, voxel.fitted_points);
      for (const Eigen::Vector3d& p : voxel.points) put_vector(out, p);
    });
    put(out, static_cast<std::uint64_t>(global_map_.size()));
    for (const auto& [code, cell] : global_map_) {
      put(out, code);
      put_vector(out, cell.sum);
      put(out, cell.count);
    }
    out.write(kEnd, sizeof(kEnd) - 1);
  });
}

void OdometryPipeline::load_state(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open the odometry state");
  Reader reader(in, file);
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
  std::vector<Eigen::Isometry3d> poses(reader.get_count("poses", 100'000'000));
  for (Eigen::Isometry3d& T : poses) {
    T = Eigen::Isometry3d::Identity();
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
