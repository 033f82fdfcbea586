// Point cloud filters of the paper's Sec. III-A ("Point Cloud Collection") and Fig. 2.
#include "planemap/filters.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <utility>

#include "planemap/error.hpp"

namespace planemap {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

std::string fmt(double value) { return std::to_string(value); }

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidArgument(message);
}

// Copies the selected entries of one per-point attribute (empty stays empty).
template <typename T>
std::vector<T> select_attribute(const std::vector<T>& values, std::span<const std::size_t> indices) {
  std::vector<T> out;
  if (values.empty()) return out;
  out.reserve(indices.size());
  for (const std::size_t i : indices) out.push_back(values[i]);
  return out;
}

ExtraField select_field(const ExtraField& field, std::span<const std::size_t> indices) {
  ExtraField out = field;
  const std::size_t bytes = field.bytes_per_point();
  out.data.resize(indices.size() * bytes);
  for (std::size_t k = 0; k < indices.size(); ++k) {
    std::copy_n(field.data.begin() + static_cast<std::ptrdiff_t>(indices[k] * bytes), bytes,
                out.data.begin() + static_cast<std::ptrdiff_t>(k * bytes));
  }
  return out;
}

// Turns a keep mask into ascending indices, dropping non-finite points.
std::vector<std::size_t> mask_to_indices(const PointCloud& cloud, const std::vector<std::uint8_t>& keep) {
  std::vector<std::size_t> indices;
  indices.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (keep[i] != 0U && cloud.points[i].allFinite()) indices.push_back(i);
  }
  return indices;
}

// Pose that maps a world position (origin + point) of the cloud into the frame placed by T_cloud_frame.
Eigen::Isometry3d frame_from_cloud(const Eigen::Isometry3d& T_cloud_frame) { return T_cloud_frame.inverse(); }

// ---- convex bodies (robot self-filter, Sec. III-A: "convex outer approximations of each robot link")

bool inside_body(const ConvexBody& body, const Eigen::Vector3d& p_body, double padding) {
  switch (body.shape) {
    case ConvexBody::Shape::kBox:
      return (p_body.cwiseAbs().array() <= (body.half_extents.array() + padding)).all();
    case ConvexBody::Shape::kSphere:
      return p_body.norm() <= body.radius + padding;
    case ConvexBody::Shape::kCapsule: {
      const double z = std::clamp(p_body.z(), -body.half_length, body.half_length);
      return (p_body - Eigen::Vector3d(0.0, 0.0, z)).norm() <= body.radius + padding;
    }
    case ConvexBody::Shape::kCylinder:
      return p_body.head<2>().norm() <= body.radius + padding && std::abs(p_body.z()) <= body.half_length + padding;
  }
  return false;
}

// ---- flying points (Sec. III-A, Fig. 3): "fall in line with the view direction of the laser"

// A return seen from the sensor: its offset from the sensor (float is ample relative to the sensor,
// also for georeferenced clouds) and its range; range 0 marks no return.
struct Ray {
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();  // point - sensor [m]
  float range = 0.0F;
  [[nodiscard]] bool valid() const noexcept { return range > 0.0F; }
};

std::vector<Ray> make_rays(const PointCloud& cloud) {
  const Eigen::Vector3d sensor = cloud.origin + cloud.sensor_origin();
  std::vector<Ray> rays(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    rays[i].offset = (cloud.world_point(i) - sensor).cast<float>();
    rays[i].range = rays[i].offset.norm();
  }
  return rays;
}

// The pair test of Fig. 3. Returns the index of the rejected (farther) point, or -1.
std::ptrdiff_t shadowed_point(const std::vector<Ray>& rays, std::size_t a, std::size_t b, float cos_max_angle,
                              float min_jump) {
  if (!rays[a].valid() || !rays[b].valid()) return -1;
  const std::size_t near = rays[a].range <= rays[b].range ? a : b;
  const std::size_t far = near == a ? b : a;
  if (rays[far].range - rays[near].range <= min_jump) return -1;
  const Eigen::Vector3f segment = rays[near].offset - rays[far].offset;
  const float length = segment.norm();
  if (length <= 0.0F) return -1;
  // angle between the view ray and the segment < max angle  <=>  |cos| > cos(max angle)
  const float cosine = std::abs(rays[far].offset.dot(segment)) / (rays[far].range * length);
  return cosine > cos_max_angle ? static_cast<std::ptrdiff_t>(far) : -1;
}

