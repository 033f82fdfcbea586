// pipeline_detail::refine_shared_edges on hand-built polygons whose refined corners are known.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "pipeline/shared_edges.hpp"
#include "planemap/error.hpp"

namespace planemap::pipeline_detail {
namespace {

// A rectangle on the plane normal . x = offset, given by 3D corners (projected into the frame).
FlatPolygon rectangle(const Eigen::Vector3d& normal, double offset, const std::vector<Eigen::Vector3d>& corners) {
  FlatPolygon flat;
  flat.frame = geometry::make_plane_frame(normal, offset, corners.front());
  for (const Eigen::Vector3d& c : corners) flat.polygon.outer.push_back(flat.frame.to_2d(c));
  if (geometry::signed_area(flat.polygon.outer) < 0.0) std::reverse(flat.polygon.outer.begin(), flat.polygon.outer.end());
  return flat;
}

std::vector<Eigen::Vector3d> corners_3d(const FlatPolygon& flat) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector2d& q : flat.polygon.outer) out.push_back(flat.frame.to_3d(q));
  return out;
}

// A tread at z = 0.2 whose hull stops 1.5 cm short of the step's edge at x = 0.3, and its riser
// below, facing -x, whose hull stops 1.2 cm under the edge.
std::vector<FlatPolygon> step() {
  return {rectangle(Eigen::Vector3d::UnitZ(), 0.2,
                    {{0.0, 0.0, 0.2}, {0.285, 0.0, 0.2}, {0.285, 1.0, 0.2}, {0.0, 1.0, 0.2}}),
          rectangle(-Eigen::Vector3d::UnitX(), -0.3,
                    {{0.3, 0.0, 0.0}, {0.3, 1.0, 0.0}, {0.3, 1.0, 0.188}, {0.3, 0.0, 0.188}})};
}

TEST(SharedEdges, TreadAndRiserMeetOnTheStepEdge) {
  std::vector<FlatPolygon> polygons = step();
  SharedEdgeSettings settings;
  settings.enabled = true;
  EXPECT_EQ(refine_shared_edges(polygons, settings), 4U);  // two vertices of each
  int on_edge = 0;
  for (const FlatPolygon& flat : polygons) {
    for (const Eigen::Vector3d& p : corners_3d(flat)) {
      if (std::abs(p.x() - 0.3) < 1e-9 && std::abs(p.z() - 0.2) < 1e-9) ++on_edge;
      EXPECT_NEAR(flat.frame.signed_distance(p), 0.0, 1e-12);  // still on its own plane
    }
  }
  EXPECT_EQ(on_edge, 4);
  // The far edges (x = 0 of the tread, z = 0 of the riser) stay where they were.
  EXPECT_NEAR(corners_3d(polygons[0])[0].x(), 0.0, 1e-12);
  EXPECT_TRUE(geometry::is_valid(polygons[0].polygon));
  EXPECT_TRUE(geometry::is_valid(polygons[1].polygon));
}

TEST(SharedEdges, NothingMovesWhenOffTooFarOrTooCloseToParallel) {
  SharedEdgeSettings settings;
  std::vector<FlatPolygon> polygons = step();
  EXPECT_EQ(refine_shared_edges(polygons, settings), 0U);  // off by default
  settings.enabled = true;
  settings.max_distance = 0.01;  // the tread stops 1.5 cm short, the riser 1.2 cm under
  EXPECT_EQ(refine_shared_edges(polygons, settings), 0U);
  // Two tops 20 deg apart: below the 30 deg limit, their common line is not an edge to trust.
  const double tilt = 20.0 * std::numbers::pi / 180.0;
  const Eigen::Vector3d tilted(std::sin(tilt), 0.0, std::cos(tilt));
  std::vector<FlatPolygon> tops = {
      rectangle(Eigen::Vector3d::UnitZ(), 0.2, {{0.0, 0.0, 0.2}, {0.29, 0.0, 0.2}, {0.29, 1.0, 0.2}, {0.0, 1.0, 0.2}}),
      rectangle(tilted, tilted.dot(Eigen::Vector3d(0.3, 0.0, 0.2)),
                {{0.31, 0.0, 0.2 - 0.01 * std::tan(tilt)}, {0.6, 0.0, 0.2 - 0.3 * std::tan(tilt)},
                 {0.6, 1.0, 0.2 - 0.3 * std::tan(tilt)}, {0.31, 1.0, 0.2 - 0.01 * std::tan(tilt)}})};
  settings.max_distance = 0.02;
  EXPECT_EQ(refine_shared_edges(tops, settings), 0U);
  settings.min_angle_deg = 15.0;
  EXPECT_EQ(refine_shared_edges(tops, settings), 4U);
}

// A vertex near two neighbours' lines (a tread's corner beside its riser and a side wall) goes to
// the point where the three planes meet.
TEST(SharedEdges, ACornerNearTwoLinesGoesToTheirCrossing) {
  std::vector<FlatPolygon> polygons = step();
  polygons.push_back(rectangle(Eigen::Vector3d::UnitY(), 0.0,  // a wall at y = 0 beside the step
                               {{0.0, 0.0, 0.0}, {0.3, 0.0, 0.0}, {0.3, 0.0, 0.186}, {0.0, 0.0, 0.186}}));
  polygons[0] = rectangle(Eigen::Vector3d::UnitZ(), 0.2, {{0.0, 0.01, 0.2}, {0.285, 0.01, 0.2}, {0.285, 1.0, 0.2}, {0.0, 1.0, 0.2}});
  SharedEdgeSettings settings;
  settings.enabled = true;
  (void)refine_shared_edges(polygons, settings);
  bool corner = false;
  for (const Eigen::Vector3d& p : corners_3d(polygons[0])) corner = corner || (p - Eigen::Vector3d(0.3, 0.0, 0.2)).norm() < 1e-9;
  EXPECT_TRUE(corner);
}

TEST(SharedEdges, AbsurdSettingsAreRejected) {
  SharedEdgeSettings settings;
  settings.max_distance = -0.01;
  EXPECT_THROW(settings.validate(), InvalidArgument);
  settings.max_distance = std::nan("");
  EXPECT_THROW(settings.validate(), InvalidArgument);
  settings = {};
  settings.min_angle_deg = 0.0;
  EXPECT_THROW(settings.validate(), InvalidArgument);
  settings.min_angle_deg = 95.0;
  EXPECT_THROW(settings.validate(), InvalidArgument);
}

}  // namespace
}  // namespace planemap::pipeline_detail
