// Scan alignment and odometry (issue 6): accuracy on the real scan pair and KITTI scans, drift on
// simulated street drives, and the time per scan with each stage's share.
//
//   build/ci/bench/planemap_odometry_bench --pair              (../shared/data/scan_pair vs relative.txt)
//   build/ci/bench/planemap_odometry_bench --kitti             (consecutive ../shared/data/kitti scans)
//   build/ci/bench/planemap_odometry_bench --sequence DIR      (a `planemap simulate --trajectory` directory)
//   build/ci/bench/planemap_odometry_bench --descriptor-study DIR   (histogram sizes: the descriptor stage alone)
//   build/ci/bench/planemap_odometry_bench --benchmark_repetitions=5   (Google Benchmark: time per KITTI scan)
// Options before the mode: --no-descriptors, --point-to-point, --bins N, --voxel M.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "planemap/io.hpp"
#include "planemap/odometry.hpp"
#include "planemap/poses.hpp"
#include "planemap/simulate.hpp"
#include "point_kd_tree.hpp"

namespace {

using namespace planemap;
namespace fs = std::filesystem;

OdometryConfig g_config;
const fs::path kData = PLANEMAP_SHARED_DATA_DIR;

Eigen::Isometry3d read_matrix(const fs::path& file) {
  std::ifstream in(file);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) in >> m(r, c);
  }
  if (!in) {
    std::fprintf(stderr, "%s: expected a 4x4 matrix\n", file.c_str());
    std::exit(3);
  }
  Eigen::Isometry3d T;
  T.matrix() = m;
  return T;
}

double angle_deg(const Eigen::Isometry3d& T) { return Eigen::AngleAxisd(T.linear()).angle() * 180.0 / M_PI; }

void print_step(const char* what, const OdometryStep& s) {
  std::printf("%s: points %zu, descriptor voxels %zu, matches %zu, inliers %zu, applied %d, icp it %d conv %d corr %zu (plane %zu) rmse %.3f m\n",
              what, s.num_points_used, s.num_descriptor_voxels, s.num_matches, s.num_match_inliers, s.descriptor_correction_applied ? 1 : 0,
              s.icp.iterations, s.icp.converged ? 1 : 0, s.icp.num_correspondences, s.icp.num_plane_correspondences, s.icp.rmse_m);
  const OdometryTimings& t = s.timings;
  std::printf("  ms: preprocess %.1f descriptors %.1f matching %.1f ransac %.1f icp %.1f map %.1f total %.1f\n", t.preprocess_ms,
              t.descriptors_ms, t.matching_ms, t.ransac_ms, t.icp_ms, t.map_update_ms, t.total_ms());
}

int run_pair() {
  const fs::path dir = kData / "scan_pair";
  if (!fs::exists(dir / "relative.txt")) {
    std::printf("../shared/data/scan_pair is absent: skipped\n");
    return 0;
  }
  const PointCloud target = read_cloud(dir / "251370668.pcd");
  const PointCloud source = read_cloud(dir / "251371071.pcd");
  const Eigen::Isometry3d truth = read_matrix(dir / "relative.txt");
  const auto start = std::chrono::steady_clock::now();
  const OdometryStep step = align_scans(source, target, g_config);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const Eigen::Isometry3d error = truth.inverse() * step.T_map_sensor;
  print_step("scan_pair", step);
  std::printf("scan_pair: align_scans %.1f ms (both scans' preprocessing, the target's map, registration)\n", ms);
  const Eigen::Vector3d e = Eigen::AngleAxisd(error.linear()).axis() * angle_deg(error);
  std::printf("scan_pair: error rotation vector [%.3f %.3f %.3f] deg, translation [%.3f %.3f %.3f] m\n", e.x(), e.y(), e.z(),
              error.translation().x(), error.translation().y(), error.translation().z());
  std::printf("scan_pair: translation error %.2f cm, rotation error %.3f deg (truth: %.3f m, %.3f deg)\n", error.translation().norm() * 100.0,
              angle_deg(error), truth.translation().norm(), angle_deg(truth));
  return 0;
}

