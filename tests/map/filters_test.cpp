#include "planemap/filters.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "map/test_scenes.hpp"
#include "planemap/error.hpp"

namespace planemap {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Points on a 21^3 grid over [-1, 1]^3, organized as 441 x 21, with intensity = index and two NaNs.
PointCloud grid_cloud() {
  PointCloud cloud;
  for (int z = 0; z < 21; ++z)
    for (int y = 0; y < 21; ++y)
      for (int x = 0; x < 21; ++x) cloud.points.emplace_back(-1.0F + 0.1F * x, -1.0F + 0.1F * y, -1.0F + 0.1F * z);
  cloud.points[5] = Eigen::Vector3f::Constant(kNaN);
  cloud.points[700] = Eigen::Vector3f(kNaN, 0.0F, 0.0F);
  for (std::size_t i = 0; i < cloud.size(); ++i) cloud.intensity.push_back(static_cast<float>(i));
  cloud.width = 441;
  cloud.height = 21;
  return cloud;
}

Eigen::Isometry3d pose(const Eigen::Vector3d& t, double yaw, double roll = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(t);
  T.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  return T;
}

// ---- bounding box ------------------------------------------------------------------------------
TEST(CropBox, MatchesBruteForceInARotatedFrame) {
  const PointCloud cloud = grid_cloud();
  BoxFilterConfig config;
  config.min_corner = {-0.3, -0.2, -0.5};
  config.max_corner = {0.4, 0.5, 0.1};
  config.T_cloud_box = pose({0.1, 0.0, 0.05}, std::numbers::pi / 6.0);
  std::vector<std::size_t> inside;
  std::vector<std::size_t> outside;
  const Eigen::Matrix3d R = config.T_cloud_box.rotation();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    // coordinates along the box axes, computed without inverting the pose
    const Eigen::Vector3d d = cloud.points[i].cast<double>() - config.T_cloud_box.translation();
    bool in = true;
    for (int a = 0; a < 3; ++a) in = in && R.col(a).dot(d) >= config.min_corner[a] && R.col(a).dot(d) <= config.max_corner[a];
    (in ? inside : outside).push_back(i);
  }
  ASSERT_GT(inside.size(), 100U);
  EXPECT_EQ(crop_box_indices(cloud, config), inside);
  config.keep_inside = false;
  EXPECT_EQ(crop_box_indices(cloud, config), outside);
}

TEST(CropBox, OrganizedKeepsLayoutUnorganizedDrops) {
  const PointCloud cloud = grid_cloud();
  BoxFilterConfig config;
  config.max_corner = {2.0, 2.0, 0.0};  // z <= 0
  const PointCloud organized = crop_box(cloud, config);
  ASSERT_EQ(organized.size(), cloud.size());
  EXPECT_EQ(organized.width, cloud.width);
  EXPECT_EQ(organized.height, cloud.height);
  EXPECT_EQ(organized.intensity, cloud.intensity);
  const std::size_t kept = crop_box_indices(cloud, config).size();
  EXPECT_EQ(organized.count_finite(), kept);
  for (std::size_t i = 0; i < organized.size(); ++i) {
    if (organized.points[i].allFinite()) {
      EXPECT_LE(organized.points[i].z(), 1e-6F);
      EXPECT_EQ(organized.points[i], cloud.points[i]);
    }
  }
  config.keep_organized = false;
  const PointCloud dropped = crop_box(cloud, config);
  EXPECT_EQ(dropped.size(), kept);
  EXPECT_EQ(dropped.height, 1U);
  for (std::size_t k = 0; k < dropped.size(); ++k) {  // attributes follow their points
    EXPECT_EQ(dropped.points[k], cloud.points[static_cast<std::size_t>(dropped.intensity[k])]);
  }
}

