#include <bit>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"
#include "planemap/regions.hpp"

namespace planemap {
namespace {

using nlohmann::ordered_json;

// Metres to the micrometre: enough for any sensor, and keeps files compact and diffable. Beyond
// 1e15 a double has no micrometres left to round (and value * 1e6 could overflow to infinity, which
// JSON cannot hold): such a value is written as it is.
double rounded(double value, double per_unit = 1e6) {
  return std::abs(value) < 1e15 ? std::round(value * per_unit) / per_unit : value;
}

ordered_json vector_json(const Eigen::Vector3d& v) { return {rounded(v.x()), rounded(v.y()), rounded(v.z())}; }

ordered_json polygon_json(const Polygon3d& polygon) {
  ordered_json out = ordered_json::array();
  for (const auto& vertex : polygon) out.push_back(vector_json(vertex));
  return out;
}

ordered_json polygons_json(const std::vector<Polygon3d>& polygons) {
  ordered_json out = ordered_json::array();
  for (const auto& polygon : polygons) out.push_back(polygon_json(polygon));
  return out;
}

ordered_json region_json(const PlanarRegion& region) {
  ordered_json out;
  out["id"] = region.id;
  out["kind"] = region.kind;
  out["normal"] = vector_json(region.normal);
  out["offset"] = rounded(region.offset);
  out["centroid"] = vector_json(region.centroid);
  out["num_points"] = region.num_points;
  out["area"] = rounded(region.area);
  out["boundary"] = polygon_json(region.boundary);
  out["holes"] = polygons_json(region.holes);
  out["convex_polygons"] = polygons_json(region.convex_polygons);
  return out;
}

Eigen::Vector3d parse_vector(const ordered_json& value, const std::string& what) {
  if (!value.is_array() || value.size() != 3) throw std::invalid_argument(what + " is not an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!value[static_cast<std::size_t>(i)].is_number()) throw std::invalid_argument(what + " has a non-number");
    v[i] = value[static_cast<std::size_t>(i)].get<double>();
  }
  if (!v.allFinite()) throw std::invalid_argument(what + " is not finite");
  return v;
}

Polygon3d parse_polygon(const ordered_json& value, const std::string& what) {
  if (!value.is_array()) throw std::invalid_argument(what + " is not an array of points");
  Polygon3d polygon;
  polygon.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) polygon.push_back(parse_vector(value[i], what + "[" + std::to_string(i) + "]"));
  return polygon;
}

std::vector<Polygon3d> parse_polygons(const ordered_json& value, const std::string& what) {
  if (!value.is_array()) throw std::invalid_argument(what + " is not an array of polygons");
  std::vector<Polygon3d> polygons;
  for (std::size_t i = 0; i < value.size(); ++i) polygons.push_back(parse_polygon(value[i], what + "[" + std::to_string(i) + "]"));
  return polygons;
}

const ordered_json& member(const ordered_json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) throw std::invalid_argument(where + " has no \"" + key + "\"");
  return *it;
}

// A finite number (nlohmann reads 1e400 as infinity; the contract has no infinite values).
double finite_number(const ordered_json& value, const std::string& what) {
  if (!value.is_number()) throw std::invalid_argument(what + " is not a number");
  const double v = value.get<double>();
  if (!std::isfinite(v)) throw std::invalid_argument(what + " is not finite");
  return v;
}

// A whole number in [lo, hi]. nlohmann's get<int>() would convert 1e10 or 3000000000 with a cast
// (undefined behaviour for a double out of range, a silent wrap for an integer): check first.
std::int64_t integer_in(const ordered_json& value, const std::string& what, std::int64_t lo, std::int64_t hi) {
  const std::string range = " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (value.is_number_unsigned()) {
    const auto v = value.get<std::uint64_t>();
    if (v > static_cast<std::uint64_t>(hi)) throw std::invalid_argument(what + range + ", got " + value.dump());
    return static_cast<std::int64_t>(v);
  }
  if (!value.is_number_integer()) throw std::invalid_argument(what + range + ", got " + value.dump());
  const auto v = value.get<std::int64_t>();
  if (v < lo || v > hi) throw std::invalid_argument(what + range + ", got " + value.dump());
  return v;
}

