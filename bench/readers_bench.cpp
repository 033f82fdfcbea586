// Bulk reads of the real recordings in ../shared/data (skipped with a message when absent): a
// 124k-point scan should take well under a millisecond of CPU.
//
//   build/ci/bench/planemap_readers_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "planemap/io.hpp"

namespace {

void BM_ReadCloud(benchmark::State& state, const std::string& relative) {
  const std::filesystem::path file = std::filesystem::path(PLANEMAP_SHARED_DATA_DIR) / relative;
  if (!std::filesystem::exists(file)) {
    state.SkipWithError(("shared data absent: " + file.string()).c_str());
    return;
  }
  std::size_t points = 0;
  for (auto _ : state) {
    const planemap::PointCloud cloud = planemap::read_cloud(file);
    points = cloud.size();
    benchmark::DoNotOptimize(cloud.points.data());
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK_CAPTURE(BM_ReadCloud, kitti_bin, std::string("kitti/000000.bin"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadCloud, binary_pcd, std::string("scan_pair/251370668.pcd"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadCloud, lzf_pcd, std::string("kinect/test0.pcd"))->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