TEST(CropBox, UsesWorldCoordinatesOfOffsetClouds) {
  PointCloud cloud = grid_cloud();
  cloud.origin = {500000.0, 4000000.0, 10.0};  // UTM-like
  BoxFilterConfig config;
  config.min_corner = cloud.origin + Eigen::Vector3d(-0.25, -0.25, -0.25);
  config.max_corner = cloud.origin + Eigen::Vector3d(0.25, 0.25, 0.25);
  EXPECT_EQ(crop_box_indices(cloud, config).size(), 125U);  // 5 x 5 x 5 grid points
}

TEST(CropBox, BadBoxThrows) {
  BoxFilterConfig config;
  config.min_corner = {0.0, 1.0, 0.0};
  config.max_corner = {1.0, 0.0, 1.0};
  try {
    (void)crop_box(grid_cloud(), config);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("min_corner[1]"), std::string::npos) << e.what();
  }
}

// ---- robot self-filter -------------------------------------------------------------------------
TEST(SelfFilter, RemovesPointsInsideBodiesLikeTheGeometry) {
  const PointCloud cloud = grid_cloud();
  SelfFilterConfig config;
  config.T_cloud_frame = pose({0.05, -0.1, 0.0}, 0.4, 0.2);  // the body frame in the cloud frame
  config.padding = 0.02;
  config.bodies.push_back(ConvexBody::box(pose({0.5, 0.0, 0.0}, 0.35), {0.2, 0.1, 0.3}));
  config.bodies.push_back(ConvexBody::sphere(pose({-0.5, 0.5, 0.0}, 0.0), 0.25));
  config.bodies.push_back(ConvexBody::capsule(pose({0.0, -0.5, 0.0}, 0.0, std::numbers::pi / 2.0), 0.1, 0.3));
  config.bodies.push_back(ConvexBody::cylinder(pose({0.0, 0.0, 0.6}, 0.0), 0.2, 0.1));
  // reference: the same bodies by their centres and axes in the cloud frame
  auto inside = [&](const Eigen::Vector3d& p) {
    const double pad = config.padding;
    for (const ConvexBody& body : config.bodies) {
      const Eigen::Isometry3d T = config.T_cloud_frame * body.T_frame_body;
      const Eigen::Vector3d c = T.translation();
      const Eigen::Matrix3d R = T.rotation();
      const Eigen::Vector3d axis = R.col(2);
      const double along = (p - c).dot(axis);
      const double radial = ((p - c) - along * axis).norm();
      switch (body.shape) {
        case ConvexBody::Shape::kBox: {
          bool in = true;
          for (int a = 0; a < 3; ++a) in = in && std::abs((p - c).dot(R.col(a))) <= body.half_extents[a] + pad;
          if (in) return true;
          break;
        }
        case ConvexBody::Shape::kSphere:
          if ((p - c).norm() <= body.radius + pad) return true;
          break;
        case ConvexBody::Shape::kCapsule: {
          const Eigen::Vector3d a = c - body.half_length * axis;
          const Eigen::Vector3d b = c + body.half_length * axis;
          const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
          if ((p - (a + t * (b - a))).norm() <= body.radius + pad) return true;
          break;
        }
        case ConvexBody::Shape::kCylinder:
          if (radial <= body.radius + pad && std::abs(along) <= body.half_length + pad) return true;
          break;
      }
    }
    return false;
  };
  std::vector<std::size_t> expected;
  std::size_t removed = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    if (inside(cloud.points[i].cast<double>())) {
      ++removed;
    } else {
      expected.push_back(i);
    }
  }
  ASSERT_GT(removed, 100U);
  EXPECT_EQ(self_filter_indices(cloud, config), expected);
  const PointCloud filtered = self_filter(cloud, config);
  EXPECT_EQ(filtered.size(), cloud.size());
  EXPECT_EQ(filtered.count_finite(), expected.size());
}

