// PCD v0.7 (and the older .7 / 0.6 headers PCL still reads): ascii, binary and binary_compressed.
//
// binary_compressed, as PCL writes it: after the header, uint32 compressed size, uint32 uncompressed
// size, then LZF data that decompresses to a structure of arrays: all points' values of the first
// non-padding field, then all of the second, ... ('_' padding fields are not stored). PCL pads
// binary files with zero bytes after the data (to a page), so zero padding after the data is
// accepted; anything else there means the header lies about the size.
#include <lzf.h>

#include <cerrno>
#include <limits>
#include <string>
#include <utility>

#include "io/io_detail.hpp"
#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"

namespace planemap::io_detail {
namespace {

/// No real field has more elements (PCL's largest descriptors have a few hundred).
constexpr std::uint64_t kMaxFieldCount = 1U << 20;
/// LZF expands at most 264 bytes from a 3-byte back reference: a bigger ratio is corrupt.
constexpr std::uint64_t kMaxLzfRatio = 100;

struct PcdField {
  std::string name;
  char letter = 'F';
  int size = 4;
  ScalarType type = ScalarType::kF32;
  int count = 1;
  std::size_t offset = 0;  ///< In a point of binary data.
  [[nodiscard]] std::size_t bytes() const noexcept {
    return static_cast<std::size_t>(size) * static_cast<std::size_t>(count);
  }
  [[nodiscard]] bool padding() const noexcept { return name == "_"; }
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t point_step = 0;
  std::uint32_t width = 0;
  std::uint32_t height = 1;
  std::size_t points = 0;
  double viewpoint[7] = {0, 0, 0, 1, 0, 0, 0};
  PcdEncoding encoding = PcdEncoding::kBinary;
  std::string data_kind;
  std::size_t data_offset = 0;  ///< First byte after the DATA line.
  std::size_t data_line = 0;    ///< Line number of the DATA line.
};

/// The header's lines as given, before they are checked against each other.
struct RawHeader {
  std::vector<std::string> names, sizes, types, counts;
  std::string width, height, points, data;
  std::vector<std::string> viewpoint;
  bool has_data = false;
};

std::string printable(std::string_view text) {
  std::string out;
  for (const char c : text.substr(0, 60)) out += (c >= 32 && c < 127) ? c : '?';
  return out + (text.size() > 60 ? "..." : "");
}

std::vector<std::string> to_strings(const std::vector<std::string_view>& tokens) {
  return {tokens.begin() + 1, tokens.end()};
}

std::string single_value(const std::filesystem::path& file, const std::vector<std::string_view>& tokens,
                         std::size_t line) {
  if (tokens.size() != 2) {
    throw InputError(
        file, "header line " + std::to_string(line) + " (" + std::string(tokens[0]) + ") must have exactly one value");
  }
  return std::string(tokens[1]);
}

// Stores one header line in @p raw; returns false at the DATA line.
bool take_header_line(const std::filesystem::path& file, const std::vector<std::string_view>& tokens, std::size_t line,
                      RawHeader& raw) {
  using List = std::vector<std::string> RawHeader::*;
  using Value = std::string RawHeader::*;
  static constexpr std::pair<std::string_view, List> kLists[] = {
      {"FIELDS", &RawHeader::names}, {"COLUMNS", &RawHeader::names},  {"SIZE", &RawHeader::sizes},
      {"TYPE", &RawHeader::types},   {"COUNT", &RawHeader::counts},   {"VIEWPOINT", &RawHeader::viewpoint}};
  static constexpr std::pair<std::string_view, Value> kValues[] = {
      {"WIDTH", &RawHeader::width}, {"HEIGHT", &RawHeader::height}, {"POINTS", &RawHeader::points}};
  const std::string_view key = tokens[0];
  if (key == "VERSION") return true;
  for (const auto& [name, member] : kLists) {
    if (key == name) return (raw.*member = to_strings(tokens), true);
  }
  for (const auto& [name, member] : kValues) {
    if (key == name) return (raw.*member = single_value(file, tokens, line), true);
  }
  if (key != "DATA") {
    throw InputError(file, "unknown PCD header line " + std::to_string(line) + ": '" + printable(key) + "'");
  }
  raw.data = single_value(file, tokens, line);
  raw.has_data = true;
  return false;
}

// Reads header lines up to DATA; the data start right after that line.
RawHeader read_raw_header(const std::filesystem::path& file, const Bytes& bytes, PcdHeader& header) {
  const auto* begin = reinterpret_cast<const char*>(bytes.data());
  LineReader lines(begin, begin + bytes.size());
  RawHeader raw;
  std::string_view line;
  std::vector<std::string_view> tokens;
  while (lines.next(line)) {
    split_tokens(line, " \t", tokens);
    if (tokens.empty() || tokens[0].front() == '#') continue;
    if (!take_header_line(file, tokens, lines.line_number(), raw)) break;
  }
  if (!raw.has_data) throw InputError(file, "has no DATA line: not a PCD file, or its header is truncated");
  header.data_offset = static_cast<std::size_t>(lines.position() - begin);
  header.data_line = lines.line_number();
  return raw;
}

std::uint64_t header_number(const std::filesystem::path& file, const std::string& key, const std::string& text,
                            std::uint64_t max) {
  std::uint64_t value = 0;
  if (!parse_u64(text, value)) throw InputError(file, key + " '" + printable(text) + "' is not a whole number");
  if (value > max) {
    throw InputError(file, key + " " + text + " is absurd (more than " + std::to_string(max) + ")");
  }
  return value;
}

void check_list_length(const std::filesystem::path& file, const char* key, std::size_t n, std::size_t fields) {
  if (n != fields) {
    throw InputError(
        file, std::string(key) + " has " + std::to_string(n) + " values for " + std::to_string(fields) + " FIELDS");
  }
}

// FIELDS / SIZE / TYPE / COUNT -> typed fields with their offsets in a binary point.
void build_fields(const std::filesystem::path& file, const RawHeader& raw, PcdHeader& header) {
  if (raw.names.empty()) throw InputError(file, "header has no FIELDS");
  const std::size_t n = raw.names.size();
  check_list_length(file, "SIZE", raw.sizes.size(), n);
  check_list_length(file, "TYPE", raw.types.size(), n);
  if (!raw.counts.empty()) check_list_length(file, "COUNT", raw.counts.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    PcdField f;
    f.name = raw.names[i];
    f.size = static_cast<int>(header_number(file, "SIZE of field '" + f.name + "'", raw.sizes[i], 1024));
    f.letter = raw.types[i].size() == 1 ? raw.types[i][0] : '?';
    if (!scalar_type_from_pcd(f.letter, f.size, f.type)) {
      throw InputError(file, "field '" + f.name + "' has an unknown TYPE/SIZE combination: " + printable(raw.types[i]) +
                                 " " + raw.sizes[i]);
    }
    f.count =
        raw.counts.empty()
            ? 1
            : static_cast<int>(header_number(file, "COUNT of field '" + f.name + "'", raw.counts[i], kMaxFieldCount));
    if (f.count < 1) throw InputError(file, "field '" + f.name + "' has COUNT 0");
    f.offset = header.point_step;
    header.point_step += f.bytes();
    header.fields.push_back(std::move(f));
  }
  require_xyz(file, raw.names);
}

// WIDTH x HEIGHT must be POINTS; missing values default as PCL's reader does for old files.
void build_size(const std::filesystem::path& file, const RawHeader& raw, PcdHeader& header) {
  constexpr std::uint64_t kMax32 = std::numeric_limits<std::uint32_t>::max();
  const bool has_points = !raw.points.empty();
  const std::uint64_t points = has_points ? header_number(file, "POINTS", raw.points, kMax32 * kMax32) : 0;
  if (raw.width.empty() && !has_points) throw InputError(file, "header has neither WIDTH nor POINTS");
  const std::uint64_t width = raw.width.empty() ? points : header_number(file, "WIDTH", raw.width, kMax32);
  const std::uint64_t height = raw.height.empty() ? 1 : header_number(file, "HEIGHT", raw.height, kMax32);
  std::uint64_t product = 0;
  if (!checked_mul(width, height, product)) throw InputError(file, "WIDTH x HEIGHT overflows");
  if (has_points && product != points) {
    throw InputError(
        file, "POINTS " + raw.points + " != WIDTH " + std::to_string(width) + " x HEIGHT " + std::to_string(height));
  }
  if (width > kMax32) {
    throw InputError(file, "POINTS " + raw.points + " is absurd for an unorganized cloud (WIDTH is 32-bit)");
  }
  header.width = static_cast<std::uint32_t>(width);
  header.height = static_cast<std::uint32_t>(height);
  header.points = static_cast<std::size_t>(product);
}

void build_viewpoint(const std::filesystem::path& file, const RawHeader& raw, PcdHeader& header) {
  if (raw.viewpoint.empty()) return;
  if (raw.viewpoint.size() != 7) {
    throw InputError(
        file, "VIEWPOINT has " + std::to_string(raw.viewpoint.size()) + " values, expected 7 (tx ty tz qw qx qy qz)");
  }
  for (std::size_t i = 0; i < 7; ++i) {
    if (!parse_double(raw.viewpoint[i], header.viewpoint[i])) {
      throw InputError(file, "VIEWPOINT value '" + printable(raw.viewpoint[i]) + "' is not a number");
    }
  }
}

void build_encoding(const std::filesystem::path& file, const RawHeader& raw, PcdHeader& header) {
  static constexpr std::pair<std::string_view, PcdEncoding> kKinds[] = {
      {"ascii", PcdEncoding::kAscii}, {"binary", PcdEncoding::kBinary}, {"binary_compressed", PcdEncoding::kBinaryCompressed}};
  header.data_kind = raw.data;
  for (const auto& [name, encoding] : kKinds) {
    if (raw.data == name) {
      header.encoding = encoding;
      return;
    }
  }
  throw InputError(file, "unknown DATA kind '" + printable(raw.data) + "' (expected ascii, binary or binary_compressed)");
}

PcdHeader parse_header(const std::filesystem::path& file, const Bytes& bytes) {
  PcdHeader header;
  const RawHeader raw = read_raw_header(file, bytes, header);
  build_fields(file, raw, header);
  build_size(file, raw, header);
  build_viewpoint(file, raw, header);
  build_encoding(file, raw, header);
  return header;
}

// ---- reading the data ----

DecodeInput decode_input(const PcdHeader& header, const std::filesystem::path& file) {
  DecodeInput input;
  input.points = header.points;
  input.width = header.width;
  input.height = header.height;
  input.sensor_pose = pose_from_viewpoint(file, header.viewpoint);
  return input;
}

void check_trailing(const std::filesystem::path& file, const std::uint8_t* end_of_data, const std::uint8_t* end,
                    const PcdHeader& header) {
  if (only_padding(end_of_data, end)) return;
  throw InputError(file, "has " + std::to_string(end - end_of_data) + " bytes of data after the " +
                             std::to_string(header.points) +
                             " points its header declares: POINTS, WIDTH x HEIGHT or SIZE is wrong");
}

// Array of structures: each field at its offset in every point_step bytes.
void view_binary(const std::filesystem::path& file, const Bytes& bytes, const PcdHeader& header, DecodeInput& input) {
  const std::size_t available = bytes.size() - header.data_offset;
  std::uint64_t expected = 0;
  if (!checked_mul(header.points, header.point_step, expected)) {
    throw InputError(file, "header declares an absurd amount of point data (" + std::to_string(header.points) +
                               " points x " + std::to_string(header.point_step) + " bytes)");
  }
  if (expected > available) {
    throw InputError(file, "expected " + std::to_string(expected) + " bytes of point data (" +
                               std::to_string(header.points) + " points x " + std::to_string(header.point_step) +
                               " bytes), file has " + std::to_string(available));
  }
  const std::uint8_t* data = bytes.data() + header.data_offset;
  check_trailing(file, data + expected, bytes.data() + bytes.size(), header);
  for (const auto& f : header.fields) {
    if (f.padding()) continue;
    input.fields.push_back({f.name, f.type, f.count, data + f.offset, header.point_step});
  }
}

std::size_t stored_point_bytes(const PcdHeader& header) {
  std::size_t bytes = 0;
  for (const auto& f : header.fields) bytes += f.padding() ? 0 : f.bytes();
  return bytes;
}

struct LzfBlock {
  std::uint32_t compressed = 0;
  std::uint32_t uncompressed = 0;
  const std::uint8_t* data = nullptr;
};

// The two sizes before the LZF data must agree with the header and with the file.
LzfBlock lzf_block(const std::filesystem::path& file, const Bytes& bytes, const PcdHeader& header) {
  const std::size_t available = bytes.size() - header.data_offset;
  if (available < 8) {
    throw InputError(
        file, "binary_compressed data is truncated: expected 8 bytes of sizes, file has " + std::to_string(available));
  }
  LzfBlock block;
  block.compressed = load_le<std::uint32_t>(bytes.data() + header.data_offset);
  block.uncompressed = load_le<std::uint32_t>(bytes.data() + header.data_offset + 4);
  block.data = bytes.data() + header.data_offset + 8;
  std::uint64_t expected = 0;
  if (!checked_mul(header.points, stored_point_bytes(header), expected) || expected != block.uncompressed) {
    throw InputError(file, "LZF uncompressed size " + std::to_string(block.uncompressed) +
                               " does not match the header's " + std::to_string(header.points) + " points x " +
                               std::to_string(stored_point_bytes(header)) + " bytes");
  }
  if (block.compressed > available - 8) {
    throw InputError(file, "expected " + std::to_string(block.compressed) + " bytes of LZF data, file has " +
                               std::to_string(available - 8));
  }
  if (block.uncompressed > kMaxLzfRatio * block.compressed + 64) {
    throw InputError(file, "LZF sizes are corrupt: " + std::to_string(block.compressed) +
                               " compressed bytes cannot hold " + std::to_string(block.uncompressed));
  }
  check_trailing(file, block.data + block.compressed, bytes.data() + bytes.size(), header);
  return block;
}

Bytes decompress(const std::filesystem::path& file, const LzfBlock& block) {
  Bytes out(block.uncompressed);
  if (block.uncompressed == 0) return out;
  errno = 0;
  const unsigned int got = lzf_decompress(block.data, block.compressed, out.data(), block.uncompressed);
  if (got != block.uncompressed) {
    const std::string why =
        got == 0 && errno == E2BIG ? "the data decompress to more than the declared size" : "the data are corrupt";
    throw InputError(file, "LZF decompression failed (" + why + "): got " + std::to_string(got) + " of " +
                               std::to_string(block.uncompressed) + " bytes");
  }
  return out;
}

// Structure of arrays: each stored field's values contiguous, in header order.
void view_compressed(const PcdHeader& header, const Bytes& soa, DecodeInput& input) {
  std::size_t start = 0;
  for (const auto& f : header.fields) {
    if (f.padding()) continue;
    input.fields.push_back({f.name, f.type, f.count, field_base(soa.data(), start), f.bytes()});
    start += f.bytes() * header.points;
  }
}

bool is_rgb_name(std::string_view name) noexcept { return name == "rgb" || name == "rgba"; }

// PCL writes float rgb as the decimal of its bits (many colours are NaN as floats).
bool is_bits_token(std::string_view token) noexcept {
  return !token.empty() && token.find_first_not_of("0123456789") == std::string_view::npos;
}

void parse_ascii_point(const std::filesystem::path& file, const PcdHeader& header,
                       const std::vector<std::string_view>& tokens, std::size_t line, std::uint8_t* point) {
  std::size_t t = 0;
  for (const auto& f : header.fields) {
    for (int k = 0; k < f.count; ++k, ++t) {
      if (f.padding()) continue;
      const bool bits = f.type == ScalarType::kF32 && is_rgb_name(f.name) && is_bits_token(tokens[t]);
      const std::string error = parse_scalar(tokens[t], bits ? ScalarType::kU32 : f.type,
                                             point + f.offset + static_cast<std::size_t>(k * f.size));
      if (!error.empty()) {
        throw InputError(file, "line " + std::to_string(line) + ", field '" + f.name + "': " + error);
      }
    }
  }
}

std::size_t values_per_point(const PcdHeader& header) {
  std::size_t n = 0;
  for (const auto& f : header.fields) n += static_cast<std::size_t>(f.count);
  return n;
}

// Refuses absurd counts before allocating, loosely, so that a truncated file gets a per-line message.
void check_ascii_size(const std::filesystem::path& file, const PcdHeader& header, std::size_t available) {
  const std::size_t per_point = values_per_point(header);
  std::uint64_t min_bytes = 0;
  if (!checked_mul(header.points, per_point, min_bytes) || min_bytes > available + 1) {
    throw InputError(file, "header declares " + std::to_string(header.points) + " points of " +
                               std::to_string(per_point) + " values, but the file has only " +
                               std::to_string(available) + " bytes of ascii data");
  }
}

// One point per non-empty line, exactly as many values as COUNT says, exactly POINTS lines.
Bytes parse_ascii(const std::filesystem::path& file, const Bytes& bytes, const PcdHeader& header) {
  check_ascii_size(file, header, bytes.size() - header.data_offset);
  const std::size_t per_point = values_per_point(header);
  Bytes aos(header.points * header.point_step);
  const auto* begin = reinterpret_cast<const char*>(bytes.data());
  LineReader lines(begin + header.data_offset, begin + bytes.size(), header.data_line + 1);
  std::string_view line;
  std::vector<std::string_view> tokens;
  std::size_t point = 0;
  while (lines.next(line)) {
    split_tokens(line, " \t", tokens);
    if (tokens.empty()) continue;
    if (point == header.points) {
      throw InputError(file, "has more than the " + std::to_string(header.points) +
                                 " points its header declares (line " + std::to_string(lines.line_number()) + ")");
    }
    if (tokens.size() != per_point) {
      throw InputError(file, "line " + std::to_string(lines.line_number()) + " has " + std::to_string(tokens.size()) +
                                 " values, expected " + std::to_string(per_point));
    }
    parse_ascii_point(file, header, tokens, lines.line_number(), aos.data() + point * header.point_step);
    ++point;
  }
  if (point != header.points) {
    throw InputError(file, "expected " + std::to_string(header.points) + " points, file has " + std::to_string(point) +
                               " (the ascii data end at line " + std::to_string(lines.line_number()) + ")");
  }
  return aos;
}

void view_aos(const PcdHeader& header, const Bytes& aos, DecodeInput& input) {
  for (const auto& f : header.fields) {
    if (f.padding()) continue;
    input.fields.push_back({f.name, f.type, f.count, field_base(aos.data(), f.offset), header.point_step});
  }
}

// ---- writing ----

std::string header_text(const PointCloud& cloud, const OutLayout& layout, PcdEncoding encoding) {
  static const char* const kData[] = {"ascii", "binary", "binary_compressed"};
  std::string names, sizes, types, counts;
  for (const auto& f : layout.fields) {
    const bool rgb_bits = encoding == PcdEncoding::kAscii && f.type == ScalarType::kF32 && is_rgb_name(f.name);
    names += " " + f.name;
    sizes += " " + std::to_string(scalar_size(f.type));
    types += std::string(" ") + (rgb_bits ? 'U' : pcd_type_letter(f.type));
    counts += " " + std::to_string(f.count);
  }
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names + "\nSIZE" + sizes + "\nTYPE" +
         types + "\nCOUNT" + counts + "\nWIDTH " + std::to_string(cloud.width) + "\nHEIGHT " +
         std::to_string(cloud.height) + "\nVIEWPOINT " + viewpoint_text(world_sensor_pose(cloud)) + "\nPOINTS " +
         std::to_string(cloud.size()) + "\nDATA " + kData[static_cast<int>(encoding)] + "\n";
}

Bytes to_structure_of_arrays(const OutLayout& layout, const Bytes& aos, std::size_t n) {
  Bytes soa(aos.size());
  std::uint8_t* dst = soa.data();
  for (const auto& f : layout.fields) {
    const std::size_t bytes = f.bytes();
    for (std::size_t i = 0; i < n; ++i, dst += bytes) {
      std::memcpy(dst, aos.data() + i * layout.point_step + f.offset, bytes);
    }
  }
  return soa;
}

Bytes compress(const Bytes& soa) {
  if (soa.size() > std::numeric_limits<std::uint32_t>::max() / 2) {
    throw InvalidArgument("point cloud is too large for PCD binary_compressed (" + std::to_string(soa.size()) +
                          " bytes; the format stores 32-bit sizes): use binary");
  }
  // LZF expands incompressible data by at most one byte in 32.
  Bytes out(8 + soa.size() + soa.size() / 16 + 64);
  const auto in_size = static_cast<unsigned int>(soa.size());
  const unsigned int size =
      soa.empty() ? 0 : lzf_compress(soa.data(), in_size, out.data() + 8, static_cast<unsigned int>(out.size() - 8));
  if (!soa.empty() && size == 0) {
    throw OutputError("LZF compression failed for " + std::to_string(soa.size()) + " bytes");
  }
  std::memcpy(out.data(), &size, 4);
  std::memcpy(out.data() + 4, &in_size, 4);
  out.resize(8 + size);
  return out;
}

void append_ascii_points(std::string& text, const OutLayout& layout, const Bytes& aos, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* point = aos.data() + i * layout.point_step;
    for (std::size_t f = 0; f < layout.fields.size(); ++f) {
      const auto& field = layout.fields[f];
      const bool rgb_bits = field.type == ScalarType::kF32 && is_rgb_name(field.name);
      for (int k = 0; k < field.count; ++k) {
        if (f > 0 || k > 0) text += ' ';
        append_scalar(text, point + field.offset + static_cast<std::size_t>(k * scalar_size(field.type)),
                      rgb_bits ? ScalarType::kU32 : field.type);
      }
    }
    text += '\n';
  }
}

void write_bytes(std::ostream& out, const Bytes& bytes) {
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::string info_types(const PcdHeader& header) {
  std::string types;
  for (const auto& f : header.fields) {
    types += (types.empty() ? "" : " ") + std::string(1, f.letter) + std::to_string(f.size) +
             (f.count == 1 ? "" : "x" + std::to_string(f.count));
  }
  return types;
}

}  // namespace

PointCloud read_pcd(const std::filesystem::path& file, const ReadOptions& options) {
  return read_pcd_bytes(file, read_file_bytes(file), options);
}

PointCloud read_pcd_bytes(const std::filesystem::path& file, const Bytes& bytes, const ReadOptions& options) {
  const PcdHeader header = parse_header(file, bytes);
  DecodeInput input = decode_input(header, file);
  Bytes decoded;  // the points' values, where binary data cannot be used in place
  switch (header.encoding) {
    case PcdEncoding::kBinary: view_binary(file, bytes, header, input); break;
    case PcdEncoding::kBinaryCompressed:
      decoded = decompress(file, lzf_block(file, bytes, header));
      view_compressed(header, decoded, input);
      break;
    case PcdEncoding::kAscii:
      decoded = parse_ascii(file, bytes, header);
      view_aos(header, decoded, input);
      break;
  }
  return decode_cloud(file, input, options);
}

void write_pcd(const std::filesystem::path& file, const PointCloud& cloud, PcdEncoding encoding) {
  const OutLayout layout = make_layout(cloud);
  const Bytes aos = encode_points(cloud, layout);
  std::string text = header_text(cloud, layout, encoding);
  Bytes binary;
  if (encoding == PcdEncoding::kAscii) {
    append_ascii_points(text, layout, aos, cloud.size());
  } else if (encoding == PcdEncoding::kBinaryCompressed) {
    binary = compress(to_structure_of_arrays(layout, aos, cloud.size()));
  }
  const Bytes& data = encoding == PcdEncoding::kBinary ? aos : binary;
  write_file_atomically(file, [&](std::ostream& out) {
    out << text;
    write_bytes(out, data);
  });
}

CloudFileInfo pcd_info(const std::filesystem::path& file) {
  const PcdHeader header = parse_header(file, read_file_prefix(file, 1U << 20));
  CloudFileInfo info;
  info.format = "PCD " + header.data_kind;
  for (const auto& f : header.fields) info.fields += (info.fields.empty() ? "" : " ") + f.name;
  info.types = info_types(header);
  info.points = header.points;
  info.width = header.width;
  info.height = header.height;
  return info;
}

}  // namespace planemap::io_detail
