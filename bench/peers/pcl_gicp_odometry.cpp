// PCL peer of planemap's scan alignment / LIDAR odometry (issue 6), benchmarks only: frame-to-frame
// pcl::GeneralizedIterativeClosestPoint.
//
//   planemap_pcl_gicp_peer [OPTIONS] --poses-out POSES --times-out TIMES.json SCAN...
//   planemap_pcl_gicp_peer [OPTIONS] --pair A B
//
// Scans (.pcd, KITTI .bin, any format planemap reads) are read with planemap's reader; non-finite
// points are dropped, then pcl::VoxelGrid(--voxel, default 0.5 m) and GICP (source = this scan,
// target = the previous one; --max-correspondence 1.0 m, --max-iterations 50, PCL's defaults
// otherwise: 20 neighbours per covariance, transformation epsilon 5e-4, rotation epsilon 2e-3), initial
// guess = the previous relative motion (constant velocity). The covariances of both scans are
// computed in every registration, as the plain API does.
// Sequence mode writes KITTI poses T_first_sensor (the first scan is the identity) and a JSON of the
// wall time of each scan from the second on (voxel grid + GICP; reading is not counted), median and
// mean in ms. Pair mode prints T with p_A = T p_B (A target, B source) from the identity as 4 rows of
// 4 numbers, then "time_ms T". relative.txt of ../shared/data/scan_pair is T for A = 251370668.pcd,
// B = 251371071.pcd.

#include <pcl/console/print.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/poses.hpp"

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

struct Options {
  double voxel = 0.5;               // [m]
  double max_correspondence = 1.0;  // [m]
  int max_iterations = 50;
  std::vector<std::string> scans;
  std::string poses_out, times_out;
  bool pair = false;
};

Cloud::Ptr read_scan(const std::string& file) {
  planemap::ReadOptions options;
  options.keep_extra_fields = false;
  const planemap::PointCloud cloud = planemap::read_cloud(file, options);
  Cloud::Ptr out(new Cloud);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    const Eigen::Vector3f p = cloud.world_point(i).cast<float>();
    out->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  if (out->size() < 10) throw planemap::InputError(file, "only " + std::to_string(out->size()) + " finite points");
  return out;
}

Cloud::Ptr downsample(const Cloud::Ptr& cloud, double voxel) {
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  const auto leaf = static_cast<float>(voxel);
  grid.setLeafSize(leaf, leaf, leaf);
  Cloud::Ptr out(new Cloud);
  grid.filter(*out);
  return out;
}

// T with p_target = T p_source, GICP from guess.
Eigen::Matrix4f align(const Cloud::Ptr& source, const Cloud::Ptr& target, const Eigen::Matrix4f& guess, const Options& o) {
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
  gicp.setMaxCorrespondenceDistance(o.max_correspondence);
  gicp.setMaximumIterations(o.max_iterations);
  gicp.setInputSource(source);
  gicp.setInputTarget(target);
  Cloud aligned;
  gicp.align(aligned, guess);
  return gicp.getFinalTransformation();
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void print_matrix(const Eigen::Matrix4f& m) {
  std::cout.precision(9);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) std::cout << (c ? " " : "") << m(r, c);
    std::cout << "\n";
  }
}

void run_pair(const Options& o) {
  const Cloud::Ptr target_raw = read_scan(o.scans[0]), source_raw = read_scan(o.scans[1]);
  const auto start = std::chrono::steady_clock::now();
  const Cloud::Ptr target = downsample(target_raw, o.voxel), source = downsample(source_raw, o.voxel);
  const Eigen::Matrix4f transform = align(source, target, Eigen::Matrix4f::Identity(), o);
  const double elapsed = ms_since(start);
  print_matrix(transform);
  std::cout << "time_ms " << elapsed << "\n";
}

