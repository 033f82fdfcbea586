#include "planemap/occupancy_map.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "map/test_scenes.hpp"
#include "planemap/error.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

using Key = std::tuple<int, int, int>;
using KeySet = std::set<Key>;

Key as_tuple(const Eigen::Vector3i& k) { return {k.x(), k.y(), k.z()}; }

KeySet occupied_set(const OccupancyMap& map) {
  KeySet keys;
  for (const auto& k : map.occupied_cells()) keys.insert(as_tuple(k));
  return keys;
}

// Occupied leaves of an OctoMap tree as our keys (pruned leaves expanded to depth 16).
KeySet occupied_set(const octomap::OcTree& tree) {
  KeySet keys;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int span = 1 << (tree.getTreeDepth() - it.getDepth());
    const octomap::OcTreeKey base = it.getIndexKey();
    for (int dz = 0; dz < span; ++dz)
      for (int dy = 0; dy < span; ++dy)
        for (int dx = 0; dx < span; ++dx) keys.insert({base[0] + dx - 32768, base[1] + dy - 32768, base[2] + dz - 32768});
  }
  return keys;
}

std::size_t intersection_size(const KeySet& a, const KeySet& b) {
  std::size_t n = 0;
  for (const Key& k : a) n += b.count(k);
  return n;
}

octomap::Pointcloud to_octomap(const std::vector<Eigen::Vector3f>& points) {
  octomap::Pointcloud pc;
  for (const auto& p : points) pc.push_back(p.x(), p.y(), p.z());
  return pc;
}

// A ground plane with two boxes, scanned from a few poses. Faces are kept off cell borders so that
// float round trips of a point cannot move it to the next cell.
test::Scene boxes_scene() {
  test::Scene scene;
  scene.ground_z = 0.011;
  scene.boxes.push_back({{1.517, -0.409, 0.011}, {2.023, 0.391, 0.507}});
  scene.boxes.push_back({{2.531, 0.613, 0.011}, {3.109, 1.007, 0.897}});
  return scene;
}

PointCloud scan_from(const test::Scene& scene, const Eigen::Vector3d& origin, double noise = 0.0, std::uint64_t seed = 1) {
  return test::scan_scene(scene, origin, 60, 120, -0.7, 0.7, -0.9, 0.1, noise, seed, 20.0);
}

// ---- configuration --------------------------------------------------------------------------
TEST(OccupancyMapConfig, BadParametersThrowNamingTheMember) {
  auto expect_throw = [](OccupancyMapConfig config, const std::string& member) {
    try {
      const OccupancyMap map(config);
      FAIL() << "expected InvalidArgument for " << member;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(member), std::string::npos) << e.what();
    }
  };
  OccupancyMapConfig c;
  c.resolution = -0.02;
  expect_throw(c, "resolution");
  c = {};
  c.resolution = std::nan("");
  expect_throw(c, "resolution");
  c = {};
  c.max_range = 0.0;
  expect_throw(c, "max_range");
  c = {};
  c.prob_hit = 0.4;
  expect_throw(c, "prob_hit");
  c = {};
  c.prob_miss = 0.6;
  expect_throw(c, "prob_miss");
  c = {};
  c.prob_near_miss = 0.3;
  expect_throw(c, "prob_near_miss");
  c = {};
  c.near_miss_radius = -1.0;
  expect_throw(c, "near_miss_radius");
  c = {};
  c.clamp_min = 0.6;
  expect_throw(c, "clamp_min");
  c = {};
  c.clamp_max = 1.0;
  expect_throw(c, "clamp_max");
  c = {};
  c.reservoir_size = 2;
  expect_throw(c, "reservoir_size");
  c = {};
  c.ransac_inlier_distance = 0.0;
  expect_throw(c, "ransac_inlier_distance");
  EXPECT_NO_THROW(OccupancyMap{OccupancyMapConfig{}});
}

TEST(OccupancyMap, EmptyCloudIsANoOp) {
  OccupancyMap map;
  const InsertStats stats = map.insert(PointCloud{});
  EXPECT_EQ(stats.hits, 0U);
  EXPECT_EQ(map.num_scans(), 0U);
  EXPECT_EQ(map.num_known_cells(), 0U);
  EXPECT_EQ(map.num_blocks(), 0U);
}

