// PCL's greedy projection triangulation as the obstacle-mesh peer (see pcl_greedy_projection.hpp).

#include "peers/pcl_greedy_projection.hpp"

#include <pcl/common/io.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>

#include <cmath>

namespace planemap_bench {

planemap::TriangleMesh pcl_greedy_projection(const std::vector<Eigen::Vector3d>& points, const PclGreedySettings& settings) {
  planemap::TriangleMesh mesh;
  mesh.vertices = points;
  if (points.size() < 3) return mesh;
  // 1. The points (centred: map-frame points may be far from the origin, PCL stores floats).
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3f q = (p - centre).cast<float>();
    cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  // 2. Normals from the k nearest neighbours.
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  estimation.setInputCloud(cloud);
  estimation.setSearchMethod(tree);
  estimation.setKSearch(settings.normal_k);
  estimation.compute(*normals);
  pcl::PointCloud<pcl::PointNormal>::Ptr with_normals(new pcl::PointCloud<pcl::PointNormal>);
  pcl::concatenateFields(*cloud, *normals, *with_normals);
  // 3. The greedy projection triangulation.
  pcl::search::KdTree<pcl::PointNormal>::Ptr tree2(new pcl::search::KdTree<pcl::PointNormal>);
  tree2->setInputCloud(with_normals);
  pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp3;
  gp3.setSearchRadius(settings.search_radius);
  gp3.setMu(settings.mu);
  gp3.setMaximumNearestNeighbors(settings.max_neighbours);
  gp3.setMaximumSurfaceAngle(settings.max_surface_angle_deg * M_PI / 180.0);
  gp3.setMinimumAngle(settings.min_angle_deg * M_PI / 180.0);
  gp3.setMaximumAngle(settings.max_angle_deg * M_PI / 180.0);
  gp3.setNormalConsistency(false);
  gp3.setInputCloud(with_normals);
  gp3.setSearchMethod(tree2);
  std::vector<pcl::Vertices> polygons;
  gp3.reconstruct(polygons);
  // 4. Its triangles on the input's indices (the cloud keeps the input order).
  for (const pcl::Vertices& polygon : polygons) {
    if (polygon.vertices.size() != 3) continue;
    mesh.triangles.push_back({static_cast<std::int32_t>(polygon.vertices[0]), static_cast<std::int32_t>(polygon.vertices[1]),
                              static_cast<std::int32_t>(polygon.vertices[2])});
  }
  return mesh;
}

}  // namespace planemap_bench
