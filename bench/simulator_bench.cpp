// Speed of simulated scans on one thread (the simulator is part of the product). Targets (Release):
// default scene + head LIDAR < 200 ms, street + HDL-64E < 300 ms per scan.
//
//   build/ci/bench/planemap_simulator_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include "planemap/simulate.hpp"

namespace {

using namespace planemap;

void BM_SimulateScan(benchmark::State& state, SceneKind scene, SensorKind sensor) {
  SimulationConfig config;
  config.scene = scene;
  config.sensor = sensor;
  config.num_threads = 1;
  std::size_t points = 0;
  for (auto _ : state) {
    const Simulation sim = simulate(config);
    points = sim.scans[0].cloud.count_finite();
    benchmark::DoNotOptimize(sim.scans.data());
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK_CAPTURE(BM_SimulateScan, default_spinning, SceneKind::kDefault, SensorKind::kSpinningLidar)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateScan, street_velodyne, SceneKind::kStreet, SensorKind::kVelodyneHdl64)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateScan, street_spinning, SceneKind::kStreet, SensorKind::kSpinningLidar)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateScan, room_depth, SceneKind::kRoom, SensorKind::kDepthCamera)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