TEST(OccupancyMap, RejectsUnaddressablePointsBeforeChangingAnything) {
  OccupancyMap map;
  const std::vector<Eigen::Vector3f> points = {{1, 0, 0}, {3e7F, 0, 0}};
  EXPECT_THROW((void)map.insert(points, Eigen::Vector3f::Zero()), InvalidArgument);
  EXPECT_EQ(map.num_known_cells(), 0U);
  EXPECT_THROW((void)map.occupied_within(Eigen::Vector3d::Zero(), -1.0), InvalidArgument);
}

// ---- log-odds arithmetic --------------------------------------------------------------------
// Eq. (1) in log-odds with clamping, evaluated in float exactly like the map (and OctoMap) does.
float expected_after(const std::vector<float>& updates, const OccupancyMapConfig& c) {
  const float lo = probability_to_log_odds(c.clamp_min);
  const float hi = probability_to_log_odds(c.clamp_max);
  float value = 0.0F;
  for (const float u : updates) value = std::clamp(value + u, lo, hi);
  return value;
}

TEST(OccupancyMap, HitMissSequenceEqualsLogOddsArithmetic) {
  OccupancyMapConfig config;
  config.resolution = 0.1;
  config.near_miss_radius = 0.0;
  OccupancyMap map(config);
  const Eigen::Vector3f origin(0.05F, 0.05F, 0.05F);
  const std::vector<Eigen::Vector3f> near_point = {{1.05F, 0.05F, 0.05F}};  // cell (10, 0, 0)
  const std::vector<Eigen::Vector3f> far_point = {{2.05F, 0.05F, 0.05F}};   // its ray crosses (10, 0, 0)
  const float hit = probability_to_log_odds(0.7);
  const float miss = probability_to_log_odds(0.4);
  const std::vector<bool> sequence = {true, true, false, true, false, false, false, true, false, false};
  std::vector<float> updates;
  const Eigen::Vector3i key(10, 0, 0);
  for (const bool is_hit : sequence) {
    (void)map.insert(is_hit ? near_point : far_point, origin);
    updates.push_back(is_hit ? hit : miss);
    ASSERT_TRUE(map.log_odds(key).has_value());
    EXPECT_EQ(*map.log_odds(key), expected_after(updates, config));  // bit-exact float
    EXPECT_EQ(map.state(key) == CellState::kOccupied, expected_after(updates, config) >= 0.0F);
  }
  EXPECT_NEAR(*map.probability(key), 1.0 / (1.0 + std::exp(-static_cast<double>(expected_after(updates, config)))), 1e-12);
  EXPECT_EQ(map.state(Eigen::Vector3i(30, 0, 0)), CellState::kUnknown);
}

TEST(OccupancyMap, NearMissCellsDecayAtTheLowerRate) {
  OccupancyMapConfig config;
  config.resolution = 0.1;
  config.near_miss_radius = 0.25;  // cells 8 and 9 before the hit in cell 10 (centre distances 0.2 and 0.1)
  OccupancyMap map(config);
  const std::vector<Eigen::Vector3f> point = {{1.05F, 0.05F, 0.05F}};
  const InsertStats stats = map.insert(point, Eigen::Vector3f(0.05F, 0.05F, 0.05F));
  EXPECT_EQ(stats.hit_cells, 1U);
  EXPECT_EQ(stats.free_cells, 10U);  // cells 0..9
  EXPECT_EQ(stats.near_miss_cells, 2U);
  EXPECT_EQ(*map.log_odds({9, 0, 0}), probability_to_log_odds(0.45));
  EXPECT_EQ(*map.log_odds({8, 0, 0}), probability_to_log_odds(0.45));
  EXPECT_EQ(*map.log_odds({7, 0, 0}), probability_to_log_odds(0.4));
  EXPECT_EQ(*map.log_odds({0, 0, 0}), probability_to_log_odds(0.4));
  EXPECT_EQ(*map.log_odds({10, 0, 0}), probability_to_log_odds(0.7));
}

