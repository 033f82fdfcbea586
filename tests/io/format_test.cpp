// What each reader understands beyond a plain round trip: field order, padding, aliases, types,
// other PLY elements and list properties, text layouts; and the file info for `planemap info`.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "io_test_util.hpp"
#include "pcd_text.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

using test::float_bytes;
using test::PcdHeaderText;

using Formats = test::FileTest;

TEST(FormatFromExtension, KnownExtensionsAnyCase) {
  EXPECT_EQ(format_from_extension("a/b.pcd"), CloudFormat::kPcd);
  EXPECT_EQ(format_from_extension("B.PCD"), CloudFormat::kPcd);
  EXPECT_EQ(format_from_extension("c.ply"), CloudFormat::kPly);
  EXPECT_EQ(format_from_extension("000000.bin"), CloudFormat::kKittiBin);
  EXPECT_EQ(format_from_extension("d.xyz"), CloudFormat::kXyz);
  EXPECT_EQ(format_from_extension("d.txt"), CloudFormat::kXyz);
  EXPECT_EQ(format_from_extension("d.CSV"), CloudFormat::kXyz);
  EXPECT_EQ(format_from_extension("e.las"), CloudFormat::kLas);
  EXPECT_EQ(format_from_extension("e.LAZ"), CloudFormat::kLas);  // read_cloud refuses it with a clear message
  EXPECT_THROW((void)format_from_extension("e.e57"), InvalidArgument);
  EXPECT_THROW((void)format_from_extension("noextension"), InvalidArgument);
}

TEST_F(Formats, ExplicitFormatOverridesTheExtension) {
  const auto file = write("scan.dat", float_bytes({1, 2, 3, 0.5f}));
  ReadOptions options;
  options.format = CloudFormat::kKittiBin;
  const PointCloud cloud = read_cloud(file, options);
  ASSERT_EQ(cloud.size(), 1U);
  EXPECT_EQ(cloud.intensity[0], 0.5f);
}

