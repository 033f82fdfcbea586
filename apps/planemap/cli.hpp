#pragma once
// Shared pieces of the planemap command-line tool: the context every command reads (the merged
// configuration and global flags), the command registrations, and a progress bar.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <string>

#include "planemap/config.hpp"
#include "planemap/planar_region_pipeline.hpp"
#include "planemap/render.hpp"

namespace planemap::cli {

/// Global state of one invocation. The configuration holds defaults, then the --config file, then
/// each command's flags, which bind directly to its fields.
struct Context {
  PlanemapConfig config;
  std::filesystem::path config_file;
  bool quiet = false;
};

void add_simulate_command(CLI::App& app, Context& context);
void add_info_command(CLI::App& app, Context& context);
void add_config_command(CLI::App& app, Context& context);
void add_demo_command(CLI::App& app, Context& context);
void add_regions_command(CLI::App& app, Context& context);
void add_evaluate_command(CLI::App& app, Context& context);
void add_city_command(CLI::App& app, Context& context);
void add_navigable_command(CLI::App& app, Context& context);
void add_odometry_command(CLI::App& app, Context& context);
void add_view_command(CLI::App& app, Context& context);

/// The PNG of a result: the cloud (cropped to the bounding box when the pipeline used one) coloured
/// by region, with the regions' polygons.
[[nodiscard]] Image render_regions(const PointCloud& cloud, const std::vector<std::int32_t>& labels,
                                   const RegionsDocument& regions, const PlanarRegionConfig& config,
                                   const RenderSettings& settings);
void print_regions_summary(const PlanarRegionResult& result, std::size_t scans, std::size_t points);

/// Prints a one-line progress bar on stderr for long work (sequences); silent when quiet or when
/// stderr is not a terminal, except for a final line.
class Progress {
 public:
  Progress(std::string label, std::size_t total, bool quiet);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void advance(std::size_t steps = 1);

 private:
  void draw(bool final_line);
  std::string label_;
  std::size_t total_;
  std::size_t done_ = 0;
  bool quiet_;
  bool interactive_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// Milliseconds since @p start.
[[nodiscard]] double elapsed_ms(std::chrono::steady_clock::time_point start);

/// The --poses file of a command: one KITTI pose per input; empty when @p file is empty.
/// @throws InputError naming the file when it is malformed or holds another number of poses.
[[nodiscard]] std::vector<Eigen::Isometry3d> read_poses_for_inputs(const std::filesystem::path& file, std::size_t inputs);

/// Creates @p directory (and parents). @throws OutputError naming it.
void ensure_directory(const std::filesystem::path& directory);

}  // namespace planemap::cli