TEST(OccupancyMap, ClampsAtOctoMapDefaults) {
  OccupancyMapConfig config;
  config.resolution = 0.1;
  OccupancyMap map(config);
  const Eigen::Vector3f origin(0.05F, 0.05F, 0.05F);
  for (int i = 0; i < 20; ++i) (void)map.insert(std::vector<Eigen::Vector3f>{{0.55F, 0.05F, 0.05F}}, origin);
  EXPECT_EQ(*map.log_odds({5, 0, 0}), probability_to_log_odds(0.971));
  EXPECT_NEAR(*map.probability({5, 0, 0}), 0.971, 1e-6);
  EXPECT_EQ(*map.log_odds({1, 0, 0}), probability_to_log_odds(0.1192));
  // from the upper clamp, exactly ceil(l_max / |l_miss|) misses make it free
  const int needed = static_cast<int>(std::ceil(probability_to_log_odds(0.971) / -probability_to_log_odds(0.4)));
  for (int i = 0; i < needed; ++i) {
    EXPECT_EQ(map.state({5, 0, 0}), CellState::kOccupied) << i;
    (void)map.insert(std::vector<Eigen::Vector3f>{{1.55F, 0.05F, 0.05F}}, origin);
  }
  EXPECT_EQ(map.state({5, 0, 0}), CellState::kFree);
}

TEST(OccupancyMap, HitCellsAreUpdatedOncePerScanAndBeyondRangeRaysAreCut) {
  OccupancyMapConfig config;
  config.resolution = 0.1;
  config.max_range = 1.0;
  OccupancyMap map(config);
  const Eigen::Vector3f origin(0.05F, 0.05F, 0.05F);
  // three points in one cell: one hit update, like OctoMap's insertPointCloud
  const std::vector<Eigen::Vector3f> same_cell = {{0.51F, 0.05F, 0.05F}, {0.55F, 0.06F, 0.04F}, {0.58F, 0.02F, 0.08F}};
  InsertStats stats = map.insert(same_cell, origin);
  EXPECT_EQ(stats.hits, 3U);
  EXPECT_EQ(stats.hit_cells, 1U);
  EXPECT_EQ(*map.log_odds({5, 0, 0}), probability_to_log_odds(0.7));
  // a point at 3 m: no hit, free space only up to 1 m
  stats = map.insert(std::vector<Eigen::Vector3f>{{3.05F, 0.05F, 0.05F}}, origin);
  EXPECT_EQ(stats.beyond_range, 1U);
  EXPECT_EQ(stats.hit_cells, 0U);
  EXPECT_EQ(map.state({30, 0, 0}), CellState::kUnknown);
  EXPECT_EQ(map.state({12, 0, 0}), CellState::kUnknown);
  EXPECT_EQ(map.state({9, 0, 0}), CellState::kFree);
}

// ---- agreement with OctoMap -------------------------------------------------------------------
TEST(OccupancyMap, SameRaysAsOctoMapGiveTheSameCells) {
  const test::Scene scene = boxes_scene();
  const std::vector<Eigen::Vector3d> origins = {{0.0, 0.0, 1.2}, {0.3, -0.5, 1.1}, {0.6, 0.4, 1.3}, {0.9, 0.0, 1.0}};
  OccupancyMapConfig config;
  config.resolution = 0.04;
  config.max_range = 4.0;
  config.prob_near_miss = config.prob_miss;  // OctoMap has no near-miss update
  OccupancyMap map(config);
  octomap::OcTree tree(config.resolution);
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const auto points = test::finite_points(scan_from(scene, origins[i], 0.01, i + 1));
    const Eigen::Vector3f o = origins[i].cast<float>();
    (void)map.insert(points, o);
    tree.insertPointCloud(to_octomap(points), octomap::point3d(o.x(), o.y(), o.z()), config.max_range);
  }
  const KeySet ours = occupied_set(map);
  const KeySet theirs = occupied_set(tree);
  ASSERT_GT(theirs.size(), 1000U);
  const std::size_t common = intersection_size(ours, theirs);
  const double of_theirs = static_cast<double>(common) / static_cast<double>(theirs.size());
  const double of_ours = static_cast<double>(common) / static_cast<double>(ours.size());
  std::cout << "[ agreement ] occupied: octomap " << theirs.size() << ", ours " << ours.size() << ", common " << common
            << " (" << 100.0 * of_theirs << "% of octomap's, " << 100.0 * of_ours << "% of ours)\n";
  EXPECT_GE(of_theirs, 0.999);
  EXPECT_GE(of_ours, 0.999);
  // every observed cell carries OctoMap's log-odds
  std::size_t compared = 0;
  std::size_t equal = 0;
  map.for_each_cell([&](const Eigen::Vector3i& key, float value) {
    const octomap::OcTreeNode* node = tree.search(octomap::OcTreeKey(static_cast<octomap::key_type>(key.x() + 32768),
                                                                     static_cast<octomap::key_type>(key.y() + 32768),
                                                                     static_cast<octomap::key_type>(key.z() + 32768)));
    ++compared;
    equal += (node != nullptr && node->getLogOdds() == value) ? 1U : 0U;
  });
  std::cout << "[ agreement ] log-odds equal in " << equal << " of " << compared << " observed cells\n";
  EXPECT_GE(static_cast<double>(equal) / static_cast<double>(compared), 0.999);
  // and OctoMap observed the same number of cells (pruned leaves expanded)
  std::size_t octomap_cells = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    octomap_cells += std::size_t{1} << (3 * (tree.getTreeDepth() - it.getDepth()));
  }
  EXPECT_EQ(octomap_cells, map.num_known_cells());
}

