#pragma once
/// @file viewer.hpp
/// @brief The viewer: a scene of point clouds, regions documents, meshes and trajectories, shown by a
/// three.js page in the browser (`planemap view`). The page is bundled at build time from viewer/
/// (three.js + viewer/src/viewer.js) and compiled into the library; nothing is fetched at run time.
///
/// The scene travels to the page as one JSON document, format "planemap.viewer/1", whose bulk arrays
/// (positions, labels, polygons, mesh vertices) are little-endian float32 / int32 / uint32 / uint8
/// arrays in base64 rather than JSON numbers, so that a million points cost 16 MB, not 40.
/// Coordinates are relative to ViewerScene::origin (whole metres), so UTM maps keep millimetres.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "planemap/point_cloud.hpp"
#include "planemap/regions.hpp"

namespace planemap {

/// What a `planemap view` input is, decided by viewer_input_kind().
enum class ViewerInputKind {
  kCloud,    ///< A point cloud read_cloud() reads (.pcd, .ply without faces, .bin, .xyz/.txt/.csv, .las).
  kRegions,  ///< A regions document (.json whose "format" is planemap.regions/1).
  kLabels,   ///< Per-point int32 region ids (.labels, .label, and a .bin whose name contains "label").
  kMesh,     ///< A triangle/polygon mesh: .obj, or a .ply with a non-empty face element.
  kPoses,    ///< A KITTI poses file (.txt whose first line holds exactly 12 numbers): a trajectory.
};

/// Decides the kind of @p file by extension and, where the extension is ambiguous, content:
/// - `.json`: regions (the format tag is checked when it is loaded);
/// - `.labels`, `.label`: labels; `.bin`: labels when the file name contains "label"
///   (`labels.bin`, `000001.label.bin`), else a KITTI point cloud;
/// - `.obj`: mesh; `.ply`: mesh when its header declares `element face N` with N > 0, else a cloud;
/// - `.txt`: poses when its first non-empty line holds exactly 12 numbers, else an XYZ cloud;
/// - `.pcd`, `.xyz`, `.csv`, `.las`, `.laz`: cloud.
/// @throws InputError naming the file when it does not exist or its extension is none of these.
[[nodiscard]] ViewerInputKind viewer_input_kind(const std::filesystem::path& file);

/// One point cloud of the scene: its finite points (NaN returns dropped) and labels.
struct ViewerCloud {
  std::string name;
  std::vector<Eigen::Vector3f> points;  ///< Relative to ViewerScene::origin [m].
  std::vector<std::int32_t> labels;     ///< The cloud's own label field (e.g. ground truth); may be empty.
  std::vector<std::int32_t> regions;    ///< Region id per point from a labels file (-1: none); may be empty.
  Eigen::Isometry3d T_scene_sensor = Eigen::Isometry3d::Identity();  ///< Sensor pose (PCD VIEWPOINT).
  bool has_sensor_pose = false;          ///< False when the file had none (KITTI, XYZ, LAS).
  std::size_t input_points = 0;          ///< Points in the file, NaN included (what a labels file counts).
  std::vector<std::uint32_t> kept;       ///< Index in the file of each kept point.
};

/// A mesh: triangles (polygons are fanned), optional per-vertex colours.
struct ViewerMesh {
  std::string name;
  std::vector<Eigen::Vector3f> vertices;           ///< Relative to ViewerScene::origin [m].
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::array<std::uint8_t, 3>> colors;  ///< Per vertex, or empty.
};

/// A trajectory: one sensor pose per scan.
struct ViewerTrajectory {
  std::string name;
  std::vector<Eigen::Isometry3d> poses;  ///< T_scene_sensor, translation relative to the origin.
};

struct ViewerRegions {
  std::string name;
  RegionsDocument document;  ///< Coordinates in the file's frame (the origin is subtracted on encoding).
};

/// Everything one page shows.
struct ViewerScene {
  std::string title = "planemap viewer";
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< Added to every coordinate [m].
  std::vector<ViewerCloud> clouds;
  std::vector<ViewerRegions> regions;
  std::vector<ViewerMesh> meshes;
  std::vector<ViewerTrajectory> trajectories;
};

struct ViewerLoadOptions {
  /// Place each cloud with its pose from the (single) poses file (T_map_sensor, as `planemap city
  /// --poses`): for clouds in their sensor frame. The counts must match.
  bool apply_poses = false;
};

/// Adds @p cloud (world point = origin + point) with optional region ids per input point
/// (@p regions empty, or exactly cloud.size() values). The first cloud added to an empty scene sets
/// the scene origin to its own. @throws InvalidArgument when @p regions has the wrong size.
void add_viewer_cloud(ViewerScene& scene, const PointCloud& cloud, const std::string& name,
                      const std::vector<std::int32_t>& regions = {});

/// Loads every input by its kind. Labels files are matched to clouds by size: a file whose count
/// equals the total of all clouds' points (NaN returns included, in command-line order, as
/// `planemap regions A B --labels-out` writes them) labels them all; otherwise it labels the first
/// cloud not yet labelled whose size it equals (`planemap city --labels-out` writes one per scan).
/// @throws InputError naming the file (unreadable, malformed, a labels file that fits no cloud, a
///         regions file of another format, a mesh face with an out-of-range index).
[[nodiscard]] ViewerScene load_viewer_scene(const std::vector<std::filesystem::path>& inputs,
                                            const ViewerLoadOptions& options = {});

/// Reads a mesh: Wavefront OBJ (`v`, `f` with `v/vt/vn` forms and negative indices) or PLY (ascii,
/// binary little/big endian; vertex x y z [red green blue], face vertex_indices / vertex_index).
/// @throws InputError naming the file and what is wrong.
[[nodiscard]] ViewerMesh read_viewer_mesh(const std::filesystem::path& file);

/// The scene as the page reads it: JSON, format "planemap.viewer/1", bulk arrays in base64.
[[nodiscard]] std::string viewer_scene_json(const ViewerScene& scene);

/// True when this build has the page (node and viewer/node_modules were there at build time).
[[nodiscard]] bool viewer_page_available() noexcept;

/// The page's HTML. With @p scene_json it is self-contained (data embedded, opens from a file);
/// with an empty one it fetches `scene.json` from where it was served.
/// @throws Error when the build has no page (see viewer_page_available()).
[[nodiscard]] std::string viewer_html(std::string_view scene_json, std::string_view title = "planemap viewer");

/// Writes the self-contained page of @p scene atomically. @throws OutputError, Error (no page).
void write_viewer_html(const std::filesystem::path& file, const ViewerScene& scene);

}  // namespace planemap