TEST(SelfFilter, BodiesInTheSensorFrameFollowEachCloudsSensor) {
  // A sphere 0.3 m in front of the sensor: the cloud's sensor (behind its origin) places it.
  PointCloud cloud = grid_cloud();
  cloud.origin = Eigen::Vector3d(10.0, 0.0, 0.0);
  cloud.sensor_pose = pose({-0.3, 0.5, 0.0}, 0.0);
  SelfFilterConfig config;
  config.frame_is_sensor = true;
  config.bodies.push_back(ConvexBody::sphere(pose({0.3, 0.0, 0.0}, 0.0), 0.2));
  const Eigen::Vector3d centre = cloud.origin + Eigen::Vector3d(0.0, 0.5, 0.0);
  std::vector<std::size_t> expected;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.points[i].allFinite() && (cloud.world_point(i) - centre).norm() > 0.2) expected.push_back(i);
  }
  ASSERT_LT(expected.size() + 10, cloud.count_finite());
  EXPECT_EQ(self_filter_indices(cloud, config), expected);
  config.frame_is_sensor = false;  // the same body about the cloud frame's zero: nothing there
  EXPECT_EQ(self_filter_indices(cloud, config).size(), cloud.count_finite());
}

TEST(SelfFilter, BadBodyThrows) {
  SelfFilterConfig config;
  config.bodies.push_back(ConvexBody::sphere(Eigen::Isometry3d::Identity(), -0.1));
  EXPECT_THROW((void)self_filter(grid_cloud(), config), InvalidArgument);
  config.bodies.clear();
  config.padding = -1.0;
  EXPECT_THROW((void)self_filter(grid_cloud(), config), InvalidArgument);
}

// ---- flying points -----------------------------------------------------------------------------
// A block at 2 m in front of a wall at 4 m (the paper's Fig. 3 / 4). At each silhouette edge of
// every row the first wall point is replaced by a mixed return between the two depths on its ray.
struct FlyingScene {
  PointCloud cloud;
  std::set<std::size_t> flying;
  std::set<std::size_t> foreground;
  std::set<std::size_t> veil;  // wall points next to a flying point (allowed to go)
};

constexpr int kFlyingRows = 16;
constexpr int kFlyingCols = 200;

// The block and the wall scanned, every return true.
PointCloud block_before_wall() {
  test::Scene scene;
  scene.ground_z.reset();
  scene.boxes.push_back({{4.0, -10.0, -10.0}, {4.2, 10.0, 10.0}});  // wall
  scene.boxes.push_back({{2.0, -0.3, -1.0}, {2.2, 0.3, 1.0}});     // block
  return test::scan_scene(scene, Eigen::Vector3d::Zero(), kFlyingRows, kFlyingCols, -0.5, 0.5, -0.1, 0.1);
}

FlyingScene flying_scene() {
  FlyingScene out;
  const int rows = kFlyingRows;
  const int cols = kFlyingCols;
  out.cloud = block_before_wall();
  auto range = [&](std::size_t i) { return out.cloud.points[i].norm(); };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r * cols + c);
      if (range(i) < 2.5F) out.foreground.insert(i);
      if (c + 1 < cols && range(i + 1) < 2.5F) out.foreground.insert(i + 1);
      const bool rising = range(i) < 2.5F && range(i + 1) > 2.5F;   // block -> wall
      const bool falling = range(i) > 2.5F && range(i + 1) < 2.5F;  // wall -> block
      if (!rising && !falling) continue;
      const std::size_t wall = rising ? i + 1 : i;
      const std::size_t block = rising ? i : i + 1;
      const Eigen::Vector3f dir = out.cloud.points[wall].normalized();
      const float mixed = 0.5F * (range(wall) + range(block)) + 0.1F * static_cast<float>(r % 3);
      out.cloud.points[wall] = dir * mixed;
      out.flying.insert(wall);
      out.veil.insert(rising ? wall + 1 : wall - 1);
    }
  }
  return out;
}

