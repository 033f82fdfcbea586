#pragma once
/// @file io.hpp
/// @brief Reading and writing point clouds: PCD, PLY, KITTI .bin, XYZ/CSV text; reading LAS.
///
/// **Fields.** Readers map stored fields to PointCloud members by name (case-insensitive; the first
/// field of a name with one element wins):
/// | stored name                                   | member        | conversion                                  |
/// |-----------------------------------------------|---------------|---------------------------------------------|
/// | x y z                                         | points/origin | any numeric type; see re-centring           |
/// | intensity, i, scalar_intensity                | intensity     | any numeric type, to float                  |
/// | ring, scalar_ring                             | ring          | integral values in [0, 65535]               |
/// | time, t, timestamp, scalar_time               | time          | float types: seconds; integer types: ns     |
/// | label, scalar_label                           | label         | uint32 keeps its bits; others by value      |
/// | `_`                                           | (skipped)     | PCD padding                                 |
/// | anything else (rgb, rgba, normal_x, ...)      | extra_fields  | raw bytes, type/size/count kept             |
///
/// Writers store x y z (float, or double world coordinates when the origin is non-zero), then
/// `intensity` (F4), `ring` (U2), `time` (F4, seconds), `label` (U4, the int32's bits, as PCL's
/// uint32 label) when present, then the extra fields as they are.
///
/// **Re-centring.** Double-typed coordinates (PCD SIZE 8, PLY double), and float coordinates whose
/// magnitude exceeds 1e4 m, are re-centred on reading: PointCloud::origin becomes the first finite
/// point floored to whole metres and the float points are relative to it. Float input is then kept
/// exactly (world_point() returns the stored float value); double input to float precision of the
/// offset from the origin (0.5 micrometre at 10 m, 0.5 mm at 8 km). Text (XYZ) is parsed as double
/// and re-centred only when larger than 1e4 m.
///
/// **Sensor pose.** PCD VIEWPOINT (tx ty tz qw qx qy qz) is the sensor pose in the file's frame;
/// it becomes PointCloud::sensor_pose relative to the origin, like the points (so a VIEWPOINT of
/// zero in a re-centred file gives a translation of -origin). PLY stores the same as a
/// `comment VIEWPOINT ...` line; KITTI and XYZ have none.
///
/// **Organized clouds.** PCD WIDTH x HEIGHT and PLY `obj_info num_cols / num_rows` (the range-image
/// convention PCL also writes) keep a cloud organized, NaN points in place. KITTI and XYZ are
/// unorganized.
///
/// **Format notes.**
/// - PCD: v0.7 and older (.7, 0.5) headers; ascii, binary, binary_compressed (LZF, PCL's layout:
///   uint32 compressed size, uint32 uncompressed size, then a structure of arrays without `_`
///   padding). Zero padding after the data (PCL pads files to a page) is accepted. In ascii, a
///   4-byte float field named rgb or rgba is written as the decimal of its bits with TYPE U, as PCL
///   does (opaque colours are NaN as floats); on reading, a decimal integer in such a field is its
///   bits, anything else a float value (as Open3D writes it).
/// - PLY: ascii, binary little and big endian; every element other than `vertex` (faces, cameras,
///   range grids) and every list property is skipped after checking it is complete. Colours are
///   uchar `red green blue [alpha]` properties: read into a packed `rgb` (F4 bits, alpha byte 0) or
///   `rgba` (U4) extra field, PCL's layout; such a field is written back as those properties. An
///   extra field with N > 1 elements is written as properties `name_0 ... name_N-1`. PLY has no
///   64-bit integers.
/// - KITTI .bin: float32 x y z intensity per point (16 bytes); other attributes are not written,
///   intensity is 0 when absent; world coordinates beyond 1e4 m are refused (float would lose them).
/// - XYZ/CSV text: values separated by spaces, tabs or commas, `#` starts a comment, an optional
///   first line of names (quoted or with CloudCompare's `//` prefix) maps columns like PCD fields;
///   without it the columns are x y z [intensity] and further ones are extra fields `column_5`, ...
///   Extra columns are read as doubles (F8). The writer adds a names line unless the columns are
///   just x y z [intensity], and writes the shortest text that reads back to the same value.
/// - LAS (read only): versions 1.0-1.4, uncompressed point data record formats 0-10. Coordinates
///   are X * scale + offset in double precision, stored as floats relative to an origin at the
///   first point floored to whole metres (UTM keeps its millimetres). intensity -> intensity,
///   classification (5 bits in formats 0-5, 8 in 6-10) -> label; return_number, number_of_returns
///   (U1), gps_time (F8), red green blue and nir (U2) -> extra fields where the format has them.
///   LAZ (compressed) is refused with an InputError. See docs/formats.md.

