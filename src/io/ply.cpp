// PLY: ascii, binary_little_endian, binary_big_endian. The vertex element becomes the cloud; every
// other element (faces, range grids, cameras) is skipped, list properties included, after checking
// that the data are complete.
//
// Organized clouds use the range-image convention (obj_info num_cols / num_rows, as PCL and the
// Stanford scanner files do), and the sensor pose a "comment VIEWPOINT tx ty tz qw qx qy qz" line.
// Colours are uchar red green blue [alpha] properties, packed into PCL's rgb / rgba field on reading.
#include <algorithm>
#include <limits>
#include <string>

#include "io/io_detail.hpp"
#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"

namespace planemap::io_detail {
namespace {

struct PlyProperty {
  std::string name;
  ScalarType type = ScalarType::kF32;
  bool is_list = false;
  ScalarType count_type = ScalarType::kU8;  ///< For lists: the type of the element count.
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;

  [[nodiscard]] bool has_lists() const noexcept {
    return std::any_of(properties.begin(), properties.end(), [](const PlyProperty& p) { return p.is_list; });
  }
  /// Bytes of the scalar properties (and list counts): the smallest binary size of one instance.
  [[nodiscard]] std::size_t min_size() const noexcept {
    std::size_t size = 0;
    for (const auto& p : properties) size += static_cast<std::size_t>(scalar_size(p.is_list ? p.count_type : p.type));
    return size;
  }
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::string format_name;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;
  std::size_t end_line = 0;  ///< Line number of end_header.
  std::uint64_t cols = 0, rows = 0;
  bool has_viewpoint = false;
  double viewpoint[7] = {0, 0, 0, 1, 0, 0, 0};
};

bool ply_type(std::string_view name, ScalarType& out) noexcept {
  static constexpr std::pair<std::string_view, ScalarType> kTypes[] = {
      {"char", ScalarType::kI8},    {"int8", ScalarType::kI8},     {"uchar", ScalarType::kU8},
      {"uint8", ScalarType::kU8},   {"short", ScalarType::kI16},   {"int16", ScalarType::kI16},
      {"ushort", ScalarType::kU16}, {"uint16", ScalarType::kU16},  {"int", ScalarType::kI32},
      {"int32", ScalarType::kI32},  {"uint", ScalarType::kU32},    {"uint32", ScalarType::kU32},
      {"float", ScalarType::kF32},  {"float32", ScalarType::kF32}, {"double", ScalarType::kF64},
      {"float64", ScalarType::kF64}};
  for (const auto& [n, t] : kTypes) {
    if (n == name) {
      out = t;
      return true;
    }
  }
  return false;
}

const char* ply_type_name(ScalarType type) {
  switch (type) {
    case ScalarType::kI8: return "char";
    case ScalarType::kU8: return "uchar";
    case ScalarType::kI16: return "short";
    case ScalarType::kU16: return "ushort";
    case ScalarType::kI32: return "int";
    case ScalarType::kU32: return "uint";
    case ScalarType::kF32: return "float";
    case ScalarType::kF64: return "double";
    case ScalarType::kI64:
    case ScalarType::kU64: break;
  }
  return nullptr;  // PLY has no 64-bit integers
}

[[noreturn]] void header_error(const std::filesystem::path& file, std::size_t line, const std::string& what) {
  throw InputError(file, "PLY header line " + std::to_string(line) + ": " + what);
}

ScalarType property_type(const std::filesystem::path& file, std::size_t line, std::string_view name) {
  ScalarType type = ScalarType::kF32;
  if (!ply_type(name, type)) header_error(file, line, "unknown property type '" + std::string(name) + "'");
  return type;
}

void take_property(const std::filesystem::path& file, std::size_t line, const std::vector<std::string_view>& tokens,
                   PlyHeader& header) {
  if (header.elements.empty()) header_error(file, line, "property before any element");
  PlyProperty p;
  if (tokens.size() == 5 && tokens[1] == "list") {
    p.is_list = true;
    p.count_type = property_type(file, line, tokens[2]);
    p.type = property_type(file, line, tokens[3]);
    p.name = tokens[4];
  } else if (tokens.size() == 3) {
    p.type = property_type(file, line, tokens[1]);
    p.name = tokens[2];
  } else {
    header_error(file, line, "malformed property line");
  }
  header.elements.back().properties.push_back(std::move(p));
}

void take_element(const std::filesystem::path& file, std::size_t line, const std::vector<std::string_view>& tokens,
                  PlyHeader& header) {
  PlyElement e;
  if (tokens.size() != 3 || !parse_u64(tokens[2], e.count)) header_error(file, line, "malformed element line");
  e.name = tokens[1];
  header.elements.push_back(std::move(e));
}

void take_format(const std::filesystem::path& file, std::size_t line, const std::vector<std::string_view>& tokens,
                 PlyHeader& header) {
  static constexpr std::pair<std::string_view, PlyEncoding> kFormats[] = {
      {"ascii", PlyEncoding::kAscii},
      {"binary_little_endian", PlyEncoding::kBinaryLittleEndian},
      {"binary_big_endian", PlyEncoding::kBinaryBigEndian}};
  if (tokens.size() != 3) header_error(file, line, "malformed format line");
  for (const auto& [name, encoding] : kFormats) {
    if (tokens[1] != name) continue;
    header.format_name = name;
    header.encoding = encoding;
    return;
  }
  header_error(file, line, "unknown format '" + std::string(tokens[1]) + "'");
}

// Comments and obj_info carry what PLY has no keyword for: organization and sensor pose.
void take_info(const std::vector<std::string_view>& tokens, PlyHeader& header) {
  if (tokens.size() == 3 && tokens[0] == "obj_info" && (tokens[1] == "num_cols" || tokens[1] == "num_rows")) {
    std::uint64_t value = 0;
    if (parse_u64(tokens[2], value)) (tokens[1] == "num_cols" ? header.cols : header.rows) = value;
  }
  if (tokens.size() == 9 && tokens[0] == "comment" && tokens[1] == "VIEWPOINT") {
    double v[7];
    for (int i = 0; i < 7; ++i) {
      if (!parse_double(tokens[static_cast<std::size_t>(i) + 2], v[i])) return;
    }
    std::copy(std::begin(v), std::end(v), header.viewpoint);
    header.has_viewpoint = true;
  }
}

// Returns false at end_header.
bool take_header_line(const std::filesystem::path& file, std::size_t line, const std::vector<std::string_view>& tokens,
                      PlyHeader& header) {
  const std::string_view key = tokens[0];
  if (key == "end_header") return false;
  if (key == "format") {
    take_format(file, line, tokens, header);
  } else if (key == "element") {
    take_element(file, line, tokens, header);
  } else if (key == "property") {
    take_property(file, line, tokens, header);
  } else if (key == "comment" || key == "obj_info") {
    take_info(tokens, header);
  } else {
    header_error(file, line, "unknown keyword '" + std::string(key.substr(0, 40)) + "'");
  }
  return true;
}

PlyHeader parse_header(const std::filesystem::path& file, const Bytes& bytes) {
  const auto* begin = reinterpret_cast<const char*>(bytes.data());
  LineReader lines(begin, begin + bytes.size());
  std::string_view line;
  if (!lines.next(line) || line != "ply") throw InputError(file, "not a PLY file (the first line is not 'ply')");
  PlyHeader header;
  std::vector<std::string_view> tokens;
  bool ended = false;
  while (!ended && lines.next(line)) {
    split_tokens(line, " \t", tokens);
    ended = !tokens.empty() && !take_header_line(file, lines.line_number(), tokens, header);
  }
  if (!ended) throw InputError(file, "PLY header has no end_header line (truncated?)");
  if (header.format_name.empty()) throw InputError(file, "PLY header has no format line");
  header.data_offset = static_cast<std::size_t>(lines.position() - begin);
  header.end_line = lines.line_number();
  return header;
}

const PlyElement& vertex_element(const std::filesystem::path& file, const PlyHeader& header) {
  const auto it = std::find_if(header.elements.begin(), header.elements.end(),
                               [](const PlyElement& e) { return e.name == "vertex"; });
  if (it == header.elements.end()) throw InputError(file, "PLY file has no vertex element");
  std::vector<std::string> names;
  for (const auto& p : it->properties) {
    if (!p.is_list) names.push_back(p.name);
  }
  require_xyz(file, names);
  return *it;
}

// ---- binary ----

// A loop of swaps rather than std::reverse, which GCC 12 at -march=x86-64-v2 reports as writing past
// the 8-byte buffers it is given (a false -Wstringop-overflow).
void swap_bytes(std::uint8_t* p, int size) noexcept {
  for (int i = 0, j = size - 1; i < j; ++i, --j) std::swap(p[i], p[j]);
}

std::uint64_t load_count(const std::uint8_t* p, ScalarType type, bool swap) {
  std::uint8_t bytes[8];
  const int size = scalar_size(type);
  std::memcpy(bytes, p, static_cast<std::size_t>(size));
  if (swap) swap_bytes(bytes, size);
  return visit_scalar_type(type, [&](auto tag) -> std::uint64_t {
    const auto value = load_le<decltype(tag)>(bytes);
    return value < 0 ? ~std::uint64_t{0} : static_cast<std::uint64_t>(value);  // negative counts are corrupt
  });
}

/// Reads binary instances of an element: scalar properties copied (byte-swapped if needed) to @p out
/// when it is not null, lists skipped. @return the position after the element.
class BinaryWalker {
 public:
  BinaryWalker(const std::filesystem::path& file, const std::uint8_t* end, bool swap)
      : file_(file), end_(end), swap_(swap) {}

