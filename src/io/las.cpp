// ASPRS LAS 1.0-1.4, uncompressed, point data record formats 0-10 (reading only).
// Public header block offsets as in the LAS 1.4 R15 specification, Table 3; point records as in
// its Tables 7-17. Integer coordinates X are scaled in double precision: x = X * scale + offset.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "io/io_detail.hpp"
#include "planemap/error.hpp"

namespace planemap::io_detail {
namespace {

constexpr std::size_t kHeader12 = 227;  // LAS 1.0-1.2 public header block [bytes]
constexpr std::size_t kHeader13 = 235;  // + start of waveform data packet record (1.3)
constexpr std::size_t kHeader14 = 375;  // + EVLRs, 64-bit point counts (1.4)

/// Where a point record format keeps its fields (offsets in bytes, -1 when absent).
struct PointFormat {
  std::size_t min_length;
  bool extended;   ///< Formats 6-10: 4-bit return numbers, full classification byte.
  int gps_time;
  int rgb;
  int nir;
};
constexpr std::array<PointFormat, 11> kFormats = {{{20, false, -1, -1, -1},
                                                   {28, false, 20, -1, -1},
                                                   {26, false, -1, 20, -1},
                                                   {34, false, 20, 28, -1},
                                                   {57, false, 20, -1, -1},
                                                   {63, false, 20, 28, -1},
                                                   {30, true, 22, -1, -1},
                                                   {36, true, 22, 30, -1},
                                                   {38, true, 22, 30, 36},
                                                   {59, true, 22, -1, -1},
                                                   {67, true, 22, 30, 36}}};

struct LasHeader {
  int major = 0;
  int minor = 0;
  std::size_t header_size = 0;
  std::size_t point_offset = 0;
  int format = 0;
  std::size_t record_length = 0;
  std::uint64_t count = 0;
  std::array<double, 3> scale{};
  std::array<double, 3> offset{};
};

/// Reads header fields at their offsets, naming the field when the file ends before it.
class HeaderReader {
 public:
  HeaderReader(const std::filesystem::path& file, const Bytes& bytes) : file_(file), bytes_(bytes) {}
  template <typename T>
  [[nodiscard]] T at(std::size_t offset, const char* field) const {
    if (bytes_.size() < offset + sizeof(T)) {
      throw InputError(file_, std::string("truncated LAS header: the file ends at byte ") +
                                  std::to_string(bytes_.size()) + ", before the " + field + " (bytes " +
                                  std::to_string(offset) + "-" + std::to_string(offset + sizeof(T) - 1) + ")");
    }
    return load_le<T>(bytes_.data() + offset);
  }

