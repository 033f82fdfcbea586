// Per-node surface statistics and normals (PCA and the paper's one-iteration-per-update RANSAC).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <tuple>
#include <vector>

#include <Eigen/Eigenvalues>

#include "planemap/occupancy_map.hpp"

namespace planemap {
namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

OccupancyMapConfig hits_only(NormalMode mode, double resolution = 0.02) {
  OccupancyMapConfig config;
  config.resolution = resolution;
  config.cast_rays = false;
  config.normal_mode = mode;
  return config;
}

// A plane patch through `center` with unit normal n: points uniform over a square of side `size`.
std::vector<Eigen::Vector3f> plane_points(const Eigen::Vector3d& center, const Eigen::Vector3d& n, double size, int count,
                                          double noise, std::mt19937& rng) {
  const Eigen::Vector3d u = n.unitOrthogonal();
  const Eigen::Vector3d v = n.cross(u);
  std::uniform_real_distribution<double> s(-0.5 * size, 0.5 * size);
  std::normal_distribution<double> e(0.0, noise > 0.0 ? noise : 1.0);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < count; ++i) {
    const double offset = noise > 0.0 ? e(rng) : 0.0;
    points.emplace_back((center + s(rng) * u + s(rng) * v + offset * n).cast<float>());
  }
  return points;
}

Eigen::Vector3d tilted_normal() {
  return (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitX()) *
          Eigen::Vector3d::UnitZ())
      .normalized();
}

struct NormalErrors {
  std::vector<double> errors_deg;
  std::size_t wrong_side = 0;
  [[nodiscard]] double median() {
    std::sort(errors_deg.begin(), errors_deg.end());
    return errors_deg[errors_deg.size() / 2];
  }
};

// A node the plane crosses well: enough points, spread in two directions (a cell cut at a corner
// or an edge holds a sliver whose normal is poorly defined by any method). With noise sigma the
// normal error is then about sigma / sqrt(n * lambda_1) <= 0.0005 / sqrt(30 * 8e-6) = 1.8 deg (1 sigma).
bool well_sampled(const MapNode& node, double resolution) {
  if (node.point_count < 30) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(node.covariance, Eigen::EigenvaluesOnly);
  return solver.eigenvalues()[1] >= resolution * resolution / 50.0;
}

// Errors of the node normals against the true one, over the well-sampled nodes.
NormalErrors normal_errors(const OccupancyMap& map, const Eigen::Vector3d& truth, const Eigen::Vector3d& sensor) {
  NormalErrors out;
  map.for_each_occupied_node([&](const MapNode& node) {
    if (!well_sampled(node, map.resolution()) || !node.normal) return;
    out.errors_deg.push_back(angle_deg(*node.normal, node.normal->dot(truth) >= 0 ? truth : -truth));
    out.wrong_side += node.normal->dot(sensor - node.mean) <= 0.0 ? 1U : 0U;
  });
  return out;
}

TEST(Surface, NodeStatisticsMatchBruteForce) {
  OccupancyMap map(hits_only(NormalMode::kPca, 0.05));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0F, 0.3F);
  std::map<std::tuple<int, int, int>, std::vector<Eigen::Vector3d>> cells;
  for (int scan = 0; scan < 5; ++scan) {
    std::vector<Eigen::Vector3f> points(800);
    for (auto& p : points) {
      p = {u(rng), u(rng), u(rng)};
      const Eigen::Vector3i k = map.key_at(p.cast<double>());
      cells[{k.x(), k.y(), k.z()}].push_back(p.cast<double>());
    }
    (void)map.insert(points, Eigen::Vector3f(0.0F, 0.0F, 2.0F));
  }
  for (const auto& [k, pts] : cells) {
    const auto node = map.node({std::get<0>(k), std::get<1>(k), std::get<2>(k)});
    ASSERT_TRUE(node.has_value());
    ASSERT_EQ(node->point_count, pts.size());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    cov /= static_cast<double>(pts.size());
    EXPECT_LT((node->mean - mean).norm(), 1e-9);
    EXPECT_LT((node->covariance - cov).cwiseAbs().maxCoeff(), 1e-12);
    // points fill the cell: isotropic, lambda_min / trace near 1/3 (far from a plane's 0)
    if (pts.size() >= 30) {
      EXPECT_GT(node->surface_variance, 0.15);
    }
  }
}