TEST(FlyingPointFilter, RemovesMixedPointsKeepsSurfacesOrganized) {
  const FlyingScene scene = flying_scene();
  ASSERT_EQ(scene.flying.size(), 32U);  // two edges in each of 16 rows
  const auto kept_list = flying_point_filter_indices(scene.cloud, {});
  const std::set<std::size_t> kept(kept_list.begin(), kept_list.end());
  for (const std::size_t i : scene.flying) EXPECT_EQ(kept.count(i), 0U) << "flying point " << i << " kept";
  for (const std::size_t i : scene.foreground) EXPECT_EQ(kept.count(i), 1U) << "block point " << i << " removed";
  std::size_t other_removed = 0;
  for (std::size_t i = 0; i < scene.cloud.size(); ++i) {
    if (kept.count(i) == 0 && scene.flying.count(i) == 0) {
      EXPECT_EQ(scene.veil.count(i), 1U) << "surface point " << i << " removed away from an edge";
      ++other_removed;
    }
  }
  EXPECT_LE(other_removed, scene.veil.size());
  const PointCloud filtered = flying_point_filter(scene.cloud, {});
  EXPECT_EQ(filtered.width, scene.cloud.width);
  EXPECT_EQ(filtered.height, scene.cloud.height);
  EXPECT_EQ(filtered.count_finite(), kept.size());
}

// With keep_continued_surfaces the first wall return beside each of the block's edges stays: the
// next wall return lies within the jump of it. The paper's test drops it with the mixed returns.
TEST(FlyingPointFilter, KeepsTheTrueReturnBesideAnEdgeWhenTheSurfaceContinues) {
  FlyingPointFilterConfig continued;
  continued.keep_continued_surfaces = true;
  const PointCloud clean = block_before_wall();
  const std::size_t finite = clean.count_finite();
  EXPECT_EQ(flying_point_filter_indices(clean, {}).size(), finite - 2 * kFlyingRows);  // two edges per row
  EXPECT_EQ(flying_point_filter_indices(clean, continued).size(), finite);
  // The mixed returns still go, and nothing else: their wall neighbours stay.
  const FlyingScene scene = flying_scene();
  const auto kept_list = flying_point_filter_indices(scene.cloud, continued);
  const std::set<std::size_t> kept(kept_list.begin(), kept_list.end());
  for (const std::size_t i : scene.flying) EXPECT_EQ(kept.count(i), 0U) << "flying point " << i << " kept";
  EXPECT_EQ(kept.size(), finite - scene.flying.size());
}

// Two scan lines with the same ranges, 0.5 deg between rays: a near surface at 5 m, then behind
// its edge a far one seen obliquely, whose ranges fall by 20, 15 and 10 cm from one ray to the next
// (too few steps for a grazed run). Its first return is in line with the near one across the jump:
// the paper's test drops it; kept as the first of a surface's steady steps. A mixed return between
// the two is not.
TEST(FlyingPointFilter, KeepsTheFirstReturnOfAnObliqueSurfaceBehindAnEdgeButNotAMixedOne) {
  const auto scan_lines = [](const std::vector<float>& ranges) {
    PointCloud cloud;
    constexpr float kStep = 0.5F * std::numbers::pi_v<float> / 180.0F;
    for (int row = 0; row < 2; ++row) {
      const float elevation = kStep * static_cast<float>(row);
      for (std::size_t j = 0; j < ranges.size(); ++j) {
        const float azimuth = kStep * static_cast<float>(j);
        cloud.points.push_back(ranges[j] * Eigen::Vector3f(std::cos(elevation) * std::cos(azimuth),
                                                           std::cos(elevation) * std::sin(azimuth), std::sin(elevation)));
      }
    }
    cloud.width = static_cast<std::uint32_t>(ranges.size());
    cloud.height = 2;
    return cloud;
  };
  const auto rejected = [](const PointCloud& cloud, const FlyingPointFilterConfig& config) {
    std::set<std::size_t> out;
    for (std::size_t i = 0; i < cloud.size(); ++i) out.insert(i);
    for (const std::size_t i : flying_point_filter_indices(cloud, config)) out.erase(i);
    return out;
  };
  FlyingPointFilterConfig continued;
  continued.keep_continued_surfaces = true;
  const PointCloud oblique = scan_lines({5.0F, 5.0F, 5.0F, 5.0F, 10.0F, 9.8F, 9.65F, 9.55F, 9.52F, 9.5F, 9.5F});
  EXPECT_EQ(rejected(oblique, {}), (std::set<std::size_t>{4, 4 + oblique.width}));
  EXPECT_TRUE(rejected(oblique, continued).empty());
  const PointCloud mixed = scan_lines({5.0F, 5.0F, 5.0F, 5.0F, 7.3F, 10.0F, 9.8F, 9.65F, 9.55F, 9.52F, 9.5F, 9.5F});
  EXPECT_EQ(rejected(mixed, continued), (std::set<std::size_t>{4, 4 + mixed.width}));
}

