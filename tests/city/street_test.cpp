// The targets on the simulated street: one HDL-64E scan, true ground removed with the
// ground-truth labels (ground segmentation is a separate task), then plane extraction and Mean
// Shift. Every facade face with >= 200 points must have a segment holding most of its points with
// a normal within 1 degree, and no segment may span two facades (two different facade planes).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>

#include "planemap/mean_shift.hpp"
#include "planemap/plane_extraction.hpp"
#include "planemap/simulate.hpp"

namespace planemap {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

bool is_ground(const GroundTruthFace& face) {
  return face.object == "road" || starts_with(face.object, "sidewalk") || starts_with(face.object, "kerb");
}

bool is_facade(const GroundTruthFace& face) { return face.object.find(" facade ") != std::string::npos; }

/// Facades are walls: coplanar facade faces (a building's strips between its windows, neighbouring
/// buildings in one row) are one facade. Key: the rounded normal and offset.
std::string facade_plane(const GroundTruthFace& face) {
  const auto r = [](double v) { return std::to_string(std::lround(v * 100.0)); };
  return r(face.normal.x()) + " " + r(face.normal.y()) + " " + r(face.normal.z()) + " " + r(face.offset);
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / kPi;
}

TEST(CityStreet, EveryFacadeFaceHasASegmentAndNoSegmentSpansTwoFacades) {
  SimulationConfig config;
  config.scene = SceneKind::kStreet;
  config.sensor = SensorKind::kVelodyneHdl64;
  config.seed = 1;
  const Simulation sim = simulate(config);
  const PointCloud& cloud = sim.scans.at(0).cloud;
  // Drop the true ground points (road, sidewalks, kerbs).
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    const GroundTruthFace* face = sim.truth.find_face(cloud.label[i]);
    if (face == nullptr || !is_ground(*face)) indices.push_back(i);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const PlaneExtractionResult planes = extract_planes(cloud, indices);
  const auto t1 = std::chrono::steady_clock::now();
  SegmentationSettings segmentation;
  segmentation.mean_shift.bandwidth = 1.0;
  const PlaneSegmentation segments = segment_planes(cloud.points, planes, segmentation);
  const auto t2 = std::chrono::steady_clock::now();

  // The facade faces with >= 200 points in view, and which segment holds each point.
  std::map<std::int32_t, std::size_t> face_points;
  for (const std::size_t i : indices) {
    const GroundTruthFace* face = sim.truth.find_face(cloud.label[i]);
    if (face != nullptr && is_facade(*face)) ++face_points[cloud.label[i]];
  }
  std::vector<std::int32_t> segment_of(cloud.size(), -1);
  for (std::size_t s = 0; s < segments.segments.size(); ++s) {
    for (const std::size_t i : segments.segments[s].indices) segment_of[i] = static_cast<std::int32_t>(s);
  }
  std::size_t targets = 0, found = 0;
  double worst_normal_deg = 0.0, worst_share = 1.0;
  for (const auto& [id, count] : face_points) {
    if (count < 200) continue;
    ++targets;
    std::map<std::int32_t, std::size_t> per_segment;
    for (const std::size_t i : indices) {
      if (cloud.label[i] == id && segment_of[i] >= 0) ++per_segment[segment_of[i]];
    }
    std::int32_t best = -1;
    std::size_t best_count = 0;
    for (const auto& [s, n] : per_segment) {
      if (n > best_count) best = s, best_count = n;
    }
    const GroundTruthFace& face = *sim.truth.find_face(id);
    const double share = static_cast<double>(best_count) / static_cast<double>(count);
    worst_share = std::min(worst_share, share);
    if (best < 0) {
      ADD_FAILURE() << face.object << ": none of its " << count << " points is in a segment";
      continue;
    }
    const double error = angle_deg(segments.segments[static_cast<std::size_t>(best)].normal, face.normal);
    worst_normal_deg = std::max(worst_normal_deg, error);
    EXPECT_GE(share, 0.5) << face.object << ": its best segment holds " << best_count << " of " << count;
    EXPECT_LE(error, 1.0) << face.object;
    found += share >= 0.5 && error <= 1.0 ? 1 : 0;
  }
  // No segment spans two facades: at most a stray 5 of its points on a second facade plane.
  std::size_t worst_second = 0;
  for (const auto& segment : segments.segments) {
    std::map<std::string, std::size_t> per_facade;
    for (const std::size_t i : segment.indices) {
      const GroundTruthFace* face = sim.truth.find_face(cloud.label[i]);
      if (face != nullptr && is_facade(*face)) ++per_facade[facade_plane(*face)];
    }
    std::vector<std::size_t> counts;
    for (const auto& [key, n] : per_facade) counts.push_back(n);
    std::sort(counts.rbegin(), counts.rend());
    const std::size_t second = counts.size() > 1 ? counts[1] : 0;
    worst_second = std::max(worst_second, second);
    EXPECT_LE(second, 5U) << "a segment of " << segment.indices.size() << " points has " << counts[0] << " and "
                           << second << " points on two facades";
  }
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::cout << "[ measure  ] street HDL-64E scan: " << indices.size() << " non-ground points, "
            << planes.planes.size() << " planes (" << planes.tries << " tries), " << segments.segments.size()
            << " segments; " << found << " of " << targets << " facade faces (>= 200 points) found, worst normal error "
            << worst_normal_deg << " deg, worst share in best segment " << worst_share
            << ", most points of a segment on a second facade " << worst_second << "; extraction "
            << ms(t0, t1) << " ms, Mean Shift " << ms(t1, t2) << " ms\n";
  // Measured (seed 1): 34 of 34 faces, worst normal error 0.17 deg, 0 points on a second facade.
  EXPECT_GE(targets, 30U);  // the scan sees many facade faces
  EXPECT_EQ(found, targets);
  EXPECT_LE(worst_normal_deg, 0.5);  // a guard below the 1 degree
}

}  // namespace
}  // namespace planemap
