// Point-to-plane ICP on the voxel map: convergence basin on a simulated street scan, against the
// known offset; degenerate and empty input.
#include <gtest/gtest.h>

#include "planemap/error.hpp"
#include "planemap/point_to_plane_icp.hpp"
#include "planemap/simulate.hpp"

namespace planemap {
namespace {

std::vector<Eigen::Vector3d> street_scan(std::uint64_t seed) {
  SimulationConfig config;
  config.scene = SceneKind::kStreet;
  config.sensor = SensorKind::kVelodyneHdl64;
  config.seed = seed;
  config.points_in_sensor_frame = true;
  const Simulation sim = simulate(config);
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3f& p : sim.scans.front().cloud.points) {
    if (p.allFinite() && p.norm() > 2.5) points.push_back(p.cast<double>());
  }
  return points;
}

struct IcpFixture : ::testing::Test {
  static void SetUpTestSuite() {
    map = new VoxelMap(1.0, 20);
    map->add_points(voxel_downsample(street_scan(1), 0.25));
    map->update_geometry({});
    source = new std::vector<Eigen::Vector3d>(voxel_downsample(street_scan(2), 1.5));  // other noise
  }
  static void TearDownTestSuite() {
    delete map;
    delete source;
  }
  static VoxelMap* map;
  static std::vector<Eigen::Vector3d>* source;
};
VoxelMap* IcpFixture::map = nullptr;
std::vector<Eigen::Vector3d>* IcpFixture::source = nullptr;

struct Offset {
  Eigen::Vector3d translation;
  double yaw_deg;
};

class IcpBasin : public IcpFixture, public ::testing::WithParamInterface<Offset> {};

TEST_P(IcpBasin, ConvergesToTheTruePose) {
  // The truth is the identity; the initial guess is off by the offset.
  Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
  guess.linear() = Eigen::AngleAxisd(GetParam().yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  guess.translation() = GetParam().translation;
  IcpSettings settings;
  settings.max_correspondence_m = 2.0;
  settings.kernel_scale_m = 0.5;
  settings.max_iterations = 60;
  const RegistrationResult result = align_to_voxel_map(*source, *map, guess, settings);
  EXPECT_TRUE(result.converged);
  EXPECT_LT(result.T_target_source.translation().norm(), 0.03);
  EXPECT_LT(Eigen::AngleAxisd(result.T_target_source.linear()).angle() * 180.0 / M_PI, 0.1);
  EXPECT_GT(result.num_plane_correspondences, result.num_correspondences / 2);  // the street is mostly planes
}

INSTANTIATE_TEST_SUITE_P(Offsets, IcpBasin,
                         ::testing::Values(Offset{{0.0, 0.0, 0.0}, 0.0}, Offset{{0.3, 0.0, 0.0}, 0.0}, Offset{{0.0, 0.5, 0.1}, 0.0},
                                           Offset{{1.0, 0.0, 0.0}, 0.0}, Offset{{0.0, 0.0, 0.0}, 2.0}, Offset{{0.0, 0.0, 0.0}, -5.0},
                                           Offset{{0.5, -0.3, 0.0}, 3.0}));

TEST_F(IcpFixture, PointToPointAlsoConvergesFromASmallOffset) {
  Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
  guess.translation() = Eigen::Vector3d(0.2, 0.1, 0.0);
  IcpSettings settings;
  settings.point_to_plane = false;
  settings.max_iterations = 60;
  const RegistrationResult result = align_to_voxel_map(*source, *map, guess, settings);
  EXPECT_LT(result.T_target_source.translation().norm(), 0.05);
  EXPECT_EQ(result.num_plane_correspondences, 0U);
}

TEST_F(IcpFixture, SupportIsHighestAtTheTruePose) {
  Eigen::Isometry3d off = Eigen::Isometry3d::Identity();
  off.translation() = Eigen::Vector3d(0.6, 0.0, 0.0);
  EXPECT_GT(count_supported_points(*source, *map, Eigen::Isometry3d::Identity(), 0.2), count_supported_points(*source, *map, off, 0.2));
}

TEST(Icp, EmptyInputReturnsTheGuessAndBadSettingsThrow) {
  VoxelMap map(1.0, 20);
  Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
  guess.translation() = Eigen::Vector3d(1.0, 2.0, 3.0);
  const std::vector<Eigen::Vector3d> source{{1.0, 0.0, 0.0}};
  const RegistrationResult result = align_to_voxel_map(source, map, guess);
  EXPECT_FALSE(result.converged);
  EXPECT_TRUE(result.T_target_source.isApprox(guess));
  IcpSettings bad;
  bad.max_iterations = 0;
  EXPECT_THROW((void)align_to_voxel_map(source, map, guess, bad), InvalidArgument);
}

}  // namespace
}  // namespace planemap