std::string times_json(const Options& o, std::vector<double> times) {
  std::ostringstream json;
  json.precision(6);
  json << "{\n \"peer\": \"pcl GeneralizedIterativeClosestPoint\",\n \"scans\": " << o.scans.size();
  const double mean = std::accumulate(times.begin(), times.end(), 0.0) / static_cast<double>(times.size());
  json << ",\n \"mean_ms\": " << mean << ",\n \"per_scan_ms\": [";
  for (std::size_t i = 0; i < times.size(); ++i) json << (i ? ", " : "") << times[i];
  std::sort(times.begin(), times.end());
  const std::size_t half = times.size() / 2;
  const double median = times.size() % 2 ? times[half] : 0.5 * (times[half - 1] + times[half]);
  json << "],\n \"median_ms\": " << median << ",\n \"settings\": {\"voxel\": " << o.voxel
       << ", \"max_correspondence\": " << o.max_correspondence << ", \"max_iterations\": " << o.max_iterations << "}\n}\n";
  std::cout << "pcl_gicp: " << o.scans.size() << " scans, median " << median << " ms, mean " << mean << " ms per scan\n";
  return json.str();
}

void run_sequence(const Options& o) {
  std::vector<Eigen::Isometry3d> poses{Eigen::Isometry3d::Identity()};
  std::vector<double> times;
  Cloud::Ptr previous;
  Eigen::Matrix4f motion = Eigen::Matrix4f::Identity();
  for (const std::string& file : o.scans) {
    const Cloud::Ptr raw = read_scan(file);
    const auto start = std::chrono::steady_clock::now();
    const Cloud::Ptr current = downsample(raw, o.voxel);
    if (previous) {
      motion = align(current, previous, motion, o);  // T_previous_current
      poses.push_back(poses.back() * Eigen::Isometry3d(motion.cast<double>()));
      times.push_back(ms_since(start));
    }
    previous = current;
  }
  for (auto& pose : poses) pose.linear() = Eigen::Quaterniond(pose.linear()).normalized().toRotationMatrix();
  planemap::write_kitti_poses(o.poses_out, poses);
  planemap::write_text_file_atomically(o.times_out, times_json(o, times));
}

double positive(const std::string& name, const char* value) {
  char* end = nullptr;
  const double v = std::strtod(value, &end);
  if (end == value || *end != '\0' || !(v > 0)) throw planemap::InvalidArgument(name + " needs a number > 0, got '" + value + "'");
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--pair") o.pair = true;
    else if (arg == "--voxel" && has_value) o.voxel = positive(arg, argv[++i]);
    else if (arg == "--max-correspondence" && has_value) o.max_correspondence = positive(arg, argv[++i]);
    else if (arg == "--max-iterations" && has_value) o.max_iterations = static_cast<int>(positive(arg, argv[++i]));
    else if (arg == "--poses-out" && has_value) o.poses_out = argv[++i];
    else if (arg == "--times-out" && has_value) o.times_out = argv[++i];
    else if (arg.starts_with("--")) throw planemap::InvalidArgument("unknown option or missing value: " + arg);
    else o.scans.push_back(arg);
  }
  if (o.pair && o.scans.size() != 2) throw planemap::InvalidArgument("--pair needs exactly two scans: A (target) B (source)");
  if (!o.pair && (o.scans.size() < 2 || o.poses_out.empty() || o.times_out.empty())) {
    throw planemap::InvalidArgument("sequence mode needs at least 2 scans, --poses-out and --times-out");
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  try {
    const Options options = parse(argc, argv);
    options.pair ? run_pair(options) : run_sequence(options);
  } catch (const planemap::InvalidArgument& e) {
    std::cerr << "planemap_pcl_gicp_peer: " << e.what()
              << "\nusage: planemap_pcl_gicp_peer [--voxel M] [--max-correspondence M] [--max-iterations N]"
                 " (--poses-out POSES --times-out TIMES.json SCAN... | --pair A B)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "planemap_pcl_gicp_peer: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