#include <cstdint>
#include <filesystem>
#include <string>

#include "planemap/point_cloud.hpp"

namespace planemap {

enum class CloudFormat {
  kAuto,  ///< From the file extension (.pcd, .ply, .bin, .xyz/.txt/.csv, .las/.laz, any case).
  kPcd,
  kPly,
  kKittiBin,  ///< float32 x y z intensity per point, no header.
  kXyz,       ///< Text: x y z [intensity], separated by spaces, tabs or commas; '#' comments.
  kLas,       ///< ASPRS LAS 1.0-1.4, uncompressed, point formats 0-10 (read only; .las, and .laz to say
              ///< that compressed LAZ is not supported).
};

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };
enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct ReadOptions {
  CloudFormat format = CloudFormat::kAuto;
  /// Keep fields planemap does not interpret (rgb, normals...) in PointCloud::extra_fields.
  bool keep_extra_fields = true;
  /// Accept points with NaN coordinates (organized clouds need them). When false, a NaN point is an
  /// InputError naming the file and the point index.
  bool allow_nan = true;
  /// Inf coordinates are always an InputError: no sensor returns them.
};

struct WriteOptions {
  CloudFormat format = CloudFormat::kAuto;
  PcdEncoding pcd_encoding = PcdEncoding::kBinary;
  PlyEncoding ply_encoding = PlyEncoding::kBinaryLittleEndian;
};

/// Reads a point cloud. Binary data are read in one block and decoded column by column (a 124k-point
/// KITTI scan or binary PCD takes well under 10 ms); text is parsed with std::from_chars.
/// @throws InputError naming the file and what is wrong: missing file, truncated data ("expected N
///         bytes of point data, file has M"), a header that lies about the size, POINTS != WIDTH x
///         HEIGHT, unknown field TYPE/SIZE, LZF failure or size mismatch, unknown DATA kind, absurd
///         counts (refused before allocating), an unparsable number (with its line), Inf or
///         disallowed NaN coordinates (with the point index), a KITTI size not a multiple of 16.
/// @throws InvalidArgument for an unknown extension with CloudFormat::kAuto.
/// @note Coordinates stored as double, or float coordinates larger than 1e4 m, are re-centred:
///       PointCloud::origin takes a whole-metre offset so the float points keep their precision.
[[nodiscard]] PointCloud read_cloud(const std::filesystem::path& file, const ReadOptions& options = {});

/// Writes a point cloud atomically (temporary file + rename; nothing is left half-written).
/// @note A cloud with a non-zero origin is written with double coordinates (PCD/PLY) so that world
///       positions survive (sub-millimetre at 1e7 m); KITTI .bin and XYZ store origin + point.
/// @throws OutputError when the file cannot be written; InvalidArgument for an inconsistent cloud
///         (PointCloud::check_consistent()), an extra field that cannot be written back as itself
///         (a name planemap interprets, white space, a duplicate, an unknown type), or a format that
///         cannot hold the cloud (64-bit integers in PLY, far world coordinates in KITTI, more than
///         4 GiB of binary_compressed data), and for LAS, which planemap does not write.
void write_cloud(const std::filesystem::path& file, const PointCloud& cloud, const WriteOptions& options = {});

/// The format a path's extension selects. @throws InvalidArgument for an unknown extension.
[[nodiscard]] CloudFormat format_from_extension(const std::filesystem::path& file);

/// A short description of a cloud's file, as `planemap info` prints it.
struct CloudFileInfo {
  std::string format;  ///< e.g. "PCD binary_compressed", "PLY binary_little_endian", "KITTI bin", "XYZ text".
  std::string fields;  ///< Field names as stored, space separated.
  /// Per field, parallel to @ref fields: the PCD type letter and size ("F4", "U1"), with "xN" when a
  /// field has N > 1 elements ("F4x33"), "list" for a PLY list property. Empty for XYZ text.
  std::string types;
  std::uint64_t points = 0;  ///< Points the file holds (header count; data lines for XYZ text).
  std::uint32_t width = 0;   ///< Points per row (== points if unorganized).
  std::uint32_t height = 1;  ///< Rows; 1 if unorganized.
};
/// Reads only what is needed to describe the file: the header (its first MiB), for KITTI the file
/// size, for XYZ text the lines.
/// @throws InputError as read_cloud() does for a missing file or a malformed header.
/// @throws InvalidArgument for an unknown extension with CloudFormat::kAuto.
[[nodiscard]] CloudFileInfo read_cloud_file_info(const std::filesystem::path& file,
                                                 CloudFormat format = CloudFormat::kAuto);

}  // namespace planemap
