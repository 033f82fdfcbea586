#pragma once
// Helpers for the I/O tests: deterministic sample clouds, cloud comparison with explicit tolerances,
// raw file writing, and running external tools (PCL, Open3D) when they are installed.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "planemap/point_cloud.hpp"
#include "test_data.hpp"

namespace planemap::test {

/// Which optional attributes a sample cloud carries.
struct SampleSpec {
  std::size_t points = 50;
  bool attributes = true;     ///< intensity, ring, time, label
  bool extras = true;         ///< count-1 extra fields of several types (rgba U4, curvature F4, ...)
  bool multi_extras = false;  ///< an extra field with count 3 (PCD keeps it whole, PLY/XYZ split it)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
};

/// Deterministic values; labels include -1, intensities span [0, 255].
[[nodiscard]] PointCloud make_sample_cloud(const SampleSpec& spec);
/// width x height, row-major, with NaN points at a few known places, intensity and label.
[[nodiscard]] PointCloud make_organized_cloud(std::uint32_t width, std::uint32_t height);

/// What a format keeps, for expect_same_cloud().
struct Kept {
  double world_tolerance_m = 0.0;  ///< |world point difference| allowed, per coordinate.
  bool organization = true;
  bool sensor_pose = true;
  bool extra_types = true;  ///< Extra field types and counts (text keeps values only).
};

/// Checks b against a: world points (NaN where a has NaN), attributes exactly, extra fields.
void expect_same_cloud(const PointCloud& a, const PointCloud& b, const Kept& kept);

/// The extra field named @p name, or nullptr.
[[nodiscard]] const ExtraField* find_extra(const PointCloud& cloud, const std::string& name);

void write_file(const std::filesystem::path& file, const std::string& bytes);

/// Fixture of the reader tests: a scratch directory, and write() to put a file of given bytes in it.
class FileTest : public ::testing::Test {
 protected:
  std::filesystem::path write(const std::string& name, const std::string& bytes) {
    const auto file = dir_ / name;
    write_file(file, bytes);
    return file;
  }
  ScratchDir dir_;
};
[[nodiscard]] std::string read_file(const std::filesystem::path& file);

/// The bytes of a value, little endian, for building binary files in tests.
template <typename T>
[[nodiscard]] std::string bytes_of(const T& value) {
  return std::string(reinterpret_cast<const char*>(&value), sizeof(T));
}

/// Runs a shell command with output appended to @p log; returns its exit status.
int run_command(const std::string& command, const std::filesystem::path& log);

/// True if Debian's python3 (not a pyenv one) can import open3d; cached.
[[nodiscard]] bool have_open3d();
/// True if the executable exists.
[[nodiscard]] bool have_tool(const std::filesystem::path& executable);

/// A scratch directory in memory (/dev/shm) when there is one, else in the temp dir: tests that rewrite
/// a file hundreds of times would spend seconds in ext4 truncation (discard) otherwise.
class MemoryScratchDir {
 public:
  MemoryScratchDir();
  ~MemoryScratchDir();
  MemoryScratchDir(const MemoryScratchDir&) = delete;
  MemoryScratchDir& operator=(const MemoryScratchDir&) = delete;
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Reads a raw little-endian array of doubles (numpy's tofile()).
[[nodiscard]] std::vector<double> read_doubles(const std::filesystem::path& file);

}  // namespace planemap::test
