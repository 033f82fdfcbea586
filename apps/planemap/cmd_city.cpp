// planemap city: the local and global city map of Velodyne scans (issue 4).
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "planemap/city_map.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/poses.hpp"
#include "planemap/render.hpp"

namespace planemap::cli {
namespace {

struct CityOptions {
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path output = "city";
  std::filesystem::path poses;
  bool labels_out = false;
};

// The picture's points: every stride-th point of every scan, in the map frame, with its label.
struct Picture {
  std::size_t stride = 1;
  PointCloud cloud;
  std::vector<std::int32_t> labels;
  bool has_origin = false;
};

void add_to_picture(Picture& picture, const PointCloud& scan, const Eigen::Isometry3d& T_map_sensor,
                    const std::vector<std::int32_t>& labels) {
  const Eigen::Isometry3d T_map_cloud = T_map_sensor * scan.sensor_pose.inverse();
  if (!picture.has_origin) {
    // Points are floats relative to origin: centre on the first sensor position (UTM stays precise).
    picture.cloud.origin = T_map_cloud * (scan.origin + scan.sensor_origin());
    picture.has_origin = true;
  }
  for (std::size_t i = 0; i < scan.size(); i += picture.stride) {
    if (!scan.points[i].allFinite()) continue;
    picture.cloud.points.push_back((T_map_cloud * scan.world_point(i) - picture.cloud.origin).cast<float>());
    picture.labels.push_back(labels[i]);
  }
}

// The document relative to @p origin (the picture's frame).
RegionsDocument shifted(RegionsDocument document, const Eigen::Vector3d& origin) {
  for (auto& region : document.regions) {
    region.offset -= region.normal.dot(origin);
    region.centroid -= origin;
    for (auto& v : region.boundary) v -= origin;
    for (auto& hole : region.holes)
      for (auto& v : hole) v -= origin;
    for (auto& piece : region.convex_polygons)
      for (auto& v : piece) v -= origin;
  }
  return document;
}

void print_city_summary(const RegionsDocument& global, const CityScanResult& last, std::size_t scans, std::size_t points,
                        double total_ms) {
  std::size_t ground = 0;
  for (const auto& region : global.regions) ground += region.kind == "ground" ? 1 : 0;
  std::cout << "city map: " << global.regions.size() << " regions (" << ground << " ground, "
            << global.regions.size() - ground << " plane segments) from " << scans << " scan(s) / " << points
            << " points in " << total_ms << " ms\n  timings (last scan, ms):";
  for (const auto& [stage, ms] : last.local.timings_ms) std::cout << " " << stage << " " << ms;
  std::cout << "\n";
}

void write_scan_labels(const std::filesystem::path& directory, const CityMapper& mapper,
                       std::vector<std::vector<std::int32_t>>& labels) {
  ensure_directory(directory);
  for (std::size_t s = 0; s < labels.size(); ++s) {
    for (auto& id : labels[s]) id = id < 0 ? id : mapper.current_id(id);
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.label", s);
    write_labels(directory / name, labels[s]);
  }
}

void run_city(const CityOptions& options, const Context& context) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Eigen::Isometry3d> poses = read_poses_for_inputs(options.poses, options.inputs.size());
  CityMapper mapper(context.config.city);
  ensure_directory(options.output);
  Picture picture;
  picture.stride = std::max<std::size_t>(1, (options.inputs.size() + 1) / 2);  // ~2 scans' worth of points
  std::vector<std::vector<std::int32_t>> labels;
  CityScanResult last;
  std::size_t points = 0;
  Progress progress("city", options.inputs.size(), context.quiet);
  for (std::size_t s = 0; s < options.inputs.size(); ++s) {
    const PointCloud scan = read_cloud(options.inputs[s]);
    const Eigen::Isometry3d T_map_sensor = poses.empty() ? scan.sensor_pose : poses[s];
    last = mapper.update(scan, T_map_sensor);
    add_to_picture(picture, scan, T_map_sensor, last.labels);
    if (options.labels_out) labels.push_back(last.labels);
    points += scan.size();
    progress.advance();
  }
  RegionsDocument global = mapper.global_map();
  for (auto& id : picture.labels) id = id < 0 ? id : mapper.current_id(id);
  write_regions(options.output / "regions.json", global);
  if (options.labels_out) write_scan_labels(options.output / "labels", mapper, labels);
  write_regions_ply(options.output / "city.ply", global);
  write_regions_obj(options.output / "city.obj", global);
  picture.cloud.set_unorganized();
  write_png(options.output / "city.png",
            render_views(picture.cloud, picture.labels, shifted(global, picture.cloud.origin), context.config.render));
  if (!context.quiet) print_city_summary(global, last, options.inputs.size(), points, elapsed_ms(start));
}

}  // namespace

void add_city_command(CLI::App& app, Context& context) {
  auto* command = app.add_subcommand("city", "City map from Velodyne scans: ground, facade segments, outlines, global map");
  static CityOptions options;
  command->add_option("INPUT", options.inputs, "Scans (PCD/PLY/KITTI .bin/XYZ/LAS), fused in order")->required();
  command->add_option("-o,--output", options.output,
                      "Directory for regions.json, city.ply, city.obj, city.png (and labels/)")
      ->capture_default_str();
  command->add_option("--poses", options.poses,
                      "KITTI pose file, one T_map_sensor per input (default: each file's VIEWPOINT; KITTI .bin: identity)");
  command->add_flag("--labels-out", options.labels_out,
                    "Write labels/NNNNNN.label per input: int32 region id per point (-1: none), ids of the final map");
  command->footer(
      "Examples:\n"
      "  planemap city ../shared/data/kitti/000000.bin -o city0\n"
      "  planemap simulate street --sensor velodyne --trajectory --num-scans 20 --step 2 -o street\n"
      "  planemap city street/scan_*.pcd --poses street/poses.txt -o street_city --labels-out\n"
      "  planemap --config my.yaml city scans/*.las -o city   # parameters: the city: section of `planemap config`");
  command->callback([&context] { run_city(options, context); });
}

}  // namespace planemap::cli
