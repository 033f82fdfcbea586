#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/ring_recovery.hpp"
#include "planemap/simulate.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

TEST(RingRecovery, TableIsTheSimulatorsHdl64e) {
  const auto& ours = hdl64e_elevations_deg();
  const auto& sim = hdl64_elevations_deg();
  ASSERT_EQ(ours.size(), sim.size());
  for (std::size_t i = 0; i < sim.size(); ++i) EXPECT_DOUBLE_EQ(ours[i], sim[i]) << i;
}

PointCloud simulated_street() {
  SimulationConfig config;
  config.scene = SceneKind::kStreet;
  config.sensor = SensorKind::kVelodyneHdl64;
  config.seed = 7;
  return simulate(config).scans.at(0).cloud;
}

TEST(RingRecovery, SimulatedVelodyneWithRingStripped) {
  const PointCloud scan = simulated_street();
  ASSERT_TRUE(scan.has_ring());
  // Unorganized, NaN returns dropped, ring field removed: only elevations (and order) remain.
  PointCloud stripped;
  stripped.sensor_pose = scan.sensor_pose;
  std::vector<std::uint16_t> truth;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.points[i].allFinite()) continue;
    stripped.points.push_back(scan.points[i]);
    truth.push_back(scan.ring[i]);
  }
  stripped.set_unorganized();
  const RingRecovery rec = recover_rings(stripped);
  EXPECT_NE(rec.source, RingSource::kNone);
  std::size_t right = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) right += rec.ring[i] == truth[i] ? 1U : 0U;
  const double pct = 100.0 * static_cast<double>(right) / static_cast<double>(truth.size());
  std::printf("[ measure  ] simulated HDL-64E street, ring stripped: %zu / %zu points (%.3f %%) exactly right, source %d\n",
              right, truth.size(), pct, static_cast<int>(rec.source));
  EXPECT_GE(pct, 99.9);
  // Organized without the field: rows are rings.
  PointCloud organized = scan;
  organized.ring.clear();
  const RingRecovery rows = recover_rings(organized);
  EXPECT_EQ(rows.source, RingSource::kOrganizedRows);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (scan.points[i].allFinite()) ASSERT_EQ(rows.ring[i], scan.ring[i]) << i;
    else ASSERT_EQ(rows.ring[i], kNoRing);
  }
}

TEST(RingRecovery, KittiScanOrderGives64RingsOfMonotoneElevation) {
  PLANEMAP_REQUIRE_SHARED_DATA("kitti/000000.bin");
  const PointCloud cloud = read_cloud(test::shared_data_dir() / "kitti/000000.bin");
  const RingRecovery rec = recover_rings(cloud);
  ASSERT_EQ(rec.source, RingSource::kScanOrder);
  ASSERT_EQ(rec.num_rings, 64);
  std::vector<double> sum(64, 0.0);
  std::vector<std::size_t> count(64, 0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_LT(rec.ring[i], 64);
    const auto& p = cloud.points[i];
    sum[rec.ring[i]] += std::atan2(p.z(), std::hypot(p.x(), p.y())) * 180.0 / M_PI;
    ++count[rec.ring[i]];
  }
  for (int r = 0; r < 64; ++r) {
    ASSERT_GT(count[static_cast<std::size_t>(r)], 1000U) << "ring " << r;
    if (r > 0) {
      EXPECT_LT(sum[static_cast<std::size_t>(r)] / count[static_cast<std::size_t>(r)],
                sum[static_cast<std::size_t>(r - 1)] / count[static_cast<std::size_t>(r - 1)]) << "ring " << r;
    }
  }
  std::printf("[ measure  ] KITTI 000000: 64 rings from the scan order, mean elevation %.2f .. %.2f deg\n",
              sum[0] / count[0], sum[63] / count[63]);
}

TEST(RingRecovery, RefusesBadTables) {
  PointCloud cloud;
  cloud.points = {Eigen::Vector3f(1, 0, 0)};
  RingRecoverySettings s;
  s.elevations_deg = {1.0, 2.0, 1.5};
  EXPECT_THROW((void)recover_rings(cloud, s), InvalidArgument);
  s.elevations_deg.clear();
  EXPECT_THROW((void)recover_rings(cloud, s), InvalidArgument);
}

}  // namespace
}  // namespace planemap
