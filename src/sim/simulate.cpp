// simulate(): validates the config, builds the scene and sensor, then per pose casts every ray and
// turns the true ranges into a noisy organized cloud with dropouts and flying points.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <thread>

#include "common/parallel.hpp"
#include "planemap/error.hpp"
#include "planemap/simulate.hpp"
#include "random.hpp"
#include "scene.hpp"
#include "sensor.hpp"

namespace planemap {
namespace {

constexpr int kMaxImageSide = 20000;                 // Pixels per row or column.
constexpr double kMaxPointsPerSimulation = 1.0e8;    // About 3 GB of points: beyond it, simulate in parts.
constexpr int kMaxScans = 100000;
constexpr int kMaxThreads = 1024;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- validation -------------------------------------------------------------------------------

template <typename T>
std::string text(T value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidArgument("SimulationConfig." + message);
}

void check_range(double value, double lo, double hi, const char* name, const char* unit) {
  require(std::isfinite(value) && value >= lo && value <= hi, std::string(name) + " must be in [" + text(lo) + ", " +
                                                                  text(hi) + "]" + unit + ", got " + text(value));
}

void validate_numbers(const SimulationConfig& c) {
  // Noise and probabilities: physical ranges; a sigma above a metre is a unit mistake.
  check_range(c.range_noise_sigma, 0.0, 1.0, "range_noise_sigma", " m");
  check_range(c.flying_point_probability, 0.0, 1.0, "flying_point_probability", "");
  check_range(c.dropout_probability, 0.0, 1.0, "dropout_probability", "");
  check_range(c.flying_point_min_jump_ratio, 0.0, 10.0, "flying_point_min_jump_ratio", "");
  require(std::isfinite(c.flying_point_min_jump_m) && c.flying_point_min_jump_m > 0.0 &&
              c.flying_point_min_jump_m <= 100.0,
          "flying_point_min_jump_m must be in (0, 100] m, got " + text(c.flying_point_min_jump_m));
  require(std::isfinite(c.step_m) && c.step_m > 0.0 && c.step_m <= 100.0,
          "step_m must be in (0, 100] m, got " + text(c.step_m));
  require(c.num_scans >= 1 && c.num_scans <= kMaxScans,
          "num_scans must be in [1, " + text(kMaxScans) + "], got " + text(c.num_scans));
  require(c.num_threads >= 0 && c.num_threads <= kMaxThreads,
          "num_threads must be in [0, " + text(kMaxThreads) + "] (0 = all cores), got " + text(c.num_threads));
}

void validate_image(const SimulationConfig& c) {
  // Image overrides: 0 = the sensor's own size; the velodyne's rows are its 64 lasers; the Hokuyo
  // needs two beams to span its fan.
  require(c.width >= 0 && c.width <= kMaxImageSide,
          "width must be in [0, " + text(kMaxImageSide) + "] (0 = the sensor's), got " + text(c.width));
  require(c.height >= 0 && c.height <= kMaxImageSide,
          "height must be in [0, " + text(kMaxImageSide) + "] (0 = the sensor's), got " + text(c.height));
  require(c.sensor != SensorKind::kVelodyneHdl64 || c.height == 0 || c.height == 64,
          "height of the velodyne is its 64 rings (0 or 64), got " + text(c.height));
  require(c.sensor != SensorKind::kSpinningLidar || c.width != 1, "width of the spinning lidar must be >= 2 beams");
  const SensorSpec spec = sensor_spec(c.sensor);
  const double w = c.width > 0 ? c.width : spec.width;
  const double h = c.height > 0 ? c.height : spec.height;
  require(w * h * c.num_scans <= kMaxPointsPerSimulation,
          "num_scans * width * height = " + text(w * h * c.num_scans) + " points exceeds " +
              text(kMaxPointsPerSimulation) + "; simulate fewer scans at a time");
}

void validate_trajectory(const SimulationConfig& c, const sim::ScenePath& path) {
  if (!c.trajectory) return;
  const double needed = (c.num_scans - 1) * c.step_m;
  const double length = path.arc_length.back();
  require(needed <= length + 1e-9, "trajectory of " + text(c.num_scans) + " scans at step_m " + text(c.step_m) +
                                       " needs " + text(needed) + " m but the " + std::string(to_string(c.scene)) +
                                       " path is " + text(length) + " m long");
}

// ---- poses ------------------------------------------------------------------------------------

// The robot base at arc length s: linear interpolation between the dense path samples.
Eigen::Isometry3d base_pose_at(const sim::ScenePath& path, double s) {
  const auto& a = path.arc_length;
  const auto it = std::upper_bound(a.begin(), a.end(), s);
  const std::size_t j = std::clamp<std::size_t>(static_cast<std::size_t>(it - a.begin()), 1, a.size() - 1);
  const std::size_t i = j - 1;
  const double f = a[j] > a[i] ? std::clamp((s - a[i]) / (a[j] - a[i]), 0.0, 1.0) : 0.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = (1.0 - f) * path.points[i] + f * path.points[j];
  const double yaw = (1.0 - f) * path.headings[i] + f * path.headings[j];
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

std::vector<Eigen::Isometry3d> sensor_poses(const SimulationConfig& c, const sim::Scene& scene,
                                            const sim::SensorModel& sensor) {
  // A trajectory steps along the path; a static sequence repeats the first pose.
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < c.num_scans; ++i) {
    const double s = c.trajectory ? i * c.step_m : 0.0;
    poses.push_back(base_pose_at(scene.path, s) * sensor.T_base_sensor);
  }
  return poses;
}

// ---- ray casting ------------------------------------------------------------------------------

/// The true return of one ray: range inf for none.
struct TrueReturn {
  double range = kInf;
  float intensity = 0.0F;
  std::int32_t label = -1;
};

// Casts the rays of rows [row0, row1) from the pose; hits outside the sensor's limits are no return.
void cast_rows(const sim::Scene& scene, const sim::SensorModel& sensor, const Eigen::Isometry3d& pose, int row0,
               int row1, std::vector<TrueReturn>& out) {
  for (int r = row0; r < row1; ++r) {
    for (int c = 0; c < sensor.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(sensor.width) +
                            static_cast<std::size_t>(c);
      const Eigen::Vector3d& d = sensor.directions[i];
      // The depth camera limits depth along x: scale the limits to this ray's length.
      const double scale = sensor.limits_on_depth ? 1.0 / d.x() : 1.0;
      const sim::Ray ray{pose.translation(), pose.linear() * d};
      const sim::Hit hit = scene.cast(ray, 1e-9, sensor.max_range * scale);
      if (!hit.valid() || hit.t < sensor.min_range * scale) continue;
      const sim::Primitive& p = scene.primitives[static_cast<std::size_t>(hit.primitive)];
      // Lambertian-like return: reflectivity times the cosine of the incidence angle.
      const double cos_incidence = std::abs(hit.normal.dot(ray.direction));
      out[i] = {hit.t, static_cast<float>(p.reflectivity * cos_incidence), p.label};
    }
  }
}

// Runs fn(row0, row1) over [0, rows) in contiguous blocks on up to `threads` threads. The result
// never depends on the split: each pixel's work only reads shared inputs.
template <typename Fn>
void parallel_rows(int rows, int threads, const Fn& fn) {
  const int n = std::clamp(threads, 1, rows);
  if (n == 1) {
    fn(0, rows);
    return;
  }
  std::vector<std::jthread> workers;
  for (int k = 0; k < n; ++k) workers.emplace_back([&, k] { fn(rows * k / n, rows * (k + 1) / n); });
}

// ---- sensor effects ---------------------------------------------------------------------------

/// Whether pixel (r, c) looks past a depth jump: a 4-neighbour hits another face/object nearer by
/// more than the threshold. Sets near_range to the nearest such neighbour's range.
bool at_depth_jump(const std::vector<TrueReturn>& rays, const sim::SensorModel& s, const SimulationConfig& cfg, int r,
                   int c, double& near_range) {
  const TrueReturn& self = rays[static_cast<std::size_t>(r) * static_cast<std::size_t>(s.width) +
                                static_cast<std::size_t>(c)];
  const double threshold = std::max(cfg.flying_point_min_jump_m, cfg.flying_point_min_jump_ratio * self.range);
  near_range = kInf;
  const int offsets[4][2] = {{0, -1}, {0, 1}, {-1, 0}, {1, 0}};
  for (const auto& o : offsets) {
    const int rn = r + o[0];
    int cn = c + o[1];
    if (s.wraps_columns) cn = (cn + s.width) % s.width;
    if (rn < 0 || rn >= s.height || cn < 0 || cn >= s.width) continue;
    const TrueReturn& n = rays[static_cast<std::size_t>(rn) * static_cast<std::size_t>(s.width) +
                               static_cast<std::size_t>(cn)];
    if (n.label != self.label && n.range < self.range - threshold) near_range = std::min(near_range, n.range);
  }
  return near_range < kInf;
}

/// What one pixel returns after dropouts, flying points and noise.
struct Measured {
  double range = kInf;  ///< inf: no return.
  float intensity = 0.0F;
  std::int32_t label = -1;
};

Measured measure(const std::vector<TrueReturn>& rays, const sim::SensorModel& s, const SimulationConfig& cfg,
                 std::uint64_t key, int r, int c) {
  const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(s.width) + static_cast<std::size_t>(c);
  const TrueReturn& t = rays[i];
  // No surface, or a lost return.
  if (!std::isfinite(t.range) || sim::uniform01(key, i, sim::Draw::kDropout) < cfg.dropout_probability) return {};
  Measured m{t.range, t.intensity, t.label};
  // A mixed return behind a depth jump: somewhere between the edge and the background.
  double near_range = kInf;
  if (cfg.flying_point_probability > 0.0 && at_depth_jump(rays, s, cfg, r, c, near_range) &&
      sim::uniform01(key, i, sim::Draw::kFlying) < cfg.flying_point_probability) {
    const double f = sim::uniform01(key, i, sim::Draw::kFlyingPosition);
    m = {near_range + f * (t.range - near_range), 0.5F * t.intensity, -1};
  }
  // Gaussian range noise along the ray.
  if (cfg.range_noise_sigma > 0.0) m.range += cfg.range_noise_sigma * sim::standard_normal(key, i);
  return m;
}

// Allocates an organized cloud for the sensor with the attributes it provides.
PointCloud make_cloud(const sim::SensorModel& s) {
  PointCloud cloud;
  const std::size_t n = static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height);
  cloud.points.assign(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  cloud.intensity.assign(n, 0.0F);
  cloud.label.assign(n, -1);
  cloud.time = s.times;
  if (s.has_ring) {
    cloud.ring.resize(n);
    for (std::size_t i = 0; i < n; ++i) cloud.ring[i] = static_cast<std::uint16_t>(i / static_cast<std::size_t>(s.width));
  }
  cloud.width = static_cast<std::uint32_t>(s.width);
  cloud.height = static_cast<std::uint32_t>(s.height);
  return cloud;
}

SimulatedScan simulate_scan(const sim::Scene& scene, const sim::SensorModel& s, const SimulationConfig& cfg,
                            const Eigen::Isometry3d& pose, std::uint64_t key, int threads) {
  // True returns of every ray first: flying points need the neighbours' ranges.
  std::vector<TrueReturn> rays(static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height));
  parallel_rows(s.height, threads, [&](int r0, int r1) { cast_rows(scene, s, pose, r0, r1, rays); });
  // Then what the sensor reports, in the world or the sensor frame.
  SimulatedScan scan;
  scan.T_world_sensor = pose;
  scan.cloud = make_cloud(s);
  const Eigen::Isometry3d to_output = cfg.points_in_sensor_frame ? Eigen::Isometry3d::Identity() : pose;
  scan.cloud.sensor_pose = to_output;
  parallel_rows(s.height, threads, [&](int r0, int r1) {
    for (int r = r0; r < r1; ++r) {
      for (int c = 0; c < s.width; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(s.width) +
                              static_cast<std::size_t>(c);
        const Measured m = measure(rays, s, cfg, key, r, c);
        if (!std::isfinite(m.range)) continue;
        scan.cloud.points[i] = (to_output * (m.range * s.directions[i])).cast<float>();
        scan.cloud.intensity[i] = m.intensity;
        scan.cloud.label[i] = m.label;
      }
    }
  });
  return scan;
}

}  // namespace