// Two range steps that continue one surface: the same direction, neither more than max_ratio
// times the other. Along a surface seen at a grazing angle the steps grow slowly with the range; a
// mixed return splits one jump into two arbitrary parts and stands out against the steps before it.
bool steady_steps(float a, float b, float max_ratio) {
  if ((a > 0.0F) != (b > 0.0F)) return false;
  const float lo = std::min(std::abs(a), std::abs(b)), hi = std::max(std::abs(a), std::abs(b));
  return hi <= max_ratio * lo;
}

// The far point of a jump pair goes on along a surface beyond it (its next two neighbours on the
// line, away from the near point): the next return lies within min_jump of it (a surface facing
// the sensor, a door's reveal behind a facade's corner), or the two steps beyond it are steady
// within kContinuedStepRatio (a surface seen obliquely, whose steps grow toward its silhouette: a
// car's flank at 25 m, by 1.6-1.7 a sample). A mixed return floats at an arbitrary depth between
// the two surfaces, away from both.
constexpr float kContinuedStepRatio = 2.0F;

bool continues_surface(const std::vector<Ray>& rays, std::size_t far, std::span<const std::size_t> beyond, float min_jump) {
  if (beyond.empty() || !rays[beyond[0]].valid()) return false;
  const float step = rays[beyond[0]].range - rays[far].range;
  if (std::abs(step) <= min_jump) return true;
  return beyond.size() > 1 && rays[beyond[1]].valid() &&
         steady_steps(step, rays[beyond[1]].range - rays[beyond[0]].range, kContinuedStepRatio);
}

// One line of the image (a scan line, or the same column across scan lines): @p count returns from
// @p first, @p stride apart. Marks in @p grazed the points of every run of at least min_surface_run
// neighbour pairs in a row across depth jumps, with steady range steps: a surface the rays graze (a
// table top or a floor seen from across the room, each ray landing farther along it). Its pairs
// fall in line with the rays or nearly (at 10 degrees of incidence some do and some do not), so the
// run is told by its steps alone. Mixed returns come one or two to a jump, at arbitrary depths.
void mark_grazed_runs(const std::vector<Ray>& rays, std::size_t first, std::size_t stride, std::size_t count,
                      const FlyingPointFilterConfig& config, float min_jump, std::vector<std::uint8_t>& grazed) {
  const auto at = [&](std::size_t k) { return first + k * stride; };
  const auto step = [&](std::size_t k) { return rays[at(k + 1)].range - rays[at(k)].range; };
  const auto is_jump = [&](std::size_t k) {
    return rays[at(k)].valid() && rays[at(k + 1)].valid() && std::abs(step(k)) > min_jump;
  };
  const auto max_ratio = static_cast<float>(config.surface_max_step_ratio);
  const auto min_run = static_cast<std::size_t>(config.min_surface_run);
  for (std::size_t k = 0; k + 1 < count;) {
    if (!is_jump(k)) {
      ++k;
      continue;
    }
    std::size_t end = k + 1;  // the run of jump pairs [k, end)
    while (end + 1 < count && is_jump(end) && steady_steps(step(end - 1), step(end), max_ratio)) ++end;
    if (end - k >= min_run) {
      for (std::size_t j = k; j <= end; ++j) grazed[at(j)] = 1;
    }
    k = end;
  }
}