 private:
  const std::filesystem::path& file_;
  const Bytes& bytes_;
};

// Signature, version and the header size its version needs.
void read_version(const std::filesystem::path& file, const Bytes& bytes, const HeaderReader& r, LasHeader& h) {
  if (bytes.size() < 4 || std::string(bytes.begin(), bytes.begin() + 4) != "LASF") {
    throw InputError(file, "not a LAS file: it does not start with the signature 'LASF'");
  }
  h.major = r.at<std::uint8_t>(24, "version major");
  h.minor = r.at<std::uint8_t>(25, "version minor");
  if (h.major != 1 || h.minor > 4) {
    throw InputError(file, "unsupported LAS version " + std::to_string(h.major) + "." + std::to_string(h.minor) +
                               " (planemap reads LAS 1.0-1.4)");
  }
  h.header_size = r.at<std::uint16_t>(94, "header size");
  const std::size_t needed = h.minor >= 4 ? kHeader14 : h.minor == 3 ? kHeader13 : kHeader12;
  if (h.header_size < needed) {
    throw InputError(file, "header size " + std::to_string(h.header_size) + " is smaller than the " +
                               std::to_string(needed) + " bytes of a LAS 1." + std::to_string(h.minor) + " header");
  }
}

// Point format, record length, point count (1.4: the 64-bit count, checked against the legacy one).
void read_layout(const std::filesystem::path& file, const HeaderReader& r, LasHeader& h) {
  h.point_offset = r.at<std::uint32_t>(96, "offset to point data");
  const int format = r.at<std::uint8_t>(104, "point data record format");
  h.record_length = r.at<std::uint16_t>(105, "point data record length");
  const std::uint32_t legacy = r.at<std::uint32_t>(107, "legacy number of point records");
  if ((format & 0xC0) != 0 || file.extension() == ".laz" || file.extension() == ".LAZ") {
    throw InputError(file, "is LAZ (compressed LAS, point format byte " + std::to_string(format) +
                               "), which planemap does not read: decompress it first (laszip, pdal translate)");
  }
  if (format > 10) throw InputError(file, "unknown LAS point data record format " + std::to_string(format) + " (0-10 exist)");
  h.format = format;
  const std::size_t min_length = kFormats[static_cast<std::size_t>(format)].min_length;
  if (h.record_length < min_length) {
    throw InputError(file, "point data record length " + std::to_string(h.record_length) + " is smaller than the " +
                               std::to_string(min_length) + " bytes of point format " + std::to_string(format));
  }
  if (h.point_offset < h.header_size) {
    throw InputError(file, "offset to point data " + std::to_string(h.point_offset) + " lies inside the " +
                               std::to_string(h.header_size) + "-byte header");
  }
  h.count = legacy;
  if (h.minor >= 4) {
    h.count = r.at<std::uint64_t>(247, "number of point records");
    if (legacy != 0 && legacy != h.count) {
      throw InputError(file, "point count mismatch: legacy number of point records " + std::to_string(legacy) +
                                 " != number of point records " + std::to_string(h.count));
    }
  }
}

LasHeader read_header(const std::filesystem::path& file, const Bytes& bytes) {
  const HeaderReader r(file, bytes);
  LasHeader h;
  read_version(file, bytes, r, h);
  read_layout(file, r, h);
  const char* const scale_names[3] = {"x scale factor", "y scale factor", "z scale factor"};
  const char* const offset_names[3] = {"x offset", "y offset", "z offset"};
  for (std::size_t k = 0; k < 3; ++k) {
    h.scale[k] = r.at<double>(131 + 8 * k, scale_names[k]);
    h.offset[k] = r.at<double>(155 + 8 * k, offset_names[k]);
    if (!std::isfinite(h.scale[k]) || h.scale[k] == 0.0 || !std::isfinite(h.offset[k])) {
      throw InputError(file, std::string(scale_names[k]) + " / " + offset_names[k] + " must be finite, the scale non-zero");
    }
  }
  (void)r.at<double>(219, "min z");  // the bounds end the 1.0-1.2 header; a file cut inside them is truncated
  if (h.minor == 3) (void)r.at<std::uint64_t>(kHeader13 - 8, "start of waveform data packet record");
  if (h.minor >= 4) (void)r.at<std::uint64_t>(kHeader14 - 8, "number of points by return");
  return h;
}

// The point records must all be there (count x record length from the offset to point data).
void check_point_data(const std::filesystem::path& file, const LasHeader& h, std::size_t file_size) {
  std::uint64_t expected = 0;
  if (!checked_mul(h.count, h.record_length, expected) || expected > (std::uint64_t{1} << 40)) {
    throw InputError(file, "absurd point count " + std::to_string(h.count) + " x record length " +
                               std::to_string(h.record_length));
  }
  if (h.point_offset + expected > file_size) {
    throw InputError(file, "truncated point data: expected " + std::to_string(expected) + " bytes (" +
                               std::to_string(h.count) + " points x " + std::to_string(h.record_length) +
                               ") from byte " + std::to_string(h.point_offset) + ", file has " +
                               std::to_string(file_size) + " bytes");
  }
}

// x = X * scale + offset in double; the origin is the first point floored to whole metres, so
// that UTM coordinates keep their millimetres as floats relative to it. A scale and offset that are
// each finite can still put a point out of double range, or out of float range from the origin:
// such a point is refused (no reader returns Inf coordinates).
void decode_points(const std::filesystem::path& file, const std::uint8_t* data, const LasHeader& h,
                   PointCloud& cloud) {
  static const char* const kAxis[3] = {"x", "y", "z"};
  const auto world = [&](std::size_t i, std::size_t k) {
    const auto raw = load_le<std::int32_t>(data + i * h.record_length + 4 * k);
    return static_cast<double>(raw) * h.scale[k] + h.offset[k];
  };
  for (std::size_t k = 0; k < 3 && h.count > 0; ++k) cloud.origin[static_cast<int>(k)] = std::floor(world(0, k));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      const double w = world(i, k);
      const auto relative = static_cast<float>(w - cloud.origin[static_cast<int>(k)]);
      if (!std::isfinite(relative)) {
        std::string value;
        append_double(value, w);
        throw InputError(file, "point " + std::to_string(i) + ": " + kAxis[k] + " = " + kAxis[k] +
                                   " * scale + offset is " + value + ", " +
                                   (std::isfinite(w) ? "too far from the first point for float coordinates"
                                                     : "not a finite coordinate") +
                                   " (check the scale factors and offsets)");
      }
      cloud.points[i][static_cast<int>(k)] = relative;
    }
  }
}