// The map's block-wise updates (a uniform block's cells in groups, a palette block's entries once
// each) against the arithmetic cell by cell: every cell that OctoMap's computeRayKeys puts on a ray
// of the scan is updated once per scan, l_hit where a point lies, else l_near_miss where its centre
// is within near_miss_radius of that ray's point, else l_miss; clamped; the prior 0. Six noisy
// scans from four poses take blocks from one value to palettes of many.
TEST(OccupancyMap, BlockUpdatesMatchTheArithmeticCellByCell) {
  const test::Scene scene = boxes_scene();
  const std::vector<Eigen::Vector3d> origins = {{0.0, 0.0, 1.2}, {0.3, -0.5, 1.1}, {0.0, 0.0, 1.2}, {0.6, 0.4, 1.3},
                                                {0.0, 0.0, 1.2}, {0.9, 0.0, 1.0}};
  OccupancyMapConfig config;
  config.resolution = 0.04;
  config.max_range = 4.0;
  config.near_miss_radius = 0.1;  // 2.5 cells: many near misses, next to hits and misses in the same blocks
  OccupancyMap map(config);
  octomap::OcTree rays(config.resolution);  // for computeRayKeys only
  const float l_hit = probability_to_log_odds(config.prob_hit), l_miss = probability_to_log_odds(config.prob_miss);
  const float l_near = probability_to_log_odds(config.prob_near_miss);
  const float l_min = probability_to_log_odds(config.clamp_min), l_max = probability_to_log_odds(config.clamp_max);
  std::map<Key, float> model;
  const auto key_of = [&](const Eigen::Vector3f& p) {
    return Key{static_cast<int>(std::floor(p.x() / config.resolution)), static_cast<int>(std::floor(p.y() / config.resolution)),
               static_cast<int>(std::floor(p.z() / config.resolution))};
  };
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const auto points = test::finite_points(scan_from(scene, origins[i], 0.01, i + 1));
    const Eigen::Vector3f o = origins[i].cast<float>();
    (void)map.insert(points, o);
    // This scan's update per cell: 0 hit, 1 near miss, 2 miss (the lowest wins).
    std::map<Key, int> update;
    for (const auto& p : points) {
      if ((p - o).norm() <= config.max_range) update[key_of(p)] = 0;
    }
    for (const auto& p : points) {
      const bool hit = (p - o).norm() <= config.max_range;
      const Eigen::Vector3f end = hit ? p : Eigen::Vector3f(o + (p - o).normalized() * static_cast<float>(config.max_range));
      octomap::KeyRay keys;
      ASSERT_TRUE(rays.computeRayKeys(octomap::point3d(o.x(), o.y(), o.z()), octomap::point3d(end.x(), end.y(), end.z()), keys));
      for (const octomap::OcTreeKey& k : keys) {
        const Key key{k[0] - 32768, k[1] - 32768, k[2] - 32768};
        const Eigen::Vector3d centre = (Eigen::Vector3d(std::get<0>(key), std::get<1>(key), std::get<2>(key)).array() + 0.5) * config.resolution;
        const bool near = hit && (centre - end.cast<double>()).norm() <= config.near_miss_radius;
        auto [it, inserted] = update.try_emplace(key, near ? 1 : 2);
        if (!inserted) it->second = std::min(it->second, near ? 1 : 2);
      }
    }
    for (const auto& [key, kind] : update) {
      const float delta = kind == 0 ? l_hit : (kind == 1 ? l_near : l_miss);
      float& value = model.try_emplace(key, 0.0F).first->second;
      value = std::clamp(value + delta, l_min, l_max);
    }
  }
  std::size_t compared = 0, equal = 0, occupied = 0;
  map.for_each_cell([&](const Eigen::Vector3i& key, float value) {
    ++compared;
    const auto it = model.find(as_tuple(key));
    equal += (it != model.end() && it->second == value) ? 1U : 0U;
  });
  for (const auto& [key, value] : model) occupied += value >= probability_to_log_odds(config.occupancy_threshold) ? 1U : 0U;
  std::cout << "[ model ] log-odds equal in " << equal << " of " << compared << " cells (model " << model.size() << ")\n";
  ASSERT_GT(model.size(), 100000U);
  EXPECT_EQ(compared, model.size());
  EXPECT_EQ(equal, compared);
  EXPECT_EQ(map.num_known_cells(), model.size());
  EXPECT_EQ(map.num_occupied_cells(), occupied);
}

