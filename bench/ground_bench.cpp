// Ground segmentation of KITTI 000000 (124k points, HDL-64E), one core: the default piecewise
// method and the paper's single ring plane. Open3D's segment_plane is timed on the same file by
// bench/peers/run_ground_peer.sh (Open3D's C++ library is not installed; its Python one is).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>
#include <filesystem>

#include "planemap/ground_segmentation.hpp"
#include "planemap/io.hpp"
#include "planemap/semantic_kitti.hpp"

namespace {

std::filesystem::path kitti_file(const char* ext) {
  if (const char* env = std::getenv("PLANEMAP_GROUND_BENCH_SCAN")) return std::filesystem::path(env).replace_extension(ext);
  return std::filesystem::path(PLANEMAP_SHARED_DATA_DIR) / "kitti" / (std::string("000000") + ext);
}

void run(benchmark::State& state, planemap::GroundMethod method) {
  const auto file = kitti_file(".bin");
  if (!std::filesystem::exists(file)) {
    state.SkipWithError(("missing " + file.string()).c_str());
    return;
  }
  const planemap::PointCloud cloud = planemap::read_cloud(file);
  planemap::GroundSegmentationSettings settings;
  settings.method = method;
  std::size_t ground = 0;
  for (auto _ : state) {
    const auto g = planemap::segment_ground(cloud, settings);
    ground = g.ground_indices.size();
    benchmark::DoNotOptimize(ground);
  }
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["ground"] = static_cast<double>(ground);
  const auto labels_file = kitti_file(".label");
  if (std::filesystem::exists(labels_file)) {
    const auto s = planemap::score_ground(planemap::segment_ground(cloud, settings).is_ground,
                                          planemap::read_semantic_kitti_labels(labels_file, cloud.size()));
    state.counters["precision_pct"] = 100.0 * s.precision();
    state.counters["recall_pct"] = 100.0 * s.recall();
    state.counters["f1_pct"] = 100.0 * s.f1();
  }
}

void BM_GroundPiecewise(benchmark::State& state) { run(state, planemap::GroundMethod::kPiecewise); }
void BM_GroundRingPlane(benchmark::State& state) { run(state, planemap::GroundMethod::kRingPlane); }

}  // namespace

BENCHMARK(BM_GroundPiecewise)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GroundRingPlane)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
