// LAS 1.2-1.4 reading: small files written here, field by field (offsets of the LAS 1.4 R15
// specification), checked value by value; then every kind of corruption.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "io_test_util.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

/// What a test LAS file holds. Points are world coordinates; the file stores them scaled.
struct LasSpec {
  int minor = 2;
  int format = 0;
  std::size_t record_length = 0;  ///< 0: the format's own length.
  std::size_t gap = 0;            ///< Bytes between the header and the points (where VLRs go).
  std::array<double, 3> scale = {0.001, 0.001, 0.001};
  std::array<double, 3> offset = {500000.0, 4100000.0, 0.0};
  std::vector<Eigen::Vector3d> world = {{500123.456, 4100234.567, 123.456},
                                        {500100.001, 4100299.999, 101.010},
                                        {500199.999, 4100200.000, 150.500}};
  bool legacy_count = true;  ///< 1.4: also fill the legacy 32-bit count.
  std::int64_t count_override = -1;
};

constexpr std::array<std::size_t, 11> kLength = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

template <typename T>
void put(std::string& bytes, std::size_t offset, T value) {
  std::memcpy(bytes.data() + offset, &value, sizeof(T));
}

std::size_t header_size(int minor) { return minor >= 4 ? 375 : minor == 3 ? 235 : 227; }

// Point i: intensity 1000 + i, returns (i % 3) + 1 of 3, class 2 + i (+ 10 in 6-10: beyond 5 bits
// only there), GPS time 1e9 + i / 8, colour 256 * (i + 1) + channel, NIR 7 + i.
std::string point_record(const LasSpec& s, std::size_t i, std::size_t length) {
  std::string r(length, '\0');
  for (int k = 0; k < 3; ++k) {
    const double raw = std::round((s.world[i][k] - s.offset[static_cast<std::size_t>(k)]) / s.scale[static_cast<std::size_t>(k)]);
    put(r, 4 * static_cast<std::size_t>(k), static_cast<std::int32_t>(raw));
  }
  put(r, 12, static_cast<std::uint16_t>(1000 + i));
  const bool extended = s.format >= 6;
  const auto ret = static_cast<std::uint8_t>(i % 3 + 1);
  put(r, 14, static_cast<std::uint8_t>(extended ? (ret | (3 << 4)) : (ret | (3 << 3))));
  if (extended) {
    put(r, 16, static_cast<std::uint8_t>(12 + i));
  } else {
    put(r, 15, static_cast<std::uint8_t>((2 + i) | 0x20));  // bit 5: the synthetic flag, not class
  }
  const int gps = s.format >= 6 ? 22 : (s.format == 1 || s.format >= 3) ? 20 : -1;
  const int rgb = s.format == 2 ? 20 : (s.format == 3 || s.format == 5) ? 28 : (s.format == 7 || s.format == 8 || s.format == 10) ? 30 : -1;
  const int nir = (s.format == 8 || s.format == 10) ? 36 : -1;
  if (gps >= 0) put(r, static_cast<std::size_t>(gps), 1e9 + static_cast<double>(i) / 8.0);
  for (int c = 0; rgb >= 0 && c < 3; ++c) put(r, static_cast<std::size_t>(rgb + 2 * c), static_cast<std::uint16_t>(256 * (i + 1) + c));
  if (nir >= 0) put(r, static_cast<std::size_t>(nir), static_cast<std::uint16_t>(7 + i));
  return r;
}

