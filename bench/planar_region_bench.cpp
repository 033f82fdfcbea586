// The planar-region pipeline end to end (filters, map insert, normals, region growing, polygons):
// planemap::PlanarRegionPipeline::update on one head-LIDAR scan into a fresh pipeline, per stage,
// and, when PCL was found at configure time, the PCL peer (bench/peers/pcl_planar_regions.cpp:
// normals + RegionGrowing + convex hulls) on the same points in the same process, with the ratio.
// Also the incremental update (a pipeline holding 3 sweeps takes a 4th) against a fresh pipeline fed
// all 4. One thread throughout.
//
//   build-peers/bench/planemap_planar_region_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Scans (bench/planar_region_scenes.hpp): "head_120k" = the default scene (stairs + cinder blocks),
// standing head LIDAR with 1081 x 187 rays (187 lines instead of 120 over the same field of view),
// 1 cm range noise, flying points and dropouts at their defaults: 120,299 returns; no bounding box;
// "demo_box" = the demo's 1081 x 120 sweep (77k returns) cropped to the terrain box (~16k points).
// "ours" is the default pipeline (free-space ray casting on); "ours_hits_only" inserts the hits
// only (map.cast_rays = false), the "map insert of hits". PCL gets exactly the points our
// filters keep that are map hits (within the 10 m map range); its timing includes those filters.
// The console output ends with the ratios of the medians (CPU time).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <ctime>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "planar_region_scenes.hpp"
#include "planemap/planar_region_pipeline.hpp"
#ifdef PLANEMAP_HAVE_PCL
#include "peers/pcl_planar_regions.hpp"
#endif

namespace {

using planemap::PlanarRegionConfig;
using planemap::PlanarRegionPipeline;
using planemap::PlanarRegionResult;
using planemap_bench::SceneScans;

constexpr int kIncrementalScans = 4;  // scans 1..3 already in the pipeline, the 4th timed

std::vector<SceneScans>& scenes() {
  static std::vector<SceneScans> all = [] {
    std::vector<SceneScans> out;
    out.push_back(planemap_bench::speed_scans("head_120k", kIncrementalScans));
    out.push_back(planemap_bench::speed_scans("demo_box", kIncrementalScans));
    return out;
  }();
  return all;
}

const planemap::PointCloud& first_scan(const SceneScans& s) { return s.simulation.scans.front().cloud; }

PlanarRegionConfig hits_only(PlanarRegionConfig config) {
  config.map.cast_rays = false;
  return config;
}

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// Per-stage CPU times, summed over the iterations and reported as means (counters "<stage>_ms").
// Our pipeline times its stages with the steady (wall) clock, which a loaded machine inflates, so
// each of its stages is scaled by the update's CPU / wall time (measured around update()); the PCL
// peer measures its stages with the thread's CPU clock directly.
struct StageTimes {
  std::map<std::string, double> sum_ms;
  void add_ours(const std::map<std::string, double>& wall_ms, double cpu_ms) {
    const auto total = wall_ms.find("total");
    const double scale = total != wall_ms.end() && total->second > 0 ? cpu_ms / total->second : 1.0;
    for (const auto& [stage, ms] : wall_ms) sum_ms[stage] += stage == "total" ? cpu_ms : ms * scale;
  }
  void add_peer(const std::map<std::string, double>& timings) {
    const std::string suffix = "_cpu";
    for (const auto& [stage, ms] : timings)
      if (stage.size() > suffix.size() && stage.ends_with(suffix)) sum_ms[stage.substr(0, stage.size() - suffix.size())] += ms;
  }
  void report(benchmark::State& state) const {
    for (const auto& [stage, ms] : sum_ms)
      state.counters[stage + "_ms"] = benchmark::Counter(ms, benchmark::Counter::kAvgIterations);
  }
};

// One timed update: the result and the CPU time it took.
PlanarRegionResult timed_update(PlanarRegionPipeline& pipeline, const planemap::PointCloud& cloud, double& cpu_ms) {
  const double start = thread_cpu_ms();
  PlanarRegionResult result = pipeline.update(cloud);
  cpu_ms = thread_cpu_ms() - start;
  return result;
}

// ---- ours: one scan into a pipeline that already holds @p preloaded scans (built untimed) ---------
// preloaded = 0: the first scan into a fresh pipeline; preloaded = 3: the incremental 4th scan.
// Construction, the preloaded scans and destruction are untimed.
void bm_ours_after(benchmark::State& state, const SceneScans* s, PlanarRegionConfig config, std::size_t preloaded) {
  const auto& scans = s->simulation.scans;
  const planemap::PointCloud& cloud = scans[preloaded].cloud;
  {  // warm-up, untimed: the process keeps this memory for the timed pipelines (see main)
    PlanarRegionPipeline warm_up(config);
    (void)warm_up.update(cloud);
  }
  StageTimes stages;
  std::size_t regions = 0, nodes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto pipeline = std::make_unique<PlanarRegionPipeline>(config);
    for (std::size_t k = 0; k < preloaded; ++k) (void)pipeline->update(scans[k].cloud);
    state.ResumeTiming();
    double cpu_ms = 0.0;
    PlanarRegionResult result = timed_update(*pipeline, cloud, cpu_ms);
    benchmark::DoNotOptimize(result);
    state.PauseTiming();
    stages.add_ours(result.document.timings_ms, cpu_ms);
    regions = result.document.regions.size();
    nodes = pipeline->map().num_surfaces();
    pipeline.reset();
    state.ResumeTiming();
  }
  stages.report(state);
  state.counters["regions"] = static_cast<double>(regions);
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["returns"] = static_cast<double>(cloud.count_finite());
}

