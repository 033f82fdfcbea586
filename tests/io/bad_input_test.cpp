// Bad input never crashes and never yields a partial cloud: it is an InputError whose message names
// the file and the problem.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "io_test_util.hpp"
#include "pcd_text.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

using test::float_bytes;
using test::PcdHeaderText;

// read_cloud must throw InputError for @p file, "FILE: ..." containing every one of @p parts.
::testing::AssertionResult fails_with(const std::filesystem::path& file, const std::vector<std::string>& parts,
                                      const ReadOptions& options = {}) {
  try {
    const PointCloud cloud = read_cloud(file, options);
    return ::testing::AssertionFailure() << "read_cloud returned " << cloud.size() << " points instead of throwing";
  } catch (const InputError& e) {
    const std::string message = e.what();
    if (message.rfind(file.string() + ": ", 0) != 0) {
      return ::testing::AssertionFailure() << "message does not start with the file: " << message;
    }
    if (e.file() != file) return ::testing::AssertionFailure() << "InputError::file() is " << e.file();
    for (const auto& part : parts) {
      if (message.find(part) == std::string::npos) {
        return ::testing::AssertionFailure() << "message lacks '" << part << "': " << message;
      }
    }
    return ::testing::AssertionSuccess() << message;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw something other than InputError: " << e.what();
  }
}

using BadInput = test::FileTest;

// ---- any format ----

TEST_F(BadInput, MissingFileInEveryFormat) {
  for (const char* name : {"none.pcd", "none.ply", "none.bin", "none.xyz"}) {
    EXPECT_TRUE(fails_with(dir_ / name, {"file does not exist"})) << name;
    EXPECT_THROW((void)read_cloud_file_info(dir_ / name), InputError) << name;
  }
}

TEST_F(BadInput, DirectoryIsNotACloud) {
  std::filesystem::create_directory(dir_ / "cloud.pcd");
  EXPECT_TRUE(fails_with(dir_ / "cloud.pcd", {"is a directory"}));
}

TEST_F(BadInput, UnknownExtensionIsInvalidArgument) {
  EXPECT_THROW((void)read_cloud(write("cloud.e57", "x")), InvalidArgument);
}

// ---- PCD header ----

TEST_F(BadInput, PcdPointsNotWidthTimesHeight) {
  PcdHeaderText h;
  h.width = "2";
  h.height = "2";
  h.points = "5";
  EXPECT_TRUE(fails_with(write("c.pcd", h.str()), {"POINTS 5 != WIDTH 2 x HEIGHT 2"}));
}

TEST_F(BadInput, PcdUnknownTypeSizeCombinations) {
  const std::pair<const char*, const char*> cases[] = {{"F F F", "4 4 2"}, {"F F X", "4 4 4"}, {"F F U", "4 4 3"}};
  for (const auto& [type, size] : cases) {
    PcdHeaderText h;
    h.type = type;
    h.size = size;
    EXPECT_TRUE(fails_with(write("c.pcd", h.str() + float_bytes({0, 0, 0, 0, 0, 0})),
                           {"field 'z'", "unknown TYPE/SIZE combination"}))
        << type << " / " << size;
  }
}

TEST_F(BadInput, PcdListLengthsDisagreeWithFields) {
  PcdHeaderText h;
  h.size = "4 4";
  EXPECT_TRUE(fails_with(write("c.pcd", h.str()), {"SIZE has 2 values for 3 FIELDS"}));
  PcdHeaderText c;
  c.count = "1 1 1 1";
  EXPECT_TRUE(fails_with(write("c.pcd", c.str()), {"COUNT has 4 values for 3 FIELDS"}));
}

TEST_F(BadInput, PcdUnknownDataKind) {
  PcdHeaderText h;
  h.data = "binary_lz4";
  EXPECT_TRUE(fails_with(write("c.pcd", h.str()), {"unknown DATA kind 'binary_lz4'"}));
}

TEST_F(BadInput, PcdHeaderWithoutData) {
  PcdHeaderText h;
  h.data.clear();
  EXPECT_TRUE(fails_with(write("c.pcd", h.str()), {"has no DATA line"}));
  EXPECT_TRUE(fails_with(write("empty.pcd", ""), {"has no DATA line"}));
}

