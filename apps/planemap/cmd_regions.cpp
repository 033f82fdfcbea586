#include <iostream>

#include "cli.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/planar_region_pipeline.hpp"
#include "planemap/poses.hpp"
#include "planemap/render.hpp"

namespace planemap::cli {
namespace {

struct RegionsOptions {
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path output = "regions.json";
  std::filesystem::path labels_out, png, ply, octomap, poses;
  std::vector<double> sensor_origin;  ///< Overrides each input's sensor position (world frame of the file) [m].
};

}  // namespace

Image render_regions(const PointCloud& cloud, const std::vector<std::int32_t>& labels, const RegionsDocument& regions,
                     const PlanarRegionConfig& config, const RenderSettings& settings) {
  if (!config.use_box_filter) return render_views(cloud, labels, regions, settings);
  // Show what the pipeline saw: the points inside the bounding box, with their labels.
  PointCloud labelled = cloud;
  labelled.label = labels;
  BoxFilterConfig box = config.box;
  box.keep_organized = false;
  const PointCloud kept = crop_box(labelled, box);
  return render_views(kept, kept.label, regions, settings);
}

void print_regions_summary(const PlanarRegionResult& result, std::size_t scans, std::size_t points) {
  double area = 0.0;
  for (const auto& region : result.document.regions) area += region.area;
  std::cout << "planar regions: " << result.document.regions.size() << " regions, " << area << " m^2, from " << scans
            << " scan(s) / " << points << " points\n  timings (last scan, ms):";
  for (const auto& [stage, ms] : result.document.timings_ms) std::cout << " " << stage << " " << ms;
  std::cout << "\n";
}

void add_regions_command(CLI::App& app, Context& context) {
  auto* command = app.add_subcommand("regions", "Planar regions (concave hulls + convex polygons) from scans");
  static RegionsOptions options;
  command->add_option("INPUT", options.inputs, "Point clouds (PCD/PLY/KITTI/XYZ/LAS), accumulated in order")->required();
  command->add_option("-o,--output", options.output, "Regions JSON (planemap.regions/1)")->capture_default_str();
  command->add_option("--labels-out", options.labels_out, "int32 region id per input point (-1: none)");
  command->add_option("--png", options.png, "Picture: top and perspective views, regions coloured");
  command->add_option("--ply", options.ply, "The convex polygons as a PLY mesh");
  command->add_option("--octomap", options.octomap, "The occupancy map as OctoMap .bt or .ot");
  command->add_option("--poses", options.poses, "KITTI pose file, one T_map_sensor per input (default: each PCD's VIEWPOINT)");
  command->add_option("--sensor-origin", options.sensor_origin,
                      "X Y Z: where the sensor was, in the inputs' coordinates [m], for files without a VIEWPOINT "
                      "(free-space rays and normal orientation start there)")
      ->expected(3);
  command->footer(
      "Examples:\n"
      "  planemap regions demo/scan_000000.pcd -o regions.json --png regions.png\n"
      "  planemap regions scans/*.bin --poses poses.txt -o map.json --labels-out labels.bin --octomap map.bt\n"
      "  planemap --config config/legged-terrain.yaml regions ../shared/data/legged_terrain/tilted-steps.pcd \\\n"
      "      --sensor-origin 0.248 0.012 1.806 --ply steps.ply");
  command->callback([&context] {
    std::vector<PointCloud> clouds;
    std::size_t points = 0;
    for (const auto& input : options.inputs) {
      clouds.push_back(read_cloud(input));
      if (!options.sensor_origin.empty()) {
        const Eigen::Vector3d sensor(options.sensor_origin[0], options.sensor_origin[1], options.sensor_origin[2]);
        if (!sensor.allFinite()) throw InvalidArgument("--sensor-origin must be finite");
        clouds.back().sensor_pose.translation() = sensor - clouds.back().origin;
      }
      points += clouds.back().size();
    }
    const std::vector<Eigen::Isometry3d> poses = read_poses_for_inputs(options.poses, clouds.size());
    PlanarRegionPipeline pipeline(context.config.regions);
    Progress progress("regions", clouds.size(), context.quiet);
    const PlanarRegionSequenceResult run = update_sequence(pipeline, clouds, poses, [&] { progress.advance(); });
    const PlanarRegionResult& result = run.last;
    write_regions(options.output, result.document);
    if (!options.labels_out.empty()) write_labels(options.labels_out, run.labels);
    if (!options.octomap.empty()) pipeline.map().write_octomap(options.octomap);
    if (!options.ply.empty()) write_regions_ply(options.ply, result.document);
    if (!options.png.empty()) {
      // The regions are in the map frame: show the last scan there too.
      PointCloud shown = clouds.back();
      if (!poses.empty()) {
        const Eigen::Isometry3d T_map_points = poses.back() * Eigen::Translation3d(shown.origin);
        for (auto& p : shown.points) p = (T_map_points * p.cast<double>()).cast<float>();
        shown.origin.setZero();
      }
      write_png(options.png, render_regions(shown, result.labels, result.document, context.config.regions, context.config.render));
    }
    if (!context.quiet) print_regions_summary(result, clouds.size(), points);
  });
}

}  // namespace planemap::cli
