// Voxel matching by descriptors: the propagation stage's "search of possible matching couples"
// (6D-SLAM paper, Section VI) with the Bhattacharyya distance of eq. 4.
#include "planemap/descriptor_matching.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include "planemap/error.hpp"
#include "planemap/normal_histogram.hpp"

namespace planemap {
namespace {

void check_settings(const DescriptorMatchSettings& s) {
  if (!(s.search_radius_m >= 0.0) || !std::isfinite(s.search_radius_m)) {
    throw InvalidArgument("DescriptorMatchSettings::search_radius_m must be >= 0 and finite");
  }
  if (!(s.max_distance > 0.0 && s.max_distance <= 1.0)) throw InvalidArgument("DescriptorMatchSettings::max_distance must lie in (0, 1]");
  if (!(s.ratio > 0.0 && s.ratio <= 1.0)) throw InvalidArgument("DescriptorMatchSettings::ratio must lie in (0, 1]");
}

struct Candidate {
  const Voxel* voxel = nullptr;
  VoxelKey key = VoxelKey::Zero();
  double distance = std::numeric_limits<double>::infinity();
};

struct SourceBest {
  VoxelKey key;
  const Voxel* voxel;
  Candidate best;
  double second = std::numeric_limits<double>::infinity();
};

using TargetBest = std::unordered_map<const Voxel*, double>;

// The best and second-best target voxel of one source voxel among the keys within @p reach; every
// distance computed also lowers the target's own best (for the mutual test).
SourceBest best_targets(const VoxelKey& key, const Voxel& voxel, const VoxelMap& target, int reach, TargetBest& target_best) {
  SourceBest result{key, &voxel, {}, std::numeric_limits<double>::infinity()};
  for (int dx = -reach; dx <= reach; ++dx) {
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dz = -reach; dz <= reach; ++dz) {
        const VoxelKey other = key + VoxelKey(dx, dy, dz);
        const Voxel* candidate = target.find(other);
        if (candidate == nullptr || candidate->descriptor.size() != voxel.descriptor.size()) continue;
        const double d = bhattacharyya_distance(voxel.descriptor, candidate->descriptor);
        auto [it, inserted] = target_best.try_emplace(candidate, d);
        if (!inserted && d < it->second) it->second = d;
        if (d < result.best.distance) {
          result.second = result.best.distance;
          result.best = {candidate, other, d};
        } else if (d < result.second) {
          result.second = d;
        }
      }
    }
  }
  return result;
}

}  // namespace

std::vector<VoxelMatch> match_voxel_descriptors(const VoxelMap& source, const VoxelMap& target, const DescriptorMatchSettings& settings) {
  check_settings(settings);
  if (std::abs(source.voxel_size() - target.voxel_size()) > 1e-9 * target.voxel_size()) {
    throw InvalidArgument("match_voxel_descriptors: the maps' voxel sizes differ");
  }
  const int reach = static_cast<int>(std::ceil(settings.search_radius_m / target.voxel_size() - 1e-9));
  // Each source voxel's best target within the radius, and each target's best source (for mutuality).
  std::vector<SourceBest> bests;
  TargetBest target_best;
  source.for_each([&](const VoxelKey& key, const Voxel& voxel) {
    if (voxel.descriptor.empty()) return;
    SourceBest b = best_targets(key, voxel, target, reach, target_best);
    if (b.best.voxel != nullptr) bests.push_back(b);
  });
  // Keep the matches under the distance bound that pass the ratio test and, if asked, are mutual.
  std::vector<VoxelMatch> matches;
  for (const SourceBest& b : bests) {
    if (b.best.distance > settings.max_distance) continue;
    if (settings.ratio < 1.0 && std::isfinite(b.second) && !(b.best.distance < settings.ratio * b.second)) continue;
    if (settings.mutual && target_best.at(b.best.voxel) < b.best.distance) continue;
    matches.push_back({b.key, b.best.key, b.voxel->centroid, b.best.voxel->centroid, b.best.distance});
  }
  return matches;
}

}  // namespace planemap
