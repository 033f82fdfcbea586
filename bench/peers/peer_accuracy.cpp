// Accuracy of the PCL peer next to planemap on the simulated scenes of
// tests/evaluation/scene_accuracy_test.cpp: stairs, cinder, stones, mixed; 4 interleaved sweeps of
// the standing head LIDAR, 1 cm range noise, flying points and dropouts at their defaults, the same
// terrain box; everything scored by planemap::evaluate_regions with the test's settings. One line per
// scene and method, in the test's format.
//
//   planemap_peer_accuracy                       # planemap, PCL tutorial, PCL tuned, PCL tuned + VoxelGrid 2 cm
//   planemap_peer_accuracy --scene cinder --only-pcl --smoothness 5 --curvature 1 --min-cluster 200 --voxel 0
//       (one custom PCL setting, starting from the tuned one, instead of the three fixed ones: for tuning)
//
// planemap runs exactly as in the test (one pipeline, update per sweep, labels of each update
// concatenated). PCL is not incremental: it segments the 4 filtered sweeps together (the same points
// the pipeline keeps: finite, in the terrain box, not flying, within the map's 10 m range), once.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "peers/pcl_planar_regions.hpp"
#include "planar_region_scenes.hpp"
#include "planemap/evaluation.hpp"
#include "planemap/planar_region_pipeline.hpp"

namespace {

using namespace planemap;
using planemap_bench::PclPeerSettings;

void print_line(const std::string& method, SceneKind scene, const RegionEvaluation& e, double ms) {
  std::cout << method << " " << to_string(scene) << ": " << e.num_regions << " regions, off-ground on true face "
            << e.off_ground_on_true_face << ", over nothing " << e.over_nothing << ", steppable coverage "
            << e.mean_steppable_coverage << " over " << e.scored_steppable_faces << " faces, median normal error "
            << e.median_normal_error_deg << " deg, spanning " << e.regions_spanning_two_faces << " (+" << e.regions_on_joined_faces
            << " on one surface), split " << e.faces_split
            << "  (" << static_cast<int>(ms) << " ms)\n";
}

// As scene_accuracy_test: 2 cm area samples, and only face points inside the pipeline's bounding box
// count as observed.
RegionEvaluationSettings test_settings(const PlanarRegionConfig& config) {
  RegionEvaluationSettings settings;
  settings.sample_spacing = 0.02;
  settings.observed_region = Eigen::AlignedBox3d(config.box.min_corner, config.box.max_corner);
  return settings;
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void run_planemap(SceneKind scene, const Simulation& sim, const PlanarRegionConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  PlanarRegionPipeline pipeline(config);
  std::vector<PointCloud> clouds;
  for (const auto& scan : sim.scans) clouds.push_back(scan.cloud);
  const PlanarRegionSequenceResult run = update_sequence(pipeline, clouds);
  const double ms = ms_since(start);
  print_line("planemap", scene, evaluate_regions(run.last.document, clouds, run.labels, sim.truth, test_settings(config)), ms);
}

void run_pcl(const std::string& method, SceneKind scene, const Simulation& sim, const PlanarRegionConfig& config,
             const PclPeerSettings& settings) {
  std::vector<PointCloud> clouds;
  std::vector<Eigen::Vector3f> points;
  std::vector<std::size_t> global_index;  // index of each peer point in the concatenated clouds
  std::size_t offset = 0;
  for (const auto& scan : sim.scans) {
    std::vector<std::size_t> kept;
    const auto scan_points = planemap_bench::peer_points(scan.cloud, config, &kept);
    points.insert(points.end(), scan_points.begin(), scan_points.end());
    for (const std::size_t i : kept) global_index.push_back(offset + i);
    offset += scan.cloud.size();
    clouds.push_back(scan.cloud);
  }
  const Eigen::Vector3d viewpoint = sim.scans.front().cloud.origin + sim.scans.front().cloud.sensor_pose.translation();
  const auto start = std::chrono::steady_clock::now();
  const planemap_bench::PclPeerResult result = planemap_bench::pcl_planar_regions(points, viewpoint, settings);
  const double ms = ms_since(start);
  std::vector<std::int32_t> labels(offset, -1);
  for (std::size_t k = 0; k < points.size(); ++k) labels[global_index[k]] = result.labels[k];
  print_line(method, scene, evaluate_regions(result.document, clouds, labels, sim.truth, test_settings(config)), ms);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<SceneKind> scenes = {SceneKind::kStairs, SceneKind::kCinder, SceneKind::kStones, SceneKind::kMixed};
  std::optional<PclPeerSettings> custom;
  bool only_pcl = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "planemap_peer_accuracy: " << arg << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    const auto tuned = [&]() -> PclPeerSettings& {
      if (!custom) custom = planemap_bench::pcl_tuned_settings();
      return *custom;
    };
    if (arg == "--scene") {
      scenes = {scene_from_string(value())};
    } else if (arg == "--only-pcl") {
      only_pcl = true;
    } else if (arg == "--smoothness") {
      tuned().smoothness_deg = std::stod(value());
    } else if (arg == "--curvature") {
      tuned().curvature = std::stod(value());
    } else if (arg == "--k") {
      tuned().normal_k = std::stoi(value());
    } else if (arg == "--neighbours") {
      tuned().neighbours = std::stoi(value());
    } else if (arg == "--min-cluster") {
      tuned().min_cluster_size = std::stoi(value());
    } else if (arg == "--voxel") {
      tuned().voxel_leaf = std::stod(value());
    } else if (arg == "--plane-distance") {
      tuned().plane_distance = std::stod(value());
    } else {
      std::cerr << "usage: planemap_peer_accuracy [--scene NAME] [--only-pcl] [--smoothness DEG] [--curvature C] [--k K]\n"
                   "       [--neighbours N] [--min-cluster N] [--voxel LEAF_M] [--plane-distance M]\n";
      return arg == "--help" ? 0 : 2;
    }
  }
  std::vector<std::pair<std::string, PclPeerSettings>> methods;
  if (custom) {
    methods.emplace_back("PCL-custom", *custom);
  } else {
    methods = {{"PCL-tutorial", planemap_bench::pcl_tutorial_settings()},
               {"PCL-tuned", planemap_bench::pcl_tuned_settings()},
               {"PCL-tuned-voxel2cm", planemap_bench::pcl_tuned_voxel_settings()}};
  }
  for (const auto& [name, settings] : methods) std::cout << name << ": " << settings.describe() << "\n";
  for (const SceneKind scene : scenes) {
    SimulationConfig simulation;
    simulation.scene = scene;
    simulation.range_noise_sigma = 0.01;
    simulation.num_scans = 4;
    const Simulation sim = simulate(simulation);
    PlanarRegionConfig config;
    config.use_box_filter = true;
    config.box = planemap_bench::terrain_box(sim.truth);
    if (!only_pcl) run_planemap(scene, sim, config);
    for (const auto& [name, settings] : methods) run_pcl(name, scene, sim, config, settings);
  }
  return 0;
}