// The residual of a step: nearest-neighbour distances from the scan's points (one per 0.5 m cell,
// beyond 2.5 m) under T to all the previous scan's points (nanoflann k-d tree).
struct Residual {
  double median_m = 0.0;
  double within_10cm_percent = 0.0;
};

std::vector<Eigen::Vector3d> usable_points(const PointCloud& cloud) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3f& p : cloud.points) {
    if (p.allFinite() && p.norm() > 2.5) points.push_back(p.cast<double>());
  }
  return points;
}

Residual residual(const PointCloud& scan, const PointCloud& previous, const Eigen::Isometry3d& T_previous_scan) {
  const std::vector<Eigen::Vector3d> reference = usable_points(previous);
  const bench::PointsAdaptor adaptor{&reference};
  bench::PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  std::vector<double> distances;
  for (const Eigen::Vector3d& p : voxel_downsample(usable_points(scan), 0.5)) {
    const Eigen::Vector3d q = T_previous_scan * p;
    unsigned int index = 0;
    double d2 = 0.0;
    tree.knnSearch(q.data(), 1, &index, &d2);
    distances.push_back(std::sqrt(d2));
  }
  Residual r;
  if (distances.empty()) return r;
  r.within_10cm_percent = 100.0 * static_cast<double>(std::count_if(distances.begin(), distances.end(), [](double d) { return d < 0.1; })) /
                          static_cast<double>(distances.size());
  std::nth_element(distances.begin(), distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2), distances.end());
  r.median_m = distances[distances.size() / 2];
  return r;
}

int run_kitti() {
  std::vector<PointCloud> scans;
  for (int i = 0; i < 6; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "kitti/%06d.bin", i);
    if (!fs::exists(kData / name)) {
      std::printf("../shared/data/%s is absent: skipped\n", name);
      return 0;
    }
    scans.push_back(read_cloud(kData / name));
  }
  OdometryPipeline pipeline(g_config);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const OdometryStep step = pipeline.register_scan(scans[i]);
    const Eigen::Isometry3d motion = i == 0 ? Eigen::Isometry3d::Identity() : pipeline.poses()[i - 1].inverse() * step.T_map_sensor;
    std::printf("kitti %06zu: motion %.3f m, %.3f deg\n", i, motion.translation().norm(), angle_deg(motion));
    print_step("  ", step);
    if (i == 0) continue;
    const Residual moved = residual(scans[i], scans[i - 1], motion);
    const Residual still = residual(scans[i], scans[i - 1], Eigen::Isometry3d::Identity());
    std::printf("  residual to the previous scan's points: median %.1f cm, within 10 cm %.1f %% (no motion: %.1f cm, %.1f %%)\n",
                100.0 * moved.median_m, moved.within_10cm_percent, 100.0 * still.median_m, still.within_10cm_percent);
  }
  return 0;
}

int run_sequence(const fs::path& dir) {
  const std::vector<Eigen::Isometry3d> truth = read_kitti_poses(dir / "poses.txt");
  OdometryPipeline pipeline(g_config);
  std::vector<double> times;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "scan_%06zu.pcd", i);
    const OdometryStep step = pipeline.register_scan(read_cloud(dir / name));
    times.push_back(step.timings.total_ms());
    if (std::getenv("PM_VERBOSE") != nullptr) {
      const Eigen::Isometry3d error = (truth.front().inverse() * truth[i]).inverse() * step.T_map_sensor;
      std::printf("scan %zu: error %.3f m %.3f deg\n", i, error.translation().norm(), angle_deg(error));
      print_step("  ", step);
    }
  }
  // Drift: the final pose against the truth, relative to the first pose.
  const Eigen::Isometry3d gt_final = truth.front().inverse() * truth.back();
  const Eigen::Isometry3d error = gt_final.inverse() * pipeline.poses().back();
  double length = 0.0;
  for (std::size_t i = 1; i < truth.size(); ++i) length += (truth[i].translation() - truth[i - 1].translation()).norm();
  std::sort(times.begin(), times.end());
  std::printf("sequence %s: %zu scans, %.1f m; final error %.3f m (%.3f %%), %.3f deg; median %.1f ms per scan\n", dir.c_str(), truth.size(),
              length, error.translation().norm(), 100.0 * error.translation().norm() / length, angle_deg(error), times[times.size() / 2]);
  return 0;
}

