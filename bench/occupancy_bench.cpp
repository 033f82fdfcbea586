// Occupancy map update: planemap::OccupancyMap vs OctoMap's insertPointCloud, same process, same
// scans, same resolution (2 cm) and max range. Scans: a real KITTI HDL-64E scan
// (../shared/data/kitti/000000.bin, skipped when absent) and a synthetic 120k-point legged-robot scan.
// Before the timings it prints the agreement of the occupied cells and the memory of both maps.
//
//   planemap_occupancy_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//   (--skip_agreement: timings only)
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include "planemap/filters.hpp"
#include "planemap/occupancy_map.hpp"

namespace {

using planemap::OccupancyMap;
using planemap::OccupancyMapConfig;

constexpr double kResolution = 0.02;

struct Scan {
  std::string name;
  std::vector<Eigen::Vector3f> points;  // map frame
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  double max_range = 10.0;
  octomap::Pointcloud octomap_points;
  planemap::PointCloud cloud;  // the scan as read / simulated (organized for the synthetic scan)
};

void fill_octomap(Scan& scan) {
  scan.octomap_points.clear();
  for (const auto& p : scan.points) scan.octomap_points.push_back(p.x(), p.y(), p.z());
}

// KITTI .bin: float32 x y z intensity per point, sensor at the origin.
std::optional<Scan> load_kitti(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  Scan scan;
  scan.name = "kitti_000000";
  scan.max_range = 20.0;
  float xyzi[4];
  while (in.read(reinterpret_cast<char*>(xyzi), sizeof(xyzi))) scan.points.emplace_back(xyzi[0], xyzi[1], xyzi[2]);
  scan.cloud.points = scan.points;
  scan.cloud.set_unorganized();
  fill_octomap(scan);
  return scan;
}

// Distance along a unit ray to the ground z = 0 or to an axis-aligned box, +inf when none.
double hit_distance(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const std::vector<Eigen::AlignedBox3d>& boxes) {
  double best = d.z() < 0.0 ? -o.z() / d.z() : std::numeric_limits<double>::infinity();
  for (const auto& box : boxes) {
    double t0 = 0.0;
    double t1 = best;
    for (int i = 0; i < 3; ++i) {
      double a = (box.min()[i] - o[i]) / d[i];
      double b = (box.max()[i] - o[i]) / d[i];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    if (t0 <= t1 && t0 > 0.0) best = t0;
  }
  return best;
}

// A legged robot's scan: sensor 1.6 m up, 300 x 400 rays over +-60 deg azimuth and -75 .. -10 deg
// elevation, a cinder-block field (40 blocks) and a wall 6 m ahead, 5 mm range noise: 120k points.
Scan synthetic_scan(const Eigen::Vector3d& origin, std::uint64_t seed) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::AlignedBox3d> boxes;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d lo(1.0 + 4.0 * u(rng), -2.5 + 5.0 * u(rng), 0.0);
    boxes.emplace_back(lo, lo + Eigen::Vector3d(0.4, 0.2, 0.1 + 0.3 * u(rng)));
  }
  boxes.emplace_back(Eigen::Vector3d(6.0, -10.0, 0.0), Eigen::Vector3d(6.3, 10.0, 3.0));
  Scan scan;
  scan.name = "synthetic_120k";
  scan.origin = origin.cast<float>();
  std::mt19937_64 noise_rng(seed);
  std::normal_distribution<double> noise(0.0, 0.005);
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (int r = 0; r < 300; ++r) {
    const double el = (-75.0 + 65.0 * r / 299.0) * kDeg;
    for (int c = 0; c < 400; ++c) {
      const double az = (-60.0 + 120.0 * c / 399.0) * kDeg;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double t = hit_distance(origin, d, boxes);
      const Eigen::Vector3f p = std::isfinite(t) ? Eigen::Vector3f((origin + (t + noise(noise_rng)) * d).cast<float>())
                                                 : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
      scan.cloud.points.push_back(p);
      if (std::isfinite(t)) scan.points.push_back(p);
    }
  }
  scan.cloud.width = 400;
  scan.cloud.height = 300;
  scan.cloud.sensor_pose = Eigen::Translation3d(origin) * Eigen::Isometry3d::Identity();
  fill_octomap(scan);
  return scan;
}

std::vector<Scan>& scans() {
  static std::vector<Scan> all = [] {
    std::vector<Scan> out;
    if (auto kitti = load_kitti(PLANEMAP_SHARED_DATA_DIR "/kitti/000000.bin")) out.push_back(std::move(*kitti));
    out.push_back(synthetic_scan({0.0, 0.0, 1.6}, 1));
    return out;
  }();
  return all;
}

OccupancyMapConfig our_config(const Scan& scan, bool cast_rays, bool discretize) {
  OccupancyMapConfig config;
  config.resolution = kResolution;
  config.max_range = scan.max_range;
  config.cast_rays = cast_rays;
  config.discretize = discretize;
  return config;
}