  const std::uint8_t* walk(const PlyElement& element, const std::uint8_t* pos, std::uint8_t* out) const {
    // Without lists the element's size is count x its properties: checked (and skipped) at once. An
    // element of no properties takes no bytes whatever its count, so visiting its instances one by
    // one could take billions of iterations over nothing.
    if (!element.has_lists()) {
      const std::uint8_t* after = skip_fixed(element, pos);
      if (out == nullptr) return after;
    }
    for (std::uint64_t i = 0; i < element.count; ++i) {
      for (const auto& p : element.properties) {
        pos = p.is_list ? skip_list(element, p, i, pos) : copy(element, p, i, pos, out);
      }
    }
    return pos;
  }

 private:
  void need(const PlyElement& element, std::uint64_t i, const std::uint8_t* pos, std::uint64_t bytes) const {
    if (bytes > static_cast<std::uint64_t>(end_ - pos)) {
      throw InputError(file_, "binary data end inside " + element.name + " " + std::to_string(i) + " of " +
                                  std::to_string(element.count) + ": the file is truncated or its header is wrong");
    }
  }
  const std::uint8_t* skip_fixed(const PlyElement& element, const std::uint8_t* pos) const {
    std::uint64_t bytes = 0;
    if (!checked_mul(element.count, element.min_size(), bytes) || bytes > static_cast<std::uint64_t>(end_ - pos)) {
      throw InputError(file_, "expected " + std::to_string(bytes) + " bytes for " + std::to_string(element.count) +
                                  " " + element.name + " elements, file has " + std::to_string(end_ - pos));
    }
    return pos + bytes;
  }
  const std::uint8_t* skip_list(const PlyElement& element, const PlyProperty& p, std::uint64_t i,
                                const std::uint8_t* pos) const {
    need(element, i, pos, static_cast<std::uint64_t>(scalar_size(p.count_type)));
    const std::uint64_t n = load_count(pos, p.count_type, swap_);
    pos += scalar_size(p.count_type);
    std::uint64_t bytes = 0;
    if (!checked_mul(n, static_cast<std::uint64_t>(scalar_size(p.type)), bytes)) bytes = ~std::uint64_t{0};
    need(element, i, pos, bytes);
    return pos + bytes;
  }
  const std::uint8_t* copy(const PlyElement& element, const PlyProperty& p, std::uint64_t i, const std::uint8_t* pos,
                           std::uint8_t*& out) const {
    const int size = scalar_size(p.type);
    need(element, i, pos, static_cast<std::uint64_t>(size));
    if (out != nullptr) {
      std::memcpy(out, pos, static_cast<std::size_t>(size));
      if (swap_) swap_bytes(out, size);
      out += size;
    }
    return pos + size;
  }