// Each pair of neighbours along a scan line (and down the columns with use_columns) in line with
// the view ray across a depth jump rejects its farther point (the paper's test), unless that point
// lies on a grazed surface along either image direction: which way a surface is grazed depends on
// how the scan lines cross it, and a narrow tread may give a scan line only two or three returns.
void flag_organized(const PointCloud& cloud, const std::vector<Ray>& rays, const FlyingPointFilterConfig& config,
                    std::vector<std::uint8_t>& keep) {
  const auto cos_max = static_cast<float>(std::cos(config.max_angle_deg * kDegToRad));
  const auto min_jump = static_cast<float>(config.min_depth_jump);
  const std::size_t width = cloud.width;
  const std::size_t height = cloud.height;
  std::vector<std::uint8_t> grazed(cloud.size(), 0);
  if (config.min_surface_run > 0) {
    for (std::size_t row = 0; row < height; ++row) mark_grazed_runs(rays, row * width, 1, width, config, min_jump, grazed);
    for (std::size_t col = 0; col < width; ++col) mark_grazed_runs(rays, col, width, height, config, min_jump, grazed);
  }
  // The pair at positions k and k + 1 of a line of count points, stride apart from first.
  auto test = [&](std::size_t first, std::size_t stride, std::size_t count, std::size_t k) {
    const std::size_t a = first + k * stride, b = a + stride;
    const std::ptrdiff_t rejected = shadowed_point(rays, a, b, cos_max, min_jump);
    if (rejected < 0 || grazed[static_cast<std::size_t>(rejected)] != 0) return;
    const auto far = static_cast<std::size_t>(rejected);
    if (config.keep_continued_surfaces) {
      std::array<std::size_t, 2> beyond{};  // the far point's next neighbours, away from the near one
      std::size_t n = 0;
      for (std::size_t d = 1; d <= 2; ++d) {
        if (far == b ? k + 1 + d >= count : d > k) break;
        beyond[n++] = far == b ? b + d * stride : a - d * stride;
      }
      if (continues_surface(rays, far, std::span(beyond.data(), n), min_jump)) return;
    }
    keep[far] = 0;
  };
  for (std::size_t row = 0; row < height; ++row) {
    for (std::size_t col = 0; col + 1 < width; ++col) test(row * width, 1, width, col);  // scan-line neighbours
  }
  if (config.use_columns) {  // neighbours on consecutive scan lines
    for (std::size_t col = 0; col < width; ++col)
      for (std::size_t row = 0; row + 1 < height; ++row) test(col, width, height, row);
  }
}

// Spherical image of the unorganized fallback: points binned by (azimuth, elevation) seen from the
// sensor, stored bin by bin (counting sort) so that a bin's points are one contiguous range.
struct SphericalImage {
  double bin = 0.0;  // bin size [rad]
  long azimuth_bins = 0;
  long elevation_bins = 0;
  std::vector<std::size_t> start;               // per bin: first slot in `points`; one extra at the end
  std::vector<std::size_t> points;              // point indices, bin by bin
  std::vector<Eigen::Vector3f> binned;          // their unit view directions, same order (contiguous scans)
  std::vector<Eigen::Vector3f> directions;      // unit view directions in the sensor frame, by point

  [[nodiscard]] long id(long az, long el) const { return el * azimuth_bins + az; }
  [[nodiscard]] std::pair<long, long> bins_of(const Eigen::Vector3f& d) const {
    const double azimuth = std::atan2(static_cast<double>(d.y()), static_cast<double>(d.x())) + std::numbers::pi;
    const double elevation = std::asin(std::clamp(static_cast<double>(d.z()), -1.0, 1.0)) + std::numbers::pi / 2.0;
    return {std::min(static_cast<long>(azimuth / bin), azimuth_bins - 1),
            std::min(static_cast<long>(elevation / bin), elevation_bins - 1)};
  }
};

