#include "planemap/evaluation.hpp"

#include <gtest/gtest.h>

namespace planemap {
namespace {

// Ground (id 0, 4 x 4 m) and a 1 x 1 m box top at 0.3 m (id 1), with a labelled cloud sampling both.
struct Scene {
  GroundTruth truth;
  PointCloud cloud;
};

Scene make_scene() {
  Scene scene;
  GroundTruthFace ground;
  ground.id = 0;
  ground.outline = {{-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}};
  ground.steppable = true;
  GroundTruthFace top;
  top.id = 1;
  top.offset = 0.3;
  top.outline = {{0, 0, 0.3}, {1, 0, 0.3}, {1, 1, 0.3}, {0, 1, 0.3}};
  top.steppable = true;
  scene.truth.faces = {ground, top};
  for (float x = 0.005F; x < 1.0F; x += 0.01F)
    for (float y = 0.005F; y < 1.0F; y += 0.01F) {
      scene.cloud.points.emplace_back(x, y, 0.3F);
      scene.cloud.label.push_back(1);
    }
  scene.cloud.set_unorganized();
  return scene;
}

PlanarRegion square_region(std::int32_t id, double x0, double x1, double z) {
  PlanarRegion region;
  region.id = id;
  region.offset = z;
  region.convex_polygons = {{{x0, 0.0, z}, {x1, 0.0, z}, {x1, 1.0, z}, {x0, 1.0, z}}};
  return region;
}

TEST(Evaluation, APerfectRegionScoresPerfectly) {
  const Scene scene = make_scene();
  RegionsDocument document;
  document.regions = {square_region(5, 0.0, 1.0, 0.3)};
  const std::vector<std::int32_t> labels(scene.cloud.size(), 5);
  const RegionEvaluation e = evaluate_regions(document, {scene.cloud}, labels, scene.truth);
  EXPECT_NEAR(e.polygon_area, 1.0, 0.02);
  EXPECT_NEAR(e.off_ground_on_true_face, 1.0, 1e-9);
  EXPECT_NEAR(e.over_nothing, 0.0, 1e-9);
  EXPECT_EQ(e.scored_steppable_faces, 1);
  EXPECT_GT(e.mean_steppable_coverage, 0.95);
  EXPECT_NEAR(e.median_normal_error_deg, 0.0, 1e-6);
  EXPECT_EQ(e.regions_spanning_two_faces, 0);
  EXPECT_EQ(e.faces_split, 0);
}

TEST(Evaluation, APolygonOverTheEdgeIsOverNothingAndHalfCoverageIsHalf) {
  const Scene scene = make_scene();
  RegionsDocument document;
  // Half of the top, and a piece reaching 0.5 m past its edge at the top's height (over the void).
  document.regions = {square_region(5, 0.5, 1.5, 0.3)};
  std::vector<std::int32_t> labels(scene.cloud.size(), -1);
  for (std::size_t i = 0; i < scene.cloud.size(); ++i)
    if (scene.cloud.points[i].x() > 0.5F) labels[i] = 5;
  const RegionEvaluation e = evaluate_regions(document, {scene.cloud}, labels, scene.truth);
  EXPECT_NEAR(e.off_ground_on_true_face, 0.5, 0.03);
  EXPECT_NEAR(e.over_nothing, 0.5, 0.03);
  EXPECT_NEAR(e.mean_steppable_coverage, 0.5, 0.03);
}

// A flat strip on a barrel's mantle (a non-planar object: labelled points, no face) lies on no true
// face, but it is over a surface: only the part of it away from the barrel's points is over nothing.
TEST(Evaluation, APolygonOnANonPlanarObjectIsOffTheFacesButNotOverNothing) {
  Scene scene = make_scene();
  scene.truth.objects.push_back({7, "barrel 0"});
  const std::size_t face_points = scene.cloud.size();
  for (float y = 2.005F; y < 3.0F; y += 0.01F)
    for (float z = 0.005F; z < 0.5F; z += 0.01F) {  // the mantle's points near x = 3, y 2 .. 3, z 0 .. 0.5
      scene.cloud.points.emplace_back(3.0F, y, z);
      scene.cloud.label.push_back(7);
    }
  scene.cloud.set_unorganized();
  PlanarRegion strip;
  strip.id = 9;
  strip.normal = Eigen::Vector3d::UnitX();
  strip.offset = 3.0;
  strip.convex_polygons = {{{3.0, 2.0, 0.0}, {3.0, 3.0, 0.0}, {3.0, 3.0, 1.0}, {3.0, 2.0, 1.0}}};  // half above the points
  RegionsDocument document;
  document.regions = {strip};
  std::vector<std::int32_t> labels(scene.cloud.size(), -1);
  for (std::size_t i = face_points; i < scene.cloud.size(); ++i) labels[i] = 9;
  const RegionEvaluation e = evaluate_regions(document, {scene.cloud}, labels, scene.truth);
  EXPECT_NEAR(e.off_ground_on_true_face, 0.0, 1e-9);
  EXPECT_NEAR(e.over_nothing, 0.5, 0.05);
  EXPECT_EQ(e.regions_spanning_two_faces, 0);  // its points are all the barrel's
}

TEST(Evaluation, SplitsTiltsAndMixedRegionsAreCounted) {
  const Scene scene = make_scene();
  RegionsDocument document;
  PlanarRegion left = square_region(1, 0.0, 0.5, 0.3), right = square_region(2, 0.5, 1.0, 0.3);
  right.normal = Eigen::Vector3d(std::sin(0.01), 0.0, std::cos(0.01));  // 0.57 degrees off
  document.regions = {left, right};
  std::vector<std::int32_t> labels(scene.cloud.size());
  for (std::size_t i = 0; i < scene.cloud.size(); ++i) labels[i] = scene.cloud.points[i].x() < 0.5F ? 1 : 2;
  RegionEvaluation e = evaluate_regions(document, {scene.cloud}, labels, scene.truth);
  EXPECT_EQ(e.faces_split, 1);
  EXPECT_NEAR(e.median_normal_error_deg, 0.573, 0.01);  // the median of {0, 0.573} is the upper one

  // A region whose points are half on another face spans two faces.
  Scene mixed = make_scene();
  for (std::size_t i = 0; i < mixed.cloud.size(); i += 2) mixed.cloud.label[i] = 0;
  e = evaluate_regions(document, {mixed.cloud}, labels, mixed.truth);
  EXPECT_EQ(e.regions_spanning_two_faces, 2);
}

// The box top as two faces (x < 0.5 and x > 0.5 + gap) at one height, and one region over both.
RegionEvaluation one_region_over_two_faces(double gap) {
  Scene scene = make_scene();
  GroundTruthFace left = scene.truth.faces[1], right = left;
  left.outline = {{0, 0, 0.3}, {0.5, 0, 0.3}, {0.5, 1, 0.3}, {0, 1, 0.3}};
  right.id = 2;
  right.outline = {{0.5 + gap, 0, 0.3}, {1, 0, 0.3}, {1, 1, 0.3}, {0.5 + gap, 1, 0.3}};
  scene.truth.faces = {scene.truth.faces[0], left, right};
  for (std::size_t i = 0; i < scene.cloud.size(); ++i) scene.cloud.label[i] = scene.cloud.points[i].x() < 0.5F ? 1 : 2;
  RegionsDocument document;
  document.regions = {square_region(7, 0.0, 1.0, 0.3)};
  return evaluate_regions(document, {scene.cloud}, std::vector<std::int32_t>(scene.cloud.size(), 7), scene.truth);
}

TEST(Evaluation, ARegionOnTwoFacesOfOneSurfaceDoesNotSpanThemButOneOverAGapDoes) {
  const RegionEvaluation joined = one_region_over_two_faces(0.0);  // two faces of one top, touching
  EXPECT_EQ(joined.regions_spanning_two_faces, 0);
  ASSERT_EQ(joined.regions_on_joined_faces, 1);
  EXPECT_EQ(joined.on_joined_faces[0].region_id, 7);
  const RegionEvaluation apart = one_region_over_two_faces(0.02);  // two blocks 2 cm apart
  EXPECT_EQ(apart.regions_spanning_two_faces, 1);
  EXPECT_EQ(apart.regions_on_joined_faces, 0);
}

TEST(Evaluation, OnlyPointsInsideTheObservedRegionCountAsObserved) {
  const Scene scene = make_scene();
  RegionsDocument document;
  document.regions = {square_region(5, 0.0, 0.5, 0.3)};  // covers x < 0.5 of the top
  std::vector<std::int32_t> labels(scene.cloud.size(), -1);
  for (std::size_t i = 0; i < scene.cloud.size(); ++i)
    if (scene.cloud.points[i].x() < 0.5F) labels[i] = 5;
  RegionEvaluationSettings settings;
  RegionEvaluation e = evaluate_regions(document, {scene.cloud}, labels, scene.truth, settings);
  ASSERT_EQ(e.faces.size(), 1U);
  EXPECT_EQ(e.faces[0].face_id, 1);
  EXPECT_EQ(e.faces[0].observed_points, scene.cloud.size());
  EXPECT_NEAR(e.faces[0].coverage, 0.5, 0.03);
  EXPECT_EQ(e.faces[0].regions, 1);
  // The pipeline was only asked about x < 0.6: the half it covers is ~5/6 of what it saw.
  settings.observed_region = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(0.6, 2, 2));
  e = evaluate_regions(document, {scene.cloud}, labels, scene.truth, settings);
  ASSERT_EQ(e.faces.size(), 1U);
  EXPECT_EQ(e.faces[0].observed_points, 60U * 100U);
  EXPECT_NEAR(e.mean_steppable_coverage, 0.5 / 0.6, 0.05);
  // Nothing of the face inside: it is not scored at all.
  settings.observed_region = Eigen::AlignedBox3d(Eigen::Vector3d(5, 5, 5), Eigen::Vector3d(6, 6, 6));
  e = evaluate_regions(document, {scene.cloud}, labels, scene.truth, settings);
  EXPECT_EQ(e.scored_steppable_faces, 0);
  EXPECT_TRUE(e.faces.empty());
}

TEST(Evaluation, NoRegionsScoreZeroCoverage) {
  const Scene scene = make_scene();
  const RegionEvaluation e = evaluate_regions({}, {scene.cloud}, std::vector<std::int32_t>(scene.cloud.size(), -1), scene.truth);
  EXPECT_EQ(e.num_regions, 0);
  EXPECT_EQ(e.scored_steppable_faces, 1);
  EXPECT_DOUBLE_EQ(e.mean_steppable_coverage, 0.0);
  EXPECT_DOUBLE_EQ(e.polygon_area, 0.0);
}

}  // namespace
}  // namespace planemap
