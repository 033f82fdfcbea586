// Scan alignment and odometry (issue 6): accuracy on the real scan pair and KITTI scans, drift on
// simulated street drives, and the time per scan with each stage's share.
//
//   build/ci/bench/planemap_odometry_bench --pair              (../shared/data/scan_pair vs relative.txt)
//   build/ci/bench/planemap_odometry_bench --kitti             (consecutive ../shared/data/kitti scans)
//   build/ci/bench/planemap_odometry_bench --sequence DIR      (a `planemap simulate --trajectory` directory)
//   build/ci/bench/planemap_odometry_bench --benchmark_repetitions=5   (Google Benchmark: time per KITTI scan)
// Options before the mode: --no-descriptors, --point-to-point, --bins N, --voxel M.

#include <benchmark/benchmark.h>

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
  const OdometryStep step = align_scans(source, target, g_config);
  const Eigen::Isometry3d error = truth.inverse() * step.T_map_sensor;
  print_step("scan_pair", step);
  const Eigen::Vector3d e = Eigen::AngleAxisd(error.linear()).axis() * angle_deg(error);
  std::printf("scan_pair: error rotation vector [%.3f %.3f %.3f] deg, translation [%.3f %.3f %.3f] m\n", e.x(), e.y(), e.z(),
              error.translation().x(), error.translation().y(), error.translation().z());
  std::printf("scan_pair: translation error %.2f cm, rotation error %.3f deg (truth: %.3f m, %.3f deg)\n", error.translation().norm() * 100.0,
              angle_deg(error), truth.translation().norm(), angle_deg(truth));
  return 0;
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
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