SphericalImage make_spherical_image(const PointCloud& cloud, const std::vector<Ray>& rays, double bin) {
  SphericalImage image;
  image.bin = bin;
  image.azimuth_bins = std::max(1L, static_cast<long>(std::ceil(2.0 * std::numbers::pi / bin)));
  image.elevation_bins = std::max(1L, static_cast<long>(std::ceil(std::numbers::pi / bin)) + 1);
  const Eigen::Matrix3f R_sensor_cloud = cloud.sensor_pose.rotation().transpose().cast<float>();
  image.directions.assign(cloud.size(), Eigen::Vector3f::Zero());
  std::vector<long> bin_of(cloud.size(), -1);
  image.start.assign(static_cast<std::size_t>(image.azimuth_bins * image.elevation_bins) + 1, 0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!rays[i].valid()) continue;
    image.directions[i] = R_sensor_cloud * rays[i].offset / rays[i].range;
    const auto [az, el] = image.bins_of(image.directions[i]);
    bin_of[i] = image.id(az, el);
    ++image.start[static_cast<std::size_t>(bin_of[i]) + 1];
  }
  for (std::size_t b = 1; b < image.start.size(); ++b) image.start[b] += image.start[b - 1];
  image.points.resize(image.start.back());
  image.binned.resize(image.start.back());
  std::vector<std::size_t> fill(image.start.begin(), image.start.end() - 1);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (bin_of[i] < 0) continue;
    const std::size_t slot = fill[static_cast<std::size_t>(bin_of[i])]++;
    image.points[slot] = i;
    image.binned[slot] = image.directions[i];
  }
  return image;
}

// The k nearest angular neighbours of point i within the search angle (cosine cos_max), from the
// bins around it, into @p out (reused, so that no point allocates).
void angular_neighbors(const SphericalImage& image, std::size_t i, int k, float cos_max,
                       std::vector<std::pair<float, std::size_t>>& out) {
  out.clear();
  const Eigen::Vector3f& d = image.directions[i];
  const auto [az, el] = image.bins_of(d);
  // An azimuth bin spans bin * cos(elevation) of true angle: search more of them toward the poles.
  const double cos_elevation = std::sqrt(std::max(0.0, 1.0 - static_cast<double>(d.z() * d.z())));
  const long reach = std::min((image.azimuth_bins - 1) / 2, static_cast<long>(std::ceil(1.0 / std::max(cos_elevation, 1e-3))));
  for (long e = std::max(0L, el - 1); e <= std::min(image.elevation_bins - 1, el + 1); ++e) {
    for (long daz = -reach; daz <= reach; ++daz) {
      const long b = image.id((az + daz + image.azimuth_bins) % image.azimuth_bins, e);  // azimuth wraps around
      for (std::size_t slot = image.start[static_cast<std::size_t>(b)]; slot < image.start[static_cast<std::size_t>(b) + 1]; ++slot) {
        const float c = d.dot(image.binned[slot]);
        if (c >= cos_max && image.points[slot] != i) out.emplace_back(-c, image.points[slot]);  // smaller first = closer
      }
    }
  }
  const std::size_t n = std::min(out.size(), static_cast<std::size_t>(k));
  std::partial_sort(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n), out.end());
  out.resize(n);
}

