#pragma once
/// @file simulate.hpp
/// @brief Simulated LIDAR / depth-camera scans of scenes with ground truth, so users (and our tests)
/// can measure accuracy without a robot.
///
/// A scene is built from primitives: planar convex polygons (every face of a box, step, block or
/// facade is its own ground-truth face) and non-planar objects (cylinders, ellipsoids) for barrels,
/// poles, trees and cars. A sensor casts one ray per pixel of its organized image against the scene
/// (through a bounding-volume hierarchy), then adds range noise, dropouts and flying points.
///
/// Frames: the world frame has z up; units are metres, seconds and radians unless noted. Every sensor
/// frame is x forward, y left, z up, the depth camera's too (its optical frame, x right, y down,
/// z forward, is p_optical = [0 -1 0; 0 0 -1; 1 0 0] * p_sensor).
///
/// Noise model: one Gaussian sigma along the ray for every sensor and range (a real depth camera's
/// noise grows with depth squared: pick sigma for the depth of interest).
///
/// The scene geometry does not depend on the seed; the seed only drives noise, dropouts and flying
/// points. Same seed, same output on any thread count: a std::mt19937_64 seeded with the seed gives
/// one key per scan, and each ray's draws come from a counter-based hash of (key, pixel, draw), so
/// no draw depends on the order rays are processed (no std distribution is used either: their
/// output differs between standard libraries).
///
/// Each scan is taken from a single pose (no motion during the sweep); the time field still says
/// when, within the sweep, a real sensor would have measured the point.
///
/// Trajectories: around the legged scenes the robot walks a circle about the terrain looking at its
/// centre (it starts west of it, looking +x); in the room it walks a 1 m circle looking outward; in
/// the street the car drives 250 m along +x, weaving gently across its lane.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "planemap/point_cloud.hpp"

namespace planemap {

enum class SceneKind {
  kDefault,  ///< Stairs beside a cinder-block field: the quick start's scene.
  kStairs,   ///< Six steps (0.18 m rise, 0.28 m run) up to a landing, on a ground plane.
  kCinder,   ///< DRC-style cinder-block field (0.4 x 0.2 m tops), some blocks tilted 15 degrees.
  kStones,   ///< Stepping stones of varying heights, shapes and yaw.
  kMixed,    ///< Ramp, platform, wall, barrels, table.
  kRoom,     ///< Indoor: floor, walls, ceiling, table, boxes, shelf.
  kStreet,   ///< 280 m street: road, kerbs, sidewalks, facades with recesses, parked cars, poles, trees.
};

enum class SensorKind {
  kSpinningLidar,  ///< MultiSense SL-like spinning Hokuyo UTM-30LX: dense, from 1.6 m, looking ahead and down.
  kVelodyneHdl64,  ///< 64 rings with the HDL-64E elevation table, ~0.17 deg azimuth steps, 1.73 m high.
  kDepthCamera,    ///< 640 x 480 depth camera, 58 x 45 deg, 1.2 m high, looking 30 deg down.
};

[[nodiscard]] std::string_view to_string(SceneKind scene) noexcept;
[[nodiscard]] std::string_view to_string(SensorKind sensor) noexcept;
/// Names: default, stairs, cinder, stones, mixed, room, street.
/// @throws InvalidArgument listing the valid names.
[[nodiscard]] SceneKind scene_from_string(std::string_view name);
/// Names: spinning, velodyne, depth.
/// @throws InvalidArgument listing the valid names.
[[nodiscard]] SensorKind sensor_from_string(std::string_view name);
[[nodiscard]] std::vector<SceneKind> all_scenes();
[[nodiscard]] std::vector<SensorKind> all_sensors();

/// Settings of one simulation. Everything is deterministic for a seed.
struct SimulationConfig {
  SceneKind scene = SceneKind::kDefault;
  SensorKind sensor = SensorKind::kSpinningLidar;
  std::uint64_t seed = 0;
  double range_noise_sigma = 0.005;        ///< Gaussian range noise along the ray [m] (1 sigma), >= 0.
  /// Chance that a ray at a depth jump returns a mixed point (label -1). A ray is at a depth jump when
  /// one of its 4 image neighbours hits another face/object nearer by at least
  /// max(flying_point_min_jump_m, flying_point_min_jump_ratio * range); its mixed point lies on the
  /// ray between that neighbour's range and its own, in the free space behind the edge.
  double flying_point_probability = 0.3;
  double flying_point_min_jump_m = 0.05;     ///< [m], > 0.
  double flying_point_min_jump_ratio = 0.05; ///< Fraction of the range, >= 0.
  double dropout_probability = 0.01;       ///< Chance that a return is lost (NaN point, label -1).
  bool trajectory = false;                 ///< Moving sensor: one scan per pose along the scene's path.
  /// Number of scans. Without trajectory, all are taken from the same pose (independent noise); the
  /// spinning head's spindle keeps turning, so scan k's lines are offset by k / num_scans of a line step.
  int num_scans = 1;
  double step_m = 0.5;                     ///< Distance between poses along the trajectory [m], > 0.
  bool points_in_sensor_frame = false;     ///< false: points in the world frame (VIEWPOINT = pose).
  /// Image size override: 0 keeps the sensor's own (spinning 1081 x 120, velodyne 2083 x 64, depth
  /// 640 x 480). Fewer pixels keep the field of view (coarser steps). The velodyne's height is its 64
  /// rings and cannot change.
  int width = 0;
  int height = 0;
  int num_threads = 1;                     ///< Threads for ray casting; 0 = hardware concurrency.
};

/// A planar face of the scene: the plane n.x = offset, n pointing out of the object (toward free
/// space), and its outline (convex, CCW seen from n).
struct GroundTruthFace {
  std::int32_t id = -1;           ///< Label of its points in the simulated cloud.
  std::string object;             ///< What it belongs to ("stair 3 tread", "block 12 top", "wall").
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;            ///< [m]
  std::vector<Eigen::Vector3d> outline;  ///< World frame [m].
  bool steppable = false;         ///< Normal within 30 degrees of up.
};

/// A non-planar object (barrel, pole, tree, car): its points carry this id as label.
struct GroundTruthObject {
  std::int32_t id = -1;
  std::string object;             ///< "barrel 2", "tree 7", "car 3", ...
};

/// Faces and objects share one id space (0, 1, 2, ...); a label is one or the other, or -1.
/// Every face of a scene is listed, including faces no sensor pose sees: count the labels of a scan
/// to know which faces are in view.
struct GroundTruth {
  std::vector<GroundTruthFace> faces;
  std::vector<GroundTruthObject> objects;