TEST(Surface, OccupiedSurfacesAreTheNodesStatisticsAndNormals) {
  // for_each_occupied_surface (what region growing reads) against the full MapNode of every cell.
  for (const NormalMode mode : {NormalMode::kRansac, NormalMode::kPca}) {
    OccupancyMap map(hits_only(mode));
    std::mt19937 rng(5);
    for (int scan = 0; scan < 3; ++scan) {
      (void)map.insert(plane_points({0.2, 0.1, 0.0}, Eigen::Vector3d(0.1, 0.2, 1.0).normalized(), 0.4, 3000, 0.002, rng),
                       Eigen::Vector3f(0.0F, 0.0F, 1.5F));
    }
    std::size_t visited = 0, with_normal = 0;
    map.for_each_occupied_surface([&](const NodeStatistics& statistics, const std::optional<Eigen::Vector3d>& normal) {
      ++visited;
      const auto node = map.node(statistics.key);
      ASSERT_TRUE(node.has_value());
      EXPECT_EQ(statistics.point_count, node->point_count);
      EXPECT_EQ(statistics.mean, node->mean);
      EXPECT_EQ(statistics.covariance, node->covariance);
      ASSERT_EQ(normal.has_value(), node->normal.has_value());
      if (normal) {
        EXPECT_EQ(*normal, *node->normal);
      }
      with_normal += normal.has_value() ? 1U : 0U;
      EXPECT_LT((statistics.view_sum.normalized() - node->view_direction).norm(), 1e-12);
    });
    std::size_t occupied_with_points = 0;
    map.for_each_occupied_node([&](const MapNode& node) { occupied_with_points += node.point_count > 0 ? 1U : 0U; });
    EXPECT_EQ(visited, occupied_with_points);
    EXPECT_GT(with_normal, visited / 2) << "most cells of a plane have a normal";
  }
}

class PlaneNormals : public ::testing::TestWithParam<NormalMode> {};

