// Writes the seed corpora of the fuzz targets (run by fuzz/make_corpus.sh, into a build directory):
// small simulated scans (planemap::simulate, the library behind `planemap simulate`) in every format
// and encoding the readers know, small LAS files, KITTI poses of a simulated trajectory, a regions
// document made of a simulated scene's ground-truth faces; and, for every real cloud given on the
// command line (../shared/data), a subsample of it in every format. (The default YAML config comes
// from `planemap config` in make_corpus.sh: this tool needs only the io, sim and regions layers, so
// that the reader targets can start before the whole instrumented library is built.)
//
//   fuzz_make_seeds OUT_DIR [REAL_CLOUD ...]
//
// OUT_DIR gets one folder per target: pcd_ascii pcd_binary pcd_compressed ply kitti las xyz
// kitti_poses regions_json config.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/poses.hpp"
#include "planemap/regions.hpp"
#include "planemap/simulate.hpp"

namespace fs = std::filesystem;
using namespace planemap;

namespace {

/// Every @p step-th point (keeping attributes), at most @p max points, unorganized.
PointCloud subsample(const PointCloud& cloud, std::size_t max) {
  PointCloud out;
  out.origin = cloud.origin;
  out.sensor_pose = cloud.sensor_pose;
  if (cloud.empty()) return out;
  const std::size_t step = std::max<std::size_t>(1, cloud.size() / max);
  for (std::size_t i = 0; i < cloud.size() && out.size() < max; i += step) out.push_back_from(cloud, i);
  out.set_unorganized();
  return out;
}

PointCloud without_attributes(const PointCloud& cloud) {
  PointCloud out;
  out.points = cloud.points;
  out.origin = cloud.origin;
  out.width = cloud.width;
  out.height = cloud.height;
  out.sensor_pose = cloud.sensor_pose;
  return out;
}

/// Adds PCL's packed rgb (F4) and a 3-element normal (F4 x 3) extra field.
PointCloud with_extras(PointCloud cloud) {
  ExtraField rgb{"rgb", 'F', 4, 1, {}};
  ExtraField normal{"normal", 'F', 4, 3, {}};
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint8_t bgra[4] = {static_cast<std::uint8_t>(i * 7), static_cast<std::uint8_t>(i * 13),
                                  static_cast<std::uint8_t>(i * 29), 0};
    rgb.data.insert(rgb.data.end(), bgra, bgra + 4);
    const float n[3] = {0.0f, 0.0f, 1.0f};
    const auto* b = reinterpret_cast<const std::uint8_t*>(n);
    normal.data.insert(normal.data.end(), b, b + 12);
  }
  cloud.extra_fields.push_back(std::move(rgb));
  cloud.extra_fields.push_back(std::move(normal));
  return cloud;
}

int written = 0;

void write_all_formats(const fs::path& out, const std::string& stem, const PointCloud& cloud, bool kitti) {
  const auto try_write = [&](const fs::path& file, const WriteOptions& options) {
    try {
      write_cloud(file, cloud, options);
      ++written;
    } catch (const Error& e) {
      std::fprintf(stderr, "make_seeds: skipped %s: %s\n", file.c_str(), e.what());
    }
  };
  WriteOptions o;
  o.pcd_encoding = PcdEncoding::kAscii;
  try_write(out / "pcd_ascii" / (stem + ".pcd"), o);
  o.pcd_encoding = PcdEncoding::kBinary;
  try_write(out / "pcd_binary" / (stem + ".pcd"), o);
  o.pcd_encoding = PcdEncoding::kBinaryCompressed;
  try_write(out / "pcd_compressed" / (stem + ".pcd"), o);
  for (const auto& [encoding, name] : {std::pair{PlyEncoding::kAscii, "_ascii"},
                                       std::pair{PlyEncoding::kBinaryLittleEndian, "_le"},
                                       std::pair{PlyEncoding::kBinaryBigEndian, "_be"}}) {
    o.ply_encoding = encoding;
    try_write(out / "ply" / (stem + name + ".ply"), o);
  }
  if (kitti) try_write(out / "kitti" / (stem + ".bin"), o);
  try_write(out / "xyz" / (stem + ".xyz"), o);
}

template <typename T>
void put(std::string& bytes, std::size_t offset, T value) {
  std::memcpy(bytes.data() + offset, &value, sizeof(T));
}

/// A LAS 1.minor file of point format @p format holding the cloud's finite world points (1 mm scale).
std::string las_bytes(const PointCloud& cloud, int minor, int format) {
  static constexpr std::size_t kLength[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  const std::size_t header = minor >= 4 ? 375 : minor == 3 ? 235 : 227;
  const std::size_t length = kLength[format];
  std::vector<Eigen::Vector3d> world;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.points[i].allFinite()) world.push_back(cloud.world_point(i));
  }
  std::string h(header, '\0');
  h.replace(0, 4, "LASF");
  put(h, 24, std::uint8_t{1});
  put(h, 25, static_cast<std::uint8_t>(minor));
  h.replace(26, 8, "planemap");
  put(h, 94, static_cast<std::uint16_t>(header));
  put(h, 96, static_cast<std::uint32_t>(header));
  put(h, 104, static_cast<std::uint8_t>(format));
  put(h, 105, static_cast<std::uint16_t>(length));
  if (format < 6) put(h, 107, static_cast<std::uint32_t>(world.size()));
  const double offset[3] = {std::floor(cloud.origin.x()), std::floor(cloud.origin.y()), 0.0};
  for (std::size_t k = 0; k < 3; ++k) {
    put(h, 131 + 8 * k, 0.001);
    put(h, 155 + 8 * k, offset[k]);
  }
  if (minor >= 4) put(h, 247, static_cast<std::uint64_t>(world.size()));
  for (std::size_t i = 0; i < world.size(); ++i) {
    std::string r(length, '\0');
    for (int k = 0; k < 3; ++k) put(r, 4 * static_cast<std::size_t>(k), static_cast<std::int32_t>(std::lround((world[i][k] - offset[k]) * 1000.0)));
    put(r, 12, static_cast<std::uint16_t>(100 + i));
    put(r, 14, std::uint8_t{0x09});
    put(r, format >= 6 ? 16 : 15, static_cast<std::uint8_t>(2 + i % 3));
    if (format >= 1 && format != 2) put(r, format >= 6 ? 22 : 20, 1e9 + static_cast<double>(i));
    h += r;
  }
  return h;
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
  ++written;
}

