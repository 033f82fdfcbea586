// The odometry's voxel map: bounded voxels, planes, descriptors, forgetting, downsampling.
#include <gtest/gtest.h>

#include <random>

#include "planemap/error.hpp"
#include "planemap/voxel_map.hpp"

namespace planemap {
namespace {

TEST(VoxelMap, KeepsAtMostTheBoundOfPointsPerVoxel) {
  VoxelMap map(1.0, 5);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 20; ++i) points.emplace_back(0.05 * i, 0.5, 0.5);  // 0..0.95: one voxel
  points.emplace_back(1.5, 0.5, 0.5);
  map.add_points(points);
  EXPECT_EQ(map.num_voxels(), 2U);
  EXPECT_EQ(map.num_points(), 6U);
  const Voxel* first = map.find(VoxelKey(0, 0, 0));
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->points.size(), 5U);
  EXPECT_EQ(first->points.front(), points.front());  // the first points are kept, later ones ignored
  EXPECT_EQ(map.key_of({-0.1, 2.3, 0.0}), VoxelKey(-1, 2, 0));
  EXPECT_EQ(map.find(VoxelKey(7, 7, 7)), nullptr);
}

TEST(VoxelMap, PlanarVoxelsGetTheirPlaneAndCurvedOnesADescriptor) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 50; ++i) points.emplace_back(u(random), u(random), 0.3 + noise(random));  // floor z = 0.3
  for (int i = 0; i < 50; ++i) {  // a corner: two walls meeting in voxel (2, 0, 0)
    const bool wall_x = i % 2 == 0;
    points.emplace_back(wall_x ? 2.5 : 2.0 + u(random), wall_x ? u(random) : 0.5, u(random));
  }
  VoxelMap map(1.0, 100);
  map.add_points(points);
  map.update_geometry({});
  const Voxel* floor = map.find(VoxelKey(0, 0, 0));
  const Voxel* corner = map.find(VoxelKey(2, 0, 0));
  ASSERT_NE(floor, nullptr);
  ASSERT_NE(corner, nullptr);
  EXPECT_TRUE(floor->planar);
  EXPECT_GT(std::abs(floor->normal.z()), 0.999);
  EXPECT_NEAR(floor->centroid.z(), 0.3, 0.005);
  EXPECT_TRUE(floor->descriptor.empty());
  EXPECT_FALSE(corner->planar);
  ASSERT_EQ(corner->descriptor.size(), 32U);
  // Two orthogonal walls: most normal pairs are near parallel (|dot| ~ 1) or near orthogonal (~ 0);
  // normals of points by the edge mix both walls and fall between.
  float extremes = 0.0F;
  for (int b = 0; b < 4; ++b) extremes += corner->descriptor[static_cast<std::size_t>(b)] + corner->descriptor[31 - static_cast<std::size_t>(b)];
  EXPECT_GT(extremes, 0.6F);
}

TEST(VoxelMap, ForgetsFarVoxelsAndUpdatesOnlyChangedOnes) {
  VoxelMap map(1.0, 20);
  map.add_points(std::vector<Eigen::Vector3d>{{0.5, 0.5, 0.5}, {50.5, 0.5, 0.5}});
  map.update_geometry({});
  EXPECT_FALSE(map.find(VoxelKey(0, 0, 0))->dirty);
  map.remove_far_from(Eigen::Vector3d::Zero(), 10.0);
  EXPECT_EQ(map.num_voxels(), 1U);
  EXPECT_NE(map.find(VoxelKey(0, 0, 0)), nullptr);
  map.add_points(std::vector<Eigen::Vector3d>{{0.6, 0.5, 0.5}});
  EXPECT_TRUE(map.find(VoxelKey(0, 0, 0))->dirty);
}

TEST(VoxelMap, BadInputThrows) {
  EXPECT_THROW(VoxelMap(0.0, 10), InvalidArgument);
  EXPECT_THROW(VoxelMap(1.0, 0), InvalidArgument);
  VoxelMap map(1.0, 10);
  EXPECT_THROW(map.add_points(std::vector<Eigen::Vector3d>{Eigen::Vector3d::Constant(std::nan(""))}), InvalidArgument);
  EXPECT_THROW(map.add_points(std::vector<Eigen::Vector3d>{Eigen::Vector3d(1e7, 0, 0)}), InvalidArgument);
  VoxelGeometrySettings bad;
  bad.histogram_bins = 0;
  EXPECT_THROW(map.update_geometry(bad), InvalidArgument);
}

TEST(VoxelDownsample, KeepsTheFirstPointOfEachCell) {
  const std::vector<Eigen::Vector3d> points{{0.1, 0.1, 0.1}, {0.2, 0.2, 0.2}, {0.6, 0.1, 0.1}, {-0.1, 0.1, 0.1},
                                            Eigen::Vector3d::Constant(std::nan(""))};
  const std::vector<Eigen::Vector3d> kept = voxel_downsample(points, 0.5);
  ASSERT_EQ(kept.size(), 3U);
  EXPECT_EQ(kept[0], points[0]);
  EXPECT_EQ(kept[1], points[2]);
  EXPECT_EQ(kept[2], points[3]);
  EXPECT_TRUE(voxel_downsample({}, 0.5).empty());
  EXPECT_THROW((void)voxel_downsample(points, 0.0), InvalidArgument);
}

}  // namespace
}  // namespace planemap

namespace planemap {
namespace {

TEST(VoxelMap, RestoredVoxelsKeepTheGeometryOfTheirFittedPoints) {
  // 5 floor points, fitted; then 3 off-plane points that do not double the count: no refit.
  std::vector<Eigen::Vector3d> points{{0.1, 0.1, 0.5}, {0.9, 0.1, 0.5}, {0.1, 0.9, 0.5}, {0.9, 0.9, 0.5}, {0.5, 0.5, 0.5}};
  VoxelMap map(1.0, 20);
  map.add_points(points);
  map.update_geometry({});
  const std::vector<Eigen::Vector3d> more{{0.5, 0.2, 0.9}, {0.2, 0.5, 0.1}, {0.7, 0.7, 0.95}};
  map.add_points(more);
  map.update_geometry({});
  const Voxel& live = *map.find(VoxelKey(0, 0, 0));
  EXPECT_EQ(live.points.size(), 8U);
  EXPECT_EQ(live.fitted_points, 5U);
  EXPECT_TRUE(live.planar);
  VoxelMap restored(1.0, 20);
  restored.restore_voxel(live.points, live.fitted_points, {});
  const Voxel& back = *restored.find(VoxelKey(0, 0, 0));
  EXPECT_EQ(back.points, live.points);
  EXPECT_EQ(back.planar, live.planar);
  EXPECT_TRUE(back.centroid.isApprox(live.centroid));
  EXPECT_THROW(restored.restore_voxel(live.points, 9, {}), InvalidArgument);
  EXPECT_THROW(restored.restore_voxel({}, 0, {}), InvalidArgument);
}

}  // namespace
}  // namespace planemap
