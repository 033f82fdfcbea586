// Soak (issue 9): 10,000 simulated scans through the incremental planar-region pipeline. Memory must
// stay bounded and the time per update must not grow.
//
//   build/ci/bench/planemap_soak_bench                        (10,000 scans of 270 x 30 rays)
//   build/ci/bench/planemap_soak_bench --scans 2000 --width 540 --height 60 --block 200
//   build/ci/bench/planemap_soak_bench --scans 100 --block 10 --stages   (each update's stages)
//
// The head LIDAR stands before the default scene (stairs and cinder blocks, cropped to the terrain
// by the box filter as in `planemap demo`) and sweeps again and again, as a robot waiting at the
// foot of the terrain does; every 100 scans come from a new seed
// (new noise, dropouts, flying points). Printed per block of 1000 scans (--block): the median and 95th
// percentile update time, the median CPU time, VmRSS, the map's own memory, its occupied cells and
// the regions.

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "planemap/planar_region_pipeline.hpp"
#include "planemap/simulate.hpp"
#include "process_memory.hpp"

namespace {

using namespace planemap;

// CPU time of this thread [ms]: on the noisy 2-core machine, less disturbed by other work than wall time.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  int scans = 10000, width = 270, height = 30, block = 1000;
  bool stages = false;  // --stages: every update's stage timings too
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--stages") stages = true;
    else if (arg == "--scans" && has_value) scans = std::atoi(argv[++i]);
    else if (arg == "--width" && has_value) width = std::atoi(argv[++i]);
    else if (arg == "--height" && has_value) height = std::atoi(argv[++i]);
    else if (arg == "--block" && has_value) block = std::atoi(argv[++i]);
  }
  if (scans < 1 || width < 1 || height < 1 || block < 1) {
    std::fprintf(stderr, "planemap_soak_bench: --scans, --width, --height and --block must be >= 1\n");
    return 2;
  }
  constexpr int kChunk = 100;
  // Cropped to the terrain as `planemap demo` does: the scene's ground plane is unbounded, and a map
  // of everything within range would keep growing as the sweeps fill it in.
  PlanarRegionConfig regions;
  regions.use_box_filter = true;
  const Eigen::AlignedBox3d terrain = scene_ground_truth(SceneKind::kDefault).terrain_bounds(0.5);
  regions.box.min_corner = terrain.min();
  regions.box.max_corner = terrain.max();
  PlanarRegionPipeline pipeline(regions);
  std::vector<double> block_ms, block_cpu_ms;
  const double rss_start = bench::rss_bytes();
  std::printf("%8s | %10s %10s %10s | %9s %10s | %10s %8s\n", "scans", "median ms", "p95 ms", "median CPU", "VmRSS MB", "map MB",
              "occupied", "regions");
  for (int done = 0; done < scans;) {
    // The next chunk of sweeps, from its own seed.
    SimulationConfig config;
    config.num_scans = std::min(kChunk, scans - done);
    config.seed = static_cast<std::uint64_t>(done / kChunk);
    config.width = width;
    config.height = height;
    for (const SimulatedScan& scan : simulate(config).scans) {
      const auto start = std::chrono::steady_clock::now();
      const double cpu_start = thread_cpu_ms();
      const PlanarRegionResult result = pipeline.update(scan.cloud);
      block_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      block_cpu_ms.push_back(thread_cpu_ms() - cpu_start);
      if (stages) {
        for (const auto& [stage, ms] : result.document.timings_ms) std::printf("%s %.1f ", stage.c_str(), ms);
        std::printf("\n");
      }
      if (++done % block == 0 || done == scans) {
        std::printf("%8d | %10.2f %10.2f %10.2f | %9.1f %10.1f | %10zu %8zu\n", done, percentile(block_ms, 0.5), percentile(block_ms, 0.95),
                    percentile(block_cpu_ms, 0.5), bench::rss_bytes() / 1e6, static_cast<double>(pipeline.map().memory_usage_bytes()) / 1e6,
                    pipeline.map().num_occupied_cells(), result.document.regions.size());
        std::fflush(stdout);
        block_ms.clear();
        block_cpu_ms.clear();
      }
    }
  }
  std::printf("VmRSS at start %.1f MB\n", rss_start / 1e6);
  return 0;
}