// ---- timings --------------------------------------------------------------------------------
// One scan into a fresh map per iteration (construction and destruction are not timed; one untimed
// warm-up map first, so that the process already holds the memory, see main()).
void bm_ours(benchmark::State& state, const Scan* scan, bool cast_rays, bool discretize, planemap::NormalMode mode) {
  OccupancyMapConfig config = our_config(*scan, cast_rays, discretize);
  config.normal_mode = mode;
  {  // warm-up, untimed: leaves the memory of one map in the process for the timed maps to reuse
    OccupancyMap warm_up(config);
    (void)warm_up.insert(scan->points, scan->origin);
  }
  for (auto _ : state) {
    state.PauseTiming();
    auto map = std::make_unique<OccupancyMap>(config);
    state.ResumeTiming();
    benchmark::DoNotOptimize(map->insert(scan->points, scan->origin));
    state.PauseTiming();
    state.counters["MiB"] = static_cast<double>(map->memory_usage_bytes()) / 1048576.0;
    map.reset();
    state.ResumeTiming();
  }
  state.counters["points"] = static_cast<double>(scan->points.size());
}

// The steady state of a mapping run: the scan into a map that already holds it (no allocations).
void bm_ours_again(benchmark::State& state, const Scan* scan, bool cast_rays, bool discretize) {
  OccupancyMap map(our_config(*scan, cast_rays, discretize));
  (void)map.insert(scan->points, scan->origin);
  for (auto _ : state) benchmark::DoNotOptimize(map.insert(scan->points, scan->origin));
}

void bm_octomap(benchmark::State& state, const Scan* scan, bool discretize) {
  const octomap::point3d origin(scan->origin.x(), scan->origin.y(), scan->origin.z());
  {  // warm-up, untimed, as for ours
    octomap::OcTree warm_up(kResolution);
    warm_up.insertPointCloud(scan->octomap_points, origin, scan->max_range, false, discretize);
  }
  for (auto _ : state) {
    state.PauseTiming();
    auto tree = std::make_unique<octomap::OcTree>(kResolution);
    state.ResumeTiming();
    tree->insertPointCloud(scan->octomap_points, origin, scan->max_range, false, discretize);
    state.PauseTiming();
    tree.reset();
    state.ResumeTiming();
  }
  state.counters["points"] = static_cast<double>(scan->points.size());
}

void bm_octomap_again(benchmark::State& state, const Scan* scan, bool discretize) {
  const octomap::point3d origin(scan->origin.x(), scan->origin.y(), scan->origin.z());
  octomap::OcTree tree(kResolution);
  tree.insertPointCloud(scan->octomap_points, origin, scan->max_range, false, discretize);
  for (auto _ : state) tree.insertPointCloud(scan->octomap_points, origin, scan->max_range, false, discretize);
}

// ---- filters (the paper's Sec. III-A, before the map update) ---------------------------------
void bm_flying_points(benchmark::State& state, const Scan* scan) {
  const planemap::FlyingPointFilterConfig config;
  for (auto _ : state) benchmark::DoNotOptimize(planemap::flying_point_filter_indices(scan->cloud, config));
  state.counters["points"] = static_cast<double>(scan->cloud.size());
}

void bm_crop_box(benchmark::State& state, const Scan* scan) {
  planemap::BoxFilterConfig config;
  config.min_corner = {-5.0, -5.0, -1.0};
  config.max_corner = {5.0, 5.0, 2.0};
  for (auto _ : state) benchmark::DoNotOptimize(planemap::crop_box(scan->cloud, config));
  state.counters["points"] = static_cast<double>(scan->cloud.size());
}

// ---- agreement and memory -------------------------------------------------------------------
using KeySet = std::set<std::tuple<int, int, int>>;

KeySet occupied(const OccupancyMap& map) {
  KeySet keys;
  for (const auto& k : map.occupied_cells()) keys.insert({k.x(), k.y(), k.z()});
  return keys;
}

KeySet occupied(const octomap::OcTree& tree) {
  KeySet keys;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int span = 1 << (tree.getTreeDepth() - it.getDepth());
    const octomap::OcTreeKey b = it.getIndexKey();
    for (int z = 0; z < span; ++z)
      for (int y = 0; y < span; ++y)
        for (int x = 0; x < span; ++x) keys.insert({b[0] + x - 32768, b[1] + y - 32768, b[2] + z - 32768});
  }
  return keys;
}

void report(const std::string& what, const KeySet& ours, const KeySet& theirs) {
  std::size_t common = 0;
  for (const auto& k : ours) common += theirs.count(k);
  std::printf("agreement %-40s octomap %8zu  ours %8zu  common %8zu  = %.3f%% of octomap's, %.3f%% of ours\n",
              what.c_str(), theirs.size(), ours.size(), common, 100.0 * static_cast<double>(common) / static_cast<double>(theirs.size()),
              100.0 * static_cast<double>(common) / static_cast<double>(ours.size()));
}