// ---- dynamic scene: Fig. 5 -------------------------------------------------------------------
TEST(OccupancyMap, RemovedObjectDecaysToFree) {
  test::Scene with_box;
  with_box.ground_z = 0.011;
  with_box.boxes.push_back({{1.62, -0.3, 0.011}, {1.9, 0.3, 0.6}});
  test::Scene without_box;  // the ground only
  without_box.ground_z = 0.011;
  const Eigen::Vector3d origin(0.0, 0.0, 1.0);
  OccupancyMapConfig config;
  config.resolution = 0.05;
  config.max_range = 6.0;
  OccupancyMap map(config);
  std::uint64_t seed = 1;
  for (int i = 0; i < 10; ++i) (void)map.insert(scan_from(with_box, origin, 0.002, seed++));
  // the box's front face x = 1.62 lies in the cells x in [1.60, 1.65): take its best-sampled node
  std::optional<MapNode> face;
  std::size_t occupied_above_ground = 0;
  map.for_each_occupied_node([&](const MapNode& node) {
    if (node.center.z() < 0.1) return;
    ++occupied_above_ground;
    if (node.key.x() == 32 && (!face || node.point_count > face->point_count)) face = node;
  });
  ASSERT_TRUE(face.has_value());
  ASSERT_GT(occupied_above_ground, 50U);
  ASSERT_EQ(face->log_odds, probability_to_log_odds(0.971));
  ASSERT_TRUE(face->normal.has_value());
  EXPECT_LT(std::abs(face->normal->x() + 1.0), 0.05) << "the face looks toward the sensor (-x)";
  // after removal each scan is one miss (the rays now reach the ground behind): from the clamp
  // l_max it takes ceil(l_max / |l_miss|) scans, not fewer, to cross the threshold
  const int needed = static_cast<int>(std::ceil(probability_to_log_odds(0.971) / -probability_to_log_odds(0.4)));
  float previous = face->log_odds;
  for (int i = 0; i < needed; ++i) {
    EXPECT_EQ(map.state(face->key), CellState::kOccupied) << "scan " << i;
    (void)map.insert(scan_from(without_box, origin, 0.002, seed++));
    EXPECT_LT(*map.log_odds(face->key), previous);
    previous = *map.log_odds(face->key);
  }
  EXPECT_EQ(map.state(face->key), CellState::kFree);
  EXPECT_EQ(map.node(face->key)->point_count, 0U);  // the surface was forgotten
  EXPECT_FALSE(map.node(face->key)->normal.has_value());
  // a few more scans and no occupied cell is left above the ground
  for (int i = 0; i < 3; ++i) (void)map.insert(scan_from(without_box, origin, 0.002, seed++));
  for (const auto& key : map.occupied_cells()) EXPECT_LT(map.cell_center(key).z(), 0.1) << key.transpose();
}

