// The planar-region pipeline on the real recordings of ../shared/data (each test skips when it is
// absent). Figures measured with these tests are in docs/BENCHMARKS.md ("Planar regions on real
// data"); each test prints its measurement on a "[ measure  ]" line. The thresholds are regression
// guards a little below what was measured (region growing is still being tuned); the issue's own
// requirement is stated next to each.
//
// To look at a run: PLANEMAP_REAL_DATA_OUT=DIR writes DIR/<case>.json (regions) and
// DIR/<case>.labels (int32 per input point); the pictures are made with the CLI (see BENCHMARKS.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "planemap/io.hpp"
#include "planemap/planar_region_pipeline.hpp"
#include "planemap/regions.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

PointCloud read_shared(const std::string& relative) { return read_cloud(test::shared_data_dir() / relative); }

void dump(const std::string& name, const PlanarRegionResult& result) {
  const char* dir = std::getenv("PLANEMAP_REAL_DATA_OUT");
  if (dir == nullptr || *dir == '\0') return;
  write_regions(std::filesystem::path(dir) / (name + ".json"), result.document);
  write_labels(std::filesystem::path(dir) / (name + ".labels"), result.labels);
}

const PlanarRegion* find_region(const RegionsDocument& document, std::int32_t id) {
  for (const auto& region : document.regions)
    if (region.id == id) return &region;
  return nullptr;
}

double degrees_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) * 180.0 / std::numbers::pi;
}

// ---------------------------------------------------------------------------------------------
// kinect/: boxes on a table, Kinect 640 x 480 organized, ~1 m away, camera frame (z forward, y down),
// sensor at the origin (VIEWPOINT 0). Labels: 0 NaN, 1-9 the supporting table, 20+ the objects.
// Pipeline defaults: they already give one table region (IoU 0.987 / 0.991), so no preset. A 2 cm map
// holds ~15-60 Kinect points per node, so every node has a normal; the flying-point filter removes the
// mixed returns at the box edges.

struct KinectCase {
  const char* file;
  double min_iou;  // measured 0.9875 (test0) and 0.9912 (learn0); the issue asks for >= 0.9
};

class RealDataKinect : public ::testing::TestWithParam<KinectCase> {};

TEST_P(RealDataKinect, TablePlaneIsOneRegion) {
  const std::string relative = std::string("kinect/") + GetParam().file;
  PLANEMAP_REQUIRE_SHARED_DATA(relative);
  const PointCloud cloud = read_shared(relative);
  ASSERT_TRUE(cloud.has_label());
  PlanarRegionPipeline pipeline;
  const PlanarRegionResult result = pipeline.update(cloud);
  dump(std::string("kinect_") + GetParam().file, result);
  // One label per input point, in input order; NaN and filtered points are -1.
  ASSERT_EQ(result.labels.size(), cloud.size());

  // The region with the most table points; point IoU over all input points (the NaN points have
  // label 0 and region -1, so they count in neither set).
  std::map<std::int32_t, std::size_t> table_points_of_region, points_of_region;
  std::size_t table = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const bool is_table = cloud.label[i] >= 1 && cloud.label[i] <= 9;
    table += is_table ? 1 : 0;
    if (result.labels[i] < 0) continue;
    EXPECT_TRUE(cloud.points[i].allFinite()) << "a NaN point has a region, index " << i;
    ++points_of_region[result.labels[i]];
    if (is_table) ++table_points_of_region[result.labels[i]];
  }
  ASSERT_FALSE(table_points_of_region.empty()) << "no region on the table";
  const auto best = std::max_element(table_points_of_region.begin(), table_points_of_region.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  const std::size_t inter = best->second;
  const std::size_t uni = table + points_of_region[best->first] - inter;
  const double iou = static_cast<double>(inter) / static_cast<double>(uni);
  // "One region": no other region holds a sizeable part of the table.
  std::size_t table_elsewhere = 0;
  for (const auto& [id, count] : table_points_of_region)
    if (id != best->first) table_elsewhere = std::max(table_elsewhere, count);
  const PlanarRegion* region = find_region(result.document, best->first);
  ASSERT_NE(region, nullptr);
  std::cout << "[ measure  ] " << relative << ": " << result.document.regions.size() << " regions; table "
            << table << " points; region " << best->first << ": " << points_of_region[best->first] << " points, "
            << inter << " on the table, IoU " << iou << "; most table points in another region: "
            << table_elsewhere << "\n";
  EXPECT_GE(iou, GetParam().min_iou);
  EXPECT_LT(static_cast<double>(table_elsewhere), 0.01 * static_cast<double>(table)) << "the table is split";
  // The contract: the normal points toward the sensor (at the origin of the camera frame).
  EXPECT_LT(region->offset, 0.0) << "table normal " << region->normal.transpose() << " points away from the camera";
}