// Several scans from a moving sensor, with free-space updates clearing and re-hitting cells.
void report_sequence() {
  OccupancyMapConfig config = our_config(scans().back(), true, false);
  config.prob_near_miss = config.prob_miss;  // OctoMap has no near-miss update
  OccupancyMap map(config);
  octomap::OcTree tree(kResolution);
  for (int i = 0; i < 5; ++i) {
    Scan scan = synthetic_scan({0.3 * i, 0.1 * i, 1.6}, static_cast<std::uint64_t>(10 + i));
    (void)map.insert(scan.points, scan.origin);
    tree.insertPointCloud(scan.octomap_points, octomap::point3d(scan.origin.x(), scan.origin.y(), scan.origin.z()),
                          config.max_range, false, false);
  }
  report("synthetic, 5 scans moving 0.3 m", occupied(map), occupied(tree));
}

void report_agreement_and_memory() {
  for (const Scan& scan : scans()) {
    for (const bool discretize : {false, true}) {
      OccupancyMap map(our_config(scan, true, discretize));
      (void)map.insert(scan.points, scan.origin);
      octomap::OcTree tree(kResolution);
      tree.insertPointCloud(scan.octomap_points, octomap::point3d(scan.origin.x(), scan.origin.y(), scan.origin.z()),
                            scan.max_range, false, discretize);
      report(scan.name + (discretize ? " (discretize)" : ""), occupied(map), occupied(tree));
      if (discretize) continue;
      std::printf("memory    %-40s ours %.1f MiB (%zu blocks, %zu known cells, %zu occupied, %zu surfaces)  "
                  "octomap %.1f MiB (%zu nodes)\n",
                  scan.name.c_str(), static_cast<double>(map.memory_usage_bytes()) / 1048576.0, map.num_blocks(),
                  map.num_known_cells(), map.num_occupied_cells(), map.num_surfaces(),
                  static_cast<double>(tree.memoryUsage()) / 1048576.0, tree.size());
    }
  }
  report_sequence();
  std::printf("sizes     block of 8^3 cells %zu B, surface record %zu B\n", OccupancyMap::block_bytes(),
              OccupancyMap::surface_bytes());
}

}  // namespace

int main(int argc, char** argv) {
  // Freed memory stays in the process, so that a fresh map (ours or OctoMap's) in each iteration
  // reuses it instead of page-faulting it in again: the timings then measure the mapping, not the
  // kernel (first-touch faults cost several x the insert on the virtual machine we measured on).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's maximum
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
  // --skip_agreement: timings only (the agreement report runs OctoMap on every scan first)
  bool agreement = true;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) != "--skip_agreement") continue;
    agreement = false;
    for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
    --argc;
    break;
  }
  benchmark::Initialize(&argc, argv);
  if (agreement) report_agreement_and_memory();
  for (const Scan& scan : scans()) {
    const Scan* s = &scan;
    const std::string n = scan.name;
    using planemap::NormalMode;
    const auto ms = benchmark::kMillisecond;
    benchmark::RegisterBenchmark(("ours_hits_only/" + n).c_str(), bm_ours, s, false, false, NormalMode::kRansac)->Unit(ms);
    benchmark::RegisterBenchmark(("ours_hits_only_pca/" + n).c_str(), bm_ours, s, false, false, NormalMode::kPca)->Unit(ms);
    benchmark::RegisterBenchmark(("ours_hits_only_again/" + n).c_str(), bm_ours_again, s, false, false)->Unit(ms);
    benchmark::RegisterBenchmark(("ours_rays/" + n).c_str(), bm_ours, s, true, false, NormalMode::kRansac)->Unit(ms);
    benchmark::RegisterBenchmark(("ours_rays_discretize/" + n).c_str(), bm_ours, s, true, true, NormalMode::kRansac)->Unit(ms);
    benchmark::RegisterBenchmark(("ours_rays_again/" + n).c_str(), bm_ours_again, s, true, false)->Unit(ms);
    benchmark::RegisterBenchmark(("octomap_insertPointCloud/" + n).c_str(), bm_octomap, s, false)->Unit(ms);
    benchmark::RegisterBenchmark(("octomap_insertPointCloud_discretize/" + n).c_str(), bm_octomap, s, true)->Unit(ms);
    benchmark::RegisterBenchmark(("octomap_insertPointCloud_again/" + n).c_str(), bm_octomap_again, s, false)->Unit(ms);
    benchmark::RegisterBenchmark((std::string(scan.cloud.is_organized() ? "filter_flying_points/" : "filter_flying_points_unorganized/") + n).c_str(),
                                 bm_flying_points, s)->Unit(ms);
    benchmark::RegisterBenchmark(("filter_crop_box/" + n).c_str(), bm_crop_box, s)->Unit(ms);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