// ---- pose handling ----------------------------------------------------------------------------
TEST(OccupancyMap, InsertWithPoseEqualsPreTransformedCloud) {
  const PointCloud world = scan_from(boxes_scene(), {0.2, 0.1, 1.2});
  Eigen::Isometry3d T_map_sensor = Eigen::Isometry3d::Identity();
  T_map_sensor.translate(Eigen::Vector3d(0.2, 0.1, 1.2));
  T_map_sensor.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  PointCloud in_sensor = world;  // the same scan expressed in the sensor frame
  for (auto& p : in_sensor.points) p = (T_map_sensor.inverse() * p.cast<double>()).cast<float>();
  in_sensor.sensor_pose = Eigen::Isometry3d::Identity();
  OccupancyMapConfig config;
  config.resolution = 0.05;
  OccupancyMap a(config);
  OccupancyMap b(config);
  (void)a.insert(world);
  (void)b.insert(in_sensor, T_map_sensor);
  const KeySet ka = occupied_set(a);
  const KeySet kb = occupied_set(b);
  ASSERT_GT(ka.size(), 500U);
  // float round trips may move a point across a cell border: allow a tiny fraction
  EXPECT_GE(static_cast<double>(intersection_size(ka, kb)) / static_cast<double>(ka.size()), 0.99);
  OccupancyMap moved = std::move(b);
  EXPECT_EQ(moved.num_occupied_cells(), kb.size());
}

// ---- neighbour search -------------------------------------------------------------------------
TEST(OccupancyMap, OccupiedWithinMatchesBruteForce) {
  OccupancyMapConfig config;
  config.resolution = 0.05;
  config.cast_rays = false;
  OccupancyMap map(config);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.5F, 1.5F);
  std::vector<Eigen::Vector3f> points(4000);
  for (auto& p : points) p = {u(rng), u(rng), u(rng)};
  (void)map.insert(points, Eigen::Vector3f(0.0F, 0.0F, 5.0F));
  const auto all = map.occupied_cells();
  ASSERT_GT(all.size(), 3000U);
  std::uniform_real_distribution<double> radius(0.0, 1.2);
  for (int q = 0; q < 40; ++q) {
    const Eigen::Vector3d c(u(rng), u(rng), u(rng));
    const double r = q == 0 ? 0.0 : (q == 1 ? 10.0 : radius(rng));
    KeySet expected;
    for (const auto& key : all) {
      if ((map.cell_center(key) - c).norm() <= r) expected.insert(as_tuple(key));
    }
    KeySet got;
    for (const auto& key : map.occupied_within(c, r)) EXPECT_TRUE(got.insert(as_tuple(key)).second) << "duplicate";
    EXPECT_EQ(got, expected) << "query " << q << " radius " << r;
  }
}

// Morton code of a key by brute force: bit b of x, y, z (offset by 2^20) to bits 3b + 2, 3b + 1, 3b.
std::uint64_t brute_force_morton(const Eigen::Vector3i& key) {
  std::uint64_t code = 0;
  for (int b = 0; b < 21; ++b) {
    for (int axis = 0; axis < 3; ++axis) {
      const auto bit = static_cast<std::uint64_t>(((key[axis] + (1 << 20)) >> b) & 1);
      code |= bit << (3 * b + 2 - axis);
    }
  }
  return code;
}

TEST(OccupancyMap, AppendedStatisticsAreTheCellsInMortonOrder) {
  OccupancyMapConfig config;
  config.resolution = 0.05;
  config.cast_rays = false;
  OccupancyMap map(config);
  std::vector<NodeStatistics> none;
  map.append_occupied_statistics(none);
  EXPECT_TRUE(none.empty());
  // Points on both sides of every axis (negative keys), over many blocks.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-2.0F, 2.0F);
  std::vector<Eigen::Vector3f> points(6000);
  for (auto& p : points) p = {u(rng), u(rng), u(rng)};
  (void)map.insert(points, Eigen::Vector3f(0.0F, 0.0F, 5.0F));
  std::vector<NodeStatistics> expected;
  map.for_each_occupied_statistics([&](const NodeStatistics& s) { expected.push_back(s); });
  ASSERT_GT(expected.size(), 4000U);
  std::vector<NodeStatistics> got(1);  // appended after what is there
  map.append_occupied_statistics(got);
  ASSERT_EQ(got.size(), expected.size() + 1);
  got.erase(got.begin());
  for (std::size_t i = 1; i < got.size(); ++i) {
    ASSERT_LT(brute_force_morton(got[i - 1].key), brute_force_morton(got[i].key)) << "at " << i;
  }
  // The same statistics as the block-by-block visit, cell by cell.
  std::sort(expected.begin(), expected.end(), [](const NodeStatistics& a, const NodeStatistics& b) {
    return brute_force_morton(a.key) < brute_force_morton(b.key);
  });
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].key, expected[i].key);
    EXPECT_EQ(got[i].point_count, expected[i].point_count);
    EXPECT_EQ(got[i].mean, expected[i].mean);
    EXPECT_EQ(got[i].covariance, expected[i].covariance);
    EXPECT_EQ(got[i].view_sum, expected[i].view_sum);
  }
}