// ---- ours, from scratch: a fresh pipeline fed all 4 scans (timed) --------------------------------
void bm_ours_from_scratch(benchmark::State& state, const SceneScans* s, PlanarRegionConfig config) {
  const auto& scans = s->simulation.scans;
  std::size_t regions = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto pipeline = std::make_unique<PlanarRegionPipeline>(config);
    state.ResumeTiming();
    PlanarRegionResult result;
    for (const auto& scan : scans) result = pipeline->update(scan.cloud);
    benchmark::DoNotOptimize(result);
    state.PauseTiming();
    regions = result.document.regions.size();
    pipeline.reset();
    state.ResumeTiming();
  }
  state.counters["regions"] = static_cast<double>(regions);
}

#ifdef PLANEMAP_HAVE_PCL
// ---- PCL peer: our filters, then normals + RegionGrowing + hulls on the kept map hits ------------
void bm_pcl(benchmark::State& state, const SceneScans* s, planemap_bench::PclPeerSettings settings) {
  const planemap::PointCloud& cloud = first_scan(*s);
  const Eigen::Vector3d viewpoint = cloud.origin + cloud.sensor_pose.translation();
  StageTimes stages;
  std::size_t regions = 0, points = 0, segmented = 0;
  for (auto _ : state) {
    const double start = thread_cpu_ms();
    const std::vector<Eigen::Vector3f> kept = planemap_bench::peer_points(cloud, s->config);
    const double filter_ms = thread_cpu_ms() - start;
    planemap_bench::PclPeerResult result = planemap_bench::pcl_planar_regions(kept, viewpoint, settings);
    benchmark::DoNotOptimize(result);
    state.PauseTiming();
    result.document.timings_ms["filter_cpu"] = filter_ms;
    result.document.timings_ms["total_cpu"] += filter_ms;
    stages.add_peer(result.document.timings_ms);
    regions = result.document.regions.size();
    points = kept.size();
    segmented = result.segmented_points;
    state.ResumeTiming();
  }
  stages.report(state);
  state.counters["regions"] = static_cast<double>(regions);
  state.counters["points"] = static_cast<double>(points);
  state.counters["segmented"] = static_cast<double>(segmented);
}
#endif

// Console output as usual, plus the median CPU time of every benchmark, for the ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      const std::string& name = run.run_name.function_name;
      if (run.run_type == Run::RT_Aggregate) {
        if (run.aggregate_name != "median") continue;
        medians_[name] = run.GetAdjustedCPUTime();
        from_median_.insert(name);
      } else if (!from_median_.count(name)) {
        medians_[name] = run.GetAdjustedCPUTime();  // no repetitions: the single run
      }
    }
  }
  [[nodiscard]] const std::map<std::string, double>& medians() const { return medians_; }

 private:
  std::map<std::string, double> medians_;
  std::set<std::string> from_median_;
};

