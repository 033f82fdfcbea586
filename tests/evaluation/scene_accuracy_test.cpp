// The planar-region pipeline on simulated scenes, scored against their ground truth (the accuracy
// section of the planar-regions issue). Each scene: 4 interleaved sweeps of the standing head LIDAR
// with 1 cm range noise and flying points. The thresholds are what the pipeline achieves today,
// guarding against regressions; the targets are in docs/BENCHMARKS.md with today's figures.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <string>

#include "planemap/evaluation.hpp"
#include "planemap/filters.hpp"
#include "planemap/planar_region_pipeline.hpp"

namespace planemap {
namespace {

struct SceneExpectation {
  SceneKind scene;
  double min_on_true_face;
  double max_over_nothing;
  double min_coverage;
  double max_median_normal_error_deg;
};

class SceneAccuracy : public ::testing::TestWithParam<SceneExpectation> {};

// The bounding box filter around everything but the ground, as the demo does.
BoxFilterConfig terrain_box(const GroundTruth& truth) {
  const Eigen::AlignedBox3d terrain = truth.terrain_bounds(0.5);
  BoxFilterConfig box;
  box.min_corner = terrain.min();
  box.max_corner = terrain.max();
  return box;
}

// The test's sweeps of @p scene through the pipeline with @p config (its box set to the terrain's),
// scored.
struct SceneRun {
  Simulation sim;
  RegionEvaluation evaluation;
  RegionsDocument regions;  // after the last sweep
};
SceneRun run_scene(SceneKind scene, PlanarRegionConfig config = {}) {
  SimulationConfig simulation;
  simulation.scene = scene;
  simulation.range_noise_sigma = 0.01;
  simulation.num_scans = 4;
  SceneRun out{simulate(simulation), {}, {}};
  config.use_box_filter = true;
  config.box = terrain_box(out.sim.truth);
  PlanarRegionPipeline pipeline(config);
  std::vector<PointCloud> clouds;
  for (const auto& scan : out.sim.scans) clouds.push_back(scan.cloud);
  const PlanarRegionSequenceResult run = update_sequence(pipeline, clouds);
  RegionEvaluationSettings settings;
  settings.sample_spacing = 0.02;  // 4 samples per 2 cm node: plenty for area fractions
  settings.observed_region = Eigen::AlignedBox3d(config.box.min_corner, config.box.max_corner);  // what the pipeline saw
  out.evaluation = evaluate_regions(run.last.document, clouds, run.labels, out.sim.truth, settings);
  out.regions = run.last.document;
  return out;
}

double coverage_of(const SceneRun& run, const std::string& face_name) {
  for (const FaceScore& face : run.evaluation.faces)
    if (run.sim.truth.find_face(face.face_id)->object == face_name) return face.coverage;
  ADD_FAILURE() << face_name << " was not scored";
  return 0.0;
}

TEST_P(SceneAccuracy, RegionsLieOnTrueFacesAndCoverThem) {
  const SceneExpectation expected = GetParam();
  const SceneRun run = run_scene(expected.scene);
  const Simulation& sim = run.sim;
  const RegionEvaluation& e = run.evaluation;
  std::cout << to_string(expected.scene) << ": " << e.num_regions << " regions, off-ground on true face "
            << e.off_ground_on_true_face << ", over nothing " << e.over_nothing << ", steppable coverage "
            << e.mean_steppable_coverage << " over " << e.scored_steppable_faces << " faces, median normal error "
            << e.median_normal_error_deg << " deg, spanning " << e.regions_spanning_two_faces << " (and "
            << e.regions_on_joined_faces << " on two faces of one surface), split " << e.faces_split << "\n";
  for (const FaceScore& face : e.faces) {
    std::cout << "  " << sim.truth.find_face(face.face_id)->object << ": " << face.observed_points << " points, "
              << face.observed_area << " m^2 observed, coverage " << face.coverage << ", " << face.regions << " region(s)\n";
  }
  const auto label_name = [&](std::int32_t label) -> std::string {
    if (const GroundTruthFace* face = sim.truth.find_face(label)) return face->object + " face " + std::to_string(label);
    return label < 0 ? "no face" : "object " + std::to_string(label);
  };
  for (const SpanningRegion& span : e.spanning) {
    std::cout << "  region " << span.region_id << " spans " << label_name(span.largest[0].label) << " ("
              << span.largest[0].points << " points) and " << label_name(span.largest[1].label) << " ("
              << span.largest[1].points << ")";
    const GroundTruthFace* a = sim.truth.find_face(span.largest[0].label);
    const GroundTruthFace* b = sim.truth.find_face(span.largest[1].label);
    if (a != nullptr && b != nullptr) {  // coplanar faces (0 deg, 0 m) are told apart only by the gap between them
      const double cos = a->normal.dot(b->normal);
      std::cout << ", planes " << std::acos(std::min(1.0, std::abs(cos))) * 180.0 / std::numbers::pi << " deg apart";
      if (std::abs(cos) > 0.9999) std::cout << ", " << std::abs(a->offset - (cos < 0.0 ? -b->offset : b->offset)) << " m";
    }
    std::cout << "\n";
  }
  for (const SpanningRegion& joined : e.on_joined_faces) {
    std::cout << "  region " << joined.region_id << " lies on one surface of two faces, " << label_name(joined.largest[0].label)
              << " (" << joined.largest[0].points << " points) and " << label_name(joined.largest[1].label) << " ("
              << joined.largest[1].points << ")\n";
  }
  EXPECT_GE(e.off_ground_on_true_face, expected.min_on_true_face);
  EXPECT_LE(e.over_nothing, expected.max_over_nothing);
  EXPECT_GE(e.mean_steppable_coverage, expected.min_coverage);
  EXPECT_LE(e.median_normal_error_deg, expected.max_median_normal_error_deg);
}

// The flying-point filter on the same sweeps, with and without the grazed-surface runs: mixed
// returns (label -1) and surface points it removes, counted from the C++ filter itself.
TEST_P(SceneAccuracy, FlyingPointFilterKeepsGrazedSurfaces) {
  SimulationConfig simulation;
  simulation.scene = GetParam().scene;
  simulation.range_noise_sigma = 0.01;
  simulation.num_scans = 4;
  const Simulation sim = simulate(simulation);
  const auto removed = [&](const FlyingPointFilterConfig& config) {
    std::array<std::size_t, 4> counts{};  // flying removed, flying, surface removed, surface
    for (const auto& scan : sim.scans) {
      const auto kept = flying_point_filter_indices(scan.cloud, config);
      std::vector<std::uint8_t> keep(scan.cloud.size(), 0);
      for (const std::size_t i : kept) keep[i] = 1;
      for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
        if (!scan.cloud.points[i].allFinite()) continue;
        const std::size_t base = scan.cloud.label[i] < 0 ? 0 : 2;
        counts[base] += keep[i] ? 0 : 1;
        ++counts[base + 1];
      }
    }
    return counts;
  };
  FlyingPointFilterConfig paper_only;
  paper_only.min_surface_run = 0;
  const auto with_runs = removed({}), paper = removed(paper_only);
  std::printf("[ measure  ] %s flying-point filter: mixed returns removed %zu of %zu (paper's test alone %zu), surface points "
              "removed %zu of %zu = %.2f %% (paper's test alone %zu = %.2f %%)\n",
              std::string(to_string(GetParam().scene)).c_str(), with_runs[0], with_runs[1], paper[0], with_runs[2], with_runs[3],
              100.0 * static_cast<double>(with_runs[2]) / static_cast<double>(with_runs[3]), paper[2],
              100.0 * static_cast<double>(paper[2]) / static_cast<double>(paper[3]));
  EXPECT_GE(with_runs[0], paper[0] * 9 / 10);  // the runs spare few mixed returns ...
  EXPECT_LE(with_runs[2], paper[2] / 2);       // ... and at least half the surface points it took
}

// Stair 5's tread, 2.4 m away, is crossed by scan lines 5-10 cm apart: its nodes take their planes
// from 8-12 cm around them, which near the landing's riser behind it and its own nosing also hold
// those and lean ~38 deg. Refitting such a plane from the neighbours within a cell of it lets the
// tread grow whole (measured 48 % without, 83 % with).
TEST(SceneAccuracyStairs, AFarTreadBesideItsRiserGrowsWhenPoorPlanesAreRefit) {
  PlanarRegionConfig no_refit;
  no_refit.growing.sparse_refit_surface_variance = 1.0 / 3.0;
  const double without = coverage_of(run_scene(SceneKind::kStairs, no_refit), "stair 5 tread");
  const double with = coverage_of(run_scene(SceneKind::kStairs), "stair 5 tread");
  std::cout << "[ measure  ] stair 5 tread coverage: " << without << " without the refit, " << with << " with it\n";
  EXPECT_LT(without, 0.6) << "else this tests nothing";
  EXPECT_GT(with, 0.75);
}

// The true edges two faces share: for each pair of faces at least 30 deg apart, the segment of one
// face's outline that lies on the other's plane.
struct TrueEdge {
  Eigen::Vector3d a, b;
};
std::vector<TrueEdge> shared_true_edges(const GroundTruth& truth) {
  std::vector<TrueEdge> edges;
  for (const GroundTruthFace& f : truth.faces)
    for (const GroundTruthFace& g : truth.faces) {
      if (f.id >= g.id || std::abs(f.normal.dot(g.normal)) > std::cos(30.0 * std::numbers::pi / 180.0)) continue;
      std::vector<Eigen::Vector3d> on_g;
      for (const Eigen::Vector3d& p : f.outline)
        if (std::abs(g.normal.dot(p) - g.offset) < 1e-6) on_g.push_back(p);
      if (on_g.size() == 2) edges.push_back({on_g[0], on_g[1]});
    }
  return edges;
}

double distance_to_segment(const Eigen::Vector3d& p, const TrueEdge& e) {
  const Eigen::Vector3d ab = e.b - e.a;
  const double t = std::clamp((p - e.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (e.a + t * ab)).norm();
}

// Shared-edge refinement on the stairs: the boundary vertices of the regions near a true step edge
// (a nosing or the foot of a riser) lie much closer to it when moved onto the planes' intersection,
// and the area figures keep their targets.
TEST(SceneAccuracyStairs, SharedEdgesMoveOntoTheTrueStepEdges) {
  struct Figures {
    double median_distance = 0.0;  // of the boundary vertices within 2 cm of a true edge [m]
    std::size_t vertices = 0;
    RegionEvaluation evaluation;
  };
  const auto measure = [](bool refine) {
    PlanarRegionConfig config;
    config.shared_edges.enabled = refine;
    const SceneRun run = run_scene(SceneKind::kStairs, config);
    const std::vector<TrueEdge> edges = shared_true_edges(run.sim.truth);
    std::vector<double> distances;
    const auto visit = [&](const Polygon3d& ring) {
      for (const Eigen::Vector3d& p : ring) {
        double nearest = 1e9;
        for (const TrueEdge& e : edges) nearest = std::min(nearest, distance_to_segment(p, e));
        if (nearest <= 0.02) distances.push_back(nearest);
      }
    };
    for (const PlanarRegion& region : run.regions.regions) {
      visit(region.boundary);
      for (const Polygon3d& hole : region.holes) visit(hole);
    }
    Figures out;
    out.evaluation = run.evaluation;
    out.vertices = distances.size();
    if (distances.empty()) return out;
    std::nth_element(distances.begin(), distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2), distances.end());
    out.median_distance = distances[distances.size() / 2];
    return out;
  };
  const Figures hulls = measure(false), refined = measure(true);
  for (const auto& [name, f] : {std::pair<const char*, const Figures&>{"alpha hulls", hulls}, {"shared edges refined", refined}}) {
    std::printf("[ measure  ] stairs, %s: %zu boundary vertices within 2 cm of a true step edge, median %.2f mm from it; "
                "steppable coverage %.4f, off-ground on a true face %.4f, over nothing %.5f\n",
                name, f.vertices, 1000.0 * f.median_distance, f.evaluation.mean_steppable_coverage, f.evaluation.off_ground_on_true_face,
                f.evaluation.over_nothing);
  }
  ASSERT_GE(hulls.vertices, 100U);
  ASSERT_GE(refined.vertices, 100U);
  EXPECT_LT(refined.median_distance, 0.6 * hulls.median_distance);
  EXPECT_LT(refined.median_distance, 0.004);
  EXPECT_GT(refined.evaluation.mean_steppable_coverage, hulls.evaluation.mean_steppable_coverage + 0.01);
  EXPECT_GE(refined.evaluation.off_ground_on_true_face, 0.99);
  EXPECT_LE(refined.evaluation.over_nothing, 0.005);
}

INSTANTIATE_TEST_SUITE_P(HeadLidar, SceneAccuracy,
                         // Measured on 2026-12-19 (session 9: the flat-node angle, the rim nodes' extent, the
                         // refit of poor sparse planes, lone scan lines attached): stairs 1.000 / 0.000 / 0.906 /
                         // 0.36 deg, cinder 0.9997 / 0.0002 / 0.93 / 0.44 deg, stones 0.993 / 0.0012 / 0.92 /
                         // 0.48 deg, mixed 0.9998 / 0.0001 / 0.95 / 0.06 deg: the targets (99 %, 0.5 %,
                         // 90 %, 0.5 deg) are met on every scene and are the thresholds.
                         ::testing::Values(SceneExpectation{SceneKind::kStairs, 0.99, 0.005, 0.90, 0.5},
                                           SceneExpectation{SceneKind::kCinder, 0.99, 0.005, 0.90, 0.5},
                                           SceneExpectation{SceneKind::kStones, 0.99, 0.005, 0.90, 0.5},
                                           SceneExpectation{SceneKind::kMixed, 0.99, 0.005, 0.90, 0.5}),
                         [](const auto& test_info) { return std::string(to_string(test_info.param.scene)); });

}  // namespace
}  // namespace planemap
