// planemap navigable: navigable space, obstacle mesh and traversability grid (issue 5).
#include <iostream>

#include "cli.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/navigable_space.hpp"
#include "planemap/poses.hpp"
#include "planemap/render.hpp"

namespace planemap::cli {
namespace {

struct NavigableOptions {
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path output = "navigable";
  std::filesystem::path poses;
  bool labels_out = false;
};

void print_navigable_summary(const NavigableSpaceResult& result, std::size_t scans, std::size_t points) {
  double area = 0.0;
  for (const NavigableSpace& space : result.spaces) area += space.patch_area;
  std::size_t obstacles = 0, unknown = 0;
  for (const NavigableLeaf& leaf : result.leaves) {
    obstacles += leaf.cls == LeafClass::kObstacle ? 1 : 0;
    unknown += leaf.cls == LeafClass::kUnknown ? 1 : 0;
  }
  std::cout << "navigable space: " << result.spaces.size() << " spaces, " << area << " m^2 of patches; obstacle mesh "
            << result.obstacle_mesh.triangles.size() << " triangles over " << result.num_obstacle_points << " points, "
            << result.num_drop_faces << " drop faces; leaves "
            << result.leaves.size() << " (" << obstacles << " obstacle, " << unknown << " unknown); from " << scans << " scan(s) / "
            << points << " points\n  timings (last scan, ms):";
  for (const auto& [stage, ms] : result.document.timings_ms) std::cout << " " << stage << " " << ms;
  std::cout << "\n";
}

void run_navigable(const NavigableOptions& options, const Context& context) {
  const std::vector<Eigen::Isometry3d> poses = read_poses_for_inputs(options.poses, options.inputs.size());
  ensure_directory(options.output);
  NavigableSpacePipeline pipeline(context.config.navigable);
  std::vector<PointCloud> clouds;
  std::size_t points = 0;
  NavigableSpaceUpdate update;
  Progress progress("navigable", options.inputs.size(), context.quiet);
  for (std::size_t s = 0; s < options.inputs.size(); ++s) {
    clouds.push_back(read_cloud(options.inputs[s]));
    points += clouds.back().size();
    update = pipeline.update(clouds.back(), poses.empty() ? Eigen::Isometry3d::Identity() : poses[s]);
    progress.advance();
  }
  const NavigableSpaceResult& result = update.result;
  const std::filesystem::path& out = options.output;
  write_regions(out / "navigable.json", result.document);
  write_patches_ply(out / "patches.ply", result);
  write_mesh_ply(out / "obstacles.ply", result.obstacle_mesh);
  if (result.grid.width > 0) write_traversability(out / "traversability.pgm", out / "traversability.yaml", result.grid);
  // Labels against the final map: every scan's points, concatenated in input order.
  std::vector<std::int32_t> labels;
  for (std::size_t s = 0; s < clouds.size(); ++s) {
    const std::vector<std::int32_t> scan = navigable_labels(result, pipeline.map(), clouds[s], poses.empty() ? Eigen::Isometry3d::Identity() : poses[s]);
    labels.insert(labels.end(), scan.begin(), scan.end());
  }
  if (options.labels_out) write_labels(out / "labels.bin", labels);
  // The picture: the last scan in the map frame, coloured by space.
  PointCloud shown = clouds.back();
  const Eigen::Isometry3d T_map_points = (poses.empty() ? Eigen::Isometry3d::Identity() : poses.back()) * Eigen::Translation3d(shown.origin);
  for (auto& p : shown.points) p = (T_map_points * p.cast<double>()).cast<float>();
  shown.origin.setZero();
  const std::vector<std::int32_t> last(labels.end() - static_cast<std::ptrdiff_t>(shown.size()), labels.end());
  write_png(out / "navigable.png", render_views(shown, last, result.document, context.config.render));
  if (!context.quiet) print_navigable_summary(result, clouds.size(), points);
}

}  // namespace

void add_navigable_command(CLI::App& app, Context& context) {
  auto* command = app.add_subcommand("navigable", "Navigable space (planar leaves merged), obstacle mesh and traversability grid");
  static NavigableOptions options;
  command->add_option("INPUT", options.inputs, "Point clouds (PCD/PLY/KITTI/XYZ/LAS), accumulated in order")->required();
  command->add_option("-o,--output", options.output,
                      "Directory for navigable.json (regions contract, kind navigable), patches.ply, obstacles.ply, "
                      "traversability.pgm + .yaml (ROS map_server), navigable.png")
      ->capture_default_str();
  command->add_option("--poses", options.poses, "KITTI pose file, one T_map_cloud per input (default: each PCD's VIEWPOINT)");
  command->add_flag("--labels-out", options.labels_out,
                    "Write labels.bin: int32 navigable-space id per input point, all inputs concatenated (-1: obstacle or unknown)");
  command->footer(
      "The map frame must have z up. Parameters: the navigable: section of `planemap config`.\n"
      "Examples:\n"
      "  planemap simulate mixed -o mixed && planemap navigable mixed/scan_000000.pcd -o mixed_nav\n"
      "  planemap simulate street --sensor velodyne -o street && planemap navigable street/scan_000000.pcd -o street_nav --labels-out");
  command->callback([&context] { run_navigable(options, context); });
}

}  // namespace planemap::cli
