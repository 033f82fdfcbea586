// Meshes for the viewer: Wavefront OBJ and PLY (ascii, binary little / big endian) faces.

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>

#include "planemap/error.hpp"
#include "planemap/viewer.hpp"

namespace planemap {
namespace {

std::string read_all(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return std::move(text).str();
}

// Adds the fan of a polygon (indices into mesh.vertices) as triangles.
void add_fan(ViewerMesh& mesh, const std::vector<std::int64_t>& polygon, const std::filesystem::path& file) {
  for (const std::int64_t index : polygon) {
    if (index < 0 || static_cast<std::size_t>(index) >= mesh.vertices.size()) {
      throw InputError(file, "face vertex index " + std::to_string(index) + " out of range (" +
                                 std::to_string(mesh.vertices.size()) + " vertices)");
    }
  }
  for (std::size_t i = 2; i < polygon.size(); ++i) {
    mesh.triangles.push_back({static_cast<std::uint32_t>(polygon[0]), static_cast<std::uint32_t>(polygon[i - 1]),
                              static_cast<std::uint32_t>(polygon[i])});
  }
}

ViewerMesh read_obj(const std::filesystem::path& file) {
  ViewerMesh mesh;
  std::istringstream in(read_all(file));
  std::string line;
  std::size_t line_number = 0;
  std::vector<std::int64_t> polygon;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream words(line);
    std::string tag;
    if (!(words >> tag)) continue;
    if (tag == "v") {
      double x = 0, y = 0, z = 0;
      if (!(words >> x >> y >> z)) throw InputError(file, "line " + std::to_string(line_number) + ": a vertex needs x y z");
      mesh.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    } else if (tag == "f") {
      polygon.clear();
      std::string corner;
      while (words >> corner) {
        std::int64_t index = 0;
        const auto [end, error] = std::from_chars(corner.data(), corner.data() + corner.size(), index);
        if (error != std::errc() || index == 0) {
          throw InputError(file, "line " + std::to_string(line_number) + ": bad face corner '" + corner + "'");
        }
        polygon.push_back(index > 0 ? index - 1 : static_cast<std::int64_t>(mesh.vertices.size()) + index);
      }
      if (polygon.size() < 3) throw InputError(file, "line " + std::to_string(line_number) + ": a face needs 3 corners");
      add_fan(mesh, polygon, file);
    }
  }
  return mesh;
}

struct PlyProperty {
  std::string name;
  std::string type;        // scalar type, or the item type of a list
  std::string count_type;  // non-empty for a list
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

int ply_type_size(const std::string& type, const std::filesystem::path& file) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" || type == "float32") return 4;
  if (type == "double" || type == "float64") return 8;
  throw InputError(file, "unknown PLY property type '" + type + "'");
}

// Reads PLY values one by one, from text or binary.
class PlyValues {
 public:
  PlyValues(const std::string& data, std::size_t start, int format, const std::filesystem::path& file)
      : data_(data), position_(start), format_(format), file_(file) {}

  double next(const std::string& type) {
    if (format_ == 0) return next_text();
    const int size = ply_type_size(type, file_);
    if (position_ + static_cast<std::size_t>(size) > data_.size()) throw InputError(file_, "truncated PLY data");
    unsigned char bytes[8];
    std::memcpy(bytes, data_.data() + position_, static_cast<std::size_t>(size));
    position_ += static_cast<std::size_t>(size);
    const bool swap = (format_ == 2) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(bytes, bytes + size);
    auto as = [&bytes]<typename T>(T) { T v; std::memcpy(&v, bytes, sizeof v); return static_cast<double>(v); };
    if (type == "char" || type == "int8") return as(std::int8_t{});
    if (type == "uchar" || type == "uint8") return as(std::uint8_t{});
    if (type == "short" || type == "int16") return as(std::int16_t{});
    if (type == "ushort" || type == "uint16") return as(std::uint16_t{});
    if (type == "int" || type == "int32") return as(std::int32_t{});
    if (type == "uint" || type == "uint32") return as(std::uint32_t{});
    if (type == "float" || type == "float32") return as(float{});
    return as(double{});
  }

 private:
  double next_text() {
    while (position_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[position_]))) ++position_;
    if (position_ >= data_.size()) throw InputError(file_, "truncated PLY data");
    double value = 0;
    const char* begin = data_.data() + position_;
    const auto [end, error] = std::from_chars(begin, data_.data() + data_.size(), value);
    if (error != std::errc()) throw InputError(file_, "bad number in PLY data at byte " + std::to_string(position_));
    position_ += static_cast<std::size_t>(end - begin);
    return value;
  }

  const std::string& data_;
  std::size_t position_;
  int format_;  // 0 ascii, 1 little, 2 big endian
  const std::filesystem::path& file_;
};

