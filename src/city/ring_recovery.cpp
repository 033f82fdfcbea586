// Ring (laser) index of the points of a spinning LIDAR scan stored without one (issue 4, step 1).
#include "planemap/ring_recovery.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "city_detail.hpp"
#include "planemap/error.hpp"

namespace planemap {
namespace {

using city_detail::fast_atan2;
using city_detail::kDegToRad;
using city_detail::kPi;

void check_settings(const RingRecoverySettings& s) {
  const auto& e = s.elevations_deg;
  if (e.empty() || e.size() >= kNoRing) {
    throw InvalidArgument("recover_rings: elevations_deg must hold 1 .. 65534 lasers, got " +
                          std::to_string(e.size()));
  }
  const bool decreasing = e.size() < 2 || e[1] < e[0];
  for (std::size_t i = 1; i < e.size(); ++i) {
    if (!std::isfinite(e[i]) || (decreasing ? e[i] >= e[i - 1] : e[i] <= e[i - 1])) {
      throw InvalidArgument("recover_rings: elevations_deg must be finite and strictly monotone (entry " +
                            std::to_string(i) + ")");
    }
  }
  if (!(s.elevation_tolerance_deg > 0.0)) throw InvalidArgument("recover_rings: elevation_tolerance_deg must be > 0");
  if (!(s.min_matched_fraction > 0.0 && s.min_matched_fraction <= 1.0)) {
    throw InvalidArgument("recover_rings: min_matched_fraction must be in (0, 1]");
  }
  if (!(s.wrap_min_jump_deg > 0.0 && s.wrap_min_jump_deg < 360.0)) {
    throw InvalidArgument("recover_rings: wrap_min_jump_deg must be in (0, 360)");
  }
}

// Sweep angle of each finite point in [0, 2 pi), counted from +x in the rotation direction of the
// scan (counter-clockwise for KITTI, clockwise for the simulator); NaN for NaN points.
std::vector<float> sweep_angles(const std::vector<Eigen::Vector3f>& p) {
  std::vector<float> a(p.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i].allFinite()) a[i] = fast_atan2(p[i].y(), p[i].x());
  }
  // The direction is the sign of most small steps between consecutive points.
  long votes = 0;
  float last = std::numeric_limits<float>::quiet_NaN();
  for (const float v : a) {
    if (std::isnan(v)) continue;
    if (!std::isnan(last) && std::fabs(v - last) < 0.1F) votes += v > last ? 1 : (v < last ? -1 : 0);
    last = v;
  }
  const float sign = votes >= 0 ? 1.0F : -1.0F;
  const auto two_pi = static_cast<float>(2.0 * kPi);
  for (float& v : a) {
    if (std::isnan(v)) continue;
    v *= sign;
    if (v < 0.0F) v += two_pi;
    if (v >= two_pi) v -= two_pi;
  }
  return a;
}

// Elevation seen from the sensor [deg] (fast_atan2: ~1e-4 deg, far below the laser spacing).
float elevation_deg(const Eigen::Vector3f& p) {
  return static_cast<float>(fast_atan2(p.z(), std::sqrt(p.x() * p.x() + p.y() * p.y())) / kDegToRad);
}

// Scan order: a new sweep starts where the sweep angle drops by more than the wrap jump. Accepted
// when there are exactly as many sweeps as lasers and their mean elevations run like the table.
bool rings_from_scan_order(const std::vector<Eigen::Vector3f>& p, const RingRecoverySettings& s,
                           std::vector<std::uint16_t>& ring) {
  const std::vector<float> a = sweep_angles(p);
  const auto jump = static_cast<float>(s.wrap_min_jump_deg * kDegToRad);
  const std::size_t lasers = s.elevations_deg.size();
  std::vector<double> elevation_sum(lasers, 0.0);
  std::vector<std::size_t> count(lasers, 0);
  std::size_t sweep = 0;
  float last = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (std::isnan(a[i])) continue;
    if (!std::isnan(last) && a[i] < last - jump && ++sweep >= lasers) return false;
    last = a[i];
    ring[i] = static_cast<std::uint16_t>(sweep);
    elevation_sum[sweep] += elevation_deg(p[i]);
    ++count[sweep];
  }
  if (sweep + 1 != lasers) return false;
  const bool decreasing = lasers < 2 || s.elevations_deg[1] < s.elevations_deg[0];
  for (std::size_t k = 1; k < lasers; ++k) {
    const double prev = elevation_sum[k - 1] / static_cast<double>(count[k - 1]);
    const double cur = elevation_sum[k] / static_cast<double>(count[k]);
    if (decreasing ? cur >= prev : cur <= prev) return false;
  }
  return true;
}