INSTANTIATE_TEST_SUITE_P(Files, RealDataKinect,
                         ::testing::Values(KinectCase{"test0.pcd", 0.975}, KinectCase{"learn0.pcd", 0.975}),
                         [](const ::testing::TestParamInfo<KinectCase>& param_info) {
                           const std::string file = param_info.param.file;
                           return file.substr(0, file.find('.'));
                         });

// ---------------------------------------------------------------------------------------------
// legged_terrain/tilted-steps.pcd: cinder-block steps scanned by Atlas's head LIDAR (MultiSense SL)
// during the DRC. Unorganized, no VIEWPOINT; the frame is z up with the ground at z = 0 (the heights
// of the points: ground -0.02..0.01 m, block tops 0.11-0.37 m). The sensor was at (0.248, 0.012, 1.806)
// looking down +x (the origin plane_seg, where the file comes from, passes for it).
//
// What the picture shows (`planemap regions` with the preset, cropped to x 0.2..2.2, y -1.2..0.8, and
// a 4 cm height map of the points): five visible block tops in two rows, each about 0.39 x 0.40 m
// (two 0.40 x 0.20 blocks side by side, or one square top: the scan shows no seam), 14-37 cm high:
//   row y -0.25..0.15:  A x 0.50..0.89, rising along +x (14 -> 22 cm), tilted ~13 deg;
//                       B x 0.89..1.33, rising along +y (28 -> 37 cm), tilted ~13 deg, on a higher block;
//                       behind B (x 1.33..1.57) the ground is in B's shadow, and no block top is seen.
//   row y -0.65..-0.27: C x 0.51..0.89, falling along +x (22 -> 14 cm), tilted ~13 deg;
//                       D x 0.89..1.33, flat at 14 cm;
//                       E x 1.33..1.73, falling along +x (22 -> 13 cm), tilted ~13 deg.
// The pipeline (config/legged-terrain.yaml) gives exactly one region per top, plus the ground.

PlanarRegionConfig legged_terrain_config() {
  PlanarRegionConfig config;              // the head-LIDAR defaults, and as config/legged-terrain.yaml:
  config.growing.max_plane_distance = 0.01;  // 2 cm lets the flat top D take in the low edge of C
  return config;
}

struct BlockTop {
  const char* name;
  double x0, x1, y0, y1;      // the top's extent seen in the scan [m]
  bool tilted;                // ~13 deg (measured 12.6-13.5), else flat
  Eigen::Vector3d downhill;   // horizontal direction the normal leans to (tilted tops)
};

const std::vector<BlockTop>& tilted_steps_tops() {
  static const std::vector<BlockTop> tops = {
      {"A", 0.50, 0.89, -0.25, 0.15, true, -Eigen::Vector3d::UnitX()},
      {"B", 0.89, 1.33, -0.25, 0.15, true, -Eigen::Vector3d::UnitY()},
      {"C", 0.51, 0.89, -0.65, -0.27, true, Eigen::Vector3d::UnitX()},
      {"D", 0.89, 1.33, -0.65, -0.27, false, Eigen::Vector3d::Zero()},
      {"E", 1.33, 1.73, -0.65, -0.27, true, Eigen::Vector3d::UnitX()},
  };
  return tops;
}

double quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(q * static_cast<double>(values.size() - 1))];
}

