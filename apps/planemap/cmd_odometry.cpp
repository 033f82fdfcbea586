// planemap odometry: scan alignment into one trajectory and one global map (issue 6).
#include <algorithm>
#include <iostream>

#include "cli.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/odometry.hpp"
#include "planemap/poses.hpp"

namespace planemap::cli {
namespace {

struct OdometryOptions {
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path poses_out;
  std::filesystem::path tum_out;
  std::filesystem::path map_out;
  std::filesystem::path state;
  bool resume = false;
  int checkpoint_every = 20;
};

// Per-stage medians over the scans of this run [ms].
void print_odometry_summary(const std::vector<OdometryTimings>& timings, const OdometryPipeline& pipeline) {
  const auto median = [&timings](auto field) {
    std::vector<double> v;
    for (const OdometryTimings& t : timings) v.push_back(field(t));
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  double length = 0.0;
  const auto& poses = pipeline.poses();
  for (std::size_t i = 1; i < poses.size(); ++i) length += (poses[i].translation() - poses[i - 1].translation()).norm();
  std::cout << "odometry: " << poses.size() << " poses, " << length << " m travelled; local map " << pipeline.local_map().num_voxels()
            << " voxels\n  median ms per scan (this run, " << timings.size() << " scans): preprocess "
            << median([](const OdometryTimings& t) { return t.preprocess_ms; }) << ", descriptors "
            << median([](const OdometryTimings& t) { return t.descriptors_ms; }) << ", matching "
            << median([](const OdometryTimings& t) { return t.matching_ms; }) << ", ransac "
            << median([](const OdometryTimings& t) { return t.ransac_ms; }) << ", icp " << median([](const OdometryTimings& t) { return t.icp_ms; })
            << ", map " << median([](const OdometryTimings& t) { return t.map_update_ms; }) << ", total "
            << median([](const OdometryTimings& t) { return t.total_ms(); }) << "\n";
}

// Everything the run has so far, each file written atomically.
void write_outputs(const OdometryOptions& options, const OdometryPipeline& pipeline) {
  write_kitti_poses(options.poses_out, pipeline.poses());
  if (!options.tum_out.empty()) {
    std::vector<double> stamps;
    for (std::size_t i = 0; i < pipeline.poses().size(); ++i) stamps.push_back(static_cast<double>(i) * pipeline.config().scan_period_s);
    write_tum_poses(options.tum_out, pipeline.poses(), stamps);
  }
  if (!options.state.empty()) pipeline.save_state(options.state);
}

void run_odometry(const OdometryOptions& options, const Context& context) {
  if (options.resume && options.state.empty()) throw InvalidArgument("--resume needs --state FILE");
  if (options.checkpoint_every < 1) throw InvalidArgument("--checkpoint-every must be >= 1");
  OdometryPipeline pipeline(context.config.odometry);
  for (const auto* out : {&options.poses_out, &options.tum_out, &options.map_out, &options.state}) {
    if (!out->empty() && out->has_parent_path()) ensure_directory(out->parent_path());
  }
  // Resuming: the saved scans are skipped; the state must not hold more scans than the inputs.
  if (options.resume && std::filesystem::exists(options.state)) {
    pipeline.load_state(options.state);
    if (pipeline.poses().size() > options.inputs.size()) {
      throw InputError(options.state, "holds " + std::to_string(pipeline.poses().size()) + " poses, more than the " +
                                          std::to_string(options.inputs.size()) + " inputs");
    }
  }
  const std::size_t first = pipeline.poses().size();
  std::vector<OdometryTimings> timings;
  Progress progress("odometry", options.inputs.size() - first, context.quiet);
  for (std::size_t s = first; s < options.inputs.size(); ++s) {
    const PointCloud scan = read_cloud(options.inputs[s]);
    try {
      timings.push_back(pipeline.register_scan(scan).timings);
    } catch (const InputError& e) {
      throw InputError(options.inputs[s], e.what());
    }
    if ((s + 1 - first) % static_cast<std::size_t>(options.checkpoint_every) == 0) write_outputs(options, pipeline);
    progress.advance();
  }
  write_outputs(options, pipeline);
  if (!options.map_out.empty()) write_cloud(options.map_out, pipeline.global_map());
  if (!context.quiet) print_odometry_summary(timings, pipeline);
}

}  // namespace

void add_odometry_command(CLI::App& app, Context& context) {
  auto* command = app.add_subcommand("odometry", "Align successive scans: trajectory (KITTI / TUM poses) and global map");
  static OdometryOptions options;
  command->add_option("SCANS", options.inputs, "Scans in order (PCD/PLY/KITTI/XYZ/LAS), each in its sensor frame or with its VIEWPOINT")
      ->required();
  command->add_option("--poses-out", options.poses_out, "KITTI poses: T_map_sensor per scan, the map frame being the first scan's")
      ->required();
  command->add_option("--tum-out", options.tum_out, "The same poses in TUM format (timestamp = index x scan_period)");
  command->add_option("--map-out", options.map_out, "Global map: one mean point per odometry.global_map_cell (PLY/PCD/...)");
  command->add_option("--state", options.state, "Save the run's state here every --checkpoint-every scans and at the end");
  command->add_flag("--resume", options.resume, "Go on from --state (its scans are skipped) instead of starting over");
  command->add_option("--checkpoint-every", options.checkpoint_every, "Scans between saves of the poses and --state")->capture_default_str();
  command->footer(
      "Parameters: the odometry: section of `planemap config`. Exit codes: 2 usage, 3 bad input.\n"
      "Examples:\n"
      "  planemap simulate street --sensor velodyne --trajectory --num-scans 200 --step 1 --sensor-frame -o street\n"
      "  planemap odometry street/scan_*.pcd --poses-out street/odometry.txt --map-out street/map.ply\n"
      "  planemap odometry kitti/*.bin --poses-out poses.txt --state run.state --resume   # after an interruption");
  command->callback([&context] { run_odometry(options, context); });
}

}  // namespace planemap::cli