TEST_F(BadInput, PcdUnknownHeaderLine) {
  EXPECT_TRUE(fails_with(write("c.pcd", "ply\nformat ascii 1.0\n"), {"unknown PCD header line 1: 'ply'"}));
}

TEST_F(BadInput, PcdWithoutXyz) {
  PcdHeaderText h;
  h.fields = "a b c";
  EXPECT_TRUE(fails_with(write("c.pcd", h.str()), {"has no x, y and z fields (fields: a b c)"}));
}

TEST_F(BadInput, PcdNonNumericAndAbsurdHeaderNumbers) {
  PcdHeaderText text;
  text.width = "two";
  EXPECT_TRUE(fails_with(write("c.pcd", text.str()), {"WIDTH 'two' is not a whole number"}));
  PcdHeaderText wide;
  wide.width = "99999999999";
  wide.points.clear();
  EXPECT_TRUE(fails_with(write("c.pcd", wide.str()), {"WIDTH 99999999999 is absurd"}));
  PcdHeaderText count;
  count.count = "1 1 1000000000";
  EXPECT_TRUE(fails_with(write("c.pcd", count.str()), {"COUNT of field 'z'", "is absurd"}));
}

TEST_F(BadInput, PcdBadViewpoint) {
  PcdHeaderText six;
  six.viewpoint = "0 0 0 1 0 0";
  EXPECT_TRUE(fails_with(write("c.pcd", six.str() + float_bytes({0, 0, 0, 0, 0, 0})), {"VIEWPOINT has 6 values"}));
  PcdHeaderText zero;
  zero.viewpoint = "0 0 0 0 0 0 0";
  EXPECT_TRUE(fails_with(write("c.pcd", zero.str() + float_bytes({0, 0, 0, 0, 0, 0})), {"VIEWPOINT quaternion"}));
}

// ---- PCD binary ----

TEST_F(BadInput, PcdBinaryTruncated) {
  PcdHeaderText h;
  h.width = "3";
  h.points = "3";
  EXPECT_TRUE(fails_with(write("c.pcd", h.str() + float_bytes({1, 2, 3, 4, 5, 6})),
                         {"expected 36 bytes of point data (3 points x 12 bytes), file has 24"}));
}

TEST_F(BadInput, PcdHeaderDeclaresFewerPointsThanTheData) {
  PcdHeaderText h;
  h.width = "1";
  h.points = "1";
  EXPECT_TRUE(fails_with(write("c.pcd", h.str() + float_bytes({1, 2, 3, 4, 5, 6})),
                         {"12 bytes of data after the 1 points its header declares"}));
}

TEST_F(BadInput, PcdZeroPaddingAfterTheDataIsAccepted) {
  // PCL pads binary files with zeros to a page boundary.
  const auto file = write("c.pcd", PcdHeaderText{}.str() + float_bytes({1, 2, 3, 4, 5, 6}) + std::string(4000, '\0'));
  const PointCloud cloud = read_cloud(file);
  ASSERT_EQ(cloud.size(), 2U);
  EXPECT_EQ(cloud.points[1], Eigen::Vector3f(4, 5, 6));
}

TEST_F(BadInput, PcdAbsurdPointCountIsRefusedBeforeAllocating) {
  PcdHeaderText h;
  h.width = "4000000000";
  h.points = "4000000000";
  EXPECT_TRUE(fails_with(write("c.pcd", h.str() + float_bytes({1, 2, 3})),
                         {"expected 48000000000 bytes of point data", "file has 12"}));
  PcdHeaderText organized;
  organized.width = "4000000000";
  organized.height = "4000000000";
  organized.points = "16000000000000000000";
  EXPECT_TRUE(fails_with(write("c.pcd", organized.str()), {"absurd amount of point data"}));
  PcdHeaderText ascii = h;
  ascii.data = "ascii";
  EXPECT_TRUE(
      fails_with(write("c.pcd", ascii.str() + "1 2 3\n"), {"declares 4000000000 points", "bytes of ascii data"}));
}