Simulation small_simulation(SceneKind scene, SensorKind sensor, int width, int height, bool trajectory) {
  SimulationConfig c;
  c.scene = scene;
  c.sensor = sensor;
  c.seed = 1;
  c.width = width;
  c.height = height;
  c.trajectory = trajectory;
  c.num_scans = trajectory ? 4 : 1;
  return simulate(c);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [REAL_CLOUD ...]\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1];
  for (const char* d : {"pcd_ascii", "pcd_binary", "pcd_compressed", "ply", "kitti", "las", "xyz", "kitti_poses",
                        "regions_json", "config"}) {
    fs::create_directories(out / d);
  }
  try {
    // Simulated scans: organized images of each sensor, small enough for -max_len.
    const Simulation spinning = small_simulation(SceneKind::kDefault, SensorKind::kSpinningLidar, 12, 6, false);
    const Simulation velodyne = small_simulation(SceneKind::kStreet, SensorKind::kVelodyneHdl64, 8, 0, true);
    const Simulation depth = small_simulation(SceneKind::kStairs, SensorKind::kDepthCamera, 10, 8, false);
    const PointCloud& head = spinning.scans.front().cloud;
    const PointCloud velo = subsample(velodyne.scans.front().cloud, 48);
    const PointCloud& cam = depth.scans.front().cloud;
    PointCloud far = subsample(head, 24);  // georeferenced: writers store double world coordinates
    far.origin = Eigen::Vector3d(500000.0, 4100000.0, 30.0);
    write_all_formats(out, "spinning_organized", head, true);
    write_all_formats(out, "velodyne_rings", velo, true);
    write_all_formats(out, "depth_organized", cam, true);
    write_all_formats(out, "xyz_only", without_attributes(subsample(head, 16)), true);
    write_all_formats(out, "extras", with_extras(subsample(velo, 12)), false);
    write_all_formats(out, "utm", far, false);
    write_all_formats(out, "empty", PointCloud{}, true);
    const std::pair<int, int> las_kinds[] = {{2, 0}, {2, 1}, {2, 3}, {3, 5}, {4, 6}, {4, 8}, {4, 10}};
    for (const auto& [minor, format] : las_kinds) {
      write_text(out / "las" / ("sim_1" + std::to_string(minor) + "_f" + std::to_string(format) + ".las"),
                 las_bytes(subsample(far, 8), minor, format));
    }
    std::vector<Eigen::Isometry3d> poses;
    for (const auto& scan : velodyne.scans) poses.push_back(scan.T_world_sensor);
    write_kitti_poses(out / "kitti_poses" / "street.txt", poses);
    ++written;
    // A regions document of the stairs scene's ground-truth faces (outline = boundary = one convex piece).
    RegionsDocument document;
    for (const auto& face : depth.truth.faces) {
      if (document.regions.size() == 4) break;
      PlanarRegion r;
      r.id = face.id;
      r.kind = face.id == 0 ? "ground" : "plane";
      r.normal = face.normal;
      r.offset = face.offset;
      r.boundary = face.outline;
      r.convex_polygons = {face.outline};
      for (const auto& v : face.outline) r.centroid += v / static_cast<double>(face.outline.size());
      r.num_points = 100 + face.id;
      r.area = 1.0;
      document.regions.push_back(r);
    }
    document.timings_ms = {{"filter", 0.5}, {"map", 12.25}, {"total", 20.0}};
    write_text(out / "regions_json" / "stairs_truth.json", to_json(document));
  } catch (const Error& e) {
    std::fprintf(stderr, "make_seeds: %s\n", e.what());
    return 1;
  }
  for (int i = 2; i < argc; ++i) {  // real clouds: a subsample in every format
    try {
      const PointCloud real = read_cloud(argv[i]);
      const std::string stem = "real_" + fs::path(argv[i]).parent_path().filename().string() + "_" +
                               fs::path(argv[i]).stem().string();
      const PointCloud small = subsample(real, 32);
      write_all_formats(out, stem, small, small.origin.isZero());
      write_text(out / "las" / (stem + ".las"), las_bytes(small, 2, 1));
    } catch (const Error& e) {
      std::fprintf(stderr, "make_seeds: skipped %s: %s\n", argv[i], e.what());
    }
  }
  std::printf("make_seeds: %d seed files in %s\n", written, out.c_str());
  return 0;
}
