// planemap: planar regions, navigable space and city maps from 3D point clouds.
// Exit codes: 0 ok, 2 usage, 3 bad input, 4 internal error; errors go to stderr.

#include <climits>
#include <cstring>
#include <iostream>
#include <string_view>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "cli.hpp"
#include "planemap/error.hpp"

namespace {

using planemap::ExitCode;

constexpr int code(ExitCode c) { return static_cast<int>(c); }

// The --config file must be loaded before the commands bind their flags to the configuration, so
// that flags override the file and the file overrides the defaults.
std::filesystem::path find_config_argument(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--config" && i + 1 < argc) return argv[i + 1];
    if (arg.rfind("--config=", 0) == 0) return std::string(arg.substr(9));
  }
  return {};
}

int run(int argc, char** argv) {
  planemap::cli::Context context;
  context.config_file = find_config_argument(argc, argv);
  if (!context.config_file.empty()) context.config = planemap::load_config(context.config_file);

  CLI::App app{"planemap: planar regions, navigable space and city maps from 3D point clouds"};
  app.set_version_flag("--version", "planemap 0.1.0");
  app.require_subcommand(1);
  app.fallthrough();
  app.add_option("--config", context.config_file, "YAML file of parameters (see `planemap config`)");
  app.add_flag("-q,--quiet", context.quiet, "Print nothing but errors");
  app.footer("Exit codes: 0 ok, 2 usage, 3 bad input, 4 internal error.\nRun `planemap COMMAND --help` for examples.");
  planemap::cli::add_demo_command(app, context);
  planemap::cli::add_regions_command(app, context);
  planemap::cli::add_evaluate_command(app, context);
  planemap::cli::add_navigable_command(app, context);
  planemap::cli::add_odometry_command(app, context);
  planemap::cli::add_city_command(app, context);
  planemap::cli::add_view_command(app, context);
  planemap::cli::add_simulate_command(app, context);
  planemap::cli::add_info_command(app, context);
  planemap::cli::add_config_command(app, context);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int exit = app.exit(e);
    return exit == 0 ? code(ExitCode::kOk) : code(ExitCode::kUsage);
  }
  return code(ExitCode::kOk);
}

// glibc maps large blocks afresh (from 128 KB, its threshold rising to 32 MB) and trims freed
// memory back to the kernel, so a scan's indices (tens of MB on an accumulated map) were
// page-faulted in again at every update: on a 10-sweep map the last update's region growing took
// 410 ms, 240 ms with all blocks from the heap and the heap kept (docs/BENCHMARKS.md).
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);  // no block is mapped on its own: all come from the heap
  mallopt(M_TRIM_THRESHOLD, INT_MAX);  // and the heap is never trimmed
#endif
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_memory();
  try {
    return run(argc, argv);
  } catch (const planemap::InvalidArgument& e) {
    std::cerr << "planemap: error: " << e.what() << "\n";
    return code(ExitCode::kUsage);
  } catch (const planemap::InputError& e) {
    std::cerr << "planemap: error: " << e.what() << "\n";
    return code(ExitCode::kBadInput);
  } catch (const planemap::OutputError& e) {
    std::cerr << "planemap: error: " << e.what() << "\n";
    return code(ExitCode::kBadInput);
  } catch (const std::exception& e) {
    std::cerr << "planemap: internal error: " << e.what() << "\n";
    return code(ExitCode::kInternal);
  }
}
