#include "planemap/point_cloud.hpp"

#include <string>

#include "planemap/error.hpp"

namespace planemap {
namespace {

template <typename T>
void check_attribute(const std::vector<T>& values, std::size_t n, const char* name) {
  if (!values.empty() && values.size() != n) {
    throw InvalidArgument(std::string("point cloud attribute '") + name + "' has " +
                          std::to_string(values.size()) + " values for " + std::to_string(n) + " points");
  }
}

template <typename T>
void resize_attribute(std::vector<T>& values, std::size_t n) {
  if (!values.empty()) values.resize(n);
}

template <typename T>
void push_attribute(std::vector<T>& to, const std::vector<T>& from, std::size_t i, std::size_t old_size,
                    const char* name) {
  if (from.empty() && to.empty()) return;
  if (from.empty() != to.empty() && old_size > 0) {
    throw InvalidArgument(std::string("cannot append a point: attribute '") + name + "' is present in only one cloud");
  }
  to.push_back(from.empty() ? T{} : from[i]);
}

}  // namespace

std::size_t PointCloud::count_finite() const noexcept {
  std::size_t n = 0;
  for (const auto& p : points) n += p.allFinite() ? 1U : 0U;
  return n;
}

void PointCloud::set_unorganized() noexcept {
  width = static_cast<std::uint32_t>(points.size());
  height = 1;
}

void PointCloud::resize(std::size_t n) {
  points.resize(n, Eigen::Vector3f::Zero());
  resize_attribute(intensity, n);
  resize_attribute(ring, n);
  resize_attribute(time, n);
  resize_attribute(label, n);
  for (auto& field : extra_fields) field.data.resize(n * field.bytes_per_point());
}

void PointCloud::push_back_from(const PointCloud& other, std::size_t i) {
  const std::size_t old_size = size();
  push_attribute(intensity, other.intensity, i, old_size, "intensity");
  push_attribute(ring, other.ring, i, old_size, "ring");
  push_attribute(time, other.time, i, old_size, "time");
  push_attribute(label, other.label, i, old_size, "label");
  points.push_back(other.points[i] + (other.origin - origin).cast<float>());
}

void PointCloud::check_consistent() const {
  const std::size_t n = size();
  check_attribute(intensity, n, "intensity");
  check_attribute(ring, n, "ring");
  check_attribute(time, n, "time");
  check_attribute(label, n, "label");
  for (const auto& field : extra_fields) {
    if (field.data.size() != n * field.bytes_per_point()) {
      throw InvalidArgument("point cloud extra field '" + field.name + "' has " + std::to_string(field.data.size()) +
                            " bytes for " + std::to_string(n) + " points");
    }
  }
  if (static_cast<std::size_t>(width) * height != n) {
    throw InvalidArgument("point cloud is " + std::to_string(width) + " x " + std::to_string(height) + " but has " +
                          std::to_string(n) + " points");
  }
}

Bounds compute_bounds(const PointCloud& cloud) noexcept {
  Bounds bounds;
  for (const auto& p : cloud.points) {
    if (!p.allFinite()) continue;
    bounds.min = bounds.min.cwiseMin(p);
    bounds.max = bounds.max.cwiseMax(p);
  }
  return bounds;
}

std::vector<std::size_t> finite_indices(const PointCloud& cloud) {
  std::vector<std::size_t> indices;
  indices.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.points[i].allFinite()) indices.push_back(i);
  }
  return indices;
}

}  // namespace planemap
