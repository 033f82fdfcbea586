// Every real recording in ../shared/data loads, with the counts its header states and the facts its
// README gives. Skipped with a clear message when ../shared is absent (a plain clone).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include <sys/resource.h>

#include "io_test_util.hpp"
#include "planemap/io.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

std::filesystem::path data(const std::string& relative) { return test::shared_data_dir() / relative; }

// POINTS / WIDTH / HEIGHT as the header text says, read here independently of the library.
std::uint64_t header_value(const std::filesystem::path& file, const std::string& key) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  while (std::getline(in, line) && line.rfind("DATA", 0) != 0) {
    if (line.rfind(key + " ", 0) == 0) return std::stoull(line.substr(key.size() + 1));
  }
  ADD_FAILURE() << file << " has no " << key << " line";
  return 0;
}

struct PcdFile {
  const char* path;
  bool organized;
};

class SharedPcd : public ::testing::TestWithParam<PcdFile> {};

TEST_P(SharedPcd, LoadsWithTheHeadersCounts) {
  PLANEMAP_REQUIRE_SHARED_DATA(GetParam().path);
  const auto file = data(GetParam().path);
  const PointCloud cloud = read_cloud(file);
  EXPECT_EQ(cloud.size(), header_value(file, "POINTS"));
  EXPECT_EQ(cloud.width, header_value(file, "WIDTH"));
  EXPECT_EQ(cloud.is_organized(), GetParam().organized);
  EXPECT_NO_THROW(cloud.check_consistent());
  EXPECT_GT(cloud.count_finite(), cloud.size() / 2);
  const CloudFileInfo info = read_cloud_file_info(file);
  EXPECT_EQ(info.points, cloud.size());
  EXPECT_EQ(info.format.rfind("PCD ", 0), 0U) << info.format;
}

const PcdFile kPcdFiles[] = {
    {"kinect/test0.pcd", true},
    {"kinect/learn0.pcd", true},
    {"airborne/samp11-utm.pcd", false},
    {"airborne/samp11-utm-ground.pcd", false},
    {"airborne/samp12-utm.pcd", false},
    {"airborne/samp12-utm-ground.pcd", false},
    {"airborne/samp21-utm.pcd", false},
    {"airborne/samp21-utm-ground.pcd", false},
    {"plane_reference/sac_plane_test.pcd", false},
    {"scan_pair/251370668.pcd", false},
    {"scan_pair/251371071.pcd", false},
    {"legged_terrain/tilted-steps.pcd", false},
    {"legged_terrain/terrain_med.pcd", false},
};

INSTANTIATE_TEST_SUITE_P(AllFiles, SharedPcd, ::testing::ValuesIn(kPcdFiles),
                         [](const ::testing::TestParamInfo<PcdFile>& p) {
                           std::string name = p.param.path;
                           std::replace_if(
                               name.begin(), name.end(),
                               [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
                           return name;
                         });

TEST(SharedKinect, OrganizedWithNaNsLabelsAndRgba) {
  PLANEMAP_REQUIRE_SHARED_DATA("kinect/test0.pcd");
  const PointCloud cloud = read_cloud(data("kinect/test0.pcd"));
  EXPECT_EQ(cloud.width, 640U);
  EXPECT_EQ(cloud.height, 480U);
  ASSERT_TRUE(cloud.has_label());
  EXPECT_LT(cloud.count_finite(), cloud.size()) << "a Kinect frame has pixels without a return";
  std::size_t nan_points = 0;
  std::set<std::int32_t> labels;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    labels.insert(cloud.label[i]);
    if (cloud.points[i].allFinite()) continue;
    ++nan_points;
    EXPECT_EQ(cloud.label[i], 0) << "README: label 0 is every NaN point (point " << i << ")";
  }
  EXPECT_GT(nan_points, 0U);
  EXPECT_TRUE(std::any_of(labels.begin(), labels.end(), [](std::int32_t l) { return l >= 1 && l <= 9; }))
      << "the supporting table (labels 1-9) must be present";
  const ExtraField* rgba = test::find_extra(cloud, "rgba");
  ASSERT_NE(rgba, nullptr);
  EXPECT_EQ(rgba->type, 'U');
  EXPECT_EQ(rgba->size, 4);
  EXPECT_EQ(rgba->data.size(), cloud.size() * 4);
  EXPECT_TRUE(cloud.origin.isZero(0.0));
  const CloudFileInfo info = read_cloud_file_info(data("kinect/test0.pcd"));
  EXPECT_EQ(info.format, "PCD binary_compressed");
  EXPECT_EQ(info.fields, "label x y z rgba");
  EXPECT_EQ(info.types, "U4 F4 F4 F4 U4");
  EXPECT_EQ(info.width, 640U);
  EXPECT_EQ(info.height, 480U);
}

TEST(SharedAirborne, UtmCoordinatesAreRecentredExactly) {
  PLANEMAP_REQUIRE_SHARED_DATA("airborne/samp11-utm.pcd");
  const PointCloud cloud = read_cloud(data("airborne/samp11-utm.pcd"));
  EXPECT_GT(cloud.origin.head<2>().cwiseAbs().minCoeff(), 1e4) << "UTM easting/northing must go into the origin";
  EXPECT_EQ(cloud.origin, cloud.origin.array().floor().matrix()) << "the origin is whole metres";
  const Bounds bounds = compute_bounds(cloud);
  EXPECT_LT(bounds.max.cwiseAbs().maxCoeff(), 1e4f);
  EXPECT_LT(bounds.min.cwiseAbs().maxCoeff(), 1e4f);
}

// The raw float values, as PCL decodes the LZF file into ascii, must be our world points exactly.
TEST(SharedAirborne, WorldPointsMatchPclsDecodingOfTheRawFloats) {
  PLANEMAP_REQUIRE_SHARED_DATA("airborne/samp21-utm.pcd");
  if (!test::have_tool("/usr/bin/pcl_convert_pcd_ascii_binary")) GTEST_SKIP() << "pcl-tools are not installed";
  test::ScratchDir dir;
  ASSERT_EQ(test::run_command("/usr/bin/pcl_convert_pcd_ascii_binary '" + data("airborne/samp21-utm.pcd").string() +
                                  "' '" + (dir / "ascii.pcd").string() + "' 0 12",
                              dir / "log"),
            0)
      << test::read_file(dir / "log");
  const PointCloud cloud = read_cloud(data("airborne/samp21-utm.pcd"));
  std::istringstream text(test::read_file(dir / "ascii.pcd"));
  std::string line;
  while (std::getline(text, line) && line.rfind("DATA", 0) != 0) {
  }
  std::size_t i = 0;
  for (; std::getline(text, line) && i < cloud.size(); ++i) {
    float raw[3];
    ASSERT_EQ(std::sscanf(line.c_str(), "%f %f %f", &raw[0], &raw[1], &raw[2]), 3) << line;
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(cloud.world_point(i)[k], static_cast<double>(raw[k])) << "point " << i << " axis " << k;
    }
  }
  EXPECT_EQ(i, cloud.size());
}