Simulation simulate(const SimulationConfig& config) { return simulate(config, SimulationProgress{}); }

Simulation simulate(const SimulationConfig& config, const SimulationProgress& progress) {
  // Settings first, so a bad one fails before any work.
  validate_numbers(config);
  validate_image(config);
  sim::Scene scene = sim::build_scene(config.scene);
  validate_trajectory(config, scene.path);
  const sim::SensorModel sensor = sim::make_sensor(config.sensor, config.width, config.height);
  // One key per scan from the seeded engine: scans get independent noise, rays draw by counter.
  std::mt19937_64 engine(config.seed);
  Simulation out;
  out.config = config;
  const int threads = parallel::thread_count(config.num_threads);
  // A head LIDAR standing still keeps spinning: its scans interleave their lines, so that the map
  // of a stationary sequence fills in (the paper accumulates sweeps this way).
  const auto poses = sensor_poses(config, scene, sensor);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const bool interleave = !config.trajectory && config.sensor == SensorKind::kSpinningLidar && k > 0;
    const sim::SensorModel turned =
        interleave ? sim::make_sensor(config.sensor, config.width, config.height, static_cast<double>(k) / static_cast<double>(poses.size()))
                   : sensor;
    out.scans.push_back(simulate_scan(scene, turned, config, poses[k], engine(), threads));
    if (progress) progress(k + 1, poses.size());
  }
  out.truth = std::move(scene.truth);
  return out;
}

GroundTruth scene_ground_truth(SceneKind scene) { return sim::build_scene(scene).truth; }

double trajectory_length_m(SceneKind scene) { return sim::build_scene(scene).path.arc_length.back(); }

}  // namespace planemap