TEST(RealDataLeggedTerrain, TiltedStepsGiveOneRegionPerBlockTop) {
  const std::string relative = "legged_terrain/tilted-steps.pcd";
  PLANEMAP_REQUIRE_SHARED_DATA(relative);
  PointCloud cloud = read_shared(relative);
  cloud.sensor_pose.translation() = Eigen::Vector3d(0.248091, 0.012443, 1.806473);
  PlanarRegionPipeline pipeline(legged_terrain_config());
  const PlanarRegionResult result = pipeline.update(cloud);
  dump("tilted-steps", result);
  ASSERT_EQ(result.labels.size(), cloud.size());

  std::set<std::int32_t> top_regions;
  for (const BlockTop& top : tilted_steps_tops()) {
    SCOPED_TRACE(std::string("block top ") + top.name);
    // The region holding most points of the top's inner part (5 cm in from its edges).
    std::map<std::int32_t, std::size_t> votes;
    std::size_t inner = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3f& p = cloud.points[i];
      if (p.x() < top.x0 + 0.05 || p.x() > top.x1 - 0.05 || p.y() < top.y0 + 0.05 || p.y() > top.y1 - 0.05 || p.z() < 0.08) continue;
      ++inner;
      ++votes[result.labels[i]];
    }
    ASSERT_GT(inner, 500U);
    std::int32_t id = -1;
    std::size_t best = 0;
    for (const auto& [label, count] : votes)
      if (label >= 0 && count > best) std::tie(id, best) = std::tie(label, count);
    ASSERT_GE(id, 0) << "no region on the top";
    top_regions.insert(id);
    const PlanarRegion* region = find_region(result.document, id);
    ASSERT_NE(region, nullptr);
    // The region's points: how many lie on this top (3 cm margin), and their extent (2-98 %).
    std::vector<double> xs, ys;
    std::size_t on_top = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (result.labels[i] != id) continue;
      const Eigen::Vector3f& p = cloud.points[i];
      xs.push_back(p.x());
      ys.push_back(p.y());
      if (p.x() >= top.x0 - 0.03 && p.x() <= top.x1 + 0.03 && p.y() >= top.y0 - 0.03 && p.y() <= top.y1 + 0.03) ++on_top;
    }
    const double share = static_cast<double>(best) / static_cast<double>(inner);
    const double on_top_fraction = static_cast<double>(on_top) / static_cast<double>(xs.size());
    const double extent_x = quantile(xs, 0.98) - quantile(xs, 0.02);
    const double extent_y = quantile(ys, 0.98) - quantile(ys, 0.02);
    const double tilt = degrees_between(region->normal, Eigen::Vector3d::UnitZ());
    std::cout << "[ measure  ] tilted-steps top " << top.name << ": region " << id << ", " << share * 100.0
              << " % of the top's inner points, " << on_top_fraction * 100.0 << " % of its " << xs.size()
              << " points on the top, extent " << extent_x << " x " << extent_y << " m, area " << region->area
              << " m^2, tilt " << tilt << " deg, normal " << region->normal.transpose() << "\n";
    EXPECT_GE(share, 0.65);             // measured 0.71 (A) .. 0.99 (E)
    EXPECT_GE(on_top_fraction, 0.95);   // measured 0.969 (A) .. 1.0 (B); D: 0.84, or C and D merged, with the 2 cm default
    EXPECT_GE(extent_x, 0.28);          // measured 0.31 .. 0.47
    EXPECT_LE(extent_x, 0.50);
    EXPECT_GE(extent_y, 0.28);          // measured 0.34 .. 0.37
    EXPECT_LE(extent_y, 0.50);
    EXPECT_GE(region->area, 0.10);      // measured 0.130 .. 0.162 m^2 (the top: ~0.156 m^2)
    EXPECT_LE(region->area, 0.19);
    EXPECT_GT(region->normal.z(), 0.0) << "toward the sensor above";
    if (top.tilted) {
      EXPECT_GE(tilt, 10.0);            // measured 12.6 .. 13.5 deg (the data README: ~15 deg)
      EXPECT_LE(tilt, 17.0);
      EXPECT_GT(region->normal.dot(top.downhill), 0.15) << "leans the wrong way";
    } else {
      EXPECT_LE(tilt, 3.0);             // measured 0.2 deg
    }
  }
  EXPECT_EQ(top_regions.size(), tilted_steps_tops().size()) << "two tops share a region";

  // Count what was seen: over the block field, between the ground and 0.6 m, exactly five non-vertical
  // regions, four of them tilted 10-17 deg.
  int field_regions = 0;
  int tilted_regions = 0;
  for (const auto& region : result.document.regions) {
    const Eigen::Vector3d& c = region.centroid;
    if (c.x() < 0.45 || c.x() > 1.80 || c.y() < -0.70 || c.y() > 0.20 || c.z() < 0.08 || c.z() > 0.6) continue;  // not the ceiling
    const double tilt = degrees_between(region.normal, Eigen::Vector3d::UnitZ());
    if (tilt > 60.0) continue;  // a block's side face
    ++field_regions;
    tilted_regions += (tilt >= 10.0 && tilt <= 17.0) ? 1 : 0;
    EXPECT_TRUE(top_regions.count(region.id)) << "region " << region.id << " over the block field is on no top";
  }
  std::cout << "[ measure  ] tilted-steps: " << result.document.regions.size() << " regions in the scan, "
            << field_regions << " on the block field, " << tilted_regions << " of them tilted 10-17 deg\n";
  EXPECT_EQ(field_regions, 5);
  EXPECT_EQ(tilted_regions, 4);
}