TEST_P(PlaneNormals, MatchTheTruePlaneAndFaceTheSensor) {
  const Eigen::Vector3d n = tilted_normal();
  const Eigen::Vector3d center(0.31, -0.17, 0.43);
  for (const double noise : {0.0, 0.0005}) {
    for (const double side : {1.0, -1.0}) {  // seen from either side of the plane
      const Eigen::Vector3d sensor = center + side * 1.5 * n + Eigen::Vector3d(0.2, 0.1, 0.0);
      OccupancyMap map(hits_only(GetParam()));
      std::mt19937 rng(11);
      for (int scan = 0; scan < 20; ++scan) {
        (void)map.insert(plane_points(center, n, 0.4, 2500, noise, rng), sensor.cast<float>());
      }
      NormalErrors errors = normal_errors(map, n, sensor);
      ASSERT_GT(errors.errors_deg.size(), 200U);
      EXPECT_EQ(errors.wrong_side, 0U) << "normals must point toward the sensor";
      const double median = errors.median();
      const double p95 = errors.errors_deg[errors.errors_deg.size() * 95 / 100];
      std::cout << "[ normals ] noise " << noise << ": " << errors.errors_deg.size() << " nodes, median " << median
                << " deg, 95% " << p95 << " deg, max " << errors.errors_deg.back() << " deg\n";
      if (noise == 0.0) {
        EXPECT_LT(errors.errors_deg.back(), 0.01);  // exact up to float storage of points and normals
      } else {
        EXPECT_LT(median, 1.0);
        EXPECT_LT(p95, 4.0);
      }
      map.for_each_occupied_node([&](const MapNode& node) {
        if (well_sampled(node, map.resolution())) {
          EXPECT_LT(node.surface_variance, noise == 0.0 ? 1e-6 : 0.02);  // flat (1/3 when isotropic)
        }
      });
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, PlaneNormals, ::testing::Values(NormalMode::kPca, NormalMode::kRansac),
                         [](const ::testing::TestParamInfo<NormalMode>& param) {
                           return param.param == NormalMode::kPca ? "Pca" : "Ransac";
                         });

// Sec. III-B: "we only require a single RANSAC iteration to be solved in each voxel per update ...
// RANSAC rapidly converging to a solution over the course of consecutive updates". One 5 cm node on
// an edge: 70% of its points on the floor z = 0.01 (the true plane), 30% on a wall x = 0.04; a least-squares (PCA)
// normal is pulled by the wall, RANSAC converges to the floor.
TEST(Surface, RansacConvergesOverConsecutiveUpdates) {
  OccupancyMapConfig config = hits_only(NormalMode::kRansac, 0.05);
  config.seed = 5;
  OccupancyMap ransac(config);
  OccupancyMap pca(hits_only(NormalMode::kPca, 0.05));
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> in_cell(0.001, 0.049);
  std::normal_distribution<double> noise(0.0, 0.001);
  const Eigen::Vector3f sensor(0.6F, 0.4F, 1.0F);
  const Eigen::Vector3i key(0, 0, 0);
  std::vector<double> errors;
  for (int update = 0; update < 40; ++update) {
    std::vector<Eigen::Vector3f> points;
    for (int i = 0; i < 20; ++i) {
      const bool floor = i % 10 < 7;
      const Eigen::Vector3d p = floor ? Eigen::Vector3d(in_cell(rng), in_cell(rng), 0.01 + noise(rng))
                                      : Eigen::Vector3d(0.04 + noise(rng), in_cell(rng), in_cell(rng));
      points.push_back(p.cast<float>());
    }
    (void)ransac.insert(points, sensor);
    (void)pca.insert(points, sensor);
    const auto node = ransac.node(key);
    ASSERT_TRUE(node.has_value());
    errors.push_back(node->normal ? angle_deg(*node->normal, Eigen::Vector3d::UnitZ()) : 180.0);
  }
  // PCA over all points is biased by the wall
  EXPECT_GT(angle_deg(*pca.node(key)->normal, Eigen::Vector3d::UnitZ()), 5.0);
  // RANSAC reaches < 1 degree and stays there: K = the update from which every error is < 1 degree
  std::size_t k = errors.size();
  while (k > 0 && errors[k - 1] < 1.0) --k;
  std::cout << "[ ransac ] error after update 1: " << errors.front() << " deg, update 5: " << errors[4]
            << " deg, < 1 deg from update K = " << k + 1 << " on, final " << errors.back() << " deg\n";
  EXPECT_GT(errors.front(), 1.0);  // a single iteration is not enough: convergence happens over updates
  EXPECT_LE(k + 1, 20U);
  EXPECT_LT(errors.back(), 0.5);
  EXPECT_GT(ransac.node(key)->plane_inliers, 8U);
  EXPECT_GT(ransac.node(key)->normal->z(), 0.0);  // the sensor is above
}

TEST(Surface, NoNormalFromCollinearOrTooFewPoints) {
  for (const NormalMode mode : {NormalMode::kPca, NormalMode::kRansac}) {
    OccupancyMap map(hits_only(mode, 0.05));
    (void)map.insert(std::vector<Eigen::Vector3f>{{0.01F, 0.01F, 0.01F}, {0.02F, 0.03F, 0.01F}}, Eigen::Vector3f(0, 0, 1));
    EXPECT_FALSE(map.node({0, 0, 0})->normal.has_value());
    EXPECT_TRUE(std::isnan(map.node({0, 0, 0})->surface_variance));
  }
  // one scan line through a node: RANSAC needs a second direction before it commits to a plane
  OccupancyMap map(hits_only(NormalMode::kRansac, 0.05));
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 12; ++i) line.emplace_back(0.002F + 0.004F * static_cast<float>(i), 0.025F, 0.025F);
  for (int update = 0; update < 5; ++update) (void)map.insert(line, Eigen::Vector3f(0, 0, 1));
  EXPECT_FALSE(map.node({0, 0, 0})->normal.has_value());
}

}  // namespace
}  // namespace planemap
