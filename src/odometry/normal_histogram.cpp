// The voxel descriptor and its distance (6D-SLAM paper, Section V, eq. 4).
#include "planemap/normal_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "planemap/error.hpp"

namespace planemap {

std::vector<float> normal_dot_histogram(std::span<const Eigen::Vector3f> normals, int bins) {
  if (bins < 1) throw InvalidArgument("normal_dot_histogram: bins must be >= 1, got " + std::to_string(bins));
  for (const Eigen::Vector3f& n : normals) {
    if (!n.allFinite()) throw InvalidArgument("normal_dot_histogram: a normal is not finite");
  }
  std::vector<float> histogram(static_cast<std::size_t>(bins), 0.0F);
  if (normals.size() < 2) return histogram;
  // Every pair i < j votes once for the bin of |n_i . n_j| (clamped: rounding can exceed 1).
  const float scale = static_cast<float>(bins);
  std::size_t pairs = 0;
  for (std::size_t i = 0; i + 1 < normals.size(); ++i) {
    for (std::size_t j = i + 1; j < normals.size(); ++j) {
      const float dot = std::min(std::abs(normals[i].dot(normals[j])), 1.0F);
      const int bin = std::min(static_cast<int>(dot * scale), bins - 1);
      histogram[static_cast<std::size_t>(bin)] += 1.0F;
      ++pairs;
    }
  }
  // Normalised to sum 1, so that eq. 4 lies in [0, 1].
  const float inverse = 1.0F / static_cast<float>(pairs);
  for (float& h : histogram) h *= inverse;
  return histogram;
}

double bhattacharyya_distance(std::span<const float> q, std::span<const float> v) {
  if (q.empty() || q.size() != v.size()) {
    throw InvalidArgument("bhattacharyya_distance: histograms must be non-empty and of one size, got " +
                          std::to_string(q.size()) + " and " + std::to_string(v.size()) + " bins");
  }
  // Eq. 4: one minus the Bhattacharyya coefficient.
  double coefficient = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) coefficient += std::sqrt(static_cast<double>(q[i]) * static_cast<double>(v[i]));
  return std::clamp(1.0 - coefficient, 0.0, 1.0);
}

}  // namespace planemap
