// The viewer's scene: inputs classified and loaded, then encoded for the page (planemap.viewer/1).

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/palette.hpp"
#include "planemap/poses.hpp"
#include "planemap/viewer.hpp"

namespace planemap {
namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

// The first lines of a file (at most @p bytes).
std::string read_head(const std::filesystem::path& file, std::size_t bytes) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open");
  std::string head(bytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(bytes));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

bool ply_has_faces(const std::filesystem::path& file) {
  const std::string head = read_head(file, 1 << 16);
  std::istringstream lines(head);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string tag, name;
    std::uint64_t count = 0;
    if (!(words >> tag)) continue;
    if (tag == "end_header") break;
    if (tag == "element" && words >> name >> count && name == "face" && count > 0) return true;
  }
  return false;
}

bool first_line_has_12_numbers(const std::filesystem::path& file) {
  std::istringstream lines(read_head(file, 4096));
  std::string line;
  while (std::getline(lines, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream words(line);
    std::string word;
    int count = 0;
    while (words >> word) {
      char* end = nullptr;
      std::strtod(word.c_str(), &end);
      if (end == word.c_str() || *end != '\0') return false;
      ++count;
    }
    return count == 12;
  }
  return false;
}

// ---- encoding ----

std::string base64(const void* data, std::size_t size) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const std::uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < size) {
    std::uint32_t v = bytes[i] << 16;
    if (i + 1 < size) v |= bytes[i + 1] << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

template <typename T>
std::string base64(const std::vector<T>& values) {
  static_assert(std::endian::native == std::endian::little, "the page reads little-endian arrays");
  return base64(values.data(), values.size() * sizeof(T));
}

std::string base64_points(const std::vector<Eigen::Vector3f>& points) {
  std::vector<float> flat;
  flat.reserve(points.size() * 3);
  for (const auto& p : points) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
  return base64(flat);
}

std::string base64_polygon(const Polygon3d& polygon, const Eigen::Vector3d& origin) {
  std::vector<float> flat;
  flat.reserve(polygon.size() * 3);
  for (const auto& p : polygon) {
    const Eigen::Vector3d local = p - origin;
    flat.insert(flat.end(), {static_cast<float>(local.x()), static_cast<float>(local.y()), static_cast<float>(local.z())});
  }
  return base64(flat);
}

nlohmann::json pose_json(const Eigen::Isometry3d& pose) {
  nlohmann::json row_major = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) row_major.push_back(std::round(pose.matrix()(r, c) * 1e6) / 1e6);
  }
  return row_major;
}

double round_to(double value, double step) { return std::round(value / step) * step; }

}  // namespace

ViewerInputKind viewer_input_kind(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw InputError(file, "no such file");
  if (std::filesystem::is_directory(file)) throw InputError(file, "is a directory (give its files, e.g. DIR/*.pcd)");
  const std::string extension = lower(file.extension().string());
  const std::string name = lower(file.filename().string());
  if (extension == ".json") return ViewerInputKind::kRegions;
  if (extension == ".labels" || extension == ".label") return ViewerInputKind::kLabels;
  if (extension == ".bin") return name.find("label") != std::string::npos ? ViewerInputKind::kLabels : ViewerInputKind::kCloud;
  if (extension == ".obj") return ViewerInputKind::kMesh;
  if (extension == ".ply") return ply_has_faces(file) ? ViewerInputKind::kMesh : ViewerInputKind::kCloud;
  if (extension == ".txt") return first_line_has_12_numbers(file) ? ViewerInputKind::kPoses : ViewerInputKind::kCloud;
  if (extension == ".pcd" || extension == ".xyz" || extension == ".csv" || extension == ".las" || extension == ".laz") {
    return ViewerInputKind::kCloud;
  }
  throw InputError(file, "unknown kind of input '" + extension +
                             "' (clouds: .pcd .ply .bin .xyz .txt .csv .las; regions: .json; labels: .labels .label "
                             "*label*.bin; meshes: .obj .ply with faces; poses: KITTI .txt)");
}

void add_viewer_cloud(ViewerScene& scene, const PointCloud& cloud, const std::string& name,
                      const std::vector<std::int32_t>& regions) {
  if (!regions.empty() && regions.size() != cloud.size()) {
    throw InvalidArgument(name + ": " + std::to_string(regions.size()) + " region labels for " +
                          std::to_string(cloud.size()) + " points");
  }
  if (scene.clouds.empty() && scene.meshes.empty() && scene.regions.empty()) scene.origin = cloud.origin;
  ViewerCloud shown;
  shown.name = name;
  shown.input_points = cloud.size();
  const Eigen::Vector3f shift = (cloud.origin - scene.origin).cast<float>();
  shown.points.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    shown.points.push_back(cloud.points[i] + shift);
    shown.kept.push_back(static_cast<std::uint32_t>(i));
    if (cloud.has_label()) shown.labels.push_back(cloud.label[i]);
    if (!regions.empty()) shown.regions.push_back(regions[i]);
  }
  shown.T_scene_sensor = Eigen::Translation3d(cloud.origin - scene.origin) * cloud.sensor_pose;
  shown.has_sensor_pose = !cloud.sensor_pose.matrix().isIdentity(1e-12);  // KITTI, XYZ, LAS have none
  scene.clouds.push_back(std::move(shown));
}

