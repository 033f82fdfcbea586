// City map (issue 4): the whole per-scan method (ground + planes + Mean Shift + ground planes +
// outlines + fusion into a fresh global map) on one scan, and the global map over a simulated drive.
//
//   build-city/bench/planemap_city_bench --benchmark_filter=Scan --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true
//   build-city/bench/planemap_city_bench --benchmark_filter=Global
// (one command line each) and read the *_median rows. The KITTI case is skipped without ../shared.
// The counters ground_ms ... outlines_ms are each stage's timings_ms, averaged over the iterations;
// with threads:2 the planes and ground_planes stages overlap, so they add up to more than the total.
//
// Global map: a simulated street drive of kGlobalScans HDL-64E scans, 1 m apart, with 1042 image
// columns instead of 2083 (half the azimuth resolution: simulating 200 full scans takes minutes and
// gigabytes on a 2-core machine). Counters: scans_per_s (mapping only; simulation is not timed),
// map_MB_per_km = CityMapper::memory_bytes() (the global map's containers, counted from their sizes)
// / km driven, and rss_MB_per_km = growth of the process's VmRSS over the run / km driven (the
// scans are in memory before it starts; this includes the allocator's overhead and what it keeps).

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "planemap/city_map.hpp"
#include "planemap/io.hpp"
#include "planemap/simulate.hpp"
#include "process_memory.hpp"

namespace {

constexpr int kGlobalScans = 200;
constexpr double kGlobalStepM = 1.0;

planemap::PointCloud kitti_scan() {
  const std::filesystem::path file = std::filesystem::path(PLANEMAP_SHARED_DATA_DIR) / "kitti/000000.bin";
  if (!std::filesystem::exists(file)) return {};
  return planemap::read_cloud(file);
}

planemap::Simulation street(int scans, int width) {
  planemap::SimulationConfig config;
  config.scene = planemap::SceneKind::kStreet;
  config.sensor = planemap::SensorKind::kVelodyneHdl64;
  config.seed = 1;
  config.trajectory = scans > 1;
  config.num_scans = scans;
  config.step_m = kGlobalStepM;
  config.width = width;
  config.num_threads = 0;
  return planemap::simulate(config);
}

using planemap::bench::rss_bytes;

void run_scan(benchmark::State& state, const planemap::PointCloud& cloud, const Eigen::Isometry3d& pose) {
  planemap::CityMapConfig config;
  config.num_threads = static_cast<int>(state.range(0));
  if (cloud.empty()) {
    state.SkipWithError("../shared/data/kitti/000000.bin absent: skipped");
    return;
  }
  std::map<std::string, double> stages;
  std::size_t regions = 0;
  for (auto _ : state) {
    planemap::CityMapper mapper(config);
    const planemap::CityScanResult result = mapper.update(cloud, pose);
    regions = result.local.regions.size();
    for (const auto& [stage, ms] : result.local.timings_ms) stages[stage] += ms;
    benchmark::DoNotOptimize(result);
  }
  for (const auto& [stage, ms] : stages) state.counters[stage + "_ms"] = ms / static_cast<double>(state.iterations());
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["regions"] = static_cast<double>(regions);
}

void BM_CityScanKitti(benchmark::State& state) {
  static const planemap::PointCloud cloud = kitti_scan();
  run_scan(state, cloud, Eigen::Isometry3d::Identity());
}

void BM_CityScanStreet(benchmark::State& state) {
  static const planemap::Simulation sim = street(1, 0);
  run_scan(state, sim.scans.at(0).cloud, sim.scans.at(0).T_world_sensor);
}

void BM_CityGlobalStreet(benchmark::State& state) {
  static const planemap::Simulation sim = street(kGlobalScans, 1042);
  const double km = (kGlobalScans - 1) * kGlobalStepM / 1000.0;
  double map_bytes = 0.0, rss_growth = 0.0;
  std::size_t regions = 0, segments = 0;
  for (auto _ : state) {
    const double rss_before = rss_bytes();
    planemap::CityMapper mapper;
    for (const planemap::SimulatedScan& scan : sim.scans) benchmark::DoNotOptimize(mapper.update(scan.cloud, scan.T_world_sensor));
    state.PauseTiming();
    map_bytes = static_cast<double>(mapper.memory_bytes());
    rss_growth = rss_bytes() - rss_before;
    segments = mapper.num_segments();
    regions = mapper.global_map().regions.size();
    state.ResumeTiming();
  }
  state.counters["scans_per_s"] =
      benchmark::Counter(static_cast<double>(kGlobalScans) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["map_MB_per_km"] = map_bytes / 1e6 / km;
  state.counters["rss_MB_per_km"] = rss_growth / 1e6 / km;
  state.counters["segments"] = static_cast<double>(segments);
  state.counters["regions"] = static_cast<double>(regions);
  state.counters["km"] = km;
}

}  // namespace

// threads: CityMapConfig::num_threads. Wall-clock time: with 2 threads the CPU time of the main
// thread alone would understate the cost.
BENCHMARK(BM_CityScanKitti)->Unit(benchmark::kMillisecond)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_CityScanStreet)->Unit(benchmark::kMillisecond)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_CityGlobalStreet)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK_MAIN();
