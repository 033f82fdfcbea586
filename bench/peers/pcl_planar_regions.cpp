#include "peers/pcl_planar_regions.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/console/print.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/region_growing.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <map>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <unordered_map>

namespace planemap_bench {
namespace {

// Per stage: wall time (steady clock, as the pipeline's own timings) and this thread's CPU time,
// which a loaded machine does not inflate.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

struct StageClock {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  double cpu = thread_cpu_ms();
  void record(std::map<std::string, double>& timings, const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    const double now_cpu = thread_cpu_ms();
    timings[stage] += std::chrono::duration<double, std::milli>(now - wall).count();
    timings[stage + "_cpu"] += now_cpu - cpu;
    wall = now;
    cpu = now_cpu;
  }
};

constexpr double kPi = 3.14159265358979323846;

std::uint64_t voxel_key(const Eigen::Vector3f& p, float inverse_leaf) {
  // pcl::VoxelGrid's cell of a point: floor(p * inverse_leaf) per axis.
  const auto cell = [&](float v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inverse_leaf)) + (1 << 20)) & 0x1FFFFF; };
  return cell(p.x()) | (cell(p.y()) << 21) | (cell(p.z()) << 42);
}

}  // namespace

std::string PclPeerSettings::describe() const {
  std::ostringstream out;
  out << (voxel_leaf > 0 ? "VoxelGrid " + std::to_string(voxel_leaf * 100).substr(0, 3) + " cm, " : std::string("no voxel grid, "))
      << "NormalEstimation k=" << normal_k << ", RegionGrowing neighbours=" << neighbours << " smoothness=" << smoothness_deg
      << " deg curvature=" << curvature << " min/max cluster=" << min_cluster_size << "/" << max_cluster_size
      << ", SAC plane " << plane_distance * 100 << " cm x" << plane_iterations << ", ConvexHull 2D";
  return out.str();
}

PclPeerSettings pcl_tutorial_settings() { return {}; }

// Tuned on stairs / cinder / stones / mixed (bench/peers/peer_accuracy.cpp, docs/BENCHMARKS.md):
// 4 deg instead of 3 lets the growth cross the 1 cm range noise on the treads and block tops (more
// coverage); clusters of >= 200 points instead of 50 drop the small patches whose planes tilt by
// 2-3 deg in that noise. The curvature threshold stays at 1.0 (0.1 or 0.05 split the faces more).
PclPeerSettings pcl_tuned_settings() {
  PclPeerSettings s;
  s.smoothness_deg = 4.0;
  s.min_cluster_size = 200;
  return s;
}

// The same on a 2 cm VoxelGrid: one point per 2 cm cell like our map, so clusters of >= 50 points are
// our min_region_nodes = 50.
PclPeerSettings pcl_tuned_voxel_settings() {
  PclPeerSettings s;
  s.voxel_leaf = 0.02;
  s.smoothness_deg = 4.0;
  s.min_cluster_size = 50;
  return s;
}