TEST_F(BadInput, PcdInfiniteCoordinate) {
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(fails_with(write("c.pcd", PcdHeaderText{}.str() + float_bytes({1, 2, 3, 4, -inf, 6})),
                         {"point 1 has an infinite coordinate (4 -inf 6)"}));
  PcdHeaderText ascii;
  ascii.data = "ascii";
  EXPECT_TRUE(fails_with(write("a.pcd", ascii.str() + "inf 2 3\n4 5 6\n"), {"point 0 has an infinite coordinate"}));
}

TEST_F(BadInput, PcdNaNOnlyWhereAllowed) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto file = write("c.pcd", PcdHeaderText{}.str() + float_bytes({1, 2, 3, nan, nan, nan}));
  EXPECT_EQ(read_cloud(file).count_finite(), 1U);
  ReadOptions strict;
  strict.allow_nan = false;
  EXPECT_TRUE(fails_with(file, {"point 1 has a NaN coordinate", "not allowed"}, strict));
}

TEST_F(BadInput, PcdRingOutOfRange) {
  PcdHeaderText h;
  h.fields = "x y z ring";
  h.size = "4 4 4 4";
  h.type = "F F F I";
  h.count = "1 1 1 1";
  h.width = "1";
  h.points = "1";
  const std::int32_t ring = 70000;
  EXPECT_TRUE(fails_with(write("c.pcd", h.str() + float_bytes({1, 2, 3}) + test::bytes_of(ring)),
                         {"field 'ring' has value 70000 at point 0", "[0, 65535]"}));
}

// ---- PCD binary_compressed ----

class BadLzf : public BadInput {
 protected:
  // A valid binary_compressed file from our writer, split into header and data.
  void SetUp() override {
    PointCloud cloud = test::make_sample_cloud(test::SampleSpec{});
    WriteOptions options;
    options.pcd_encoding = PcdEncoding::kBinaryCompressed;
    write_cloud(dir_ / "good.pcd", cloud, options);
    const std::string bytes = test::read_file(dir_ / "good.pcd");
    const auto data = bytes.find("DATA binary_compressed\n") + 23;
    header_ = bytes.substr(0, data);
    data_ = bytes.substr(data);
    ASSERT_GT(data_.size(), 8U);
  }
  void set_u32(std::size_t at, std::uint32_t value) { std::memcpy(data_.data() + at, &value, 4); }
  std::uint32_t u32(std::size_t at) const {
    std::uint32_t value = 0;
    std::memcpy(&value, data_.data() + at, 4);
    return value;
  }
  std::string header_, data_;
};

TEST_F(BadLzf, CorruptDataFailsToDecompress) {
  data_[8] = static_cast<char>(0xe0);  // a back reference before the start of the output
  EXPECT_TRUE(fails_with(write("c.pcd", header_ + data_), {"LZF decompression failed", "corrupt"}));
}

TEST_F(BadLzf, UncompressedSizeDisagreesWithTheHeader) {
  set_u32(4, u32(4) + 4);
  EXPECT_TRUE(fails_with(write("c.pcd", header_ + data_), {"LZF uncompressed size", "does not match"}));
}

TEST_F(BadLzf, CompressedSizeBeyondTheFile) {
  const std::uint32_t size = u32(0);
  set_u32(0, size + 100);
  EXPECT_TRUE(fails_with(write("c.pcd", header_ + data_), {"expected " + std::to_string(size + 100) +
                                                           " bytes of LZF data, file has " + std::to_string(size)}));
}

TEST_F(BadLzf, TruncatedData) {
  EXPECT_TRUE(
      fails_with(write("c.pcd", header_ + data_.substr(0, data_.size() - 10)), {"bytes of LZF data, file has"}));
  EXPECT_TRUE(fails_with(write("d.pcd", header_ + data_.substr(0, 5)), {"expected 8 bytes of sizes, file has 5"}));
}

TEST_F(BadLzf, AbsurdSizesAreRefusedBeforeAllocating) {
  PcdHeaderText h;
  h.data = "binary_compressed";
  h.width = "300000000";
  h.points = "300000000";
  const std::uint32_t compressed = 10, uncompressed = 3600000000U;
  EXPECT_TRUE(fails_with(
      write("c.pcd", h.str() + test::bytes_of(compressed) + test::bytes_of(uncompressed) + std::string(10, '\x01')),
      {"LZF sizes are corrupt"}));
}

// ---- PCD ascii ----