PlanarRegion parse_region(const ordered_json& value, const std::string& where) {
  if (!value.is_object()) throw std::invalid_argument(where + " is not an object");
  PlanarRegion region;
  region.id = static_cast<std::int32_t>(integer_in(member(value, "id", where), where + ".id",
                                                   std::numeric_limits<std::int32_t>::min(),
                                                   std::numeric_limits<std::int32_t>::max()));
  if (value.contains("kind")) region.kind = value["kind"].get<std::string>();
  region.normal = parse_vector(member(value, "normal", where), where + ".normal");
  region.offset = finite_number(member(value, "offset", where), where + ".offset");
  region.centroid = parse_vector(member(value, "centroid", where), where + ".centroid");
  region.num_points = integer_in(member(value, "num_points", where), where + ".num_points", 0,
                                 std::numeric_limits<std::int64_t>::max());
  region.area = finite_number(member(value, "area", where), where + ".area");
  region.boundary = parse_polygon(member(value, "boundary", where), where + ".boundary");
  region.holes = parse_polygons(member(value, "holes", where), where + ".holes");
  region.convex_polygons = parse_polygons(member(value, "convex_polygons", where), where + ".convex_polygons");
  return region;
}

}  // namespace

std::string to_json(const RegionsDocument& document) {
  ordered_json out;
  out["format"] = kRegionsFormat;
  out["frame"] = document.frame;
  out["regions"] = ordered_json::array();
  for (const auto& region : document.regions) out["regions"].push_back(region_json(region));
  out["timings_ms"] = ordered_json::object();
  for (const auto& [stage, ms] : document.timings_ms) out["timings_ms"][stage] = rounded(ms, 1e3);
  return out.dump(1) + "\n";
}

RegionsDocument regions_from_json(const std::string& text, const std::string& source) {
  try {
    const ordered_json root = ordered_json::parse(text);
    if (!root.is_object()) throw std::invalid_argument("top level is not an object");
    const auto& format = member(root, "format", "document");
    if (!format.is_string() || format.get<std::string>() != kRegionsFormat) {
      throw std::invalid_argument(std::string("format is not \"") + kRegionsFormat + "\"");
    }
    RegionsDocument document;
    document.frame = member(root, "frame", "document").get<std::string>();
    const auto& regions = member(root, "regions", "document");
    if (!regions.is_array()) throw std::invalid_argument("\"regions\" is not an array");
    for (std::size_t i = 0; i < regions.size(); ++i) {
      document.regions.push_back(parse_region(regions[i], "regions[" + std::to_string(i) + "]"));
    }
    if (root.contains("timings_ms")) {
      for (const auto& [stage, ms] : root["timings_ms"].items()) {
        document.timings_ms[stage] = finite_number(ms, "timings_ms." + stage);
      }
    }
    return document;
  } catch (const ordered_json::exception& e) {
    throw InputError(source, std::string("not a valid regions file: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(source, std::string("not a valid regions file: ") + e.what());
  }
}

void write_regions(const std::filesystem::path& file, const RegionsDocument& document) {
  write_text_file_atomically(file, to_json(document));
}

RegionsDocument read_regions(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return regions_from_json(text.str(), file.string());
}

void write_labels(const std::filesystem::path& file, const std::vector<std::int32_t>& labels) {
  static_assert(std::endian::native == std::endian::little, "labels are written little endian");
  write_file_atomically(file, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(labels.data()), static_cast<std::streamsize>(labels.size() * sizeof(std::int32_t)));
  });
}

std::vector<std::int32_t> read_labels(const std::filesystem::path& file) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(file, ec);
  if (ec) throw InputError(file, "cannot open file: " + ec.message());
  if (bytes % sizeof(std::int32_t) != 0) {
    throw InputError(file, "size " + std::to_string(bytes) + " bytes is not a multiple of 4 (int32 labels)");
  }
  std::vector<std::int32_t> labels(bytes / sizeof(std::int32_t));
  std::ifstream in(file, std::ios::binary);
  in.read(reinterpret_cast<char*>(labels.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw InputError(file, "read failed");
  return labels;
}

}  // namespace planemap
