// The paper's principal ground plane from the ring geometry: 3D City Models (Hernandez-Garcia et
// al. 2011), Sec. III-A, Table II, and the parabolic fit / extrapolation of Sec. V-A.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "city_detail.hpp"
#include "planemap/ground_segmentation.hpp"

namespace planemap {
namespace {

using city_detail::fast_atan2;
using city_detail::kDegToRad;
using city_detail::kPi;

// phi_i of each laser: the median angle of its points from the downward vertical (Fig. 2), NaN for
// a laser without points. Calibration-free: KITTI's lasers differ from the nominal table.
std::vector<double> laser_angles_from_down(const std::vector<Eigen::Vector3f>& p,
                                           const std::vector<std::uint16_t>& ring, int num_rings) {
  std::vector<std::vector<float>> per_ring(static_cast<std::size_t>(num_rings));
  for (std::size_t i = 0; i < p.size(); i += 4) {  // every 4th point is plenty for a median
    if (ring[i] >= num_rings || !p[i].allFinite()) continue;
    per_ring[ring[i]].push_back(std::atan2(std::hypot(p[i].x(), p[i].y()), -p[i].z()));
  }
  std::vector<double> phi(per_ring.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t k = 0; k < per_ring.size(); ++k) {
    auto& v = per_ring[k];
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    phi[k] = v[v.size() / 2];
  }
  return phi;
}

// r_i(theta_j): per azimuth bin and usable laser, the range of the point nearest the bin centre.
std::vector<float> ranges_by_bin(const std::vector<Eigen::Vector3f>& p, const std::vector<std::uint16_t>& ring,
                                 const std::vector<std::uint8_t>& usable, int bins) {
  const std::size_t rings = usable.size();
  std::vector<float> range(static_cast<std::size_t>(bins) * rings, std::numeric_limits<float>::quiet_NaN());
  std::vector<float> off(range.size(), std::numeric_limits<float>::infinity());
  const double scale = bins / (2.0 * kPi);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (ring[i] >= rings || usable[ring[i]] == 0U || !p[i].allFinite()) continue;
    double a = fast_atan2(p[i].y(), p[i].x());
    if (a < 0.0) a += 2.0 * kPi;
    const double u = a * scale;
    const auto j = std::min(static_cast<std::size_t>(u), static_cast<std::size_t>(bins - 1));
    const auto d = static_cast<float>(std::fabs(u - (static_cast<double>(j) + 0.5)));
    const std::size_t cell = j * rings + ring[i];
    if (d < off[cell]) {
      off[cell] = d;
      range[cell] = p[i].norm();
    }
  }
  return range;
}

// Eq. (1) at one azimuth: A x = 0 with rows [-1, r_i cos(phi_i), r_i sin(phi_i)] and
// x = [h, cos(phi_0), sin(phi_0)]; x is the right singular vector of the smallest singular value
// (computed as the eigenvector of A^T A, whose eigenvalues are the squared singular values).
bool solve_azimuth(const float* r, const std::vector<double>& phi, const std::vector<std::uint8_t>& usable,
                   int min_rows, RingFitSample& out) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  int rows = 0;
  for (std::size_t i = 0; i < phi.size(); ++i) {
    if (usable[i] == 0U || std::isnan(r[i])) continue;
    const Eigen::Vector3d row(-1.0, r[i] * std::cos(phi[i]), r[i] * std::sin(phi[i]));
    ata.noalias() += row * row.transpose();
    ++rows;
  }
  if (rows < min_rows) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(ata);
  Eigen::Vector3d x = eig.eigenvectors().col(0);
  const double scale = std::hypot(x(1), x(2));  // (cos phi_0, sin phi_0) is a unit vector
  if (!(scale > 1e-9)) return false;
  x /= scale;
  if (x(0) < 0.0) x = -x;  // h > 0: the ground is below the sensor
  out.height_m = x(0);
  out.phi0_rad = std::atan2(x(2), x(1));
  out.sigma = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
  out.rows = rows;
  return true;
}

// Sec. V-A: sigma is parabolic around its minimum; the vertex of the parabola through the minimum
// and its two neighbours refines theta_k (a fraction of a bin, clamped to half a bin).
double parabolic_vertex_offset(double s_minus, double s_k, double s_plus) {
  const double curvature = s_minus - 2.0 * s_k + s_plus;
  if (!(curvature > 0.0)) return 0.0;
  return std::clamp(0.5 * (s_minus - s_plus) / curvature, -0.5, 0.5);
}