ExtraField make_extra(const char* name, char type, int size, std::size_t n) {
  ExtraField f;
  f.name = name;
  f.type = type;
  f.size = size;
  f.data.resize(n * static_cast<std::size_t>(size));
  return f;
}

// Intensity, classification (as label), returns, GPS time, colour and NIR where the format has them.
void decode_attributes(const std::uint8_t* data, const LasHeader& h, const ReadOptions& options, PointCloud& cloud) {
  const PointFormat& f = kFormats[static_cast<std::size_t>(h.format)];
  const std::size_t n = cloud.size();
  cloud.intensity.resize(n);
  cloud.label.resize(n);
  std::vector<ExtraField> extras;
  extras.push_back(make_extra("return_number", 'U', 1, n));
  extras.push_back(make_extra("number_of_returns", 'U', 1, n));
  if (f.gps_time >= 0) extras.push_back(make_extra("gps_time", 'F', 8, n));
  if (f.rgb >= 0) {
    for (const char* c : {"red", "green", "blue"}) extras.push_back(make_extra(c, 'U', 2, n));
  }
  if (f.nir >= 0) extras.push_back(make_extra("nir", 'U', 2, n));
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = data + i * h.record_length;
    cloud.intensity[i] = static_cast<float>(load_le<std::uint16_t>(p + 12));
    const std::uint8_t returns = p[14];
    extras[0].data[i] = f.extended ? (returns & 0x0F) : (returns & 0x07);
    extras[1].data[i] = f.extended ? (returns >> 4) : ((returns >> 3) & 0x07);
    cloud.label[i] = f.extended ? p[16] : (p[15] & 0x1F);
    std::size_t e = 2;
    if (f.gps_time >= 0) std::memcpy(extras[e++].data.data() + 8 * i, p + f.gps_time, 8);
    for (int c = 0; f.rgb >= 0 && c < 3; ++c) std::memcpy(extras[e++].data.data() + 2 * i, p + f.rgb + 2 * c, 2);
    if (f.nir >= 0) std::memcpy(extras[e].data.data() + 2 * i, p + f.nir, 2);
  }
  if (options.keep_extra_fields) cloud.extra_fields = std::move(extras);
}

std::string field_names(const PointFormat& f, std::string& types) {
  std::string names = "x y z intensity return_number number_of_returns classification";
  types = "I4 I4 I4 U2 U1 U1 U1";
  if (f.gps_time >= 0) {
    names += " gps_time";
    types += " F8";
  }
  if (f.rgb >= 0) {
    names += " red green blue";
    types += " U2 U2 U2";
  }
  if (f.nir >= 0) {
    names += " nir";
    types += " U2";
  }
  return names;
}

}  // namespace

PointCloud read_las(const std::filesystem::path& file, const ReadOptions& options) {
  return read_las_bytes(file, read_file_bytes(file), options);
}

PointCloud read_las_bytes(const std::filesystem::path& file, const Bytes& bytes, const ReadOptions& options) {
  const LasHeader h = read_header(file, bytes);
  check_point_data(file, h, bytes.size());
  const std::uint8_t* data = bytes.data() + h.point_offset;
  PointCloud cloud;
  cloud.points.resize(static_cast<std::size_t>(h.count));
  decode_points(file, data, h, cloud);
  decode_attributes(data, h, options, cloud);
  cloud.set_unorganized();
  cloud.sensor_pose.translation() = -cloud.origin;  // LAS has no viewpoint: the world origin, as PCD's default
  return cloud;
}

CloudFileInfo las_info(const std::filesystem::path& file) {
  const Bytes bytes = read_file_prefix(file, kHeader14);
  const LasHeader h = read_header(file, bytes);
  CloudFileInfo info;
  info.format = "LAS 1." + std::to_string(h.minor) + " point format " + std::to_string(h.format);
  info.fields = field_names(kFormats[static_cast<std::size_t>(h.format)], info.types);
  info.points = h.count;
  info.width = static_cast<std::uint32_t>(std::min<std::uint64_t>(h.count, 0xffffffffU));
  info.height = 1;
  return info;
}

}  // namespace planemap::io_detail
