#pragma once
// Free-space ray casting (Sec. III-B, Fig. 5: "the ray from the sensor to the hit point passes
// through another cell"): Amanatides & Woo's 3D DDA with the same arithmetic, tie-breaking and
// stopping rules as OctoMap's computeRayKeys, so that our free cells match OctoMap's cell for cell.

#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

namespace planemap::map_internal {

/// floor(coordinate / resolution) computed like OctoMap's coordToKey (double, 1 / resolution).
inline Eigen::Vector3i key_of_point(const Eigen::Vector3f& p, double inv_resolution) noexcept {
  return Eigen::Vector3i(static_cast<int>(std::floor(inv_resolution * static_cast<double>(p.x()))),
                         static_cast<int>(std::floor(inv_resolution * static_cast<double>(p.y()))),
                         static_cast<int>(std::floor(inv_resolution * static_cast<double>(p.z()))));
}

/// |v| the way octomath computes it: squares summed in float, square root in double.
inline double octomath_norm(const Eigen::Vector3f& v) noexcept {
  const float squared = v.x() * v.x() + v.y() * v.y() + v.z() * v.z();
  return std::sqrt(static_cast<double>(squared));
}

/// Where OctoMap cuts a ray longer than max_range: origin + normalized(end - origin) * max_range (float).
inline Eigen::Vector3f cut_ray(const Eigen::Vector3f& origin, const Eigen::Vector3f& end, double max_range) noexcept {
  const Eigen::Vector3f d = end - origin;
  const auto length = static_cast<float>(octomath_norm(d));
  return origin + (d / length) * static_cast<float>(max_range);
}

/// Visits the cells from the origin's up to (excluding) the end's: visit(key, t_enter, dim) with
/// t_enter the distance from the origin where the ray enters the cell (0 for the origin's cell) and
/// dim the axis of the step that entered it as a std::integral_constant<int, axis> (-1 for the
/// origin's cell). Nothing is visited when both lie in the same cell. Amanatides & Woo, "A Faster
/// Voxel Traversal Algorithm for Ray Tracing"; the per-axis state is kept in scalars so that it
/// stays in registers.
template <typename Visit>
void walk_ray(const Eigen::Vector3f& origin, const Eigen::Vector3f& end, const Eigen::Vector3i& key_origin,
              const Eigen::Vector3i& key_end, double resolution, Visit&& visit) {
  if (key_origin == key_end) return;
  visit(key_origin, 0.0, std::integral_constant<int, -1>{});
  Eigen::Vector3f direction = end - origin;
  const auto length = static_cast<double>(static_cast<float>(octomath_norm(direction)));
  direction /= static_cast<float>(length);

  int step[3];
  double t_max[3];
  double t_delta[3];
  int remaining[3];  // steps left to the end cell along each axis (key == key_end <=> all zero)
  for (int i = 0; i < 3; ++i) {
    step[i] = direction[i] > 0.0F ? 1 : (direction[i] < 0.0F ? -1 : 0);
    remaining[i] = (key_end[i] - key_origin[i]) * step[i];
    if (step[i] == 0) {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
      remaining[i] = key_end[i] - key_origin[i];
      continue;
    }
    double border = (static_cast<double>(key_origin[i]) + 0.5) * resolution;  // cell centre ...
    border += static_cast<float>(step[i] * resolution * 0.5);                // ... to the exit face
    t_max[i] = (border - static_cast<double>(origin[i])) / static_cast<double>(direction[i]);
    t_delta[i] = resolution / std::fabs(static_cast<double>(direction[i]));
  }
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  int rx = remaining[0], ry = remaining[1], rz = remaining[2];
  int kx = key_origin.x(), ky = key_origin.y(), kz = key_origin.z();
  while (true) {
    // The smallest t_max is the next face crossed (OctoMap's tie-breaking). Each step stops at the
    // end cell, or where accumulated rounding stepped past it (where OctoMap stops). Each branch
    // visits with its axis known at compile time, so the visitor's block test reads that key directly.
    if (tx < ty ? tx < tz : false) {
      const double t_enter = tx;
      tx += t_delta[0], --rx, kx += step[0];
      if ((rx | ry | rz) == 0 || std::min(std::min(tx, ty), tz) > length) return;
      visit(Eigen::Vector3i(kx, ky, kz), t_enter, std::integral_constant<int, 0>{});
    } else if (!(tx < ty) && ty < tz) {
      const double t_enter = ty;
      ty += t_delta[1], --ry, ky += step[1];
      if ((rx | ry | rz) == 0 || std::min(std::min(tx, ty), tz) > length) return;
      visit(Eigen::Vector3i(kx, ky, kz), t_enter, std::integral_constant<int, 1>{});
    } else {
      const double t_enter = tz;
      tz += t_delta[2], --rz, kz += step[2];
      if ((rx | ry | rz) == 0 || std::min(std::min(tx, ty), tz) > length) return;
      visit(Eigen::Vector3i(kx, ky, kz), t_enter, std::integral_constant<int, 2>{});
    }
  }
}

}  // namespace planemap::map_internal