  const std::filesystem::path& file_;
  const std::uint8_t* end_;
  bool swap_;
};

std::size_t scalar_bytes(const PlyElement& element) {
  std::size_t size = 0;
  for (const auto& p : element.properties) size += p.is_list ? 0 : static_cast<std::size_t>(scalar_size(p.type));
  return size;
}

// Views of the vertex properties in @p aos (scalar properties only, packed in header order).
void view_vertices(const PlyElement& vertex, const std::uint8_t* aos, DecodeInput& input) {
  const std::size_t step = scalar_bytes(vertex);
  std::size_t offset = 0;
  for (const auto& p : vertex.properties) {
    if (p.is_list) continue;
    input.fields.push_back({p.name, p.type, 1, field_base(aos, offset), step});
    offset += static_cast<std::size_t>(scalar_size(p.type));
  }
}

void check_end(const std::filesystem::path& file, const std::uint8_t* pos, const std::uint8_t* end) {
  if (only_padding(pos, end)) return;
  throw InputError(file, "has " + std::to_string(end - pos) +
                             " bytes after the elements its header declares: an element count is wrong");
}

// Little-endian vertices without lists are used in place; otherwise they are packed into @p packed.
void read_binary(const std::filesystem::path& file, const Bytes& bytes, const PlyHeader& header,
                 const PlyElement& vertex, Bytes& packed, DecodeInput& input) {
  const std::uint8_t* end = bytes.data() + bytes.size();
  const BinaryWalker walker(file, end, header.encoding == PlyEncoding::kBinaryBigEndian);
  const std::uint8_t* pos = bytes.data() + header.data_offset;
  for (const auto& element : header.elements) {
    if (&element != &vertex) {
      pos = walker.walk(element, pos, nullptr);
      continue;
    }
    const bool in_place = !vertex.has_lists() && header.encoding == PlyEncoding::kBinaryLittleEndian;
    if (in_place) {
      view_vertices(vertex, pos, input);
      pos = walker.walk(vertex, pos, nullptr);
      continue;
    }
    std::uint64_t min_bytes = 0;
    if (!checked_mul(vertex.count, vertex.min_size(), min_bytes) || min_bytes > static_cast<std::uint64_t>(end - pos)) {
      throw InputError(file, "expected at least " + std::to_string(min_bytes) + " bytes for " +
                                 std::to_string(vertex.count) + " vertices, file has " + std::to_string(end - pos));
    }
    packed.resize(static_cast<std::size_t>(vertex.count) * scalar_bytes(vertex));
    pos = walker.walk(vertex, pos, packed.data());
    view_vertices(vertex, packed.data(), input);
  }
  check_end(file, pos, end);
}

// ---- ascii ----

class AsciiWalker {
 public:
  AsciiWalker(const std::filesystem::path& file, const Bytes& bytes, const PlyHeader& header)
      : file_(file),
        lines_(reinterpret_cast<const char*>(bytes.data()) + header.data_offset,
               reinterpret_cast<const char*>(bytes.data()) + bytes.size(), header.end_line + 1),
        remaining_(bytes.size() - header.data_offset) {}