// ---- export ------------------------------------------------------------------------------------
TEST(OccupancyMap, ExportRoundTripsThroughLibOctomap) {
  OccupancyMapConfig config;
  config.resolution = 0.05;
  OccupancyMap map(config);
  for (const auto& o : {Eigen::Vector3d(0.0, 0.0, 1.2), Eigen::Vector3d(0.5, 0.3, 1.0)}) {
    (void)map.insert(scan_from(boxes_scene(), o));
  }
  const KeySet ours = occupied_set(map);
  ASSERT_GT(ours.size(), 500U);
  test::ScratchDir dir;

  map.write_octomap(dir / "map.bt");
  octomap::OcTree binary(0.1);
  ASSERT_TRUE(binary.readBinary((dir / "map.bt").string()));
  EXPECT_DOUBLE_EQ(binary.getResolution(), 0.05);
  EXPECT_EQ(occupied_set(binary), ours);

  map.write_octomap(dir / "map.ot");
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read((dir / "map.ot").string()));
  auto* full = dynamic_cast<octomap::OcTree*>(read.get());
  ASSERT_NE(full, nullptr);
  EXPECT_EQ(occupied_set(*full), ours);
  std::size_t mismatched = 0;
  map.for_each_cell([&](const Eigen::Vector3i& key, float value) {
    const auto* node = full->search(map.cell_center(key).x(), map.cell_center(key).y(), map.cell_center(key).z());
    mismatched += (node == nullptr || node->getLogOdds() != value) ? 1U : 0U;
  });
  EXPECT_EQ(mismatched, 0U);
  EXPECT_THROW(map.write_octomap(dir / "map.pcd"), InvalidArgument);
}

}  // namespace
}  // namespace planemap

namespace planemap {
namespace {

// Free space that one scan crossed holds one log-odds value per block (each cell updated once by the
// scan), so a block costs well under the 2 KiB its 512 floats would; the values stay exact.
TEST(OccupancyMap, FreeSpaceBlocksKeepOneValue) {
  OccupancyMapConfig config;
  config.resolution = 0.05;
  config.max_range = 30.0;
  OccupancyMap map(config);
  std::vector<Eigen::Vector3f> points;  // rays 20 m long: most of their blocks lie far from the hits
  for (int i = 0; i < 200; ++i) {
    const double azimuth = 2.0 * 3.14159265358979 * i / 200.0;
    for (int k = -2; k <= 2; ++k) points.emplace_back(20.0 * std::cos(azimuth), 20.0 * std::sin(azimuth), 1.0 * k);
  }
  (void)map.insert(points, Eigen::Vector3f(0.01F, 0.02F, 0.03F));
  ASSERT_GT(map.num_blocks(), 100U);
  EXPECT_LT(static_cast<double>(map.memory_usage_bytes()) / static_cast<double>(map.num_blocks()), 1024.0);
  EXPECT_EQ(*map.log_odds(map.key_at({1.0, 0.0, 0.0})), probability_to_log_odds(0.4));
  EXPECT_EQ(*map.log_odds(map.key_at({2.5, 0.0, 0.0})), probability_to_log_odds(0.4));
  EXPECT_EQ(*map.log_odds(map.key_at({20.0, 0.0, 0.0})), probability_to_log_odds(0.7));
  EXPECT_EQ(map.state(map.key_at({0.0, 0.0, 3.0})), CellState::kUnknown);
}

}  // namespace
}  // namespace planemap