// A wall the rays graze: its face y = 0.5 runs from x = 1 to 8 m beside the sensor, a far wall
// stands at x = 20 m behind its end. Past x = 4.7 m the steps from one ray to the next along a scan
// line exceed the 5 cm jump and lie within 10 deg of the rays, so the paper's pair test alone takes
// the grazed wall for flying points. The first far-wall return after the near wall's end is replaced
// by a mixed return halfway between the two.
TEST(FlyingPointFilter, KeepsASurfaceTheRaysGrazeAndStillRemovesTheMixedReturnAtItsEnd) {
  test::Scene scene;
  scene.ground_z.reset();
  scene.boxes.push_back({{1.0, 0.5, -5.0}, {8.0, 0.7, 5.0}});
  scene.boxes.push_back({{20.0, -5.0, -5.0}, {20.2, 5.0, 5.0}});
  const int rows = 4, cols = 300;
  PointCloud cloud = test::scan_scene(scene, Eigen::Vector3d::Zero(), rows, cols, 0.02, 0.35, -0.01, 0.01, 0.005, 3);
  std::vector<std::size_t> grazed, mixed;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r * cols + c);
      const float y = cloud.points[i].y(), x = cloud.points[i].x();
      const bool on_wall = std::abs(y - 0.5F) < 0.05F && x < 8.5F;
      if (on_wall && x > 5.0F) grazed.push_back(i);
      if (x > 19.0F && cloud.points[i + 1].x() < 8.5F) {  // far wall, then the near wall's end
        cloud.points[i] *= 0.5F * (8.0F / cloud.points[i].x() + 1.0F);
        mixed.push_back(i);
      }
    }
  }
  ASSERT_GE(grazed.size(), 4U * 25U);
  ASSERT_EQ(mixed.size(), 4U);
  const auto kept_by = [&](const FlyingPointFilterConfig& config) {
    const auto list = flying_point_filter_indices(cloud, config);
    return std::set<std::size_t>(list.begin(), list.end());
  };
  const auto count_in = [](const std::set<std::size_t>& kept, const std::vector<std::size_t>& points) {
    return static_cast<std::size_t>(std::count_if(points.begin(), points.end(), [&](std::size_t i) { return kept.count(i) != 0; }));
  };
  const std::set<std::size_t> kept = kept_by({});
  EXPECT_GE(count_in(kept, grazed), grazed.size() * 97 / 100);
  EXPECT_EQ(count_in(kept, mixed), 0U);
  FlyingPointFilterConfig paper_only;
  paper_only.min_surface_run = 0;
  const std::set<std::size_t> kept_paper = kept_by(paper_only);
  EXPECT_LE(count_in(kept_paper, grazed), grazed.size() / 5);
  EXPECT_EQ(count_in(kept_paper, mixed), 0U);
}