// Sec. V-A: phi and h "computed by extrapolation when sigma = 0": a least-squares line of the
// value against sigma over the azimuths near the minimum, read at sigma = 0. Falls back to the
// value at the minimum when the line is ill-posed or leaves the range of the values seen.
double extrapolate_to_zero_sigma(const std::vector<double>& sigma, const std::vector<double>& value, double at_min) {
  const auto n = static_cast<double>(sigma.size());
  if (sigma.size() < 3) return at_min;
  double ms = 0.0, mv = 0.0;
  for (std::size_t i = 0; i < sigma.size(); ++i) { ms += sigma[i]; mv += value[i]; }
  ms /= n;
  mv /= n;
  double sss = 0.0, ssv = 0.0;
  for (std::size_t i = 0; i < sigma.size(); ++i) {
    sss += (sigma[i] - ms) * (sigma[i] - ms);
    ssv += (sigma[i] - ms) * (value[i] - mv);
  }
  if (!(sss > 1e-18)) return at_min;
  const double v0 = mv - ssv / sss * ms;
  const auto [lo, hi] = std::minmax_element(value.begin(), value.end());
  const double spread = *hi - *lo;
  return std::fabs(v0 - at_min) <= spread ? v0 : at_min;
}

}  // namespace

RingPlaneFit fit_ring_plane(const std::vector<Eigen::Vector3f>& sensor_points, const std::vector<std::uint16_t>& ring,
                            int num_rings, const GroundSegmentationSettings& s) {
  RingPlaneFit fit;
  // Table II (i): the lasers phi_i, and which of them are rows of A (looking down far enough).
  const std::vector<double> phi = laser_angles_from_down(sensor_points, ring, num_rings);
  const double max_phi = (90.0 + s.ring_fit_max_elevation_deg) * kDegToRad;
  std::vector<std::uint8_t> usable(phi.size());
  for (std::size_t i = 0; i < phi.size(); ++i) usable[i] = std::isfinite(phi[i]) && phi[i] <= max_phi ? 1 : 0;
  // Table II (ii)-(iii): solve Eq. (1) for every theta_j, giving T = {(phi_0j, h_j, theta_j, sigma_j)}.
  const int bins = s.ring_fit_azimuth_bins;
  const std::vector<float> range = ranges_by_bin(sensor_points, ring, usable, bins);
  std::vector<int> sample_of_bin(static_cast<std::size_t>(bins), -1);
  for (int j = 0; j < bins; ++j) {
    RingFitSample sample;
    sample.azimuth_rad = (j + 0.5) * 2.0 * kPi / bins;
    if (!solve_azimuth(range.data() + static_cast<std::size_t>(j) * phi.size(), phi, usable,
                       s.ring_fit_min_rows, sample)) continue;
    sample_of_bin[static_cast<std::size_t>(j)] = static_cast<int>(fit.samples.size());
    fit.samples.push_back(sample);
  }
  if (fit.samples.empty()) return fit;
  // Table II (iv): theta_k of the smallest sigma, refined by the parabolic fit (Sec. V-A).
  const auto best = std::min_element(fit.samples.begin(), fit.samples.end(),
                                     [](const RingFitSample& a, const RingFitSample& b) { return a.sigma < b.sigma; });
  const int k = static_cast<int>(std::lround(best->azimuth_rad * bins / (2.0 * kPi) - 0.5));
  const auto at = [&](int j) { return sample_of_bin[static_cast<std::size_t>(((j % bins) + bins) % bins)]; };
  fit.sigma = best->sigma;
  fit.azimuth_rad = best->azimuth_rad;
  if (at(k - 1) >= 0 && at(k + 1) >= 0) {
    const double offset = parabolic_vertex_offset(fit.samples[static_cast<std::size_t>(at(k - 1))].sigma, best->sigma,
                                                  fit.samples[static_cast<std::size_t>(at(k + 1))].sigma);
    fit.azimuth_rad += offset * 2.0 * kPi / bins;
  }
  // Sec. V-A: phi_0 and h extrapolated to sigma = 0 from the azimuths around theta_k.
  // Only the valley of the minimum (sigma within 3x the smallest) is used: past it the azimuths
  // see obstacles, not the floor, and would bend the line.
  std::vector<double> sig, ph, hh;
  for (int j = k - s.ring_fit_extrapolation_bins; j <= k + s.ring_fit_extrapolation_bins; ++j) {
    if (at(j) < 0) continue;
    const RingFitSample& t = fit.samples[static_cast<std::size_t>(at(j))];
    if (t.sigma > 3.0 * best->sigma) continue;
    sig.push_back(t.sigma);
    ph.push_back(t.phi0_rad);
    hh.push_back(t.height_m);
  }
  fit.phi0_rad = extrapolate_to_zero_sigma(sig, ph, best->phi0_rad);
  fit.height_m = extrapolate_to_zero_sigma(sig, hh, best->height_m);
  // Table II (v): pi_0. The paper's (A0, B0, C0) = (cos phi cos theta, cos phi sin theta, sin phi)
  // with phi the normal's elevation; from the downward-vertical phi_0 of Eq. (1) the normal pointing
  // to the ground is (sin phi_0 cos theta, sin phi_0 sin theta, -cos phi_0) and D0 = h. We report
  // the upward normal n = -that, so n.p + h = 0.
  const double th = fit.azimuth_rad;
  fit.plane.normal = Eigen::Vector3d(-std::sin(fit.phi0_rad) * std::cos(th), -std::sin(fit.phi0_rad) * std::sin(th),
                                     std::cos(fit.phi0_rad));
  fit.plane.offset = fit.height_m;
  fit.valid = true;
  return fit;
}

}  // namespace planemap