PclPeerResult pcl_planar_regions(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& viewpoint,
                                 const PclPeerSettings& settings) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  PclPeerResult result;
  result.document.frame = "map";
  auto& timings = result.document.timings_ms;
  StageClock total;

  pcl::PointCloud<pcl::PointXYZ>::Ptr input(new pcl::PointCloud<pcl::PointXYZ>);
  input->reserve(points.size());
  for (const auto& p : points) input->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));

  // 0. Optional voxel grid (PCL's usual first step; our map also works on 2 cm cells).
  StageClock stage;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = input;
  if (settings.voxel_leaf > 0.0) {
    cloud.reset(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    const auto leaf = static_cast<float>(settings.voxel_leaf);
    grid.setLeafSize(leaf, leaf, leaf);
    grid.setInputCloud(input);
    grid.filter(*cloud);
  }
  stage.record(timings, "voxel");
  result.segmented_points = cloud->size();

  // 1. Normals: k nearest neighbours through a kd-tree, oriented toward the sensor.
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(cloud);
  estimation.setSearchMethod(tree);
  estimation.setKSearch(settings.normal_k);
  estimation.setViewPoint(static_cast<float>(viewpoint.x()), static_cast<float>(viewpoint.y()), static_cast<float>(viewpoint.z()));
  estimation.compute(*normals);
  stage.record(timings, "normals");

  // 2. Region growing (smoothness + curvature tests, as in PCL's tutorial).
  pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> growing;
  growing.setMinClusterSize(settings.min_cluster_size);
  growing.setMaxClusterSize(settings.max_cluster_size);
  growing.setSearchMethod(tree);
  growing.setNumberOfNeighbours(static_cast<unsigned int>(settings.neighbours));
  growing.setInputCloud(cloud);
  growing.setInputNormals(normals);
  growing.setSmoothnessThreshold(static_cast<float>(settings.smoothness_deg / 180.0 * kPi));
  growing.setCurvatureThreshold(static_cast<float>(settings.curvature));
  std::vector<pcl::PointIndices> clusters;
  growing.extract(clusters);
  stage.record(timings, "growing");
  result.clusters = clusters.size();

  // 3. Per cluster: RANSAC plane, inliers projected on it, their 2D convex hull.
  std::vector<std::int32_t> cluster_region(clusters.size(), -1);
  pcl::SACSegmentation<pcl::PointXYZ> segmentation;  // not random: seeded with a fixed value
  segmentation.setOptimizeCoefficients(true);
  segmentation.setModelType(pcl::SACMODEL_PLANE);
  segmentation.setMethodType(pcl::SAC_RANSAC);
  segmentation.setDistanceThreshold(settings.plane_distance);
  segmentation.setMaxIterations(settings.plane_iterations);
  segmentation.setInputCloud(cloud);
  pcl::ProjectInliers<pcl::PointXYZ> projection;
  projection.setModelType(pcl::SACMODEL_PLANE);
  projection.setInputCloud(cloud);
  pcl::ConvexHull<pcl::PointXYZ> hull;
  hull.setDimension(2);
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    pcl::PointIndices::Ptr members(new pcl::PointIndices(clusters[c]));
    pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
    pcl::ModelCoefficients::Ptr plane(new pcl::ModelCoefficients);
    segmentation.setIndices(members);
    segmentation.segment(*inliers, *plane);
    if (plane->values.size() != 4 || static_cast<int>(inliers->indices.size()) < settings.min_hull_points) continue;
    pcl::PointCloud<pcl::PointXYZ>::Ptr projected(new pcl::PointCloud<pcl::PointXYZ>);
    projection.setIndices(inliers);
    projection.setModelCoefficients(plane);
    projection.filter(*projected);
    pcl::PointCloud<pcl::PointXYZ> vertices;
    hull.setInputCloud(projected);
    hull.reconstruct(vertices);
    if (vertices.size() < 3) continue;

    planemap::PlanarRegion region;
    region.id = static_cast<std::int32_t>(result.document.regions.size());
    Eigen::Vector3d normal(plane->values[0], plane->values[1], plane->values[2]);
    double offset = -plane->values[3] / normal.norm();
    normal.normalize();
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const int i : inliers->indices) centroid += (*cloud)[static_cast<std::size_t>(i)].getVector3fMap().cast<double>();
    centroid /= static_cast<double>(inliers->indices.size());
    if (normal.dot(viewpoint - centroid) < 0.0) {  // the contract: normal toward the sensor
      normal = -normal;
      offset = -offset;
    }
    region.normal = normal;
    region.offset = offset;
    region.centroid = centroid;
    region.num_points = static_cast<std::int64_t>(clusters[c].indices.size());
    for (const auto& v : vertices) region.boundary.push_back(v.getVector3fMap().cast<double>());
    Eigen::Vector3d newell = Eigen::Vector3d::Zero();  // twice the vector area
    for (std::size_t i = 0; i < region.boundary.size(); ++i)
      newell += region.boundary[i].cross(region.boundary[(i + 1) % region.boundary.size()]);
    if (newell.dot(normal) < 0.0) std::reverse(region.boundary.begin(), region.boundary.end());  // CCW seen from the normal
    region.area = 0.5 * std::abs(newell.dot(normal));
    region.convex_polygons.push_back(region.boundary);
    cluster_region[c] = region.id;
    result.document.regions.push_back(std::move(region));
  }
  stage.record(timings, "hulls");
  total.record(timings, "total");

  // Labels per input point (not timed): through the voxel of each point when a grid was used.
  std::vector<std::int32_t> segmented_labels(cloud->size(), -1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const int i : clusters[c].indices) segmented_labels[static_cast<std::size_t>(i)] = cluster_region[c];
  if (settings.voxel_leaf <= 0.0) {
    result.labels = std::move(segmented_labels);
  } else {
    const auto inverse_leaf = static_cast<float>(1.0 / settings.voxel_leaf);
    std::unordered_map<std::uint64_t, std::int32_t> label_of_voxel;
    label_of_voxel.reserve(cloud->size());
    for (std::size_t i = 0; i < cloud->size(); ++i) label_of_voxel.emplace(voxel_key((*cloud)[i].getVector3fMap(), inverse_leaf), segmented_labels[i]);
    result.labels.assign(points.size(), -1);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto it = label_of_voxel.find(voxel_key(points[i], inverse_leaf));
      if (it != label_of_voxel.end()) result.labels[i] = it->second;
    }
  }
  return result;
}

}  // namespace planemap_bench
