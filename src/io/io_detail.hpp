#pragma once
/// @file io_detail.hpp
/// @brief Private building blocks shared by the format readers and writers of planemap::io.
///
/// Every reader turns its file into a list of FieldView (where each field's values lie in a
/// little-endian buffer) and calls decode_cloud(); every writer calls make_layout() and
/// encode_points() to get one little-endian array-of-structures buffer and then serializes it.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <string_view>
#include <vector>

#include "planemap/io.hpp"
#include "planemap/point_cloud.hpp"

namespace planemap::io_detail {

static_assert(std::endian::native == std::endian::little, "planemap::io assumes a little-endian host");

// ---- buffers and files -----------------------------------------------------------------------

/// An allocator that leaves new elements uninitialized: buffers about to be overwritten by fread,
/// LZF or the encoder are not zeroed first (that memset cost more than reading a KITTI scan).
template <typename T>
struct UninitializedAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = UninitializedAllocator<U>;
  };
  UninitializedAllocator() = default;
  template <typename U>
  UninitializedAllocator(const UninitializedAllocator<U>&) noexcept {}  // NOLINT: allocator conversion
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

/// Raw bytes (file contents, decoded point data), not zeroed on resize.
using Bytes = std::vector<std::uint8_t, UninitializedAllocator<std::uint8_t>>;

/// The whole file. @throws InputError when it is missing, a directory, or unreadable.
[[nodiscard]] Bytes read_file_bytes(const std::filesystem::path& file);
/// At most @p max_bytes from the start of the file (for headers). @throws InputError as above.
[[nodiscard]] Bytes read_file_prefix(const std::filesystem::path& file, std::size_t max_bytes);

// ---- scalar types ---------------------------------------------------------------------------

/// The numeric element types PCD, PLY and planemap know (PCD TYPE letter + SIZE in bytes).
enum class ScalarType { kI8, kU8, kI16, kU16, kI32, kU32, kI64, kU64, kF32, kF64 };

/// The type for a PCD TYPE letter and SIZE; false for an unknown combination (F 2, U 3, X 4...).
[[nodiscard]] bool scalar_type_from_pcd(char type, int size, ScalarType& out) noexcept;
[[nodiscard]] char pcd_type_letter(ScalarType type) noexcept;
[[nodiscard]] int scalar_size(ScalarType type) noexcept;