  // One instance per line; scalar values parsed into @p out when it is not null.
  void walk(const PlyElement& element, std::uint8_t* out) {
    std::uint64_t min_bytes = 0;
    if (!checked_mul(element.count, 2, min_bytes) || min_bytes > remaining_ + 1) {
      throw InputError(file_, "header declares " + std::to_string(element.count) + " " + element.name +
                                  " elements, but the file has only " + std::to_string(remaining_) + " bytes of data");
    }
    for (std::uint64_t i = 0; i < element.count; ++i) {
      next_line(element, i);
      parse_instance(element, i, out);
    }
  }

  void check_end() {
    std::string_view line;
    while (lines_.next(line)) {
      split_tokens(line, " \t", tokens_);
      if (!tokens_.empty()) {
        throw InputError(file_, "line " + std::to_string(lines_.line_number()) +
                                    ": data after the elements the header declares (an element count is wrong)");
      }
    }
  }

 private:
  void next_line(const PlyElement& element, std::uint64_t i) {
    std::string_view line;
    do {
      if (!lines_.next(line)) {
        throw InputError(file_, "expected " + std::to_string(element.count) + " " + element.name +
                                    " elements, file has " + std::to_string(i) + " (the data end at line " +
                                    std::to_string(lines_.line_number()) + ")");
      }
      split_tokens(line, " \t", tokens_);
    } while (tokens_.empty());
  }