  /// The face with this id, or nullptr.
  [[nodiscard]] const GroundTruthFace* find_face(std::int32_t id) const noexcept;
  /// The object with this id, or nullptr.
  [[nodiscard]] const GroundTruthObject* find_object(std::int32_t id) const noexcept;
  /// Bounds of every face but the unbounded ground (id 0), grown by @p margin [m] on each side: the
  /// terrain a bounding-box filter should keep. Empty when there is no such face.
  [[nodiscard]] Eigen::AlignedBox3d terrain_bounds(double margin) const;
};

struct SimulatedScan {
  /// Organized (width x height = the sensor's image); label = face/object id, -1 for flying points
  /// and no return (NaN point). intensity in [0, 1] from reflectivity and incidence angle. The
  /// velodyne sets ring (row) and time (fraction of the 0.1 s rotation); the spinning lidar sets time
  /// (25 ms per line). sensor_pose = T_world_sensor, or identity with points_in_sensor_frame.
  PointCloud cloud;
  Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
};

struct Simulation {
  SimulationConfig config;
  GroundTruth truth;
  std::vector<SimulatedScan> scans;
};

/// Fixed properties of a sensor model (before the config's width/height override).
struct SensorSpec {
  int width = 0;              ///< Columns of the organized image.
  int height = 0;             ///< Rows.
  double min_range_m = 0.0;   ///< Nearer hits are no return (the depth camera: nearer depth).
  double max_range_m = 0.0;   ///< Farther hits are no return (the depth camera: farther depth).
  double mount_height_m = 0.0;  ///< Above the ground the robot stands on.
  double pitch_down_deg = 0.0;  ///< Tilt of the sensor's x axis below the horizon.
};
[[nodiscard]] SensorSpec sensor_spec(SensorKind sensor) noexcept;

/// HDL-64E laser elevations [deg], indexed by ring: ring 0 is the uppermost (+2.0), ring 63 the
/// lowest (-24.8). Upper block: 32 lasers at 1/3 deg spacing; lower block: 32 lasers at ~0.52 deg.
/// Row r of a velodyne cloud is ring r.
[[nodiscard]] const std::array<double, 64>& hdl64_elevations_deg() noexcept;

/// Length of the path a trajectory follows in @p scene [m]: num_scans - 1 steps must fit in it.
[[nodiscard]] double trajectory_length_m(SceneKind scene);

/// Simulates the scans of config.scene as config.sensor sees it.
/// @throws InvalidArgument for out-of-range settings (negative or non-finite noise, probability
///         outside [0,1], num_scans < 1, absurd image sizes, a trajectory longer than the path).
[[nodiscard]] Simulation simulate(const SimulationConfig& config);

/// Called after each simulated scan with (scans done, scans in all), e.g. for a progress bar.
using SimulationProgress = std::function<void(std::size_t done, std::size_t total)>;
/// As simulate(config), reporting progress scan by scan.
[[nodiscard]] Simulation simulate(const SimulationConfig& config, const SimulationProgress& progress);

/// The ground truth of a scene alone (what simulate() puts in Simulation::truth).
[[nodiscard]] GroundTruth scene_ground_truth(SceneKind scene);

/// Writes scan_NNNNNN.pcd (binary, VIEWPOINT = pose, label field), ground_truth.json (config, faces,
/// objects, poses) and, for a trajectory, poses.txt (KITTI format: row-major 3x4 T_world_sensor per
/// line) into @p directory (created). Each file is written atomically.
/// @throws OutputError when a file cannot be written.
void write_simulation(const std::filesystem::path& directory, const Simulation& simulation);

/// Reads what write_simulation() wrote: config, ground truth, poses and the scans.
/// @throws InputError naming the file when it is missing or malformed.
[[nodiscard]] Simulation read_simulation(const std::filesystem::path& directory);

}  // namespace planemap
