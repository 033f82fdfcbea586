// XYZ / CSV text: one point per line, values separated by spaces, tabs or commas, '#' starts a
// comment. An optional first line of names says what the columns are; without it the columns are
// x y z [intensity], and further columns are kept as extra fields column_5, column_6, ...
#include <string>

#include "io/io_detail.hpp"
#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"

namespace planemap::io_detail {
namespace {

constexpr std::string_view kSeparators = " \t,";

std::string_view strip_comment(std::string_view line) noexcept {
  const auto hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

bool all_numbers(const std::vector<std::string_view>& tokens) noexcept {
  double value = 0.0;
  for (const auto token : tokens) {
    if (!parse_double(token, value)) return false;
  }
  return true;
}

std::vector<std::string> default_names(std::size_t columns) {
  std::vector<std::string> names = {"x", "y", "z", "intensity"};
  names.resize(std::min<std::size_t>(columns, 4));
  for (std::size_t c = 4; c < columns; ++c) names.push_back("column_" + std::to_string(c + 1));
  return names;
}

// CSV exports quote names, CloudCompare starts its header with "//".
std::string header_name(std::string_view token) {
  while (!token.empty() && (token.front() == '"' || token.front() == '\'' || token.front() == '/')) {
    token.remove_prefix(1);
  }
  while (!token.empty() && (token.back() == '"' || token.back() == '\'')) token.remove_suffix(1);
  return std::string(token);
}

/// Sets the column names from the first line; returns true if that line was a header (no data).
bool start_columns(const std::filesystem::path& file, const std::vector<std::string_view>& tokens, std::size_t line,
                   std::vector<std::string>& names) {
  if (all_numbers(tokens)) {
    if (tokens.size() < 3) {
      throw InputError(file, "line " + std::to_string(line) + " has " + std::to_string(tokens.size()) +
                                 " values; XYZ text needs at least x y z");
    }
    names = default_names(tokens.size());
    return false;
  }
  for (const auto token : tokens) names.push_back(header_name(token));
  require_xyz(file, names);
  return true;
}

void parse_row(const std::filesystem::path& file, const std::vector<std::string_view>& tokens, std::size_t line,
               std::size_t columns, std::vector<double>& values) {
  if (tokens.size() != columns) {
    throw InputError(file, "line " + std::to_string(line) + " has " + std::to_string(tokens.size()) +
                               " values, expected " + std::to_string(columns));
  }
  for (std::size_t c = 0; c < columns; ++c) {
    double value = 0.0;
    if (!parse_double(tokens[c], value)) {
      throw InputError(file, "line " + std::to_string(line) + ": unparsable number '" +
                                 std::string(tokens[c].substr(0, 40)) + "' in column " + std::to_string(c + 1));
    }
    values.push_back(value);
  }
}

struct XyzTable {
  std::vector<std::string> names;
  std::vector<double> values;  ///< Row-major, names.size() per point.
  std::size_t rows = 0;
};

XyzTable parse_table(const std::filesystem::path& file, const Bytes& bytes, bool values_wanted) {
  const auto* begin = reinterpret_cast<const char*>(bytes.data());
  LineReader lines(begin, begin + bytes.size());
  XyzTable table;
  std::string_view line;
  std::vector<std::string_view> tokens;
  while (lines.next(line)) {
    split_tokens(strip_comment(line), kSeparators, tokens);
    if (tokens.empty()) continue;
    if (table.names.empty() && start_columns(file, tokens, lines.line_number(), table.names)) continue;
    if (values_wanted) parse_row(file, tokens, lines.line_number(), table.names.size(), table.values);
    ++table.rows;
  }
  if (table.names.empty()) table.names = default_names(3);
  return table;
}

// Names line only when the columns are not the default x y z [intensity].
std::string header_line(const OutLayout& layout) {
  std::vector<std::string> names;
  for (const auto& f : layout.fields) {
    for (int k = 0; k < f.count; ++k) names.push_back(f.count == 1 ? f.name : f.name + "_" + std::to_string(k));
  }
  if (names == default_names(names.size()) && names.size() <= 4) return {};
  std::string line;
  for (const auto& n : names) line += (line.empty() ? "" : " ") + n;
  return line + "\n";
}

}  // namespace

PointCloud read_xyz(const std::filesystem::path& file, const ReadOptions& options) {
  return read_xyz_bytes(file, read_file_bytes(file), options);
}

PointCloud read_xyz_bytes(const std::filesystem::path& file, const Bytes& bytes, const ReadOptions& options) {
  const XyzTable table = parse_table(file, bytes, true);
  DecodeInput input;
  input.points = table.rows;
  input.recentre_double = false;  // text: re-centre only large coordinates
  const std::size_t stride = table.names.size() * sizeof(double);
  const auto* base = reinterpret_cast<const std::uint8_t*>(table.values.data());
  for (std::size_t c = 0; c < table.names.size(); ++c) {
    input.fields.push_back({table.names[c], ScalarType::kF64, 1, field_base(base, c * sizeof(double)), stride});
  }
  return decode_cloud(file, input, options);
}

void write_xyz(const std::filesystem::path& file, const PointCloud& cloud) {
  OutLayout layout = make_layout(cloud);
  for (auto& f : layout.fields) {
    if (f.role == FieldRole::kLabel) f.type = ScalarType::kI32;  // same bits; text reads better signed
  }
  const Bytes aos = encode_points(cloud, layout);
  std::string text = header_line(layout);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    bool first = true;
    for (const auto& f : layout.fields) {
      for (int k = 0; k < f.count; ++k) {
        if (!first) text += ' ';
        first = false;
        append_scalar(text,
                      aos.data() + i * layout.point_step + f.offset + static_cast<std::size_t>(k * scalar_size(f.type)),
                      f.type);
      }
    }
    text += '\n';
  }
  write_text_file_atomically(file, text);
}

CloudFileInfo xyz_info(const std::filesystem::path& file) {
  const XyzTable table = parse_table(file, read_file_bytes(file), false);
  CloudFileInfo info;
  info.format = "XYZ text";
  for (const auto& n : table.names) info.fields += (info.fields.empty() ? "" : " ") + n;
  info.points = table.rows;
  info.width = static_cast<std::uint32_t>(table.rows);
  info.height = 1;
  return info;
}

}  // namespace planemap::io_detail