// Elevation table: nearest laser by elevation (binary search in the sorted table).
bool rings_from_elevation(const std::vector<Eigen::Vector3f>& p, const RingRecoverySettings& s,
                          std::vector<std::uint16_t>& ring) {
  const auto& e = s.elevations_deg;
  const bool decreasing = e.size() >= 2 && e[1] < e[0];
  std::vector<double> ascending = e;
  if (decreasing) std::reverse(ascending.begin(), ascending.end());
  std::size_t finite = 0;
  std::size_t matched = 0;
  std::vector<std::size_t> per_laser(e.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p[i].allFinite()) continue;
    ++finite;
    const double el = elevation_deg(p[i]);
    auto it = std::lower_bound(ascending.begin(), ascending.end(), el);
    if (it == ascending.end() || (it != ascending.begin() && el - *(it - 1) < *it - el)) --it;
    if (std::fabs(*it - el) > s.elevation_tolerance_deg) continue;
    const auto k = static_cast<std::size_t>(it - ascending.begin());
    ring[i] = static_cast<std::uint16_t>(decreasing ? e.size() - 1 - k : k);
    ++matched;
    ++per_laser[k];
  }
  // A scan spreads over the lasers; points all near one elevation (far data seen from a sensor
  // pose that is not theirs, e.g. airborne UTM with VIEWPOINT 0) are no scan.
  const std::size_t busiest = *std::max_element(per_laser.begin(), per_laser.end());
  if (e.size() >= 4 && 2 * busiest > matched) return false;
  return finite > 0 && static_cast<double>(matched) >= s.min_matched_fraction * static_cast<double>(finite);
}

}  // namespace

const std::vector<double>& hdl64e_elevations_deg() {
  static const std::vector<double> table = [] {
    std::vector<double> t(64);
    for (int i = 0; i < 32; ++i) t[static_cast<std::size_t>(i)] = 2.0 - i / 3.0;
    for (int i = 0; i < 32; ++i) t[static_cast<std::size_t>(32 + i)] = -8.83 - (24.8 - 8.83) * i / 31.0;
    return t;
  }();
  return table;
}

RingRecovery recover_rings(const PointCloud& cloud, const RingRecoverySettings& settings) {
  check_settings(settings);
  RingRecovery out;
  out.num_rings = static_cast<int>(settings.elevations_deg.size());
  out.ring.assign(cloud.size(), kNoRing);
  // 1. A ring field is the truth.
  if (cloud.has_ring()) {
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (!cloud.points[i].allFinite()) continue;
      out.ring[i] = cloud.ring[i];
      if (cloud.ring[i] != kNoRing) out.num_rings = std::max(out.num_rings, cloud.ring[i] + 1);
    }
    out.source = RingSource::kField;
    return out;
  }
  // 2. An organized velodyne image has one row per laser.
  if (cloud.is_organized() && cloud.height == settings.elevations_deg.size() &&
      static_cast<std::size_t>(cloud.width) * cloud.height == cloud.size()) {
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (cloud.points[i].allFinite()) out.ring[i] = static_cast<std::uint16_t>(i / cloud.width);
    }
    out.source = RingSource::kOrganizedRows;
    return out;
  }
  // 3. Scan order, then 4. the elevation table, both seen from the sensor.
  const std::vector<Eigen::Vector3f> p = city_detail::to_sensor_frame(cloud);
  if (rings_from_scan_order(p, settings, out.ring)) {
    out.source = RingSource::kScanOrder;
    return out;
  }
  out.ring.assign(cloud.size(), kNoRing);
  if (rings_from_elevation(p, settings, out.ring)) {
    out.source = RingSource::kElevationTable;
    return out;
  }
  out.ring.assign(cloud.size(), kNoRing);
  out.source = RingSource::kNone;
  return out;
}

}  // namespace planemap