  [[noreturn]] void line_error(const std::string& what) const {
    throw InputError(file_, "line " + std::to_string(lines_.line_number()) + ": " + what);
  }

  void parse_instance(const PlyElement& element, std::uint64_t i, std::uint8_t*& out) {
    std::size_t t = 0;
    for (const auto& p : element.properties) {
      if (t >= tokens_.size()) line_error("too few values for " + element.name + " " + std::to_string(i));
      if (p.is_list) {
        std::uint64_t n = 0;
        if (!parse_u64(tokens_[t], n)) line_error("list length '" + std::string(tokens_[t]) + "' is not a count");
        if (n > tokens_.size() - t - 1) line_error("list '" + p.name + "' has fewer values than its length");
        t += 1 + static_cast<std::size_t>(n);
        continue;
      }
      if (out != nullptr) {
        const std::string error = parse_scalar(tokens_[t], p.type, out);
        if (!error.empty()) line_error("property '" + p.name + "': " + error);
        out += scalar_size(p.type);
      }
      ++t;
    }
    if (t != tokens_.size()) {
      line_error("has " + std::to_string(tokens_.size()) + " values, " + element.name + " " + std::to_string(i) +
                 " needs " + std::to_string(t));
    }
  }

  const std::filesystem::path& file_;
  LineReader lines_;
  std::size_t remaining_;
  std::vector<std::string_view> tokens_;
};

void read_ascii(const std::filesystem::path& file, const Bytes& bytes, const PlyHeader& header,
                const PlyElement& vertex, Bytes& packed, DecodeInput& input) {
  AsciiWalker walker(file, bytes, header);
  for (const auto& element : header.elements) {
    if (&element != &vertex) {
      walker.walk(element, nullptr);
      continue;
    }
    if (vertex.count > bytes.size()) {  // each vertex needs a line: refuse before allocating
      throw InputError(file, "header declares " + std::to_string(vertex.count) + " vertices, file has " +
                                 std::to_string(bytes.size()) + " bytes");
    }
    packed.resize(static_cast<std::size_t>(vertex.count) * scalar_bytes(vertex));
    walker.walk(vertex, packed.data());
    view_vertices(vertex, packed.data(), input);
  }
  walker.check_end();
}

// A range grid whose size is not the vertex count (Stanford scans keep only valid points) is unorganized.
bool is_organized(const PlyHeader& header, const PlyElement& vertex) noexcept {
  std::uint64_t grid = 0;
  return header.rows > 1 && checked_mul(header.cols, header.rows, grid) && grid == vertex.count;
}

DecodeInput decode_input(const std::filesystem::path& file, const PlyHeader& header, const PlyElement& vertex) {
  if (vertex.count > std::numeric_limits<std::uint32_t>::max()) {
    throw InputError(file, "vertex count " + std::to_string(vertex.count) + " is absurd (more than 2^32 - 1)");
  }
  DecodeInput input;
  input.points = static_cast<std::size_t>(vertex.count);
  if (is_organized(header, vertex)) {
    input.width = static_cast<std::uint32_t>(header.cols);
    input.height = static_cast<std::uint32_t>(header.rows);
  }
  if (header.has_viewpoint) input.sensor_pose = pose_from_viewpoint(file, header.viewpoint);
  return input;
}

// ---- colours ----

int find_channel(const PointCloud& cloud, std::string_view name) {
  for (std::size_t e = 0; e < cloud.extra_fields.size(); ++e) {
    const auto& f = cloud.extra_fields[e];
    if (f.name == name && f.type == 'U' && f.size == 1 && f.count == 1) return static_cast<int>(e);
  }
  return -1;
}

bool has_extra(const PointCloud& cloud, std::string_view name) {
  return std::any_of(cloud.extra_fields.begin(), cloud.extra_fields.end(),
                     [&](const ExtraField& f) { return f.name == name; });
}

// uchar red green blue [alpha] become one packed field, as PCL stores colours: rgba (uint32) with
// alpha, else rgb (float bits, alpha byte 0), little-endian bytes b g r a.
void merge_colour_channels(PointCloud& cloud) {
  const int r = find_channel(cloud, "red"), g = find_channel(cloud, "green"), b = find_channel(cloud, "blue");
  const int a = find_channel(cloud, "alpha");
  if (r < 0 || g < 0 || b < 0 || has_extra(cloud, "rgb") || has_extra(cloud, "rgba")) return;
  const auto& fields = cloud.extra_fields;
  ExtraField packed{a >= 0 ? "rgba" : "rgb", a >= 0 ? 'U' : 'F', 4, 1, std::vector<std::uint8_t>(cloud.size() * 4, 0)};
  const int sources[4] = {b, g, r, a};
  for (int byte = 0; byte < 4; ++byte) {
    if (sources[byte] < 0) continue;
    const auto& channel = fields[static_cast<std::size_t>(sources[byte])].data;
    for (std::size_t i = 0; i < cloud.size(); ++i) packed.data[4 * i + static_cast<std::size_t>(byte)] = channel[i];
  }
  std::vector<ExtraField> merged;
  for (std::size_t e = 0; e < fields.size(); ++e) {
    const int index = static_cast<int>(e);
    if (index == r) merged.push_back(std::move(packed));
    if (index != r && index != g && index != b && index != a) merged.push_back(fields[e]);
  }
  cloud.extra_fields = std::move(merged);
}

// ---- writing ----

std::string property_lines(const OutLayout& layout) {
  std::string text;
  for (const auto& f : layout.fields) {
    const char* type = ply_type_name(f.type);
    if (type == nullptr) {
      throw InvalidArgument("extra field '" + f.name + "' is a 64-bit integer, which PLY cannot store: write PCD");
    }
    for (int k = 0; k < f.count; ++k) {
      text += std::string("property ") + type + " " + f.name + (f.count == 1 ? "" : "_" + std::to_string(k)) + "\n";
    }
  }
  return text;
}

std::string header_text(const PointCloud& cloud, const OutLayout& layout, PlyEncoding encoding) {
  static const char* const kFormat[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  std::string text = std::string("ply\nformat ") + kFormat[static_cast<int>(encoding)] + " 1.0\ncomment planemap\n";
  const Eigen::Isometry3d pose = world_sensor_pose(cloud);
  if (!pose.isApprox(Eigen::Isometry3d::Identity(), 0.0)) text += "comment VIEWPOINT " + viewpoint_text(pose) + "\n";
  text +=
      "obj_info num_cols " + std::to_string(cloud.width) + "\nobj_info num_rows " + std::to_string(cloud.height) + "\n";
  text += "element vertex " + std::to_string(cloud.size()) + "\n" + property_lines(layout) + "end_header\n";
  return text;
}

void swap_to_big_endian(const OutLayout& layout, Bytes& aos, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& f : layout.fields) {
      const int size = scalar_size(f.type);
      std::uint8_t* p = aos.data() + i * layout.point_step + f.offset;
      for (int k = 0; k < f.count; ++k, p += size) swap_bytes(p, size);
    }
  }
}

void append_ascii_vertices(std::string& text, const OutLayout& layout, const Bytes& aos, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    bool first = true;
    for (const auto& f : layout.fields) {
      const int size = scalar_size(f.type);
      for (int k = 0; k < f.count; ++k) {
        if (!first) text += ' ';
        first = false;
        append_scalar(text, aos.data() + i * layout.point_step + f.offset + static_cast<std::size_t>(k * size), f.type);
      }
    }
    text += '\n';
  }
}