// legged_terrain/terrain_med.pcd: a DRC field of tilted cinder blocks, same robot and sensor. The frame is
// the sensor's, pitched ~10 deg: the floor's normal is (-0.176, 0.01, 0.984), so "up" is that normal, not
// z. Sensor at (-0.029, -0.007, 0.088) (plane_seg's origin for this file).
//
// What the pictures show (levelled with --poses, cropped to the field, coloured by height): a grid of 6 x
// 6 block places, ~0.40 m apart, between x 1.4 and 3.9 m; the tops are tilted ~15 deg in alternating
// directions, some stand higher than their neighbours and shadow the next place. I counted about 26
// visible tops (16 in the three nearer columns, 9-10 in the farther ones, where some tops have few points
// and I am not sure of each); the pipeline finds 24-25 top-sized regions there (as region growing was
// being tuned), each tilted 11.6-16.2 deg from
// the floor and none spanning two tops. With the 2 cm default four to five regions spanned two tops
// (0.7-0.75 m long), the same effect as D/C on tilted-steps; the test pins the preset.

TEST(RealDataLeggedTerrain, TerrainMedTopsAreSeparateTiltedRegions) {
  const std::string relative = "legged_terrain/terrain_med.pcd";
  PLANEMAP_REQUIRE_SHARED_DATA(relative);
  PointCloud cloud = read_shared(relative);
  cloud.sensor_pose.translation() = Eigen::Vector3d(-0.028862, -0.007466, 0.087855);
  PlanarRegionPipeline pipeline(legged_terrain_config());
  const PlanarRegionResult result = pipeline.update(cloud);
  dump("terrain_med", result);
  ASSERT_FALSE(result.document.regions.empty());
  // The floor in front of the field is the largest region; its normal is the up axis.
  const PlanarRegion& floor = *std::max_element(result.document.regions.begin(), result.document.regions.end(),
                                                [](const PlanarRegion& a, const PlanarRegion& b) { return a.area < b.area; });
  const Eigen::Vector3d up(-0.176, 0.01, 0.984);
  EXPECT_LE(degrees_between(floor.normal, up), 2.0) << "floor normal " << floor.normal.transpose();
  EXPECT_GT(floor.area, 4.0);  // measured 5.4 m^2

  std::map<std::int32_t, std::vector<std::size_t>> points_of_region;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (result.labels[i] >= 0) points_of_region[result.labels[i]].push_back(i);
  // "None wider than one top": the 10-90 % extent of a region's points, along the cloud's x and y. One
  // top gives ~0.30 m (0.8 x 0.38 m), two merged tops 0.49-0.62 m (measured with the 2 cm default), a
  // top with a strip of its neighbour in between (measured: up to 0.43 m with the preset).
  int tops = 0;
  double widest = 0.0, min_tilt = 90.0, max_tilt = 0.0;
  for (const auto& region : result.document.regions) {
    const Eigen::Vector3d& c = region.centroid;
    if (region.id == floor.id || c.x() < 1.4 || c.x() > 4.0 || c.y() < -1.5 || c.y() > 1.6) continue;
    const double tilt = degrees_between(region.normal, floor.normal);
    if (tilt > 60.0) continue;  // side faces
    std::vector<double> xs, ys;
    for (const std::size_t i : points_of_region[region.id]) {
      xs.push_back(cloud.points[i].x());
      ys.push_back(cloud.points[i].y());
    }
    ASSERT_FALSE(xs.empty());
    const double extent = std::max(quantile(xs, 0.9) - quantile(xs, 0.1), quantile(ys, 0.9) - quantile(ys, 0.1));
    widest = std::max(widest, extent);
    min_tilt = std::min(min_tilt, tilt);
    max_tilt = std::max(max_tilt, tilt);
    ++tops;
    EXPECT_LE(extent, 0.47) << "region " << region.id << " spans more than one top";
    EXPECT_GE(tilt, 10.0) << "region " << region.id;  // measured 11.6 .. 16.2
    EXPECT_LE(tilt, 18.0) << "region " << region.id;
  }
  std::cout << "[ measure  ] terrain_med: " << result.document.regions.size() << " regions, floor " << floor.area
            << " m^2; " << tops << " regions on the block field, tilted " << min_tilt << " .. " << max_tilt
            << " deg from the floor, widest (10-90 %) " << widest << " m\n";
  EXPECT_GE(tops, 22);  // measured 24-25 (about 26 tops visible)
}

