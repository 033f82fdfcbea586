// Navigable space (issue 5): accuracy on the simulated scenes against ground truth, and the time of
// planes + merging + obstacle mesh (the map insert excluded) per 120k-point scan, with each stage's share.
//
//   build/ci/bench/planemap_navigable_bench --benchmark_min_time=2s     (Google Benchmark, medians)
//   build/ci/bench/planemap_navigable_bench --accuracy                    (prints the accuracy table)
//   build/ci/bench/planemap_navigable_bench --mesh-peer                   (obstacle mesh vs CGAL advancing front)

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <benchmark/benchmark.h>

#include <chrono>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>

#include "planemap/navigable_evaluation.hpp"
#include "planemap/navigable_space.hpp"
#include "planemap/simulate.hpp"

namespace {

using namespace planemap;

struct Scene {
  SceneKind kind;
  SensorKind sensor;
};

const std::map<std::string, Scene>& scenes() {
  static const std::map<std::string, Scene> all{{"mixed", {SceneKind::kMixed, SensorKind::kSpinningLidar}},
                                                {"room", {SceneKind::kRoom, SensorKind::kSpinningLidar}},
                                                {"street", {SceneKind::kStreet, SensorKind::kVelodyneHdl64}}};
  return all;
}

Simulation simulate_scene(const Scene& scene) {
  SimulationConfig config;
  config.scene = scene.kind;
  config.sensor = scene.sensor;
  return simulate(config);
}

// The config under test: defaults, or `--set leaf_levels=5 --set max_plane_mse=2e-4 ...` style overrides.
NavigableSpaceConfig g_config;

// The peer: CGAL's advancing-front surface reconstruction on the same obstacle points.
TriangleMesh advancing_front(const std::vector<Eigen::Vector3d>& points) {
  using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
  std::vector<Point> input;
  input.reserve(points.size());
  for (const auto& p : points) input.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::array<std::size_t, 3>> facets;
  CGAL::advancing_front_surface_reconstruction(input.begin(), input.end(), std::back_inserter(facets));
  TriangleMesh mesh;
  mesh.vertices = points;
  for (const auto& f : facets) mesh.triangles.push_back({static_cast<std::int32_t>(f[0]), static_cast<std::int32_t>(f[1]), static_cast<std::int32_t>(f[2])});
  return mesh;
}

// Share of the scene's obstacle points within 2 cm of a mesh, over the objects with >= 300 points.
double meshed_fraction(const NavigableEvaluation& e) {
  std::size_t points = 0;
  double near = 0.0;
  for (const ObstacleScore& o : e.obstacles) {
    if (o.points < 300) continue;
    points += o.points;
    near += o.within_distance * static_cast<double>(o.points);
  }
  return points == 0 ? 0.0 : near / static_cast<double>(points);
}

void print_mesh_comparison() {
  std::printf("%-7s %8s | %12s %10s | %12s %10s\n", "scene", "points", "ours ms", "within 2cm", "AFSR ms", "within 2cm");
  for (const auto& [name, scene] : scenes()) {
    const Simulation sim = simulate_scene(scene);
    NavigableSpacePipeline pipeline(g_config);
    NavigableSpaceUpdate update = pipeline.update(sim.scans[0].cloud);
    const std::vector<PointCloud> clouds{sim.scans[0].cloud};
    const double ours_ms = update.result.document.timings_ms.at("mesh");
    const double ours = meshed_fraction(evaluate_navigable(update.result, sim.truth, clouds));
    const auto start = std::chrono::steady_clock::now();
    update.result.obstacle_mesh = advancing_front(update.result.obstacle_points);
    const double peer_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const double peer = meshed_fraction(evaluate_navigable(update.result, sim.truth, clouds));
    std::printf("%-7s %8zu | %12.1f %9.2f%% | %12.1f %9.2f%%\n", name.c_str(), update.result.obstacle_points.size(), ours_ms, 100 * ours, peer_ms,
                100 * peer);
  }
}

void print_accuracy() {
  std::printf("%-7s %7s %9s %9s %9s %9s %9s  %s\n", "scene", "points", "coverage", "on_drive", "on_obst", "nothing", "spaces", "obstacles within 2 cm (min, worst object)");
  for (const auto& [name, scene] : scenes()) {
    const Simulation sim = simulate_scene(scene);
    NavigableSpacePipeline pipeline(g_config);
    const NavigableSpaceUpdate update = pipeline.update(sim.scans[0].cloud);
    std::vector<PointCloud> clouds{sim.scans[0].cloud};
    const NavigableEvaluation e = evaluate_navigable(update.result, sim.truth, clouds);
    double worst = 1.0;
    std::string worst_name;
    for (const ObstacleScore& o : e.obstacles)
      if (o.within_distance < worst) worst = o.within_distance, worst_name = o.name;
    std::printf("%-7s %7zu %8.2f%% %8.2f%% %8.2f%% %8.2f%% %9zu  %.2f%% (%s)\n", name.c_str(), sim.scans[0].cloud.size(), 100 * e.coverage,
                100 * e.on_drivable, 100 * e.on_obstacle, 100 * e.over_nothing, update.result.spaces.size(), 100 * worst, worst_name.c_str());
    if (std::getenv("PLANEMAP_DUMP_OFF") != nullptr) {
      for (std::size_t k = 0; k < e.over_nothing_samples.size(); k += 7)
        std::printf("    off %.2f %.2f %.2f\n", e.over_nothing_samples[k].x(), e.over_nothing_samples[k].y(), e.over_nothing_samples[k].z());
    }
    for (const ObstacleScore& o : e.obstacles) std::printf("    %-28s %7zu points %6.2f%%\n", o.name.c_str(), o.points, 100 * o.within_distance);
    std::printf("    timings (ms):");
    for (const auto& [stage, ms] : update.result.document.timings_ms) std::printf(" %s %.1f", stage.c_str(), ms);
    std::printf("\n");
  }
}

// Planes, merging, polygons, mesh and grid on the map of one scan (what extract_navigable_space does).
void BM_NavigableExtract(benchmark::State& state, const std::string& name) {
  const Simulation sim = simulate_scene(scenes().at(name));
  NavigableSpacePipeline pipeline(g_config);
  (void)pipeline.update(sim.scans[0].cloud);
  std::map<std::string, double> stage_ms;
  for (auto _ : state) {
    const NavigableSpaceResult result = extract_navigable_space(pipeline.map(), pipeline.config());
    for (const auto& [stage, ms] : result.document.timings_ms) stage_ms[stage] += ms;
    benchmark::DoNotOptimize(result.spaces.data());
  }
  for (const auto& [stage, ms] : stage_ms) state.counters[stage + "_ms"] = ms / static_cast<double>(state.iterations());
  state.counters["points"] = static_cast<double>(sim.scans[0].cloud.size());
}
BENCHMARK_CAPTURE(BM_NavigableExtract, mixed, std::string("mixed"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NavigableExtract, room, std::string("room"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NavigableExtract, street, std::string("street"))->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  bool accuracy = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--accuracy") == 0) accuracy = true;
    if (std::strcmp(argv[i], "--mesh-peer") == 0) {
      print_mesh_comparison();
      return 0;
    }
    if (std::strcmp(argv[i], "--leaf-levels") == 0 && i + 1 < argc) g_config.leaf_levels = std::atoi(argv[i + 1]);
  }
  if (accuracy) {
    print_accuracy();
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