template <typename T>
[[nodiscard]] inline T load_le(const std::uint8_t* p) noexcept {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

/// Calls fn(Tag{}) with a value-initialized object of the C++ type of @p type, so that templated
/// lambdas can dispatch once per column instead of once per value.
template <typename Fn>
decltype(auto) visit_scalar_type(ScalarType type, Fn&& fn) {
  switch (type) {
    case ScalarType::kI8: return fn(std::int8_t{});
    case ScalarType::kU8: return fn(std::uint8_t{});
    case ScalarType::kI16: return fn(std::int16_t{});
    case ScalarType::kU16: return fn(std::uint16_t{});
    case ScalarType::kI32: return fn(std::int32_t{});
    case ScalarType::kU32: return fn(std::uint32_t{});
    case ScalarType::kI64: return fn(std::int64_t{});
    case ScalarType::kU64: return fn(std::uint64_t{});
    case ScalarType::kF32: return fn(float{});
    case ScalarType::kF64: break;
  }
  return fn(double{});
}

// ---- decoding: fields in a buffer -> PointCloud -----------------------------------------------

/// Where the values of one stored field lie: element k of point i is at
/// `base + i * stride + k * size`, little endian.
struct FieldView {
  std::string name;
  ScalarType type = ScalarType::kF32;
  int count = 1;
  const std::uint8_t* base = nullptr;
  std::size_t stride = 0;
  [[nodiscard]] int size() const noexcept { return scalar_size(type); }
  [[nodiscard]] std::size_t bytes_per_point() const noexcept {
    return static_cast<std::size_t>(size()) * static_cast<std::size_t>(count);
  }
};

/// @p base + @p offset, for FieldView::base: @p base itself when it is null (the data() of an empty
/// buffer, a cloud of no points, where nothing is read through it; null + offset is undefined).
[[nodiscard]] inline const std::uint8_t* field_base(const std::uint8_t* base, std::size_t offset) noexcept {
  return base == nullptr ? base : base + offset;
}

/// What a reader found, ready to become a PointCloud.
struct DecodeInput {
  std::vector<FieldView> fields;
  std::size_t points = 0;
  std::uint32_t width = 0;  ///< 0: unorganized (width = points).
  std::uint32_t height = 1;
  Eigen::Isometry3d sensor_pose = Eigen::Isometry3d::Identity();  ///< In the file's (world) frame.
  /// Re-centre double-typed coordinates even when they are small (binary formats, whose writer chose
  /// double for precision). Text is parsed as double but re-centred only when large.
  bool recentre_double = true;
};

/// The role planemap gives a field name (first match wins; duplicates become extra fields).
enum class FieldRole { kX, kY, kZ, kIntensity, kRing, kTime, kLabel, kPadding, kExtra };
[[nodiscard]] FieldRole role_of(std::string_view name) noexcept;

/// Checks that @p fields has x, y and z. @throws InputError naming the file and the fields.
void require_xyz(const std::filesystem::path& file, const std::vector<std::string>& names);

/// Builds the cloud: maps known fields, re-centres large or double coordinates onto a round origin,
/// keeps or skips the others, and rejects Inf (and NaN unless allowed) coordinates.
/// @throws InputError naming the file and the point.
[[nodiscard]] PointCloud decode_cloud(const std::filesystem::path& file, const DecodeInput& input,
                                      const ReadOptions& options);

// ---- encoding: PointCloud -> one array-of-structures buffer -----------------------------------

/// One field a writer stores, at @p offset in each point of the encoded buffer.
struct OutField {
  std::string name;
  ScalarType type = ScalarType::kF32;
  int count = 1;
  FieldRole role = FieldRole::kExtra;
  const ExtraField* extra = nullptr;  ///< For role kExtra.
  int extra_byte = -1;                ///< >= 0: one byte of @ref extra (a colour channel of a packed rgb / rgba).
  std::size_t offset = 0;
  [[nodiscard]] std::size_t bytes() const noexcept {
    return static_cast<std::size_t>(scalar_size(type)) * static_cast<std::size_t>(count);
  }
};

struct OutLayout {
  std::vector<OutField> fields;
  std::size_t point_step = 0;
  bool world_xyz = false;  ///< x y z are double world coordinates (origin + point).
};

/// The fields a writer stores: x y z (double world coordinates when the origin is non-zero, else
/// float), then intensity, ring, time, label when present, then the extra fields. With
/// @p colour_channels (PLY), a packed 4-byte rgb / rgba field is stored as uchar red green blue
/// [alpha], the way PLY readers expect colours.
/// @throws InvalidArgument for an inconsistent cloud or an unusable extra field.
[[nodiscard]] OutLayout make_layout(const PointCloud& cloud, bool colour_channels = false);

/// True for a 4-byte, one-element field named rgb or rgba: PCL's packed colour (b g r a bytes).
[[nodiscard]] bool is_packed_colour(const ExtraField& field) noexcept;

/// The cloud's points, `layout.point_step` bytes each, little endian.
[[nodiscard]] Bytes encode_points(const PointCloud& cloud, const OutLayout& layout);

/// The sensor pose as the file stores it: in the world frame (the origin added).
[[nodiscard]] Eigen::Isometry3d world_sensor_pose(const PointCloud& cloud);

// ---- text -----------------------------------------------------------------------------------

/// Parses all of @p token as a double ("nan", "inf", a leading '+' accepted). False if it is not one.
[[nodiscard]] bool parse_double(std::string_view token, double& out) noexcept;
/// Parses all of @p token as an unsigned integer. False if it is not one (or overflows).
[[nodiscard]] bool parse_u64(std::string_view token, std::uint64_t& out) noexcept;

/// Parses @p token as a value of @p type into @p dst (size bytes, little endian): integers must be
/// integral and in range; "nan" only for floating types.
/// @return an empty string on success, else why not (for the caller's message).
[[nodiscard]] std::string parse_scalar(std::string_view token, ScalarType type, std::uint8_t* dst);

/// Appends the value at @p src (of @p type) as the shortest text that reads back exactly.
void append_scalar(std::string& out, const std::uint8_t* src, ScalarType type);
/// Appends a double as the shortest text that reads back exactly ("nan" for NaN).
void append_double(std::string& out, double value);

/// Splits @p line at runs of the characters in @p separators, into @p tokens (cleared first).
void split_tokens(std::string_view line, std::string_view separators, std::vector<std::string_view>& tokens);

/// Iterates over the lines of a text buffer (without '\r' / '\n'), counting them from 1.
class LineReader {
 public:
  LineReader(const char* begin, const char* end, std::size_t first_line = 1) noexcept
      : pos_(begin), end_(end), line_(first_line - 1) {}
  /// The next line, false at the end of the buffer.
  [[nodiscard]] bool next(std::string_view& line) noexcept;
  [[nodiscard]] std::size_t line_number() const noexcept { return line_; }
  [[nodiscard]] const char* position() const noexcept { return pos_; }

 private:
  const char* pos_;
  const char* end_;
  std::size_t line_;
};

// ---- checks ---------------------------------------------------------------------------------

/// True if every byte of [begin, end) is zero or ASCII white space (PCL pads files to a page).
[[nodiscard]] bool only_padding(const std::uint8_t* begin, const std::uint8_t* end) noexcept;

/// a * b, or false when it overflows 64 bits.
[[nodiscard]] bool checked_mul(std::uint64_t a, std::uint64_t b, std::uint64_t& out) noexcept;

/// The quaternion qw qx qy qz and translation as a pose. @throws InputError for a zero quaternion.
[[nodiscard]] Eigen::Isometry3d pose_from_viewpoint(const std::filesystem::path& file, const double (&v)[7]);
/// tx ty tz qw qx qy qz, space separated, shortest exact text.
[[nodiscard]] std::string viewpoint_text(const Eigen::Isometry3d& pose);

// ---- the formats ----------------------------------------------------------------------------

[[nodiscard]] PointCloud read_pcd(const std::filesystem::path& file, const ReadOptions& options);
[[nodiscard]] PointCloud read_ply(const std::filesystem::path& file, const ReadOptions& options);
[[nodiscard]] PointCloud read_kitti(const std::filesystem::path& file, const ReadOptions& options);
[[nodiscard]] PointCloud read_xyz(const std::filesystem::path& file, const ReadOptions& options);
[[nodiscard]] PointCloud read_las(const std::filesystem::path& file, const ReadOptions& options);

/// The same readers on a file's contents already in memory (read_X(file) is
/// read_X_bytes(file, read_file_bytes(file))); @p file only names the input in messages. The fuzz
/// targets (fuzz/) feed these directly, without a file.
[[nodiscard]] PointCloud read_pcd_bytes(const std::filesystem::path& file, const Bytes& bytes, const ReadOptions& options);
[[nodiscard]] PointCloud read_ply_bytes(const std::filesystem::path& file, const Bytes& bytes, const ReadOptions& options);
[[nodiscard]] PointCloud read_kitti_bytes(const std::filesystem::path& file, const Bytes& bytes,
                                          const ReadOptions& options);
[[nodiscard]] PointCloud read_xyz_bytes(const std::filesystem::path& file, const Bytes& bytes, const ReadOptions& options);
[[nodiscard]] PointCloud read_las_bytes(const std::filesystem::path& file, const Bytes& bytes, const ReadOptions& options);

void write_pcd(const std::filesystem::path& file, const PointCloud& cloud, PcdEncoding encoding);
void write_ply(const std::filesystem::path& file, const PointCloud& cloud, PlyEncoding encoding);
void write_kitti(const std::filesystem::path& file, const PointCloud& cloud);
void write_xyz(const std::filesystem::path& file, const PointCloud& cloud);

[[nodiscard]] CloudFileInfo pcd_info(const std::filesystem::path& file);
[[nodiscard]] CloudFileInfo ply_info(const std::filesystem::path& file);
[[nodiscard]] CloudFileInfo kitti_info(const std::filesystem::path& file);
[[nodiscard]] CloudFileInfo xyz_info(const std::filesystem::path& file);
[[nodiscard]] CloudFileInfo las_info(const std::filesystem::path& file);

}  // namespace planemap::io_detail
