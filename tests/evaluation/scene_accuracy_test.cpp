// The planar-region pipeline on simulated scenes, scored against their ground truth (the accuracy
// section of the planar-regions issue). Each scene: 4 interleaved sweeps of the standing head LIDAR
// with 1 cm range noise and flying points. The thresholds are what the pipeline achieves today,
// guarding against regressions; the targets are in docs/BENCHMARKS.md with today's figures.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <iostream>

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

TEST_P(SceneAccuracy, RegionsLieOnTrueFacesAndCoverThem) {
  const SceneExpectation expected = GetParam();
  SimulationConfig simulation;
  simulation.scene = expected.scene;
  simulation.range_noise_sigma = 0.01;
  simulation.num_scans = 4;
  const Simulation sim = simulate(simulation);
  PlanarRegionConfig config;
  config.use_box_filter = true;
  config.box = terrain_box(sim.truth);
  PlanarRegionPipeline pipeline(config);
  std::vector<PointCloud> clouds;
  for (const auto& scan : sim.scans) clouds.push_back(scan.cloud);
  const PlanarRegionSequenceResult run = update_sequence(pipeline, clouds);
  const PlanarRegionResult& result = run.last;
  const std::vector<std::int32_t>& labels = run.labels;
  RegionEvaluationSettings settings;
  settings.sample_spacing = 0.02;  // 4 samples per 2 cm node: plenty for area fractions
  settings.observed_region = Eigen::AlignedBox3d(config.box.min_corner, config.box.max_corner);  // what the pipeline saw
  const RegionEvaluation e = evaluate_regions(result.document, clouds, labels, sim.truth, settings);
  std::cout << to_string(expected.scene) << ": " << e.num_regions << " regions, off-ground on true face "
            << e.off_ground_on_true_face << ", over nothing " << e.over_nothing << ", steppable coverage "
            << e.mean_steppable_coverage << " over " << e.scored_steppable_faces << " faces, median normal error "
            << e.median_normal_error_deg << " deg, spanning " << e.regions_spanning_two_faces << ", split "
            << e.faces_split << "\n";
  for (const FaceScore& face : e.faces) {
    std::cout << "  " << sim.truth.find_face(face.face_id)->object << ": " << face.observed_points << " points, "
              << face.observed_area << " m^2 observed, coverage " << face.coverage << ", " << face.regions << " region(s)\n";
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

INSTANTIATE_TEST_SUITE_P(HeadLidar, SceneAccuracy,
                         // Measured on 2026-12-14 (session 7, barrel lids in the ground truth, grazed
                         // surfaces kept by the flying-point filter, alpha widened for sparse regions):
                         // stairs 1.000 / 0.000 / 0.79 / 0.25 deg, cinder 0.9995 / 0.0002 / 0.92 / 0.90 deg,
                         // stones 0.992 / 0.0014 / 0.89 / 0.48 deg, mixed 0.83 / 0.0009 / 0.92 / 0.06 deg.
                         ::testing::Values(SceneExpectation{SceneKind::kStairs, 0.99, 0.01, 0.75, 0.4},
                                           SceneExpectation{SceneKind::kCinder, 0.99, 0.01, 0.88, 1.1},
                                           SceneExpectation{SceneKind::kStones, 0.99, 0.01, 0.85, 0.6},
                                           SceneExpectation{SceneKind::kMixed, 0.80, 0.01, 0.88, 0.3}),
                         [](const auto& test_info) { return std::string(to_string(test_info.param.scene)); });

}  // namespace
}  // namespace planemap
