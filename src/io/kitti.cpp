// KITTI Velodyne .bin: no header, float32 x y z intensity per point (16 bytes), little endian.
#include <cmath>
#include <string>

#include "io/io_detail.hpp"
#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"

namespace planemap::io_detail {
namespace {

constexpr std::size_t kPointBytes = 16;
/// float32 keeps about 1 mm up to this magnitude [m]; beyond it KITTI cannot hold world coordinates.
constexpr double kMaxFloatWorld = 1e4;

std::size_t point_count(const std::filesystem::path& file, std::size_t bytes) {
  if (bytes % kPointBytes != 0) {
    throw InputError(file, "file size " + std::to_string(bytes) +
                               " bytes is not a multiple of 16 (KITTI .bin is float32 x y z intensity per point)");
  }
  return bytes / kPointBytes;
}

// Writing float world coordinates far from zero would silently lose precision: refuse instead.
void check_float_world(const PointCloud& cloud) {
  if (cloud.origin.isZero(0.0)) return;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    if (cloud.world_point(i).cwiseAbs().maxCoeff() > kMaxFloatWorld) {
      throw InvalidArgument(
          "KITTI .bin stores float32 world coordinates, but point " + std::to_string(i) +
          " is more than 1e4 m from zero (origin + point) and would lose precision: write PCD or PLY");
    }
  }
}

}  // namespace

PointCloud read_kitti(const std::filesystem::path& file, const ReadOptions& options) {
  return read_kitti_bytes(file, read_file_bytes(file), options);
}

PointCloud read_kitti_bytes(const std::filesystem::path& file, const Bytes& bytes, const ReadOptions& options) {
  DecodeInput input;
  input.points = point_count(file, bytes.size());
  const char* const names[4] = {"x", "y", "z", "intensity"};
  for (std::size_t k = 0; k < 4; ++k) {
    input.fields.push_back({names[k], ScalarType::kF32, 1, field_base(bytes.data(), 4 * k), kPointBytes});
  }
  return decode_cloud(file, input, options);
}

void write_kitti(const std::filesystem::path& file, const PointCloud& cloud) {
  cloud.check_consistent();
  check_float_world(cloud);
  std::vector<float> values(cloud.size() * 4);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.world_point(i);
    values[4 * i + 0] = static_cast<float>(p.x());
    values[4 * i + 1] = static_cast<float>(p.y());
    values[4 * i + 2] = static_cast<float>(p.z());
    values[4 * i + 3] = cloud.has_intensity() ? cloud.intensity[i] : 0.0f;
  }
  write_file_atomically(file, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(values.data()),
              static_cast<std::streamsize>(values.size() * sizeof(float)));
  });
}

CloudFileInfo kitti_info(const std::filesystem::path& file) {
  (void)read_file_prefix(file, 0);  // the same errors as read_cloud for a missing or unreadable file
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec) throw InputError(file, "cannot read its size: " + ec.message());
  CloudFileInfo info;
  info.format = "KITTI bin";
  info.fields = "x y z intensity";
  info.types = "F4 F4 F4 F4";
  info.points = point_count(file, static_cast<std::size_t>(size));
  info.width = static_cast<std::uint32_t>(info.points);
  info.height = 1;
  return info;
}

}  // namespace planemap::io_detail