std::string make_las(const LasSpec& s) {
  const std::size_t hs = header_size(s.minor);
  const std::size_t length = s.record_length != 0 ? s.record_length : kLength[static_cast<std::size_t>(s.format)];
  std::string h(hs + s.gap, '\0');
  h.replace(0, 4, "LASF");
  put(h, 24, static_cast<std::uint8_t>(1));
  put(h, 25, static_cast<std::uint8_t>(s.minor));
  h.replace(26, 8, "planemap");
  put(h, 94, static_cast<std::uint16_t>(hs));
  put(h, 96, static_cast<std::uint32_t>(hs + s.gap));
  put(h, 104, static_cast<std::uint8_t>(s.format));
  put(h, 105, static_cast<std::uint16_t>(length));
  const std::uint64_t count = s.count_override >= 0 ? static_cast<std::uint64_t>(s.count_override) : s.world.size();
  if (s.minor < 4 || s.legacy_count) put(h, 107, static_cast<std::uint32_t>(count));
  for (std::size_t k = 0; k < 3; ++k) {
    put(h, 131 + 8 * k, s.scale[k]);
    put(h, 155 + 8 * k, s.offset[k]);
  }
  if (s.minor >= 4) put(h, 247, static_cast<std::uint64_t>(s.world.size()));
  for (std::size_t i = 0; i < s.world.size(); ++i) h += point_record(s, i, length);
  return h;
}

using Las = test::FileTest;

std::uint16_t u16_at(const ExtraField& f, std::size_t i) {
  std::uint16_t v = 0;
  std::memcpy(&v, f.data.data() + 2 * i, 2);
  return v;
}

void expect_cloud(const LasSpec& s, const PointCloud& cloud) {
  ASSERT_EQ(cloud.size(), s.world.size());
  EXPECT_EQ(cloud.origin, Eigen::Vector3d(500123.0, 4100234.0, 123.0));  // the first point, floored
  for (std::size_t i = 0; i < s.world.size(); ++i) {
    // The file holds the world point rounded to the 1 mm scale; floats near the origin keep it.
    EXPECT_LT((cloud.world_point(i) - s.world[i]).cwiseAbs().maxCoeff(), 0.5e-3 + 1e-5) << "point " << i;
    EXPECT_EQ(cloud.intensity[i], static_cast<float>(1000 + i));
    EXPECT_EQ(cloud.label[i], static_cast<std::int32_t>(s.format >= 6 ? 12 + i : 2 + i));
    const ExtraField* ret = test::find_extra(cloud, "return_number");
    const ExtraField* num = test::find_extra(cloud, "number_of_returns");
    ASSERT_TRUE(ret != nullptr && num != nullptr);
    EXPECT_EQ(ret->data[i], i % 3 + 1);
    EXPECT_EQ(num->data[i], 3);
  }
  const ExtraField* gps = test::find_extra(cloud, "gps_time");
  EXPECT_EQ(gps != nullptr, s.format != 0 && s.format != 2);
  for (std::size_t i = 0; gps != nullptr && i < s.world.size(); ++i) {
    double t = 0.0;
    std::memcpy(&t, gps->data.data() + 8 * i, 8);
    EXPECT_EQ(t, 1e9 + static_cast<double>(i) / 8.0);
  }
  const ExtraField* blue = test::find_extra(cloud, "blue");
  EXPECT_EQ(blue != nullptr, s.format == 2 || s.format == 3 || s.format == 5 || s.format == 7 || s.format == 8 || s.format == 10);
  for (std::size_t i = 0; blue != nullptr && i < s.world.size(); ++i) EXPECT_EQ(u16_at(*blue, i), 256 * (i + 1) + 2);
  const ExtraField* nir = test::find_extra(cloud, "nir");
  EXPECT_EQ(nir != nullptr, s.format == 8 || s.format == 10);
  for (std::size_t i = 0; nir != nullptr && i < s.world.size(); ++i) EXPECT_EQ(u16_at(*nir, i), 7 + i);
}

