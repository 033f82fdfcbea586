// The odometry pipeline end to end: a simulated street drive against its true trajectory, the real
// scan pair against its reference transform, KITTI scans, resuming from a saved state, bad input.
#include <gtest/gtest.h>

#include <fstream>

#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/odometry.hpp"
#include "planemap/simulate.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

double angle_deg(const Eigen::Isometry3d& T) { return Eigen::AngleAxisd(T.linear()).angle() * 180.0 / M_PI; }

const Simulation& street_drive() {
  static const Simulation sim = [] {
    SimulationConfig config;
    config.scene = SceneKind::kStreet;
    config.sensor = SensorKind::kVelodyneHdl64;
    config.trajectory = true;
    config.num_scans = 30;
    config.step_m = 1.0;
    config.points_in_sensor_frame = true;
    return simulate(config);
  }();
  return sim;
}

TEST(Odometry, StreetDriveFollowsTheTrueTrajectory) {
  const Simulation& sim = street_drive();
  OdometryPipeline pipeline(OdometryConfig{});
  const Eigen::Isometry3d T_first_world = sim.scans.front().T_world_sensor.inverse();
  double worst_step_error = 0.0;
  for (std::size_t i = 0; i < sim.scans.size(); ++i) {
    const OdometryStep step = pipeline.register_scan(sim.scans[i].cloud);
    ASSERT_EQ(pipeline.poses().size(), i + 1);
    if (i == 0) continue;
    // Relative pose error of this step (truth: the simulator's poses).
    const Eigen::Isometry3d truth = sim.scans[i - 1].T_world_sensor.inverse() * sim.scans[i].T_world_sensor;
    const Eigen::Isometry3d found = pipeline.poses()[i - 1].inverse() * step.T_map_sensor;
    worst_step_error = std::max(worst_step_error, (truth.inverse() * found).translation().norm());
    EXPECT_TRUE(step.icp.converged) << "scan " << i;
  }
  const Eigen::Isometry3d truth_final = T_first_world * sim.scans.back().T_world_sensor;
  const Eigen::Isometry3d drift = truth_final.inverse() * pipeline.poses().back();
  EXPECT_LT(drift.translation().norm(), 0.01 * 29.0) << "more than 1 % drift over 29 m";
  EXPECT_LT(angle_deg(drift), 0.005 * 29.0);
  // The worst step is the second scan: registered to a one-scan map with the loose initial bound
  // (3 x 2 m), along a street whose facades leave the x translation weakly constrained (13 cm).
  EXPECT_LT(worst_step_error, 0.15);
  EXPECT_GT(pipeline.local_map().num_voxels(), 1000U);
  EXPECT_GT(pipeline.global_map().size(), 10000U);
}

TEST(Odometry, ScansInTheWorldFrameGiveTheSamePoses) {
  // The same drive written in the world frame (VIEWPOINT = pose): brought back into the sensor frame.
  const Simulation& sim = street_drive();
  OdometryPipeline sensor_frame(OdometryConfig{}), world_frame(OdometryConfig{});
  for (std::size_t i = 0; i < 4; ++i) {
    PointCloud world = sim.scans[i].cloud;
    world.sensor_pose = sim.scans[i].T_world_sensor;
    for (Eigen::Vector3f& p : world.points) p = (world.sensor_pose * p.cast<double>()).cast<float>();
    const OdometryStep a = sensor_frame.register_scan(sim.scans[i].cloud);
    const OdometryStep b = world_frame.register_scan(world);
    // Not bit-identical: world coordinates rounded to float move a few points across cell borders,
    // so the downsampling keeps other points (a few mm).
    EXPECT_LT((a.T_map_sensor.translation() - b.T_map_sensor.translation()).norm(), 0.01);
  }
}

TEST(Odometry, ResumingFromASavedStateContinuesExactly) {
  const Simulation& sim = street_drive();
  test::ScratchDir dir;
  OdometryPipeline whole(OdometryConfig{});
  for (std::size_t i = 0; i < 6; ++i) (void)whole.register_scan(sim.scans[i].cloud);
  {
    OdometryPipeline first(OdometryConfig{});
    for (std::size_t i = 0; i < 3; ++i) (void)first.register_scan(sim.scans[i].cloud);
    first.save_state(dir / "state.bin");
  }
  OdometryPipeline resumed(OdometryConfig{});
  resumed.load_state(dir / "state.bin");
  ASSERT_EQ(resumed.poses().size(), 3U);
  for (std::size_t i = 3; i < 6; ++i) (void)resumed.register_scan(sim.scans[i].cloud);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_LT((resumed.poses()[i].matrix() - whole.poses()[i].matrix()).norm(), 1e-6) << "pose " << i;
  }
  EXPECT_EQ(resumed.global_map().size(), whole.global_map().size());
}