void flag_unorganized(const PointCloud& cloud, const std::vector<Ray>& rays, const FlyingPointFilterConfig& config,
                      std::vector<std::uint8_t>& keep) {
  const auto cos_max = static_cast<float>(std::cos(config.max_angle_deg * kDegToRad));
  const auto min_jump = static_cast<float>(config.min_depth_jump);
  const double search = config.max_neighbor_angle_deg * kDegToRad;
  const SphericalImage image = make_spherical_image(cloud, rays, search);
  std::vector<std::pair<float, std::size_t>> neighbors;
  for (const std::size_t i : image.points) {
    angular_neighbors(image, i, config.max_neighbors, static_cast<float>(std::cos(search)), neighbors);
    for (const auto& neighbor : neighbors) {
      const std::ptrdiff_t rejected = shadowed_point(rays, i, neighbor.second, cos_max, min_jump);
      if (rejected >= 0) keep[static_cast<std::size_t>(rejected)] = 0;
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
void BoxFilterConfig::validate() const {
  for (int axis = 0; axis < 3; ++axis) {
    require(!std::isnan(min_corner[axis]) && !std::isnan(max_corner[axis]),
            "BoxFilterConfig: corner coordinate " + std::to_string(axis) + " is NaN");
    require(min_corner[axis] <= max_corner[axis],
            "BoxFilterConfig: min_corner[" + std::to_string(axis) + "] = " + fmt(min_corner[axis]) +
                " is greater than max_corner[" + std::to_string(axis) + "] = " + fmt(max_corner[axis]));
  }
}

std::vector<std::size_t> crop_box_indices(const PointCloud& cloud, const BoxFilterConfig& config) {
  config.validate();
  const Eigen::Isometry3d T_box_cloud = frame_from_cloud(config.T_cloud_box);
  std::vector<std::uint8_t> keep(cloud.size(), 0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p_box = T_box_cloud * cloud.world_point(i);
    const bool inside = (p_box.array() >= config.min_corner.array()).all() &&
                        (p_box.array() <= config.max_corner.array()).all();
    keep[i] = inside == config.keep_inside ? 1 : 0;
  }
  return mask_to_indices(cloud, keep);
}

PointCloud crop_box(const PointCloud& cloud, const BoxFilterConfig& config) {
  return extract(cloud, crop_box_indices(cloud, config), config.keep_organized);
}

// ---------------------------------------------------------------------------------------------
ConvexBody ConvexBody::box(const Eigen::Isometry3d& T_frame_body, const Eigen::Vector3d& half_extents) {
  ConvexBody body;
  body.shape = Shape::kBox;
  body.T_frame_body = T_frame_body;
  body.half_extents = half_extents;
  return body;
}

ConvexBody ConvexBody::sphere(const Eigen::Isometry3d& T_frame_body, double radius) {
  ConvexBody body;
  body.shape = Shape::kSphere;
  body.T_frame_body = T_frame_body;
  body.radius = radius;
  return body;
}

ConvexBody ConvexBody::capsule(const Eigen::Isometry3d& T_frame_body, double radius, double half_length) {
  ConvexBody body = sphere(T_frame_body, radius);
  body.shape = Shape::kCapsule;
  body.half_length = half_length;
  return body;
}

ConvexBody ConvexBody::cylinder(const Eigen::Isometry3d& T_frame_body, double radius, double half_length) {
  ConvexBody body = capsule(T_frame_body, radius, half_length);
  body.shape = Shape::kCylinder;
  return body;
}

void SelfFilterConfig::validate() const {
  require(std::isfinite(padding) && padding >= 0.0, "SelfFilterConfig.padding must be >= 0 and finite, got " + fmt(padding));
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const ConvexBody& body = bodies[b];
    const std::string name = "SelfFilterConfig.bodies[" + std::to_string(b) + "]";
    require(body.half_extents.allFinite() && (body.half_extents.array() >= 0.0).all(),
            name + ".half_extents must be >= 0 and finite");
    require(std::isfinite(body.radius) && body.radius >= 0.0, name + ".radius must be >= 0 and finite, got " + fmt(body.radius));
    require(std::isfinite(body.half_length) && body.half_length >= 0.0,
            name + ".half_length must be >= 0 and finite, got " + fmt(body.half_length));
    require(body.T_frame_body.matrix().allFinite(), name + ".T_frame_body is not finite");
  }
}

std::vector<std::size_t> self_filter_indices(const PointCloud& cloud, const SelfFilterConfig& config) {
  config.validate();
  const Eigen::Isometry3d T_cloud_frame =
      config.frame_is_sensor ? Eigen::Translation3d(cloud.origin) * cloud.sensor_pose * config.T_cloud_frame : config.T_cloud_frame;
  std::vector<Eigen::Isometry3d> T_body_cloud;
  for (const ConvexBody& body : config.bodies) {
    T_body_cloud.push_back(body.T_frame_body.inverse() * frame_from_cloud(T_cloud_frame));
  }
  std::vector<std::uint8_t> keep(cloud.size(), 1);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.world_point(i);
    for (std::size_t b = 0; b < config.bodies.size() && keep[i] != 0U; ++b) {
      if (inside_body(config.bodies[b], T_body_cloud[b] * p, config.padding)) keep[i] = 0;
    }
  }
  return mask_to_indices(cloud, keep);
}

PointCloud self_filter(const PointCloud& cloud, const SelfFilterConfig& config) {
  return extract(cloud, self_filter_indices(cloud, config), config.keep_organized);
}

// ---------------------------------------------------------------------------------------------
void FlyingPointFilterConfig::validate() const {
  require(max_angle_deg > 0.0 && max_angle_deg < 90.0,
          "FlyingPointFilterConfig.max_angle_deg must be in (0, 90), got " + fmt(max_angle_deg));
  require(std::isfinite(min_depth_jump) && min_depth_jump >= 0.0,
          "FlyingPointFilterConfig.min_depth_jump must be >= 0 and finite, got " + fmt(min_depth_jump));
  require(max_neighbors >= 1, "FlyingPointFilterConfig.max_neighbors must be >= 1, got " + std::to_string(max_neighbors));
  require(min_surface_run >= 0, "FlyingPointFilterConfig.min_surface_run must be >= 0, got " + std::to_string(min_surface_run));
  require(std::isfinite(surface_max_step_ratio) && surface_max_step_ratio >= 1.0,
          "FlyingPointFilterConfig.surface_max_step_ratio must be finite and >= 1, got " + fmt(surface_max_step_ratio));
  require(max_neighbor_angle_deg > 0.0 && max_neighbor_angle_deg <= 10.0,
          "FlyingPointFilterConfig.max_neighbor_angle_deg must be in (0, 10], got " + fmt(max_neighbor_angle_deg));
}

std::vector<std::size_t> flying_point_filter_indices(const PointCloud& cloud, const FlyingPointFilterConfig& config) {
  config.validate();
  const std::vector<Ray> rays = make_rays(cloud);
  std::vector<std::uint8_t> keep(cloud.size(), 1);
  if (cloud.is_organized()) {
    if (static_cast<std::size_t>(cloud.width) * cloud.height != cloud.size()) {
      throw InvalidArgument("flying_point_filter: organized cloud has width x height = " + std::to_string(cloud.width) +
                            " x " + std::to_string(cloud.height) + " but " + std::to_string(cloud.size()) + " points");
    }
    flag_organized(cloud, rays, config, keep);
  } else {
    flag_unorganized(cloud, rays, config, keep);
  }
  return mask_to_indices(cloud, keep);
}

PointCloud flying_point_filter(const PointCloud& cloud, const FlyingPointFilterConfig& config) {
  return extract(cloud, flying_point_filter_indices(cloud, config), config.keep_organized);
}

// ---------------------------------------------------------------------------------------------

PointCloud remove_non_finite(const PointCloud& cloud) { return extract(cloud, finite_indices(cloud), false); }

PointCloud extract(const PointCloud& cloud, std::span<const std::size_t> kept_indices, bool keep_organized) {
  for (const std::size_t i : kept_indices) {
    if (i >= cloud.size()) {
      throw InvalidArgument("extract: index " + std::to_string(i) + " is out of range for " +
                            std::to_string(cloud.size()) + " points");
    }
  }
  if (keep_organized && cloud.is_organized()) {  // same layout, rejected points become NaN
    PointCloud out = cloud;
    std::vector<std::uint8_t> kept(cloud.size(), 0);
    for (const std::size_t i : kept_indices) kept[i] = 1;
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (kept[i] == 0U) out.points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    }
    return out;
  }
  PointCloud out;
  out.origin = cloud.origin;
  out.sensor_pose = cloud.sensor_pose;
  out.points = select_attribute(cloud.points, kept_indices);
  out.intensity = select_attribute(cloud.intensity, kept_indices);
  out.ring = select_attribute(cloud.ring, kept_indices);
  out.time = select_attribute(cloud.time, kept_indices);
  out.label = select_attribute(cloud.label, kept_indices);
  for (const ExtraField& field : cloud.extra_fields) out.extra_fields.push_back(select_field(field, kept_indices));
  out.set_unorganized();
  return out;
}

}  // namespace planemap