TEST_F(BadInput, PcdAsciiUnparsableNumberNamesLineAndField) {
  PcdHeaderText h;
  h.data = "ascii";
  // The header has 11 lines (comment included), so the second point is line 13.
  EXPECT_TRUE(fails_with(write("c.pcd", h.str() + "1 2 3\n4 abc 6\n"), {"line 13, field 'y': 'abc' is not a number"}));
}

TEST_F(BadInput, PcdAsciiWrongValueCount) {
  PcdHeaderText h;
  h.data = "ascii";
  EXPECT_TRUE(fails_with(write("c.pcd", h.str() + "1 2 3\n4 5\n"), {"line 13 has 2 values, expected 3"}));
}

TEST_F(BadInput, PcdAsciiTooFewOrTooManyPoints) {
  PcdHeaderText h;
  h.data = "ascii";
  h.width = "3";
  h.points = "3";
  EXPECT_TRUE(fails_with(write("c.pcd", h.str() + "1 2 3\n4 5 6\n"), {"expected 3 points, file has 2"}));
  PcdHeaderText two;
  two.data = "ascii";
  EXPECT_TRUE(
      fails_with(write("d.pcd", two.str() + "1 2 3\n4 5 6\n7 8 9\n"), {"has more than the 2 points", "line 14"}));
}

TEST_F(BadInput, PcdAsciiIntegerOutOfRange) {
  PcdHeaderText h;
  h.data = "ascii";
  h.fields = "x y z flags";
  h.size = "4 4 4 1";
  h.type = "F F F U";
  h.count = "1 1 1 1";
  EXPECT_TRUE(
      fails_with(write("c.pcd", h.str() + "1 2 3 7\n4 5 6 300\n"), {"field 'flags'", "'300' is not an integer"}));
}

// ---- PLY ----

const char* const kPlyHead =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";

TEST_F(BadInput, PlyNotAPlyFile) {
  EXPECT_TRUE(fails_with(write("c.ply", "# .PCD v0.7\nVERSION 0.7\n"), {"not a PLY file"}));
}

TEST_F(BadInput, PlyUnknownFormatAndType) {
  EXPECT_TRUE(fails_with(write("c.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n"),
                         {"PLY header line 2", "unknown format 'binary_middle_endian'"}));
  EXPECT_TRUE(fails_with(write("d.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float16 x\nend_header\n"),
                         {"PLY header line 4", "unknown property type 'float16'"}));
}

