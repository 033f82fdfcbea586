// Ground truth of the scenes: well-formed faces, correct flags, the content each scene promises.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <string>

#include "planemap/error.hpp"
#include "planemap/simulate.hpp"

namespace planemap {
namespace {

int count_named(const GroundTruth& truth, const std::string& part) {
  int n = 0;
  for (const auto& f : truth.faces) n += f.object.find(part) != std::string::npos ? 1 : 0;
  return n;
}

int count_objects(const GroundTruth& truth, const std::string& part) {
  int n = 0;
  for (const auto& o : truth.objects) n += o.object.find(part) != std::string::npos ? 1 : 0;
  return n;
}

double tilt_deg(const GroundTruthFace& f) { return std::acos(std::clamp(f.normal.z(), -1.0, 1.0)) * 180.0 / std::numbers::pi; }

class SceneTruth : public ::testing::TestWithParam<SceneKind> {};

TEST_P(SceneTruth, FacesAreUnitPlanarConvexAndCounterClockwise) {
  const GroundTruth truth = scene_ground_truth(GetParam());
  ASSERT_FALSE(truth.faces.empty());
  for (const auto& f : truth.faces) {
    SCOPED_TRACE(f.object);
    EXPECT_NEAR(f.normal.norm(), 1.0, 1e-12);
    ASSERT_GE(f.outline.size(), 3U);
    for (std::size_t k = 0; k < f.outline.size(); ++k) {
      const auto& a = f.outline[k];
      const auto& b = f.outline[(k + 1) % f.outline.size()];
      const auto& c = f.outline[(k + 2) % f.outline.size()];
      EXPECT_NEAR(f.normal.dot(a), f.offset, 1e-9) << "vertex off the plane";
      // Every turn is to the left seen from the normal: convex and CCW.
      EXPECT_GT((b - a).cross(c - b).dot(f.normal), 0.0) << "not convex CCW at vertex " << k;
    }
  }
}

TEST_P(SceneTruth, SteppableMeansWithinThirtyDegreesOfUp) {
  const GroundTruth truth = scene_ground_truth(GetParam());
  for (const auto& f : truth.faces) {
    EXPECT_EQ(f.steppable, tilt_deg(f) <= 30.0 + 1e-9) << f.object << " tilt " << tilt_deg(f);
  }
}

TEST_P(SceneTruth, IdsAreUniqueAndFoundByLookUp) {
  const GroundTruth truth = scene_ground_truth(GetParam());
  std::set<std::int32_t> ids;
  for (const auto& f : truth.faces) {
    EXPECT_TRUE(ids.insert(f.id).second) << "duplicate id " << f.id;
    ASSERT_NE(truth.find_face(f.id), nullptr);
    EXPECT_EQ(truth.find_face(f.id)->object, f.object);
    EXPECT_EQ(truth.find_object(f.id), nullptr);
  }
  for (const auto& o : truth.objects) {
    EXPECT_TRUE(ids.insert(o.id).second) << "duplicate id " << o.id;
    ASSERT_NE(truth.find_object(o.id), nullptr);
    EXPECT_EQ(truth.find_face(o.id), nullptr);
  }
  EXPECT_EQ(truth.find_face(-1), nullptr);
}

TEST_P(SceneTruth, GroundIsAnUpwardSteppableFace) {
  const GroundTruth truth = scene_ground_truth(GetParam());
  int grounds = 0;
  for (const auto& f : truth.faces) {
    if (f.object != "ground" && f.object != "floor" && f.object != "road") continue;
    ++grounds;
    EXPECT_TRUE(f.steppable);
    EXPECT_NEAR(f.normal.z(), 1.0, 1e-12);
    EXPECT_NEAR(f.offset, 0.0, 1e-12);
  }
  EXPECT_EQ(grounds, 1);
}

INSTANTIATE_TEST_SUITE_P(AllScenes, SceneTruth, ::testing::ValuesIn(all_scenes()),
                         [](const auto& param_info) { return std::string(to_string(param_info.param)); });

TEST(Scenes, StairsHaveSixRisesOfEighteenCentimetres) {
  const GroundTruth truth = scene_ground_truth(SceneKind::kStairs);
  std::vector<double> tread_heights;
  for (const auto& f : truth.faces) {
    if (f.object.find("tread") == std::string::npos) continue;
    EXPECT_TRUE(f.steppable);
    tread_heights.push_back(f.offset);
  }
  ASSERT_EQ(tread_heights.size(), 6U);
  std::sort(tread_heights.begin(), tread_heights.end());
  for (std::size_t i = 0; i < tread_heights.size(); ++i) EXPECT_NEAR(tread_heights[i], 0.18 * (i + 1), 1e-12);
  EXPECT_EQ(count_named(truth, "riser"), 6);
  for (const auto& f : truth.faces) {
    if (f.object.find("riser") != std::string::npos) {
      EXPECT_FALSE(f.steppable) << f.object;
    }
  }
}

TEST(Scenes, TerrainBoundsHoldEveryFaceButTheGroundPlusTheMargin) {
  const GroundTruth truth = scene_ground_truth(SceneKind::kStairs);
  const Eigen::AlignedBox3d tight = truth.terrain_bounds(0.0), loose = truth.terrain_bounds(0.5);
  ASSERT_FALSE(tight.isEmpty());
  for (const auto& f : truth.faces) {
    if (f.id == 0) continue;
    for (const auto& v : f.outline) EXPECT_TRUE(tight.contains(v)) << f.object;
  }
  EXPECT_NEAR(tight.max().z(), 0.18 * 6, 1e-9);  // the landing's top, not the ground's extent
  EXPECT_LT(tight.diagonal().x(), 10.0);
  EXPECT_NEAR((loose.min() - tight.min()).minCoeff(), -0.5, 1e-12);
  EXPECT_NEAR((loose.max() - tight.max()).maxCoeff(), 0.5, 1e-12);
  GroundTruth ground_only;
  ground_only.faces.push_back(truth.faces.front());
  EXPECT_TRUE(ground_only.terrain_bounds(0.5).isEmpty());
}

TEST(Scenes, CinderBlocksHaveFortyByTwentyTopsSomeTiltedFifteenDegrees) {
  const GroundTruth truth = scene_ground_truth(SceneKind::kCinder);
  int tops = 0;
  int tilted = 0;
  for (const auto& f : truth.faces) {
    if (f.object.find(" top") == std::string::npos) continue;
    ++tops;
    EXPECT_TRUE(f.steppable) << f.object;
    const bool is_tilted = f.object.find("tilted") != std::string::npos;
    EXPECT_NEAR(tilt_deg(f), is_tilted ? 15.0 : 0.0, 1e-9) << f.object;
    tilted += is_tilted ? 1 : 0;
    // The footprint is 0.4 x 0.2 m (the tilted top is longer along its slope).
    ASSERT_EQ(f.outline.size(), 4U);
    const double a = (f.outline[1] - f.outline[0]).head<2>().norm();
    const double b = (f.outline[2] - f.outline[1]).head<2>().norm();
    EXPECT_NEAR(std::min(a, b), 0.2, 1e-9);
    EXPECT_NEAR(std::max(a, b), 0.4, 1e-9);
  }
  EXPECT_EQ(tops, 32);
  EXPECT_GE(tilted, 8);
}

TEST(Scenes, DefaultHasStairsBesideCinderBlocks) {
  const GroundTruth truth = scene_ground_truth(SceneKind::kDefault);
  EXPECT_EQ(count_named(truth, "tread"), 6);
  EXPECT_EQ(count_named(truth, "block"), 32 * 5);
}

TEST(Scenes, MixedAndRoomHaveTheirObjects) {
  const GroundTruth mixed = scene_ground_truth(SceneKind::kMixed);
  EXPECT_GT(count_named(mixed, "ramp top"), 0);
  EXPECT_GT(count_named(mixed, "platform top"), 0);
  EXPECT_GT(count_named(mixed, "wall"), 0);
  EXPECT_GT(count_named(mixed, "table top"), 0);
  EXPECT_EQ(count_objects(mixed, "barrel"), 3);
  for (int k = 0; k < 3; ++k) {  // each barrel's lid is a steppable face at its height
    const GroundTruthFace* lid = nullptr;
    for (const auto& f : mixed.faces)
      if (f.object == "barrel " + std::to_string(k) + " top") lid = &f;
    ASSERT_NE(lid, nullptr) << k;
    EXPECT_TRUE(lid->steppable);
    EXPECT_NEAR(lid->offset, 0.88, 1e-3);
  }
  const GroundTruth room = scene_ground_truth(SceneKind::kRoom);
  EXPECT_EQ(count_named(room, "wall "), 4);
  EXPECT_GT(count_named(room, "shelf board"), 0);
  EXPECT_GT(count_named(room, "box"), 0);
  EXPECT_EQ(count_named(room, "ceiling"), 1);
}

TEST(Scenes, StreetIsLongAndHasItsClutter) {
  const GroundTruth truth = scene_ground_truth(SceneKind::kStreet);
  EXPECT_GE(trajectory_length_m(SceneKind::kStreet), 200 * 0.5);
  EXPECT_EQ(count_named(truth, "kerb"), 2);
  EXPECT_EQ(count_named(truth, "sidewalk"), 2);
  EXPECT_GT(count_named(truth, "facade"), 100);
  EXPECT_GT(count_named(truth, "window"), 100);
  EXPECT_GT(count_named(truth, "door"), 20);
  EXPECT_GT(count_objects(truth, "car"), 20);
  EXPECT_GT(count_objects(truth, "pole"), 10);
  EXPECT_GT(count_objects(truth, "tree"), 10);
}

TEST(Scenes, NamesRoundTripAndUnknownNamesListTheValidOnes) {
  for (const auto scene : all_scenes()) EXPECT_EQ(scene_from_string(to_string(scene)), scene);
  for (const auto sensor : all_sensors()) EXPECT_EQ(sensor_from_string(to_string(sensor)), sensor);
  try {
    (void)scene_from_string("moon");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("'moon'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("street"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)sensor_from_string("lidar"), InvalidArgument);
}

}  // namespace
}  // namespace planemap