ViewerScene load_viewer_scene(const std::vector<std::filesystem::path>& inputs, const ViewerLoadOptions& options) {
  ViewerScene scene;
  std::vector<std::filesystem::path> labels_files, pose_files;
  for (const auto& input : inputs) {
    switch (viewer_input_kind(input)) {
      case ViewerInputKind::kCloud: {
        const PointCloud cloud = read_cloud(input);
        add_viewer_cloud(scene, cloud, input.filename().string());
        break;
      }
      case ViewerInputKind::kRegions:
        scene.regions.push_back({input.filename().string(), read_regions(input)});
        break;
      case ViewerInputKind::kLabels:
        labels_files.push_back(input);
        break;
      case ViewerInputKind::kMesh:
        scene.meshes.push_back(read_viewer_mesh(input));
        break;
      case ViewerInputKind::kPoses:
        pose_files.push_back(input);
        break;
    }
  }
  if (scene.clouds.empty() && scene.regions.empty() && scene.meshes.empty() && pose_files.empty()) {
    throw InvalidArgument("nothing to show: give point clouds, a regions JSON, meshes or a poses file");
  }
  // Labels: to all clouds (concatenated) or to the first unlabelled cloud of the same size.
  std::size_t total = 0;
  for (const auto& cloud : scene.clouds) total += cloud.input_points;
  for (const auto& file : labels_files) {
    const std::vector<std::int32_t> labels = read_labels(file);
    const bool none_labelled = std::all_of(scene.clouds.begin(), scene.clouds.end(), [](const auto& c) { return c.regions.empty(); });
    auto label_cloud = [](ViewerCloud& cloud, const std::int32_t* values) {
      cloud.regions.resize(cloud.kept.size());
      for (std::size_t i = 0; i < cloud.kept.size(); ++i) cloud.regions[i] = values[cloud.kept[i]];
    };
    if (labels.size() == total && none_labelled && !scene.clouds.empty()) {
      std::size_t start = 0;
      for (auto& cloud : scene.clouds) {
        label_cloud(cloud, labels.data() + start);
        start += cloud.input_points;
      }
      continue;
    }
    auto match = std::find_if(scene.clouds.begin(), scene.clouds.end(),
                              [&](const ViewerCloud& c) { return c.regions.empty() && c.input_points == labels.size(); });
    if (match == scene.clouds.end()) {
      std::string sizes;
      for (const auto& cloud : scene.clouds) sizes += (sizes.empty() ? "" : ", ") + cloud.name + " " + std::to_string(cloud.input_points);
      throw InputError(file, std::to_string(labels.size()) + " labels fit no unlabelled point cloud given (" +
                                 (sizes.empty() ? std::string("none") : sizes + "; all together " + std::to_string(total)) + ")");
    }
    label_cloud(*match, labels.data());
  }
  for (const auto& file : pose_files) {
    ViewerTrajectory trajectory{file.filename().string(), read_kitti_poses(file)};
    for (auto& pose : trajectory.poses) pose = Eigen::Translation3d(-scene.origin) * pose;
    scene.trajectories.push_back(std::move(trajectory));
  }
  if (options.apply_poses) {
    if (scene.trajectories.size() != 1) throw InvalidArgument("--apply-poses needs exactly one poses file");
    const auto& poses = scene.trajectories.front().poses;
    if (poses.size() != scene.clouds.size()) {
      throw InputError(pose_files.front(), std::to_string(poses.size()) + " poses for " + std::to_string(scene.clouds.size()) + " point clouds");
    }
    for (std::size_t i = 0; i < poses.size(); ++i) {
      // The cloud's points are relative to the scene origin: move them to the sensor frame's origin first.
      const Eigen::Isometry3d T = poses[i] * Eigen::Translation3d(scene.origin);
      for (auto& p : scene.clouds[i].points) p = (T * p.cast<double>()).cast<float>();
      scene.clouds[i].T_scene_sensor = poses[i];
      scene.clouds[i].has_sensor_pose = true;
    }
  }
  if (!inputs.empty()) {
    scene.title = "planemap viewer: " + inputs.front().filename().string();
    if (inputs.size() > 1) scene.title += " + " + std::to_string(inputs.size() - 1) + " more";
  }
  return scene;
}

