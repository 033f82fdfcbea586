// The public entry points: choose the format, then hand over to its reader or writer.
#include <algorithm>
#include <cctype>
#include <string>

#include "io/io_detail.hpp"
#include "planemap/error.hpp"

namespace planemap {
namespace {

std::string lower_extension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

CloudFormat resolve(const std::filesystem::path& file, CloudFormat format) {
  return format == CloudFormat::kAuto ? format_from_extension(file) : format;
}

}  // namespace

CloudFormat format_from_extension(const std::filesystem::path& file) {
  const std::string ext = lower_extension(file);
  if (ext == ".pcd") return CloudFormat::kPcd;
  if (ext == ".ply") return CloudFormat::kPly;
  if (ext == ".bin") return CloudFormat::kKittiBin;
  if (ext == ".xyz" || ext == ".txt" || ext == ".csv") return CloudFormat::kXyz;
  if (ext == ".las" || ext == ".laz") return CloudFormat::kLas;  // LAZ: read_cloud says it is not supported
  throw InvalidArgument(file.string() + ": unknown point cloud extension '" + file.extension().string() +
                        "' (expected .pcd, .ply, .bin, .xyz, .txt, .csv or .las)");
}

PointCloud read_cloud(const std::filesystem::path& file, const ReadOptions& options) {
  switch (resolve(file, options.format)) {
    case CloudFormat::kPcd: return io_detail::read_pcd(file, options);
    case CloudFormat::kPly: return io_detail::read_ply(file, options);
    case CloudFormat::kKittiBin: return io_detail::read_kitti(file, options);
    case CloudFormat::kLas: return io_detail::read_las(file, options);
    case CloudFormat::kXyz:
    case CloudFormat::kAuto: break;
  }
  return io_detail::read_xyz(file, options);
}

void write_cloud(const std::filesystem::path& file, const PointCloud& cloud, const WriteOptions& options) {
  switch (resolve(file, options.format)) {
    case CloudFormat::kPcd: io_detail::write_pcd(file, cloud, options.pcd_encoding); return;
    case CloudFormat::kPly: io_detail::write_ply(file, cloud, options.ply_encoding); return;
    case CloudFormat::kKittiBin: io_detail::write_kitti(file, cloud); return;
    case CloudFormat::kLas:
      throw InvalidArgument(file.string() + ": planemap reads LAS but does not write it; write PCD or PLY");
    case CloudFormat::kXyz:
    case CloudFormat::kAuto: break;
  }
  io_detail::write_xyz(file, cloud);
}

CloudFileInfo read_cloud_file_info(const std::filesystem::path& file, CloudFormat format) {
  switch (resolve(file, format)) {
    case CloudFormat::kPcd: return io_detail::pcd_info(file);
    case CloudFormat::kPly: return io_detail::ply_info(file);
    case CloudFormat::kKittiBin: return io_detail::kitti_info(file);
    case CloudFormat::kLas: return io_detail::las_info(file);
    case CloudFormat::kXyz:
    case CloudFormat::kAuto: break;
  }
  return io_detail::xyz_info(file);
}

}  // namespace planemap