// The paper's descriptor stage alone, for each histogram size: every 10th scan of a simulated drive
// is predicted off its true pose by a known error (0.5 m sideways and forward, 2 deg yaw); its
// non-planar voxels are matched to the map (built by the pipeline from the scans before it) and
// RANSAC corrects the prediction. Reported: match precision (matched centroids within 0.5 m under the
// true pose), how often RANSAC finds a consensus, and the pose error before / after the correction.
int run_descriptor_study(const fs::path& dir) {
  const std::vector<Eigen::Isometry3d> truth = read_kitti_poses(dir / "poses.txt");
  std::vector<PointCloud> scans;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "scan_%06zu.pcd", i);
    scans.push_back(read_cloud(dir / name));
  }
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.linear() = Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  offset.translation() = Eigen::Vector3d(0.5, 0.5, 0.0);
  std::printf("%6s | %8s %9s | %8s %12s | %14s %14s | %8s\n", "bins", "matches", "precision", "found", "applied", "error before", "error after", "ms");
  for (const int bins : {8, 16, 32, 64, 128, 1000}) {
    OdometryConfig config = g_config;
    config.geometry.histogram_bins = bins;
    OdometryPipeline pipeline(config);
    std::size_t matches = 0, correct = 0, trials = 0, found = 0, improved = 0;
    double before = 0.0, after = 0.0, ms = 0.0;
    for (std::size_t i = 0; i < scans.size(); ++i) {
      if (i >= 10 && i % 10 == 0) {
        const Eigen::Isometry3d T_true = truth.front().inverse() * truth[i];
        const Eigen::Isometry3d predicted = T_true * offset;
        std::vector<Eigen::Vector3d> frame;
        for (const Eigen::Vector3f& p : scans[i].points) {
          if (p.allFinite() && p.norm() > config.min_range_m && p.norm() < config.max_range_m) frame.push_back(predicted * p.cast<double>());
        }
        const auto start = std::chrono::steady_clock::now();
        VoxelMap scan_voxels(config.voxel_size_m, config.max_points_per_voxel);
        scan_voxels.add_points(voxel_downsample(frame, config.frame_cell_ratio * config.voxel_size_m));
        scan_voxels.update_geometry(config.geometry);
        const std::vector<VoxelMatch> m = match_voxel_descriptors(scan_voxels, pipeline.local_map(), config.matching);
        std::vector<Eigen::Vector3d> source, target;
        const Eigen::Isometry3d fix = T_true * predicted.inverse();  // maps the predicted frame onto the true one
        for (const VoxelMatch& v : m) {
          source.push_back(v.source_centroid);
          target.push_back(v.target_centroid);
          correct += (fix * v.source_centroid - v.target_centroid).norm() < 0.5 ? 1 : 0;
        }
        const RansacResult r = ransac_rigid_transform(source, target, config.ransac);
        ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        matches += m.size();
        ++trials;
        const double e0 = (T_true.inverse() * predicted).translation().norm();
        const double e1 = r.found ? (T_true.inverse() * (r.T_target_source * predicted)).translation().norm() : e0;
        found += r.found ? 1 : 0;
        improved += e1 < e0 ? 1 : 0;
        before += e0;
        after += e1;
      }
      (void)pipeline.register_scan(scans[i]);
    }
    const double n = static_cast<double>(trials);
    std::printf("%6d | %8.1f %8.1f%% | %7.0f%% %11.0f%% | %12.3f m %12.3f m | %8.1f\n", bins, static_cast<double>(matches) / n,
                100.0 * static_cast<double>(correct) / std::max<double>(1.0, static_cast<double>(matches)), 100.0 * static_cast<double>(found) / n,
                100.0 * static_cast<double>(improved) / n, before / n, after / n, ms / n);
  }
  return 0;
}

