// Speed of full scans on one core. Targets (Release): spinning default < 200 ms, velodyne street
// < 300 ms. Measured as process CPU time (one thread), which a busy shared machine disturbs less
// than wall time; the assertions still allow 4x the target. The times are printed.

#include <gtest/gtest.h>

#include <chrono>
#include <ctime>
#include <iostream>

#include "planemap/simulate.hpp"

namespace planemap {
namespace {

struct Timing {
  double cpu_ms = 1e30;
  double wall_ms = 1e30;
};

Timing best_of_three(const SimulationConfig& c) {
  Timing best;
  for (int k = 0; k < 3; ++k) {
    const std::clock_t cpu_start = std::clock();
    const auto wall_start = std::chrono::steady_clock::now();
    const Simulation sim = simulate(c);
    const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_start).count();
    const double cpu = 1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    best.cpu_ms = std::min(best.cpu_ms, cpu);
    best.wall_ms = std::min(best.wall_ms, wall);
    EXPECT_GT(sim.scans[0].cloud.count_finite(), 0U);
  }
  return best;
}

void check_speed(SceneKind scene, SensorKind sensor, double target_ms) {
#if defined(__SANITIZE_ADDRESS__) || !defined(NDEBUG)
  GTEST_SKIP() << "timings are only meaningful in Release builds without sanitizers";
#endif
  SimulationConfig c;
  c.scene = scene;
  c.sensor = sensor;
  c.num_threads = 1;
  const Timing t = best_of_three(c);
  const SensorSpec spec = sensor_spec(sensor);
  std::cout << "[ timing   ] " << to_string(scene) << " + " << to_string(sensor) << ": " << spec.width << " x "
            << spec.height << " rays in " << t.cpu_ms << " ms CPU, " << t.wall_ms << " ms wall, one thread (target "
            << target_ms << " ms)\n";
  EXPECT_LT(t.cpu_ms, 4.0 * target_ms);
}

TEST(Performance, SpinningScanOfTheDefaultScene) { check_speed(SceneKind::kDefault, SensorKind::kSpinningLidar, 200.0); }

TEST(Performance, VelodyneScanOfTheStreet) { check_speed(SceneKind::kStreet, SensorKind::kVelodyneHdl64, 300.0); }

}  // namespace
}  // namespace planemap