TEST_F(BadInput, PlyHeaderWithoutEndOrVertex) {
  EXPECT_TRUE(
      fails_with(write("c.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"), {"no end_header"}));
  EXPECT_TRUE(fails_with(
      write("d.ply", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n"),
      {"no vertex element"}));
  EXPECT_TRUE(fails_with(
      write("e.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n"),
      {"has no x, y and z fields"}));
}

TEST_F(BadInput, PlyBinaryTruncatedVertices) {
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float "
      "z\nend_header\n";
  EXPECT_TRUE(fails_with(write("c.ply", head + float_bytes({1, 2, 3, 4, 5, 6})),
                         {"expected 36 bytes for 3 vertex elements, file has 24"}));
  std::string big = head;
  big.replace(big.find("binary_little_endian"), 20, "binary_big_endian");
  EXPECT_TRUE(fails_with(write("d.ply", big + float_bytes({1, 2, 3, 4, 5, 6})), {"for 3 vertices, file has 24"}));
}

TEST_F(BadInput, PlyBinaryTruncatedFaceList) {
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string face = std::string(1, '\x03') + test::bytes_of(0) + test::bytes_of(0) + test::bytes_of(0);
  EXPECT_TRUE(
      fails_with(write("c.ply", head + float_bytes({1, 2, 3}) + face + std::string(1, '\x03') + test::bytes_of(0)),
                 {"binary data end inside face 1 of 2"}));
}

TEST_F(BadInput, PlyBinaryDataAfterTheElements) {
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float "
      "z\nend_header\n";
  EXPECT_TRUE(fails_with(write("c.ply", head + float_bytes({1, 2, 3, 4, 5, 6})), {"12 bytes after the elements"}));
}

TEST_F(BadInput, PlyAsciiBadNumberAndCounts) {
  EXPECT_TRUE(fails_with(write("c.ply", std::string(kPlyHead) + "1 2 3\n4 abc 6\n"),
                         {"line 9: property 'y': 'abc' is not a number"}));
  EXPECT_TRUE(
      fails_with(write("d.ply", std::string(kPlyHead) + "1 2 3\n"), {"expected 2 vertex elements, file has 1"}));
  EXPECT_TRUE(fails_with(write("e.ply", std::string(kPlyHead) + "1 2 3\n4 5 6\n7 8 9\n"),
                         {"line 10", "data after the elements"}));
  EXPECT_TRUE(fails_with(write("f.ply", std::string(kPlyHead) + "1 2 3\n4 5 6 7\n"), {"line 9: has 4 values"}));
}

TEST_F(BadInput, PlyAbsurdVertexCount) {
  std::string head = kPlyHead;
  head.replace(head.find("vertex 2"), 8, "vertex 1000000000000");
  EXPECT_TRUE(fails_with(write("c.ply", head + "1 2 3\n"), {"vertex count 1000000000000 is absurd"}));
  std::string binary = head;
  binary.replace(binary.find("ascii"), 5, "binary_little_endian");
  binary.replace(binary.find("1000000000000"), 13, "4000000000");
  EXPECT_TRUE(fails_with(write("d.ply", binary + float_bytes({1, 2, 3})), {"expected 48000000000 bytes"}));
}

// Found by fuzz_ply (a timeout): an element with no properties takes no bytes whatever its count,
// but the big-endian reader visited each of its 4e9 instances (minutes); ascii refuses the count.
TEST_F(BadInput, PlyElementOfNoPropertiesWithAHugeCountIsSkippedAtOnce) {
  const std::string elements =
      " 1.0\nelement marker 4000000000\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n";
  for (const std::string format : {"binary_big_endian", "binary_little_endian"}) {
    const auto start = std::chrono::steady_clock::now();
    const PointCloud cloud = read_cloud(write(format + ".ply", "ply\nformat " + format + elements + float_bytes({1, 2, 3})));
    EXPECT_EQ(cloud.size(), 1U) << format;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0) << format;
  }
  EXPECT_TRUE(fails_with(write("ascii.ply", "ply\nformat ascii" + elements + "1 2 3\n"),
                         {"header declares 4000000000 marker elements"}));
}

TEST_F(BadInput, PlyInfiniteCoordinate) {
  EXPECT_TRUE(
      fails_with(write("c.ply", std::string(kPlyHead) + "1 2 3\n4 5 -inf\n"), {"point 1 has an infinite coordinate"}));
}

// ---- KITTI ----

TEST_F(BadInput, KittiSizeNotAMultipleOf16) {
  EXPECT_TRUE(fails_with(write("c.bin", float_bytes({1, 2, 3, 4, 5})), {"file size 20 bytes is not a multiple of 16"}));
  EXPECT_THROW((void)read_cloud_file_info(dir_ / "c.bin"), InputError);
}

TEST_F(BadInput, KittiInfiniteCoordinate) {
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(
      fails_with(write("c.bin", float_bytes({1, 2, 3, 0.5f, inf, 0, 0, 0})), {"point 1 has an infinite coordinate"}));
}

TEST_F(BadInput, KittiEmptyFileIsAnEmptyCloud) { EXPECT_TRUE(read_cloud(write("c.bin", "")).empty()); }

// ---- XYZ ----

TEST_F(BadInput, XyzUnparsableNumberNamesTheLine) {
  EXPECT_TRUE(fails_with(write("c.xyz", "# scan\n1 2 3\n4 5 x6\n"), {"line 3: unparsable number 'x6' in column 3"}));
}

TEST_F(BadInput, XyzInconsistentColumns) {
  EXPECT_TRUE(fails_with(write("c.xyz", "1 2 3\n4 5\n"), {"line 2 has 2 values, expected 3"}));
  EXPECT_TRUE(fails_with(write("d.xyz", "1 2\n"), {"line 1 has 2 values; XYZ text needs at least x y z"}));
}

TEST_F(BadInput, XyzHeaderWithoutXyz) {
  EXPECT_TRUE(fails_with(write("c.csv", "a,b,c\n1,2,3\n"), {"has no x, y and z fields (fields: a b c)"}));
}