ViewerMesh read_ply(const std::filesystem::path& file) {
  const std::string data = read_all(file);
  const std::size_t header_end = data.find("end_header");
  if (data.rfind("ply", 0) != 0 || header_end == std::string::npos) throw InputError(file, "not a PLY file");
  std::size_t body = data.find('\n', header_end);
  if (body == std::string::npos) throw InputError(file, "PLY header without data");
  ++body;
  std::istringstream header(data.substr(0, header_end));
  std::string line;
  int format = -1;
  std::vector<PlyElement> elements;
  while (std::getline(header, line)) {
    std::istringstream words(line);
    std::string tag;
    words >> tag;
    if (tag == "format") {
      std::string name;
      words >> name;
      format = name == "ascii" ? 0 : name == "binary_little_endian" ? 1 : name == "binary_big_endian" ? 2 : -1;
      if (format < 0) throw InputError(file, "unknown PLY format '" + name + "'");
    } else if (tag == "element") {
      PlyElement element;
      if (!(words >> element.name >> element.count)) throw InputError(file, "bad PLY element line '" + line + "'");
      elements.push_back(element);
    } else if (tag == "property") {
      if (elements.empty()) throw InputError(file, "PLY property before any element");
      PlyProperty property;
      std::string type;
      words >> type;
      if (type == "list") {
        words >> property.count_type >> property.type;
      } else {
        property.type = type;
      }
      words >> property.name;
      elements.back().properties.push_back(property);
    }
  }
  if (format < 0) throw InputError(file, "PLY header without a format line");
  ViewerMesh mesh;
  PlyValues values(data, body, format, file);
  std::vector<std::int64_t> polygon;
  for (const auto& element : elements) {
    const bool vertex = element.name == "vertex", face = element.name == "face";
    auto find = [&element](const std::string& name) {
      for (std::size_t i = 0; i < element.properties.size(); ++i) if (element.properties[i].name == name) return static_cast<int>(i);
      return -1;
    };
    const int x = find("x"), y = find("y"), z = find("z"), red = find("red"), green = find("green"), blue = find("blue");
    int indices = find("vertex_indices");
    if (indices < 0) indices = find("vertex_index");
    if (vertex && (x < 0 || y < 0 || z < 0)) throw InputError(file, "PLY vertex element without x y z");
    if (face && indices < 0) throw InputError(file, "PLY face element without vertex_indices");
    const bool colored = vertex && red >= 0 && green >= 0 && blue >= 0;
    std::vector<double> scalar(element.properties.size());
    for (std::uint64_t item = 0; item < element.count; ++item) {
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        if (property.count_type.empty()) {
          scalar[p] = values.next(property.type);
          continue;
        }
        const double count = values.next(property.count_type);
        if (count < 0 || count > 1e6) throw InputError(file, "absurd PLY list length " + std::to_string(count));
        const bool keep = face && static_cast<int>(p) == indices;
        if (keep) polygon.clear();
        for (int k = 0; k < static_cast<int>(count); ++k) {
          const double value = values.next(property.type);
          if (keep) polygon.push_back(static_cast<std::int64_t>(value));
        }
        if (keep) add_fan(mesh, polygon, file);
      }
      if (vertex) {
        mesh.vertices.emplace_back(static_cast<float>(scalar[static_cast<std::size_t>(x)]),
                                   static_cast<float>(scalar[static_cast<std::size_t>(y)]),
                                   static_cast<float>(scalar[static_cast<std::size_t>(z)]));
        if (colored) {
          mesh.colors.push_back({static_cast<std::uint8_t>(scalar[static_cast<std::size_t>(red)]),
                                 static_cast<std::uint8_t>(scalar[static_cast<std::size_t>(green)]),
                                 static_cast<std::uint8_t>(scalar[static_cast<std::size_t>(blue)])});
        }
      }
    }
  }
  return mesh;
}

std::string lower_extension(const std::filesystem::path& file) {
  std::string extension = file.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  return extension;
}

}  // namespace

ViewerMesh read_viewer_mesh(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw InputError(file, "no such file");
  const std::string extension = lower_extension(file);
  ViewerMesh mesh;
  if (extension == ".obj") {
    mesh = read_obj(file);
  } else if (extension == ".ply") {
    mesh = read_ply(file);
  } else {
    throw InputError(file, "a mesh must be .obj or .ply");
  }
  mesh.name = file.filename().string();
  if (mesh.triangles.empty()) throw InputError(file, "the mesh has no faces");
  return mesh;
}

}  // namespace planemap