// Google Benchmark: the whole pipeline per scan (preprocessing to map update; reading excluded), one
// core. Each iteration registers a fresh sequence and reports the mean per scan after the first.
void time_sequence(benchmark::State& state, const std::vector<PointCloud>& scans) {
  if (scans.size() < 2) {
    state.SkipWithError("the scans are absent (../shared/data)");
    return;
  }
  for (auto _ : state) {
    OdometryPipeline pipeline(g_config);
    (void)pipeline.register_scan(scans.front());
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 1; i < scans.size(); ++i) benchmark::DoNotOptimize(pipeline.register_scan(scans[i]));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(seconds / static_cast<double>(scans.size() - 1));
  }
}

void BM_OdometryKittiScan(benchmark::State& state) {
  static const std::vector<PointCloud> scans = [] {
    std::vector<PointCloud> all;
    for (int i = 0; i < 6; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "kitti/%06d.bin", i);
      if (!fs::exists(kData / name)) return std::vector<PointCloud>{};
      all.push_back(read_cloud(kData / name));
    }
    return all;
  }();
  time_sequence(state, scans);
}
BENCHMARK(BM_OdometryKittiScan)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_OdometryStreetScan(benchmark::State& state) {
  static const std::vector<PointCloud> scans = [] {
    SimulationConfig config;
    config.scene = SceneKind::kStreet;
    config.sensor = SensorKind::kVelodyneHdl64;
    config.trajectory = true;
    config.num_scans = 10;
    config.step_m = 1.0;
    config.points_in_sensor_frame = true;
    std::vector<PointCloud> all;
    for (SimulatedScan& scan : simulate(config).scans) all.push_back(std::move(scan.cloud));
    return all;
  }();
  time_sequence(state, scans);
}
BENCHMARK(BM_OdometryStreetScan)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--no-descriptors") g_config.use_descriptors = false;
    else if (arg == "--point-to-point") g_config.icp.point_to_plane = false;
    else if (arg == "--bins" && i + 1 < argc) g_config.geometry.histogram_bins = std::atoi(argv[++i]);
    else if (arg == "--voxel" && i + 1 < argc) g_config.voxel_size_m = std::atof(argv[++i]);
    else if (arg == "--max-points" && i + 1 < argc) g_config.max_points_per_voxel = std::atoi(argv[++i]);
    else if (arg == "--frame-ratio" && i + 1 < argc) g_config.frame_cell_ratio = std::atof(argv[++i]);
    else if (arg == "--plane-rms" && i + 1 < argc) g_config.geometry.max_plane_rms_m = std::atof(argv[++i]);
    else if (arg == "--source-ratio" && i + 1 < argc) g_config.source_cell_ratio = std::atof(argv[++i]);
    else if (arg == "--min-range" && i + 1 < argc) g_config.min_range_m = std::atof(argv[++i]);
    else if (arg == "--initial-threshold" && i + 1 < argc) g_config.initial_threshold_m = std::atof(argv[++i]);
    else if (arg == "--pair") return run_pair();
    else if (arg == "--kitti") return run_kitti();
    else if (arg == "--sequence" && i + 1 < argc) return run_sequence(argv[i + 1]);
    else if (arg == "--descriptor-study" && i + 1 < argc) return run_descriptor_study(argv[i + 1]);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
