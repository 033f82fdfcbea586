#include "evaluation/face_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace planemap::evaluation_detail {

double point_polygon_distance(const Eigen::Vector3d& p, const GroundTruthFace& face) {
  const std::vector<Eigen::Vector3d>& v = face.outline;
  const Eigen::Vector3d n = face.normal.normalized();
  const double height = n.dot(p) - face.offset;
  const Eigen::Vector3d q = p - height * n;  // p in the face's plane
  int sign = 0;
  bool inside = v.size() >= 3;
  double edge = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Eigen::Vector3d& a = v[k];
    const Eigen::Vector3d& b = v[(k + 1) % v.size()];
    const double side = n.dot((b - a).cross(q - a));
    if (side != 0.0) {
      const int s = side > 0.0 ? 1 : -1;
      if (sign != 0 && s != sign) inside = false;
      sign = s;
    }
    const double t = std::clamp((p - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-18), 0.0, 1.0);
    edge = std::min(edge, (p - (a + t * (b - a))).norm());
  }
  return inside ? std::abs(height) : edge;
}

void outline_samples(const GroundTruthFace& face, double step, std::vector<Eigen::Vector3d>& out) {
  for (std::size_t k = 0; k < face.outline.size(); ++k) {
    const Eigen::Vector3d& a = face.outline[k];
    const Eigen::Vector3d& b = face.outline[(k + 1) % face.outline.size()];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int i = 0; i < n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  }
}

double face_distance(const GroundTruthFace& a, const GroundTruthFace& b, double step, double enough) {
  double best = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector3d> outline;
  for (const auto& [from, to] : {std::pair{&a, &b}, std::pair{&b, &a}}) {
    outline.clear();
    outline_samples(*from, step, outline);
    for (std::size_t k = 0; k < outline.size() && best > enough; ++k) best = std::min(best, point_polygon_distance(outline[k], *to));
  }
  return best;
}

bool faces_join(const GroundTruthFace& a, const GroundTruthFace& b, double max_angle_deg, double max_distance) {
  const Eigen::Vector3d na = a.normal.normalized(), nb = b.normal.normalized();
  const double cos = na.dot(nb);
  if (std::abs(cos) < std::cos(max_angle_deg * M_PI / 180.0)) return false;
  if (std::abs(a.offset - (cos > 0.0 ? b.offset : -b.offset)) > max_distance) return false;
  return face_distance(a, b, 0.5 * max_distance, max_distance) <= max_distance;
}

}  // namespace planemap::evaluation_detail