std::string viewer_scene_json(const ViewerScene& scene) {
  nlohmann::json out;
  out["format"] = "planemap.viewer/1";
  out["title"] = scene.title;
  out["origin"] = {scene.origin.x(), scene.origin.y(), scene.origin.z()};
  std::set<std::int32_t> ids;
  out["clouds"] = nlohmann::json::array();
  for (const auto& cloud : scene.clouds) {
    nlohmann::json c;
    c["name"] = cloud.name;
    c["count"] = cloud.points.size();
    c["positions"] = base64_points(cloud.points);
    c["labels"] = cloud.labels.empty() ? nlohmann::json() : nlohmann::json(base64(cloud.labels));
    c["regions"] = cloud.regions.empty() ? nlohmann::json() : nlohmann::json(base64(cloud.regions));
    c["sensor"] = cloud.has_sensor_pose ? pose_json(cloud.T_scene_sensor) : nlohmann::json();
    ids.insert(cloud.labels.begin(), cloud.labels.end());
    ids.insert(cloud.regions.begin(), cloud.regions.end());
    out["clouds"].push_back(std::move(c));
  }
  out["regions"] = nlohmann::json::array();
  for (const auto& regions : scene.regions) {
    nlohmann::json document;
    document["name"] = regions.name;
    document["frame"] = regions.document.frame;
    document["regions"] = nlohmann::json::array();
    for (const auto& region : regions.document.regions) {
      nlohmann::json r;
      r["id"] = region.id;
      r["kind"] = region.kind;
      r["normal"] = {round_to(region.normal.x(), 1e-6), round_to(region.normal.y(), 1e-6), round_to(region.normal.z(), 1e-6)};
      r["area"] = region.area;
      r["num_points"] = region.num_points;
      const Eigen::Vector3d centroid = region.centroid - scene.origin;
      r["centroid"] = {round_to(centroid.x(), 1e-6), round_to(centroid.y(), 1e-6), round_to(centroid.z(), 1e-6)};
      r["boundary"] = base64_polygon(region.boundary, scene.origin);
      r["holes"] = nlohmann::json::array();
      for (const auto& hole : region.holes) r["holes"].push_back(base64_polygon(hole, scene.origin));
      r["convex"] = nlohmann::json::array();
      for (const auto& piece : region.convex_polygons) r["convex"].push_back(base64_polygon(piece, scene.origin));
      ids.insert(region.id);
      document["regions"].push_back(std::move(r));
    }
    out["regions"].push_back(std::move(document));
  }
  out["meshes"] = nlohmann::json::array();
  for (const auto& mesh : scene.meshes) {
    std::vector<Eigen::Vector3f> vertices = mesh.vertices;
    const Eigen::Vector3f shift = (-scene.origin).cast<float>();
    for (auto& v : vertices) v += shift;
    std::vector<std::uint32_t> indices;
    indices.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles) indices.insert(indices.end(), t.begin(), t.end());
    std::vector<std::uint8_t> colors;
    for (const auto& c : mesh.colors) colors.insert(colors.end(), c.begin(), c.end());
    out["meshes"].push_back({{"name", mesh.name},
                             {"positions", base64_points(vertices)},
                             {"indices", base64(indices)},
                             {"colors", colors.empty() ? nlohmann::json() : nlohmann::json(base64(colors))}});
  }
  out["trajectories"] = nlohmann::json::array();
  for (const auto& trajectory : scene.trajectories) {
    std::vector<float> poses;
    for (const auto& pose : trajectory.poses) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) poses.push_back(static_cast<float>(pose.matrix()(r, c)));
      }
    }
    out["trajectories"].push_back({{"name", trajectory.name}, {"count", trajectory.poses.size()}, {"poses", base64(poses)}});
  }
  // One colour per id, the palette of the PNGs and PLYs.
  ids.erase(-1);
  std::vector<std::int32_t> id_list(ids.begin(), ids.end());
  std::vector<std::uint8_t> rgb;
  rgb.reserve(id_list.size() * 3);
  for (const std::int32_t id : id_list) {
    const auto color = label_color(id);
    rgb.insert(rgb.end(), color.begin(), color.end());
  }
  const auto none = label_color(-1);
  out["palette"] = {{"ids", base64(id_list)}, {"rgb", base64(rgb)}, {"none", {none[0], none[1], none[2]}}};
  return out.dump();
}

void write_viewer_html(const std::filesystem::path& file, const ViewerScene& scene) {
  const std::string html = viewer_html(viewer_scene_json(scene), scene.title);
  write_text_file_atomically(file, html);
}

}  // namespace planemap
