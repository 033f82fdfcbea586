// Random plane extraction (Table III) on synthetic planes with known inliers, noise and clutter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "planemap/error.hpp"
#include "planemap/plane_extraction.hpp"

namespace planemap {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A plane patch: centre, two in-plane axes with half extents, the points it produced.
struct Patch {
  Eigen::Vector3d centre;
  Eigen::Vector3d u;
  Eigen::Vector3d v;
  double half_u;
  double half_v;
  std::set<std::size_t> truth;
  [[nodiscard]] Eigen::Vector3d normal() const { return u.cross(v).normalized(); }
};

/// Several perpendicular and tilted planes, 1 cm Gaussian noise along the normal, and clutter
/// (uniform points in a box, far from every plane or dropped).
struct Scene {
  std::vector<Eigen::Vector3f> points;
  std::vector<Patch> patches;
  std::set<std::size_t> clutter;
};

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}
double gaussian(std::mt19937_64& rng) {  // Box-Muller, so the scene is the same with any std library
  const double a = std::max(uniform(rng, 0.0, 1.0), 1e-300);
  return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * kPi * uniform(rng, 0.0, 1.0));
}

Scene make_scene() {
  Scene s;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d tilted = Eigen::AngleAxisd(0.5, z) * x;  // a wall at 28.6 deg
  s.patches = {{{0, 8, 4}, x, z, 10, 4, {}},                      // facade, normal y
               {{12, 0, 5}, y, z, 6, 5, {}},                      // side wall, normal x
               {{-6, -6, 3}, tilted, z, 3, 3, {}},                // tilted wall
               {{0, 0, 9}, x, Eigen::Vector3d(0, 1, 0.3).normalized(), 4, 2, {}}};  // sloped roof
  std::mt19937_64 rng(7);
  for (auto& patch : s.patches) {
    const int n = static_cast<int>(600 * patch.half_u * patch.half_v / 12.0);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d p = patch.centre + uniform(rng, -1, 1) * patch.half_u * patch.u +
                                uniform(rng, -1, 1) * patch.half_v * patch.v + 0.01 * gaussian(rng) * patch.normal();
      patch.truth.insert(s.points.size());
      s.points.push_back(p.cast<float>());
    }
  }
  // Clutter: uniform in the scene's box, kept only when 0.3 m or more from every plane.
  while (s.clutter.size() < 1500) {
    const Eigen::Vector3d p(uniform(rng, -12, 14), uniform(rng, -10, 10), uniform(rng, 0, 12));
    const bool near_plane = std::any_of(s.patches.begin(), s.patches.end(), [&](const Patch& patch) {
      return std::abs(patch.normal().dot(p - patch.centre)) < 0.3;
    });
    if (near_plane) continue;
    s.clutter.insert(s.points.size());
    s.points.push_back(p.cast<float>());
  }
  return s;
}

std::vector<std::size_t> all_indices(std::size_t n) {
  std::vector<std::size_t> indices(n);
  for (std::size_t i = 0; i < n; ++i) indices[i] = i;
  return indices;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / kPi;
}

TEST(PlaneExtraction, FindsEveryPlaneWithItsInliers) {
  const Scene scene = make_scene();
  const PlaneExtractionResult result = extract_planes(scene.points, all_indices(scene.points.size()));
  ASSERT_EQ(result.planes.size(), scene.patches.size());
  std::set<std::size_t> matched;
  for (const Patch& patch : scene.patches) {
    // The plane holding most of the patch's points.
    std::size_t best = 0, best_common = 0;
    for (std::size_t p = 0; p < result.planes.size(); ++p) {
      const auto& in = result.planes[p].inliers;
      const std::size_t common = static_cast<std::size_t>(
          std::count_if(in.begin(), in.end(), [&](std::size_t i) { return patch.truth.count(i) > 0; }));
      if (common > best_common) best = p, best_common = common;
    }
    const ExtractedPlane& plane = result.planes[best];
    EXPECT_TRUE(matched.insert(best).second) << "two patches in one plane";
    EXPECT_LT(angle_deg(plane.normal, patch.normal()), 0.5);
    EXPECT_NEAR(std::abs(plane.normal.dot(patch.centre) - plane.offset), 0.0, 0.01);
    // Inliers: epsilon = 10 cm is 10 sigma of the noise, so all of the patch but the points on the
    // intersection lines with other planes (taken by whichever plane came first).
    EXPECT_GE(static_cast<double>(best_common), 0.97 * static_cast<double>(patch.truth.size()));
    const std::size_t foreign = plane.inliers.size() - best_common;
    EXPECT_LE(static_cast<double>(foreign), 0.03 * static_cast<double>(plane.inliers.size()));
    // RMS: 1 cm of noise, plus the few foreign points within epsilon where another patch crosses
    // this plane's infinite extension (the roof's plane cuts the side wall).
    EXPECT_LT(plane.rms, 0.02);
    EXPECT_TRUE(std::is_sorted(plane.inliers.begin(), plane.inliers.end()));
    for (const std::size_t i : plane.inliers) EXPECT_EQ(scene.clutter.count(i), 0U) << "clutter point " << i;
  }
  // The clutter stays: nothing is lost or counted twice.
  std::size_t total = result.remaining.size();
  for (const auto& plane : result.planes) total += plane.inliers.size();
  EXPECT_EQ(total, scene.points.size());
  for (const std::size_t i : scene.clutter) {
    EXPECT_TRUE(std::binary_search(result.remaining.begin(), result.remaining.end(), i)) << i;
  }
}