TEST(Odometry, BrokenOrForeignStateFilesAreRefused) {
  const Simulation& sim = street_drive();
  test::ScratchDir dir;
  OdometryPipeline pipeline(OdometryConfig{});
  (void)pipeline.register_scan(sim.scans[0].cloud);
  pipeline.save_state(dir / "state.bin");
  // Truncated: every prefix is refused with the file's name.
  std::ifstream in(dir / "state.bin", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::size_t keep : {std::size_t{0}, std::size_t{10}, bytes.size() / 2, bytes.size() - 1}) {
    std::ofstream(dir / "cut.bin", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(keep));
    OdometryPipeline other(OdometryConfig{});
    try {
      other.load_state(dir / "cut.bin");
      ADD_FAILURE() << "a state cut to " << keep << " bytes was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cut.bin"), std::string::npos) << e.what();
      EXPECT_TRUE(other.poses().empty());  // nothing half-restored
    }
  }
  // Another configuration: its map would not mix with this one.
  OdometryConfig other_config;
  other_config.voxel_size_m = 0.5;
  OdometryPipeline other(other_config);
  EXPECT_THROW(other.load_state(dir / "state.bin"), InputError);
  EXPECT_THROW(other.load_state(dir / "missing.bin"), InputError);
}

TEST(Odometry, BadConfigurationAndEmptyScansThrow) {
  const auto rejects = [](const char* field, auto change) {
    OdometryConfig config;
    change(config);
    try {
      OdometryPipeline pipeline(config);
      ADD_FAILURE() << field << " was accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  rejects("voxel_size_m", [](OdometryConfig& c) { c.voxel_size_m = -1.0; });
  rejects("min_range_m", [](OdometryConfig& c) { c.min_range_m = 200.0; });
  rejects("max_points_per_voxel", [](OdometryConfig& c) { c.max_points_per_voxel = 0; });
  rejects("frame_cell_ratio", [](OdometryConfig& c) { c.frame_cell_ratio = 2.0; });
  rejects("histogram_bins", [](OdometryConfig& c) { c.geometry.histogram_bins = 0; });
  rejects("ratio", [](OdometryConfig& c) { c.matching.ratio = 1.5; });
  rejects("min_inliers", [](OdometryConfig& c) { c.ransac.min_inliers = 2; });
  rejects("max_iterations", [](OdometryConfig& c) { c.icp.max_iterations = 0; });
  OdometryPipeline pipeline(OdometryConfig{});
  PointCloud empty;
  EXPECT_THROW((void)pipeline.register_scan(empty), InputError);
  PointCloud near;
  near.points.assign(100, Eigen::Vector3f(0.5F, 0.0F, 0.0F));  // all inside min_range_m
  EXPECT_THROW((void)pipeline.register_scan(near), InputError);
  EXPECT_TRUE(pipeline.poses().empty());
}

TEST(Odometry, RealScanPairMatchesItsReferenceTransform) {
  PLANEMAP_REQUIRE_SHARED_DATA("scan_pair/relative.txt");
  const std::filesystem::path dir = test::shared_data_dir() / "scan_pair";
  std::ifstream in(dir / "relative.txt");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) in >> m(i / 4, i % 4);
  ASSERT_TRUE(in);
  Eigen::Isometry3d truth;
  truth.matrix() = m;
  // relative.txt maps the later scan (source) into the earlier one (target); identity initial guess.
  const OdometryStep step = align_scans(read_cloud(dir / "251371071.pcd"), read_cloud(dir / "251370668.pcd"));
  const Eigen::Isometry3d error = truth.inverse() * step.T_map_sensor;
  EXPECT_LT(error.translation().norm(), 0.05);
  EXPECT_LT(angle_deg(error), 0.5);
}

TEST(Odometry, ConsecutiveKittiScansAlign) {
  PLANEMAP_REQUIRE_SHARED_DATA("kitti/000002.bin");
  const std::filesystem::path dir = test::shared_data_dir() / "kitti";
  OdometryPipeline pipeline(OdometryConfig{});
  for (const char* name : {"000000.bin", "000001.bin", "000002.bin"}) (void)pipeline.register_scan(read_cloud(dir / name));
  // The car drives forward slowly (sequence 00 starts at ~0.7 m per scan), almost straight.
  for (std::size_t i = 1; i < 3; ++i) {
    const Eigen::Isometry3d motion = pipeline.poses()[i - 1].inverse() * pipeline.poses()[i];
    EXPECT_GT(motion.translation().x(), 0.4);
    EXPECT_LT(motion.translation().x(), 1.2);
    EXPECT_LT(std::abs(motion.translation().z()), 0.1);
    EXPECT_LT(angle_deg(motion), 1.0);
  }
  // The pairwise alignment of 1 to 0 agrees with the pipeline's first step.
  const OdometryStep pair = align_scans(read_cloud(dir / "000001.bin"), read_cloud(dir / "000000.bin"));
  EXPECT_LT((pair.T_map_sensor.translation() - pipeline.poses()[1].translation()).norm(), 0.05);
}

}  // namespace
}  // namespace planemap