TEST(FlyingPointFilter, UnorganizedFallbackUsesTheSphericalImage) {
  const FlyingScene scene = flying_scene();
  PointCloud shuffled = scene.cloud;
  std::vector<std::size_t> order(scene.cloud.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(4));
  for (std::size_t k = 0; k < order.size(); ++k) shuffled.points[k] = scene.cloud.points[order[k]];
  shuffled.intensity.clear();
  shuffled.set_unorganized();
  const FlyingPointFilterConfig config;
  const auto kept_list = flying_point_filter_indices(shuffled, config);
  std::set<std::size_t> kept;  // original indices
  for (const std::size_t k : kept_list) kept.insert(order[k]);
  for (const std::size_t i : scene.flying) EXPECT_EQ(kept.count(i), 0U) << "flying point " << i << " kept";
  for (const std::size_t i : scene.foreground) EXPECT_EQ(kept.count(i), 1U) << "block point " << i << " removed";
  // any other removal is a wall point within the angular search radius of the block or a flying point
  const double cos_radius = std::cos(config.max_neighbor_angle_deg * std::numbers::pi / 180.0);
  for (std::size_t i = 0; i < scene.cloud.size(); ++i) {
    if (kept.count(i) != 0 || scene.flying.count(i) != 0) continue;
    const Eigen::Vector3f d = scene.cloud.points[i].normalized();
    bool near_edge = false;
    for (const std::size_t j : scene.flying) near_edge = near_edge || d.dot(scene.cloud.points[j].normalized()) >= cos_radius;
    EXPECT_TRUE(near_edge) << "wall point " << i << " removed away from an edge";
  }
  EXPECT_GT(kept.size(), scene.cloud.size() * 9 / 10);
}

TEST(FlyingPointFilter, BadSettingsThrow) {
  FlyingPointFilterConfig config;
  config.max_angle_deg = 95.0;
  EXPECT_THROW((void)flying_point_filter(grid_cloud(), config), InvalidArgument);
  config = {};
  config.min_depth_jump = -0.1;
  EXPECT_THROW((void)flying_point_filter(grid_cloud(), config), InvalidArgument);
  config = {};
  config.max_neighbors = 0;
  EXPECT_THROW((void)flying_point_filter(grid_cloud(), config), InvalidArgument);
  config = {};
  config.min_surface_run = -1;
  EXPECT_THROW((void)flying_point_filter(grid_cloud(), config), InvalidArgument);
  config = {};
  config.surface_max_step_ratio = 0.9;
  EXPECT_THROW((void)flying_point_filter(grid_cloud(), config), InvalidArgument);
}

// ---- NaN removal -------------------------------------------------------------------------------
TEST(RemoveNonFinite, KeepsFinitePointsWithTheirAttributes) {
  PointCloud cloud;
  for (int i = 0; i < 10; ++i) {
    cloud.points.emplace_back(static_cast<float>(i), 0.0F, 0.0F);
    cloud.label.push_back(100 + i);
  }
  cloud.points[2].x() = kNaN;
  cloud.points[5].z() = std::numeric_limits<float>::infinity();
  cloud.points[9] = Eigen::Vector3f::Constant(kNaN);
  ExtraField field;
  field.name = "rgb";
  field.type = 'U';
  field.size = 1;
  field.count = 3;
  for (int i = 0; i < 10; ++i) field.data.insert(field.data.end(), {std::uint8_t(i), std::uint8_t(i + 1), std::uint8_t(i + 2)});
  cloud.extra_fields.push_back(field);
  cloud.width = 5;
  cloud.height = 2;
  EXPECT_EQ(finite_indices(cloud), (std::vector<std::size_t>{0, 1, 3, 4, 6, 7, 8}));
  const PointCloud out = remove_non_finite(cloud);
  ASSERT_EQ(out.size(), 7U);
  EXPECT_FALSE(out.is_organized());
  EXPECT_NO_THROW(out.check_consistent());
  EXPECT_EQ(out.label, (std::vector<std::int32_t>{100, 101, 103, 104, 106, 107, 108}));
  EXPECT_EQ(out.extra_fields[0].data[3 * 2], 3U);  // point 2 of the output is input point 3
  EXPECT_THROW((void)extract(cloud, std::vector<std::size_t>{10}, false), InvalidArgument);
}

}  // namespace
}  // namespace planemap