TEST_F(BadInput, XyzInfAndDisallowedNaN) {
  EXPECT_TRUE(fails_with(write("c.xyz", "1 2 3\ninf 2 3\n"), {"point 1 has an infinite coordinate"}));
  ReadOptions strict;
  strict.allow_nan = false;
  EXPECT_TRUE(fails_with(write("d.xyz", "1 2 3\nnan 2 3\n"), {"point 1 has a NaN coordinate"}, strict));
}

// ---- no crash, whatever the bytes ----

class Corruption : public ::testing::TestWithParam<const char*> {
 protected:
  // A small valid file of the format under test, written by us.
  std::string valid_file(const std::filesystem::path& file) {
    test::SampleSpec spec;
    spec.points = 6;
    spec.multi_extras = true;
    WriteOptions options;
    const std::string kind = GetParam();
    if (kind == "pcd_ascii") options.pcd_encoding = PcdEncoding::kAscii;
    if (kind == "pcd_compressed") options.pcd_encoding = PcdEncoding::kBinaryCompressed;
    if (kind == "ply_ascii") options.ply_encoding = PlyEncoding::kAscii;
    if (kind == "ply_big_endian") options.ply_encoding = PlyEncoding::kBinaryBigEndian;
    write_cloud(file, test::make_sample_cloud(spec), options);
    return test::read_file(file);
  }
  [[nodiscard]] std::filesystem::path path() const {
    const std::string kind = GetParam();
    return dir_ / (kind.substr(0, 3) == "ply" ? "c.ply"
                   : kind == "kitti"          ? "c.bin"
                   : kind == "xyz"            ? "c.xyz"
                                              : "c.pcd");
  }
  [[nodiscard]] bool binary() const {
    const std::string kind = GetParam();
    return kind.find("ascii") == std::string::npos && kind != "xyz";
  }
  // Reading gives a consistent cloud or an InputError naming the file; nothing else.
  static ::testing::AssertionResult reads_or_refuses(const std::filesystem::path& file, bool& refused) {
    refused = false;
    try {
      const PointCloud cloud = read_cloud(file);
      cloud.check_consistent();
      return ::testing::AssertionSuccess();
    } catch (const InputError& e) {
      refused = true;
      if (e.file() != file) return ::testing::AssertionFailure() << "InputError for another file: " << e.what();
      return ::testing::AssertionSuccess();
    } catch (const std::exception& e) {
      return ::testing::AssertionFailure() << "unexpected exception: " << e.what();
    }
  }
  test::MemoryScratchDir dir_;
};

TEST_P(Corruption, EveryTruncationIsRefusedOrStillWhole) {
  const auto file = path();
  const std::string bytes = valid_file(file);
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    test::write_file(file, bytes.substr(0, length));
    bool refused = false;
    ASSERT_TRUE(reads_or_refuses(file, refused)) << "truncated to " << length << " of " << bytes.size();
    // Binary data have no slack: any lost byte is detected (KITTI only at record boundaries).
    if (binary() && std::string(GetParam()) != "kitti") {
      ASSERT_TRUE(refused) << "a file truncated to " << length << " of " << bytes.size() << " bytes was accepted";
    }
  }
}

TEST_P(Corruption, RandomByteChangesNeverCrash) {
  const auto file = path();
  const std::string bytes = valid_file(file);
  std::uint64_t state = 0x9e3779b97f4a7c15ULL;
  const auto next = [&state] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  for (int trial = 0; trial < 400; ++trial) {
    std::string changed = bytes;
    const int changes = 1 + static_cast<int>(next() % 4);
    for (int c = 0; c < changes; ++c) changed[next() % changed.size()] = static_cast<char>(next() & 0xff);
    test::write_file(file, changed);
    bool refused = false;
    ASSERT_TRUE(reads_or_refuses(file, refused)) << "trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(AllFormats, Corruption,
                         ::testing::Values("pcd_ascii", "pcd_binary", "pcd_compressed", "ply_ascii", "ply_binary",
                                           "ply_big_endian", "kitti", "xyz"),
                         [](const ::testing::TestParamInfo<const char*>& param) { return std::string(param.param); });

}  // namespace
}  // namespace planemap