std::string info_types(const PlyElement& vertex) {
  std::string types;
  for (const auto& p : vertex.properties) {
    if (!types.empty()) types += ' ';
    types += p.is_list ? std::string("list") : pcd_type_letter(p.type) + std::to_string(scalar_size(p.type));
  }
  return types;
}

}  // namespace

PointCloud read_ply(const std::filesystem::path& file, const ReadOptions& options) {
  return read_ply_bytes(file, read_file_bytes(file), options);
}

PointCloud read_ply_bytes(const std::filesystem::path& file, const Bytes& bytes, const ReadOptions& options) {
  const PlyHeader header = parse_header(file, bytes);
  const PlyElement& vertex = vertex_element(file, header);
  DecodeInput input = decode_input(file, header, vertex);
  Bytes packed;  // vertices that cannot be used in place
  if (header.encoding == PlyEncoding::kAscii) {
    read_ascii(file, bytes, header, vertex, packed, input);
  } else {
    read_binary(file, bytes, header, vertex, packed, input);
  }
  PointCloud cloud = decode_cloud(file, input, options);
  merge_colour_channels(cloud);
  return cloud;
}

void write_ply(const std::filesystem::path& file, const PointCloud& cloud, PlyEncoding encoding) {
  const OutLayout layout = make_layout(cloud, true);
  Bytes aos = encode_points(cloud, layout);
  std::string text = header_text(cloud, layout, encoding);
  if (encoding == PlyEncoding::kAscii) {
    append_ascii_vertices(text, layout, aos, cloud.size());
    aos.clear();
  } else if (encoding == PlyEncoding::kBinaryBigEndian) {
    swap_to_big_endian(layout, aos, cloud.size());
  }
  write_file_atomically(file, [&](std::ostream& out) {
    out << text;
    out.write(reinterpret_cast<const char*>(aos.data()), static_cast<std::streamsize>(aos.size()));
  });
}

CloudFileInfo ply_info(const std::filesystem::path& file) {
  const PlyHeader header = parse_header(file, read_file_prefix(file, 1U << 20));
  const PlyElement& vertex = vertex_element(file, header);
  CloudFileInfo info;
  info.format = "PLY " + header.format_name;
  for (const auto& p : vertex.properties) info.fields += (info.fields.empty() ? "" : " ") + p.name;
  info.types = info_types(vertex);
  info.points = vertex.count;
  const bool organized = is_organized(header, vertex);
  info.width = organized ? static_cast<std::uint32_t>(header.cols) : static_cast<std::uint32_t>(vertex.count);
  info.height = organized ? static_cast<std::uint32_t>(header.rows) : 1;
  return info;
}

}  // namespace planemap::io_detail