TEST_F(Las, ReadsEveryPointFormatOf12To14Headers) {
  const std::vector<std::pair<int, int>> cases = {{2, 0}, {2, 1}, {2, 2}, {2, 3}, {3, 3}, {3, 5},
                                                  {4, 1}, {4, 6}, {4, 7}, {4, 8}, {4, 9}, {4, 10}};
  for (const auto& [minor, format] : cases) {
    LasSpec s;
    s.minor = minor;
    s.format = format;
    s.legacy_count = format < 6;  // LAS 1.4: formats 6-10 leave the legacy count 0
    const auto file = write("f" + std::to_string(minor) + "_" + std::to_string(format) + ".las", make_las(s));
    SCOPED_TRACE("LAS 1." + std::to_string(minor) + " format " + std::to_string(format));
    expect_cloud(s, read_cloud(file));
    const CloudFileInfo info = read_cloud_file_info(file);
    EXPECT_EQ(info.format, "LAS 1." + std::to_string(minor) + " point format " + std::to_string(format));
    EXPECT_EQ(info.points, 3U);
    EXPECT_EQ(info.fields.rfind("x y z intensity return_number number_of_returns classification", 0), 0U) << info.fields;
  }
}

TEST_F(Las, LongerRecordsVlrGapAndNoExtraFields) {
  LasSpec s;
  s.format = 3;
  s.record_length = 34 + 6;  // extra bytes per point (LAS 1.4 "extra bytes")
  s.gap = 54;                // a VLR's header would sit here
  const auto file = write("long.las", make_las(s));
  expect_cloud(s, read_cloud(file));
  ReadOptions options;
  options.keep_extra_fields = false;
  const PointCloud bare = read_cloud(file, options);
  EXPECT_TRUE(bare.extra_fields.empty());
  EXPECT_EQ(bare.label.size(), 3U);
}

// read_cloud must throw InputError "FILE: ..." containing @p part.
::testing::AssertionResult fails_with(const std::filesystem::path& file, const std::string& part) {
  try {
    const PointCloud cloud = read_cloud(file);
    return ::testing::AssertionFailure() << "read " << cloud.size() << " points instead of throwing";
  } catch (const InputError& e) {
    const std::string message = e.what();
    if (message.rfind(file.string() + ": ", 0) != 0) return ::testing::AssertionFailure() << "no file: " << message;
    if (message.find(part) == std::string::npos) return ::testing::AssertionFailure() << "lacks '" << part << "': " << message;
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "not an InputError: " << e.what();
  }
}

TEST_F(Las, TruncatedAtEveryHeaderFieldBoundary) {
  // Field starts of the public header block (LAS 1.4 Table 3), then its end.
  const std::vector<std::size_t> boundaries = {0,   4,   6,   8,   12,  14,  16,  24,  25,  26,  58,  90,  92,  94,
                                               96,  100, 104, 105, 107, 111, 131, 139, 147, 155, 163, 171, 179, 187,
                                               195, 203, 211, 219, 227, 235, 243, 247, 255, 375};
  for (const int minor : {2, 3, 4}) {
    LasSpec s;
    s.minor = minor;
    const std::string bytes = make_las(s);
    for (const std::size_t b : boundaries) {
      if (b >= header_size(minor)) continue;
      for (const std::size_t cut : {b, b + 1}) {
        const auto file = write("cut.las", bytes.substr(0, cut));
        const char* expected = cut < 4 ? "signature" : cut < 96 ? "truncated LAS header" : "truncated";
        EXPECT_TRUE(fails_with(file, expected)) << "LAS 1." << minor << " cut at byte " << cut;
        EXPECT_THROW((void)read_cloud_file_info(file), InputError) << "LAS 1." << minor << " cut at byte " << cut;
      }
    }
  }
}

TEST_F(Las, TruncatedPointData) {
  LasSpec s;
  s.format = 1;
  const std::string bytes = make_las(s);
  EXPECT_TRUE(fails_with(write("a.las", bytes.substr(0, bytes.size() - 1)),
                         "truncated point data: expected 84 bytes (3 points x 28) from byte 227, file has 310 bytes"));
  s.count_override = 4;  // the header promises a point that is not there
  EXPECT_TRUE(fails_with(write("b.las", make_las(s)), "truncated point data"));
}