void print_ratios(const std::map<std::string, double>& t) {
  const auto find = [&](const std::string& name) { const auto it = t.find(name); return it == t.end() ? -1.0 : it->second; };
  std::printf("\nRatios of median CPU times (> 1: ours faster)\n");
  for (const SceneScans& s : scenes()) {
    for (const std::string ours : {"ours", "ours_hits_only"}) {
      const double ours_ms = find(ours + "/" + s.name);
      if (ours_ms <= 0) continue;
      for (const std::string peer : {"pcl_tutorial", "pcl_tuned", "pcl_tuned_voxel2cm"}) {
        const double peer_ms = find(peer + "/" + s.name);
        if (peer_ms > 0) std::printf("  %-10s %-20s %8.1f ms / %-15s %7.2f ms = %6.1fx\n", s.name.c_str(), peer.c_str(), peer_ms, ours.c_str(), ours_ms, peer_ms / ours_ms);
      }
    }
    const double incremental = find("ours_incremental_4th_scan/" + s.name);
    const double scratch = find("ours_from_scratch_4_scans/" + s.name);
    if (incremental > 0 && scratch > 0)
      std::printf("  %-10s 4th scan into a 3-scan pipeline %.2f ms vs fresh pipeline fed 4 scans %.2f ms = %.1fx\n", s.name.c_str(),
                  incremental, scratch, scratch / incremental);
  }
}

}  // namespace

int main(int argc, char** argv) {
  // As planemap_occupancy_bench: freed memory stays in the process, so a fresh pipeline in each
  // iteration (ours or PCL's clouds and trees) reuses it instead of page-faulting it in again.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's maximum
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
  benchmark::Initialize(&argc, argv);
  for (const SceneScans& s : scenes()) {
    const auto& cloud = first_scan(s);
    const auto kept = planemap_bench::pipeline_filter_indices(cloud, s.config);
    std::printf("scan %-10s %s: %u x %u rays, %zu returns, %zu kept by the filters, %zu map hits (within %.0f m); %d sweeps for the incremental runs\n",
                s.name.c_str(), s.description.c_str(), cloud.width, cloud.height, cloud.count_finite(), kept.size(),
                planemap_bench::peer_points(cloud, s.config).size(), s.config.map.max_range, kIncrementalScans);
  }
#ifdef PLANEMAP_HAVE_PCL
  std::printf("pcl_tutorial:       %s\n", planemap_bench::pcl_tutorial_settings().describe().c_str());
  std::printf("pcl_tuned:          %s\n", planemap_bench::pcl_tuned_settings().describe().c_str());
  const planemap_bench::PclPeerSettings voxel = planemap_bench::pcl_tuned_voxel_settings();
  std::printf("pcl_tuned_voxel2cm: %s\n", voxel.describe().c_str());
#else
  std::printf("PCL not found at configure time: the PCL peer is not built (apt-get install libpcl-dev)\n");
#endif
  std::fflush(stdout);
  const auto ms = benchmark::kMillisecond;
  for (const SceneScans& s : scenes()) {
    const SceneScans* p = &s;
    benchmark::RegisterBenchmark(("ours/" + s.name).c_str(), bm_ours_after, p, s.config, 0)->Unit(ms);
    benchmark::RegisterBenchmark(("ours_hits_only/" + s.name).c_str(), bm_ours_after, p, hits_only(s.config), 0)->Unit(ms);
#ifdef PLANEMAP_HAVE_PCL
    benchmark::RegisterBenchmark(("pcl_tutorial/" + s.name).c_str(), bm_pcl, p, planemap_bench::pcl_tutorial_settings())->Unit(ms);
    benchmark::RegisterBenchmark(("pcl_tuned/" + s.name).c_str(), bm_pcl, p, planemap_bench::pcl_tuned_settings())->Unit(ms);
    benchmark::RegisterBenchmark(("pcl_tuned_voxel2cm/" + s.name).c_str(), bm_pcl, p, voxel)->Unit(ms);
#endif
    benchmark::RegisterBenchmark(("ours_incremental_4th_scan/" + s.name).c_str(), bm_ours_after, p, s.config,
                                 kIncrementalScans - 1)->Unit(ms);
    benchmark::RegisterBenchmark(("ours_from_scratch_4_scans/" + s.name).c_str(), bm_ours_from_scratch, p, s.config)->Unit(ms);
  }
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_ratios(reporter.medians());
  benchmark::Shutdown();
  return 0;
}