// ---------------------------------------------------------------------------------------------
// plane_reference/sac_plane_test.pcd: 3283 points (PCL's SAC plane test), 0.8 x 1.0 x 0.6 m, one
// dominant plane a x + b y + c z + d = 0 with (a/d, b/d, c/d) = (-0.8964, -0.5868, -1.208) within 0.1
// and more than 2000 inliers. Sensor at the origin (VIEWPOINT 0). Points are ~1.5 cm apart, so a 2 cm
// node holds 1-3 of them (few have a normal of their own; they join on distance); the 4 cm case scales
// every length of the defaults by 2 (~10 points per node).

struct PlaneReferenceCase {
  const char* name;
  double scale;          // lengths of the defaults times this
  std::int64_t min_points;  // measured 2139 (2 cm) and 2222 (4 cm); the reference asks for > 2000
};

class RealDataPlaneReference : public ::testing::TestWithParam<PlaneReferenceCase> {};

TEST_P(RealDataPlaneReference, DominantPlaneMatchesPcl) {
  const std::string relative = "plane_reference/sac_plane_test.pcd";
  PLANEMAP_REQUIRE_SHARED_DATA(relative);
  const PointCloud cloud = read_shared(relative);
  PlanarRegionConfig config;
  const double s = GetParam().scale;
  config.map.resolution *= s;
  config.map.near_miss_radius *= s;
  config.growing.search_radius *= s;
  config.growing.neighbourhood_radius *= s;
  config.hull.alpha_radius *= s;
  PlanarRegionPipeline pipeline(config);
  const PlanarRegionResult result = pipeline.update(cloud);
  dump(std::string("plane_reference_") + GetParam().name, result);
  ASSERT_FALSE(result.document.regions.empty());
  const PlanarRegion& dominant = *std::max_element(
      result.document.regions.begin(), result.document.regions.end(),
      [](const PlanarRegion& a, const PlanarRegion& b) { return a.num_points < b.num_points; });
  // normal . x = offset  <=>  a x + b y + c z + d = 0 with (a, b, c, d) = (normal, -offset).
  ASSERT_GT(std::abs(dominant.offset), 0.1);
  const Eigen::Vector3d abc_over_d = -dominant.normal / dominant.offset;
  const Eigen::Vector3d reference(-0.8964, -0.5868, -1.208);
  std::size_t within_2cm = 0;
  for (const auto& p : cloud.points)
    within_2cm += std::abs(dominant.normal.dot(p.cast<double>()) - dominant.offset) <= 0.02 ? 1 : 0;
  std::cout << "[ measure  ] " << relative << " at " << config.map.resolution << " m: " << result.document.regions.size()
            << " regions; dominant region " << dominant.id << ": " << dominant.num_points << " points, "
            << within_2cm << " cloud points within 2 cm of its plane; (a/d, b/d, c/d) = " << abc_over_d.transpose()
            << " (reference " << reference.transpose() << ", largest difference "
            << (abc_over_d - reference).cwiseAbs().maxCoeff() << ")\n";
  // The reference's tolerance is 0.1; measured differences are <= 0.023.
  EXPECT_LE((abc_over_d - reference).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_GE(dominant.num_points, GetParam().min_points);
}

INSTANTIATE_TEST_SUITE_P(Resolutions, RealDataPlaneReference,
                         ::testing::Values(PlaneReferenceCase{"defaults_2cm", 1.0, 2100},
                                           PlaneReferenceCase{"scaled_4cm", 2.0, 2150}),
                         [](const ::testing::TestParamInfo<PlaneReferenceCase>& param_info) {
                           return std::string(param_info.param.name);
                         });

}  // namespace
}  // namespace planemap