TEST_F(Las, BadHeaders) {
  LasSpec s;
  std::string bytes = make_las(s);
  bytes[0] = 'X';
  EXPECT_TRUE(fails_with(write("sig.las", bytes), "not a LAS file: it does not start with the signature 'LASF'"));
  bytes = make_las(s);
  bytes[24] = 2;
  EXPECT_TRUE(fails_with(write("ver.las", bytes), "unsupported LAS version 2.2"));
  bytes = make_las(s);
  put(bytes, 94, static_cast<std::uint16_t>(200));
  EXPECT_TRUE(fails_with(write("hs.las", bytes), "header size 200 is smaller than the 227 bytes of a LAS 1.2 header"));
  bytes = make_las(s);
  put(bytes, 96, static_cast<std::uint32_t>(100));
  EXPECT_TRUE(fails_with(write("off.las", bytes), "offset to point data 100 lies inside the 227-byte header"));
  bytes = make_las(s);
  put(bytes, 104, static_cast<std::uint8_t>(11));
  EXPECT_TRUE(fails_with(write("fmt.las", bytes), "unknown LAS point data record format 11"));
  bytes = make_las(s);
  put(bytes, 105, static_cast<std::uint16_t>(19));
  EXPECT_TRUE(fails_with(write("len.las", bytes), "point data record length 19 is smaller than the 20 bytes of point format 0"));
  bytes = make_las(s);
  put(bytes, 131, 0.0);
  EXPECT_TRUE(fails_with(write("scale.las", bytes), "x scale factor"));
}

// Found by fuzz/fuzz_las: a finite scale and offset whose product with the stored integer leaves
// double range (or float range around the first point) gave Inf coordinates.
TEST_F(Las, CoordinatesOutOfRangeAreRefused) {
  LasSpec s;
  s.scale = {1e300, 0.001, 0.001};
  s.offset = {0.0, 4100000.0, 0.0};
  s.world = {{0.0, 4100234.567, 123.456}, {0.0, 4100299.999, 101.010}};  // X stored as 0 for both
  std::string bytes = make_las(s);
  const std::size_t second_x = header_size(s.minor) + kLength[0];
  put(bytes, second_x, std::int32_t{1000});  // 1e303: finite, but 1e303 m from the first point
  EXPECT_TRUE(fails_with(write("far.las", bytes), "too far from the first point for float coordinates"));
  put(bytes, second_x, std::numeric_limits<std::int32_t>::max());  // 2.1e309: beyond double
  EXPECT_TRUE(fails_with(write("inf.las", bytes), "point 1: x = x * scale + offset is inf, not a finite coordinate"));
}

TEST_F(Las, CountMismatchIn14) {
  LasSpec s;
  s.minor = 4;
  s.format = 1;
  s.count_override = 2;  // legacy count 2, 64-bit count 3
  EXPECT_TRUE(fails_with(write("count.las", make_las(s)),
                         "point count mismatch: legacy number of point records 2 != number of point records 3"));
}

TEST_F(Las, LazIsNotSupported) {
  LasSpec s;
  std::string bytes = make_las(s);
  put(bytes, 104, static_cast<std::uint8_t>(0x80 | 3));  // LASzip's compressed-format bit
  EXPECT_TRUE(fails_with(write("compressed.las", bytes), "is LAZ (compressed LAS"));
  EXPECT_TRUE(fails_with(write("scan.laz", make_las(s)), "which planemap does not read: decompress it first"));
  EXPECT_THROW((void)read_cloud_file_info(dir_ / "scan.laz"), InputError);
}

TEST_F(Las, EmptyFileOfZeroPointsAndNoWriter) {
  LasSpec s;
  s.minor = 4;
  s.format = 6;
  s.world.clear();
  const PointCloud cloud = read_cloud(write("empty.las", make_las(s)));
  EXPECT_TRUE(cloud.empty());
  EXPECT_EQ(cloud.origin, Eigen::Vector3d::Zero());
  EXPECT_THROW(write_cloud(dir_ / "out.las", cloud), InvalidArgument);
}

}  // namespace
}  // namespace planemap
