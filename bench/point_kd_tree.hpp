#pragma once
// A nanoflann k-d tree over double 3D points: the benchmarks' reference nearest-point searches
// (the odometry residuals, the obstacle mesh's distance to the true surfaces).

#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <nanoflann.hpp>

namespace planemap::bench {

/// nanoflann's view of @p points (not owned: they must outlive the tree).
struct PointsAdaptor {
  const std::vector<Eigen::Vector3d>* points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points->size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i](static_cast<int>(dim)); }
  template <class Box>
  bool kdtree_get_bbox(Box& /*box*/) const {
    return false;
  }
};
using PointKdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>, PointsAdaptor, 3>;

}  // namespace planemap::bench