TEST(SharedPlaneReference, AsciiWithNormalsAsExtraFields) {
  PLANEMAP_REQUIRE_SHARED_DATA("plane_reference/sac_plane_test.pcd");
  const PointCloud cloud = read_cloud(data("plane_reference/sac_plane_test.pcd"));
  ASSERT_EQ(cloud.size(), 3283U);
  // The first data line of the file: "1.068 0.094720997 -0.016231 -0.33680952 ...".
  EXPECT_EQ(cloud.points[0], Eigen::Vector3f(1.068f, 0.094720997f, -0.016231f));
  for (const char* name : {"normal_x", "normal_y", "normal_z", "curvature"}) {
    const ExtraField* f = test::find_extra(cloud, name);
    ASSERT_NE(f, nullptr) << name;
    EXPECT_EQ(f->type, 'F');
    EXPECT_EQ(f->data.size(), cloud.size() * 4);
  }
  float first_normal_x = 0.0f;
  std::memcpy(&first_normal_x, test::find_extra(cloud, "normal_x")->data.data(), 4);
  EXPECT_EQ(first_normal_x, -0.33680952f);
  std::size_t unit = 0;  // the file has 15 "nan" normals (points whose neighbourhood was too small)
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    float n[3];
    for (int k = 0; k < 3; ++k) {
      std::memcpy(&n[k], test::find_extra(cloud, std::string("normal_") + "xyz"[k])->data.data() + 4 * i, 4);
    }
    const float norm = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (std::isnan(norm)) continue;
    ASSERT_NEAR(norm, 1.0f, 1e-3f) << "normal of point " << i;
    ++unit;
  }
  EXPECT_EQ(unit, cloud.size() - 15);
  EXPECT_EQ(read_cloud_file_info(data("plane_reference/sac_plane_test.pcd")).format, "PCD ascii");
}

TEST(SharedScanPair, BinaryWithIntensity) {
  PLANEMAP_REQUIRE_SHARED_DATA("scan_pair/251370668.pcd");
  const PointCloud cloud = read_cloud(data("scan_pair/251370668.pcd"));
  EXPECT_EQ(cloud.size(), 69088U);
  EXPECT_EQ(cloud.intensity.size(), cloud.size());
  EXPECT_TRUE(cloud.extra_fields.empty());
  EXPECT_TRUE(cloud.sensor_pose.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(SharedLeggedTerrain, OldVersionHeaderWithoutViewpoint) {
  PLANEMAP_REQUIRE_SHARED_DATA("legged_terrain/tilted-steps.pcd");
  const PointCloud cloud = read_cloud(data("legged_terrain/tilted-steps.pcd"));
  EXPECT_EQ(cloud.size(), 181648U);
  EXPECT_FALSE(cloud.has_intensity());
  EXPECT_EQ(cloud.count_finite(), cloud.size());
  EXPECT_TRUE(cloud.sensor_pose.isApprox(Eigen::Isometry3d::Identity()));
}

class SharedKitti : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedKitti, LoadsOnePointPer16Bytes) {
  const std::string relative = std::string("kitti/") + GetParam();
  PLANEMAP_REQUIRE_SHARED_DATA(relative);
  const auto file = data(relative);
  const PointCloud cloud = read_cloud(file);
  ASSERT_EQ(cloud.size(), std::filesystem::file_size(file) / 16);
  EXPECT_GT(cloud.size(), 120000U);
  EXPECT_EQ(cloud.count_finite(), cloud.size());
  const auto [lo, hi] = std::minmax_element(cloud.intensity.begin(), cloud.intensity.end());
  EXPECT_GE(*lo, 0.0f);
  EXPECT_LE(*hi, 1.0f) << "KITTI reflectance is in [0, 1]";
  // The first record, read here byte by byte.
  const std::string head = test::read_file(file).substr(0, 16);
  float raw[4];
  std::memcpy(raw, head.data(), 16);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3f(raw[0], raw[1], raw[2]));
  EXPECT_EQ(cloud.intensity[0], raw[3]);
}

INSTANTIATE_TEST_SUITE_P(AllScans, SharedKitti,
                         ::testing::Values("000000.bin", "000001.bin", "000002.bin", "000003.bin", "000004.bin",
                                           "000005.bin"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return "scan_" + std::string(p.param).substr(0, 6);
                         });

}  // namespace
}  // namespace planemap