// Fields in any order, with padding, aliases, integer types and multi-element extras.
TEST_F(Formats, PcdAnyFieldOrderPaddingAndAliases) {
  PcdHeaderText h;
  h.fields = "_ i z ring y normal x t label";
  h.size = "4 2 4 1 8 4 4 4 2";
  h.type = "U U F U F F F U I";
  h.count = "1 1 1 1 1 3 1 1 1";
  h.width = "1";
  h.points = "1";
  const std::string point = test::bytes_of(std::uint32_t{0xdeadbeef}) + test::bytes_of(std::uint16_t{300}) +
                            test::bytes_of(3.0f) + test::bytes_of(std::uint8_t{63}) + test::bytes_of(2.0) +
                            float_bytes({0.0f, 0.6f, 0.8f}) + test::bytes_of(1.0f) +
                            test::bytes_of(std::uint32_t{2500000}) + test::bytes_of(std::int16_t{-7});
  const PointCloud cloud = read_cloud(write("c.pcd", h.str() + point));
  ASSERT_EQ(cloud.size(), 1U);
  // y is double-typed, so the cloud is re-centred on the floored first point.
  EXPECT_EQ(cloud.world_point(0), Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(cloud.origin, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(cloud.intensity, std::vector<float>{300.0f});
  EXPECT_EQ(cloud.ring, std::vector<std::uint16_t>{63});
  ASSERT_EQ(cloud.time.size(), 1U);
  EXPECT_FLOAT_EQ(cloud.time[0], 2.5e-3f) << "integer time is nanoseconds";
  EXPECT_EQ(cloud.label, std::vector<std::int32_t>{-7});
  ASSERT_EQ(cloud.extra_fields.size(), 1U) << "padding is skipped, normal is kept";
  EXPECT_EQ(cloud.extra_fields[0].name, "normal");
  EXPECT_EQ(cloud.extra_fields[0].count, 3);
  EXPECT_EQ(cloud.extra_fields[0].data.size(), 12U);
}

TEST_F(Formats, PcdViewpointBecomesTheSensorPoseRelativeToTheOrigin) {
  PcdHeaderText h;
  h.viewpoint = "4500010 2 3 0.7071067811865476 0 0 0.7071067811865476";
  const auto file = write("c.pcd", h.str() + float_bytes({4500000.5f, 0, 0, 4500001.5f, 0, 0}));
  const PointCloud cloud = read_cloud(file);
  EXPECT_EQ(cloud.origin, Eigen::Vector3d(4500000.0, 0.0, 0.0));
  EXPECT_TRUE(cloud.sensor_origin().isApprox(Eigen::Vector3d(10, 2, 3), 1e-12));
  EXPECT_TRUE((cloud.sensor_pose.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_EQ(cloud.points[1], Eigen::Vector3f(1.5f, 0, 0));
}

TEST_F(Formats, PcdOrganizedAsciiWithNaNAndComments) {
  PcdHeaderText h;
  h.data = "ascii";
  h.width = "2";
  h.height = "2";
  h.points = "4";
  const PointCloud cloud =
      read_cloud(write("c.pcd", "# made by hand\n" + h.str() + "1 2 3\r\nnan nan nan\n\n4 5 6\nNaN 0 0\n"));
  EXPECT_EQ(cloud.width, 2U);
  EXPECT_EQ(cloud.height, 2U);
  EXPECT_EQ(cloud.count_finite(), 2U);
  EXPECT_EQ(cloud.points[2], Eigen::Vector3f(4, 5, 6));
}

TEST_F(Formats, PcdOldHeaderWithoutWidthHeightOrCount) {
  const PointCloud cloud = read_cloud(
      write("c.pcd", "VERSION .5\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n"));
  EXPECT_EQ(cloud.size(), 2U);
  EXPECT_EQ(cloud.width, 2U);
  EXPECT_EQ(cloud.height, 1U);
}

TEST_F(Formats, LargeFloatCoordinatesAreRecentredOnlyWhenLarge) {
  const PointCloud small = read_cloud(write("s.bin", float_bytes({9999, 2, 3, 0})));
  EXPECT_TRUE(small.origin.isZero(0.0));
  const PointCloud large = read_cloud(write("l.bin", float_bytes({10001.25f, 2, 3, 0, -20000.5f, 1, 1, 0})));
  EXPECT_EQ(large.origin, Eigen::Vector3d(10001, 2, 3));
  EXPECT_EQ(large.world_point(1), Eigen::Vector3d(-20000.5, 1, 1));
  EXPECT_EQ(large.points[0], Eigen::Vector3f(0.25f, 0, 0));
}

// PLY: an element before the vertices, a list property inside them, faces after; big endian.
std::string swapped(std::string bytes) {
  for (std::size_t i = 0; i + 4 <= bytes.size(); i += 4) {
    std::swap(bytes[i], bytes[i + 3]);
    std::swap(bytes[i + 1], bytes[i + 2]);
  }
  return bytes;
}

TEST_F(Formats, PlySkipsOtherElementsAndListProperties) {
  const std::string head =
      "ply\nformat binary_big_endian 1.0\ncomment from a scanner\nobj_info scanner model\n"
      "element camera 1\nproperty float view_px\n"
      "element vertex 2\nproperty float x\nproperty float y\nproperty list uchar int neighbours\nproperty float z\n"
      "property float scalar_intensity\nproperty uchar red\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string camera = swapped(float_bytes({9.0f}));
  const std::string v0 = swapped(float_bytes({1, 2})) + std::string(1, '\x01') + swapped(test::bytes_of(7)) +
                         swapped(float_bytes({3, 0.5f})) + std::string(1, '\xc8');
  const std::string v1 =
      swapped(float_bytes({4, 5})) + std::string(1, '\x00') + swapped(float_bytes({6, 0.25f})) + std::string(1, '\x10');
  const std::string face = std::string(1, '\x02') + swapped(test::bytes_of(0)) + swapped(test::bytes_of(1));
  const PointCloud cloud = read_cloud(write("c.ply", head + camera + v0 + v1 + face));
  ASSERT_EQ(cloud.size(), 2U);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(cloud.points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(cloud.intensity, (std::vector<float>{0.5f, 0.25f}));
  const ExtraField* red = test::find_extra(cloud, "red");
  ASSERT_NE(red, nullptr);
  EXPECT_EQ(red->type, 'U');
  EXPECT_EQ(red->size, 1);
  EXPECT_EQ(red->data, (std::vector<std::uint8_t>{200, 16}));
  const CloudFileInfo info = read_cloud_file_info(dir_ / "c.ply");
  EXPECT_EQ(info.format, "PLY binary_big_endian");
  EXPECT_EQ(info.fields, "x y neighbours z scalar_intensity red");
  EXPECT_EQ(info.types, "F4 F4 list F4 F4 U1");
  EXPECT_EQ(info.points, 2U);
}

TEST_F(Formats, PlyAsciiWithFacesAndCrLf) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\n"
      "element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
      "4500000.25 5300000.5 10\r\n4500001.25 5300000.5 10\r\n4500000.25 5300001.5 10.125\r\n3 0 1 2\r\n";
  const PointCloud cloud = read_cloud(write("c.ply", text));
  ASSERT_EQ(cloud.size(), 3U);
  EXPECT_EQ(cloud.origin, Eigen::Vector3d(4500000, 5300000, 10));
  EXPECT_EQ(cloud.world_point(2), Eigen::Vector3d(4500000.25, 5300001.5, 10.125));
}

TEST_F(Formats, PlyRangeGridThatIsNotTheVertexCountStaysUnorganized) {
  const std::string text =
      "ply\nformat ascii 1.0\nobj_info num_cols 4\nobj_info num_rows 3\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n1 2 3\n4 5 6\n";
  const PointCloud cloud = read_cloud(write("c.ply", text));
  EXPECT_EQ(cloud.width, 2U);
  EXPECT_EQ(cloud.height, 1U);
}

TEST_F(Formats, XyzSeparatorsCommentsAndHeader) {
  const PointCloud plain = read_cloud(write("a.xyz", "# x y z i\n1 2 3 0.5\n\n4\t5\t6\t0.25 # trailing\r\n"));
  ASSERT_EQ(plain.size(), 2U);
  EXPECT_EQ(plain.points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(plain.intensity, (std::vector<float>{0.5f, 0.25f}));
  const PointCloud csv =
      read_cloud(write("b.csv", "\"X\",\"Y\",\"Z\",\"label\",\"red\"\n1,2,3,7,255\n4, 5, 6, -1, 0\n"));
  ASSERT_EQ(csv.size(), 2U);
  EXPECT_EQ(csv.label, (std::vector<std::int32_t>{7, -1}));
  const ExtraField* red = test::find_extra(csv, "red");
  ASSERT_NE(red, nullptr);
  double second = 0.0;
  std::memcpy(&second, red->data.data() + 8, 8);
  EXPECT_EQ(second, 0.0);
  const PointCloud extra = read_cloud(write("c.txt", "1 2 3 4 5\n"));
  EXPECT_NE(test::find_extra(extra, "column_5"), nullptr);
}

TEST_F(Formats, XyzRecentresLargeCoordinatesFromDoubleText) {
  const PointCloud cloud = read_cloud(write("c.xyz", "4512345.678 5301234.125 250.5\n4512346.678 5301234.125 250.5\n"));
  EXPECT_EQ(cloud.origin, Eigen::Vector3d(4512345, 5301234, 250));
  EXPECT_NEAR(cloud.world_point(1).x(), 4512346.678, 1e-6);
  EXPECT_NEAR(cloud.world_point(0).y(), 5301234.125, 1e-9);
}

TEST_F(Formats, FileInfoForEveryFormat) {
  PointCloud cloud = test::make_organized_cloud(4, 3);
  write_cloud(dir_ / "c.pcd", cloud);
  const CloudFileInfo pcd = read_cloud_file_info(dir_ / "c.pcd");
  EXPECT_EQ(pcd.format, "PCD binary");
  EXPECT_EQ(pcd.fields, "x y z intensity label");
  EXPECT_EQ(pcd.types, "F4 F4 F4 F4 U4");
  EXPECT_EQ(pcd.points, 12U);
  EXPECT_EQ(pcd.width, 4U);
  EXPECT_EQ(pcd.height, 3U);
  WriteOptions ascii;
  ascii.ply_encoding = PlyEncoding::kAscii;
  write_cloud(dir_ / "c.ply", cloud, ascii);
  const CloudFileInfo ply = read_cloud_file_info(dir_ / "c.ply");
  EXPECT_EQ(ply.format, "PLY ascii");
  EXPECT_EQ(ply.types, "F4 F4 F4 F4 U4");
  EXPECT_EQ(ply.height, 3U);
  write_cloud(dir_ / "c.bin", cloud);
  const CloudFileInfo bin = read_cloud_file_info(dir_ / "c.bin");
  EXPECT_EQ(bin.format, "KITTI bin");
  EXPECT_EQ(bin.points, 12U);
  write_cloud(dir_ / "c.xyz", cloud);
  const CloudFileInfo xyz = read_cloud_file_info(dir_ / "c.xyz");
  EXPECT_EQ(xyz.format, "XYZ text");
  EXPECT_EQ(xyz.fields, "x y z intensity label");
  EXPECT_EQ(xyz.points, 12U);
}

}  // namespace
}  // namespace planemap