TEST(PlaneExtraction, NormalsFaceTheViewpoint) {
  const Scene scene = make_scene();
  const Eigen::Vector3d viewpoint(2, 1, 1.7);
  const auto result = extract_planes(scene.points, all_indices(scene.points.size()), {}, viewpoint);
  ASSERT_FALSE(result.planes.empty());
  for (const auto& plane : result.planes) EXPECT_GT(plane.normal.dot(viewpoint) - plane.offset, 0.0);
}

TEST(PlaneExtraction, SameSeedSameResultOtherSeedSamePlanes) {
  const Scene scene = make_scene();
  const auto indices = all_indices(scene.points.size());
  PlaneExtractionSettings settings;
  settings.seed = 42;
  const auto a = extract_planes(scene.points, indices, settings);
  const auto b = extract_planes(scene.points, indices, settings);
  ASSERT_EQ(a.planes.size(), b.planes.size());
  EXPECT_EQ(a.tries, b.tries);
  EXPECT_EQ(a.remaining, b.remaining);
  for (std::size_t p = 0; p < a.planes.size(); ++p) {
    EXPECT_EQ(a.planes[p].inliers, b.planes[p].inliers);
    EXPECT_EQ(a.planes[p].normal, b.planes[p].normal);
    EXPECT_EQ(a.planes[p].offset, b.planes[p].offset);
  }
  settings.seed = 43;
  const auto c = extract_planes(scene.points, indices, settings);
  EXPECT_EQ(c.planes.size(), a.planes.size());
}

TEST(PlaneExtraction, SubsetNonFiniteAndDuplicateIndices) {
  Scene scene = make_scene();
  const std::size_t nan_point = *scene.patches[0].truth.begin();
  scene.points[nan_point] = Eigen::Vector3f::Constant(std::nanf(""));
  // Only the first patch, each index twice, plus the NaN point.
  std::vector<std::size_t> indices(scene.patches[0].truth.begin(), scene.patches[0].truth.end());
  indices.insert(indices.end(), scene.patches[0].truth.begin(), scene.patches[0].truth.end());
  const auto result = extract_planes(scene.points, indices);
  ASSERT_EQ(result.planes.size(), 1U);
  EXPECT_EQ(result.planes[0].inliers.size() + result.remaining.size(), scene.patches[0].truth.size() - 1);
  EXPECT_FALSE(std::binary_search(result.planes[0].inliers.begin(), result.planes[0].inliers.end(), nan_point));
}

TEST(PlaneExtraction, EmptyAndTooSmallInput) {
  const std::vector<Eigen::Vector3f> points(50, Eigen::Vector3f::Zero());
  EXPECT_TRUE(extract_planes(points, {}).planes.empty());
  EXPECT_EQ(extract_planes(points, {}).tries, 0U);
  const auto few = extract_planes(points, all_indices(50));  // fewer than M = 100 points
  EXPECT_TRUE(few.planes.empty());
  EXPECT_EQ(few.remaining.size(), 50U);
  const PointCloud cloud;
  EXPECT_TRUE(extract_planes(cloud, finite_indices(cloud)).planes.empty());
}

TEST(PlaneExtraction, BadParametersAndIndices) {
  const std::vector<Eigen::Vector3f> points(10, Eigen::Vector3f::Zero());
  const auto bad = [&](auto change) {
    PlaneExtractionSettings s;
    change(s);
    EXPECT_THROW((void)extract_planes(points, all_indices(10), s), InvalidArgument);
  };
  bad([](PlaneExtractionSettings& s) { s.num_neighbors = 2; });
  bad([](PlaneExtractionSettings& s) { s.inlier_distance = 0.0; });
  bad([](PlaneExtractionSettings& s) { s.inlier_distance = std::nan(""); });
  bad([](PlaneExtractionSettings& s) { s.min_inliers = 2; });
  bad([](PlaneExtractionSettings& s) { s.max_consecutive_failures = 0; });
  bad([](PlaneExtractionSettings& s) { s.max_seed_rms = -1.0; });
  bad([](PlaneExtractionSettings& s) { s.refine_iterations = 0; });
  try {
    (void)extract_planes(points, {3, 10});
    FAIL() << "no exception for index 10 of 10 points";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("index 10 is out of range (10 points)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace planemap
