// planemap city: the local and global city map of Velodyne scans (issue 4).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "planemap/atomic_file.hpp"
#include "planemap/city_map.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/poses.hpp"
#include "planemap/render.hpp"
#include "planemap/state_file.hpp"

namespace planemap::cli {
namespace {

struct CityOptions {
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path output = "city";
  std::filesystem::path poses;
  bool labels_out = false;
  std::filesystem::path state;
  bool resume = false;
  int checkpoint_every = 20;
  int threads = -1;  // -1: the config's city.num_threads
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

std::filesystem::path label_file(const std::filesystem::path& output, std::size_t scan) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.label", scan);
  return output / "labels" / name;
}

// Each scan's labels are written as soon as it is mapped, with the ids of that moment; at the end
// every file is rewritten with the final ids (current_id of a final id is itself, so a run killed
// while rewriting them and resumed rewrites them again to the same).
void relabel_scans(const std::filesystem::path& output, const CityMapper& mapper, std::size_t scans) {
  for (std::size_t s = 0; s < scans; ++s) {
    std::vector<std::int32_t> labels = read_labels(label_file(output, s));
    for (auto& id : labels) id = id < 0 ? id : mapper.current_id(id);
    write_labels(label_file(output, s), labels);
  }
}

// The run's state: the mapper's, then the CLI's own (the input count it was started with, the
// inputs done (the mapper does not count scans without 3 finite points), the points read and the
// picture's points so far).
constexpr char kCliStateMagic[] = "planemap-city-run\n";
constexpr char kCliStateEnd[] = "end\n";

struct RunState {
  std::size_t inputs = 0;
  std::size_t done = 0;
  std::size_t points = 0;
  Picture picture;
};

void save_run(const std::filesystem::path& file, const CityMapper& mapper, const RunState& run) {
  write_file_atomically(file, [&](std::ostream& stream) {
    mapper.save_state(stream);
    StateWriter out(stream);
    out.put_text(kCliStateMagic);
    out.put(static_cast<std::uint64_t>(run.inputs));
    out.put(static_cast<std::uint64_t>(run.done));
    out.put(static_cast<std::uint64_t>(run.points));
    out.put(static_cast<std::uint8_t>(run.picture.has_origin ? 1 : 0));
    out.put_vector(run.picture.cloud.origin);
    out.put(static_cast<std::uint64_t>(run.picture.cloud.points.size()));
    for (const Eigen::Vector3f& p : run.picture.cloud.points)
      for (int i = 0; i < 3; ++i) out.put(p(i));
    for (const std::int32_t label : run.picture.labels) out.put(label);
    out.put_text(kCliStateEnd);
  });
}

void load_run(const std::filesystem::path& file, CityMapper& mapper, RunState& run) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw InputError(file, "cannot open the city run state");
  CityMapper restored(mapper.config());
  restored.load_state(stream, file);
  StateReader in(stream, file, "city run state");
  in.expect(kCliStateMagic, "run header");
  if (const std::uint64_t inputs = in.get<std::uint64_t>("input count"); inputs != run.inputs) {
    throw InputError(file, "was written for " + std::to_string(inputs) + " inputs, this run has " + std::to_string(run.inputs));
  }
  RunState loaded;
  loaded.inputs = run.inputs;
  loaded.done = static_cast<std::size_t>(in.get_count("inputs done", run.inputs));
  loaded.points = static_cast<std::size_t>(in.get<std::uint64_t>("point count"));
  loaded.picture.stride = run.picture.stride;
  loaded.picture.has_origin = in.get<std::uint8_t>("picture") != 0;
  loaded.picture.cloud.origin = in.get_vector("picture origin");
  const std::uint64_t n = in.get_count("picture points", 1'000'000'000);
  for (std::uint64_t i = 0; i < n; ++i) {
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k) p(k) = in.get<float>("picture points");
    if (!p.allFinite()) throw InputError(file, "non-finite picture point");
    loaded.picture.cloud.points.push_back(p);
  }
  for (std::uint64_t i = 0; i < n; ++i) loaded.picture.labels.push_back(in.get<std::int32_t>("picture labels"));
  in.expect(kCliStateEnd, "end marker");
  mapper = std::move(restored);
  run = std::move(loaded);
}

void run_city(const CityOptions& options, const Context& context) {
  if (options.resume && options.state.empty()) throw InvalidArgument("--resume needs --state FILE");
  if (options.checkpoint_every < 1) throw InvalidArgument("--checkpoint-every must be >= 1");
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Eigen::Isometry3d> poses = read_poses_for_inputs(options.poses, options.inputs.size());
  CityMapConfig config = context.config.city;
  if (options.threads >= 0) config.num_threads = options.threads;
  CityMapper mapper(config);
  ensure_directory(options.output);
  if (options.labels_out) ensure_directory(options.output / "labels");
  if (!options.state.empty() && options.state.has_parent_path()) ensure_directory(options.state.parent_path());
  RunState run;
  run.inputs = options.inputs.size();
  run.picture.stride = std::max<std::size_t>(1, (options.inputs.size() + 1) / 2);  // ~2 scans' worth of points
  // Resuming: the saved scans are skipped (their labels are already written).
  if (options.resume && std::filesystem::exists(options.state)) load_run(options.state, mapper, run);
  const std::size_t first = run.done;
  CityScanResult last;
  Progress progress("city", options.inputs.size() - first, context.quiet);
  for (std::size_t s = first; s < options.inputs.size(); ++s) {
    const PointCloud scan = read_cloud(options.inputs[s]);
    const Eigen::Isometry3d T_map_sensor = poses.empty() ? scan.sensor_pose : poses[s];
    last = mapper.update(scan, T_map_sensor);
    add_to_picture(run.picture, scan, T_map_sensor, last.labels);
    if (options.labels_out) write_labels(label_file(options.output, s), last.labels);
    run.points += scan.size();
    run.done = s + 1;
    if (!options.state.empty() && (s + 1 - first) % static_cast<std::size_t>(options.checkpoint_every) == 0) {
      save_run(options.state, mapper, run);
    }
    progress.advance();
  }
  if (!options.state.empty()) save_run(options.state, mapper, run);
  RegionsDocument global = mapper.global_map();
  Picture& picture = run.picture;
  for (auto& id : picture.labels) id = id < 0 ? id : mapper.current_id(id);
  write_regions(options.output / "regions.json", global);
  if (options.labels_out) relabel_scans(options.output, mapper, options.inputs.size());
  write_regions_ply(options.output / "city.ply", global);
  write_regions_obj(options.output / "city.obj", global);
  picture.cloud.set_unorganized();
  write_png(options.output / "city.png",
            render_views(picture.cloud, picture.labels, shifted(global, picture.cloud.origin), context.config.render));
  if (!context.quiet) print_city_summary(global, last, options.inputs.size(), run.points, elapsed_ms(start));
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
  command->add_option("--state", options.state,
                      "Save the run's state here every --checkpoint-every scans and at the end");
  command->add_flag("--resume", options.resume, "Go on from --state (its scans are skipped) instead of starting over");
  command->add_option("--checkpoint-every", options.checkpoint_every, "Scans between saves of --state")->capture_default_str();
  command->add_option("--threads", options.threads,
                      "Threads per scan, 0: all cores (default: the config's city.num_threads, 1); the map is the same")
      ->check(CLI::Range(0, CityMapConfig::kMaxThreads));
  command->footer(
      "Examples:\n"
      "  planemap city ../shared/data/kitti/000000.bin -o city0\n"
      "  planemap simulate street --sensor velodyne --trajectory --num-scans 20 --step 2 -o street\n"
      "  planemap city street/scan_*.pcd --poses street/poses.txt -o street_city --labels-out\n"
      "  planemap city kitti/*.bin -o city --threads 0 --state city.state --resume   # all cores; after an interruption\n"
      "  planemap --config my.yaml city scans/*.las -o city   # parameters: the city: section of `planemap config`");
  command->callback([&context] { run_city(options, context); });
}

}  // namespace planemap::cli
