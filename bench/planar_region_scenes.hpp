#pragma once
// Scans and filters shared by the planar-region benchmarks (bench/planar_region_bench.cpp) and the
// PCL peer (bench/peers/): the same simulated head-LIDAR sweeps, the same terrain box as
// tests/evaluation/scene_accuracy_test.cpp, and the pipeline's own filters, so that planemap and the
// peer see exactly the same points.

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planemap/filters.hpp"
#include "planemap/planar_region_pipeline.hpp"
#include "planemap/point_cloud.hpp"
#include "planemap/simulate.hpp"

namespace planemap_bench {

// The bounding box filter around everything but the ground (face 0), 0.5 m margin: as the demo and
// tests/evaluation/scene_accuracy_test.cpp do.
inline planemap::BoxFilterConfig terrain_box(const planemap::GroundTruth& truth) {
  const Eigen::AlignedBox3d terrain = truth.terrain_bounds(0.5);
  planemap::BoxFilterConfig box;
  box.min_corner = terrain.min();
  box.max_corner = terrain.max();
  return box;
}

// What PlanarRegionPipeline::update keeps of a cloud before the map (its step 1).
inline std::vector<std::size_t> pipeline_filter_indices(const planemap::PointCloud& cloud,
                                                        const planemap::PlanarRegionConfig& config) {
  return planemap::planar_region_filter_indices(cloud, config);
}

// The points a peer segments: the filtered points (world frame, identity T_map_cloud) that are map
// hits, i.e. within config.map.max_range of the sensor (farther ones only cut free-space rays in our
// map). @p kept_out receives their input indices.
inline std::vector<Eigen::Vector3f> peer_points(const planemap::PointCloud& cloud, const planemap::PlanarRegionConfig& config,
                                                std::vector<std::size_t>* kept_out = nullptr) {
  const Eigen::Vector3d sensor = cloud.sensor_pose.translation();
  std::vector<Eigen::Vector3f> points;
  if (kept_out) kept_out->clear();
  for (const std::size_t i : pipeline_filter_indices(cloud, config)) {
    const Eigen::Vector3d p = cloud.world_point(i);
    if ((p - (cloud.origin + sensor)).norm() > config.map.max_range) continue;
    points.push_back(p.cast<float>());
    if (kept_out) kept_out->push_back(i);
  }
  return points;
}

// One head-LIDAR scan setup: the simulation and the pipeline configuration used on it.
struct SceneScans {
  std::string name;                 // benchmark suffix
  std::string description;          // printed at startup
  planemap::Simulation simulation;
  planemap::PlanarRegionConfig config;
};

// The speed scans. "head_120k": the default scene (stairs + cinder blocks) seen by the standing head
// LIDAR, 1 cm range noise, flying points and dropouts at their defaults, one sweep of 1081 x 187
// rays (the sensor's 1081-column lines, 187 lines instead of 120 over the same field of view, i.e. a
// slower spindle): 120,299 returns, the 120k-point scan; no bounding box (the whole scan
// within the map's 10 m range), flying-point filter on. "demo_box": the demo's sweep, 1081 x 120 rays
// (77k returns), cropped to the terrain box (~16k points). @p num_scans interleaved sweeps from the
// same pose (the incremental benchmarks use 4).
inline SceneScans speed_scans(const std::string& which, int num_scans) {
  SceneScans s;
  planemap::SimulationConfig sim;
  sim.scene = planemap::SceneKind::kDefault;
  sim.range_noise_sigma = 0.01;
  sim.num_scans = num_scans;
  if (which == "head_120k") {
    sim.height = 187;
    s.description = "default scene, head LIDAR 1081 x 187 rays, 1 cm noise, no bounding box";
  } else {
    s.description = "default scene, head LIDAR 1081 x 120 rays, 1 cm noise, terrain box (the demo)";
  }
  s.name = which;
  s.simulation = planemap::simulate(sim);
  if (which != "head_120k") {
    s.config.use_box_filter = true;
    s.config.box = terrain_box(s.simulation.truth);
  }
  return s;
}

}  // namespace planemap_bench
