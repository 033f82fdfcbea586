// planemap evaluate: scores a regions document and its per-point labels against the ground truth of
// a simulation written by `planemap simulate` (the planar-regions issue's accuracy figures), the
// same way for planemap's own output and for a peer's output in the regions contract.

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"
#include "planemap/evaluation.hpp"
#include "planemap/regions.hpp"
#include "planemap/simulate.hpp"

namespace planemap::cli {
namespace {

struct EvaluateOptions {
  std::filesystem::path simulation, regions, labels, json;
  std::vector<double> observed_box;  ///< xmin ymin zmin xmax ymax zmax, or empty.
  RegionEvaluationSettings settings;
};

// Where the pipeline was asked to map: --observed-box, else the --config file's bounding-box filter
// (so that `planemap --config F regions` and `planemap --config F evaluate` agree), else everywhere.
Eigen::AlignedBox3d observed_region(const EvaluateOptions& options, const PlanarRegionConfig& regions) {
  if (!options.observed_box.empty()) {
    const Eigen::Vector3d min(options.observed_box[0], options.observed_box[1], options.observed_box[2]);
    const Eigen::Vector3d max(options.observed_box[3], options.observed_box[4], options.observed_box[5]);
    if (!min.allFinite() || !max.allFinite() || (min.array() > max.array()).any()) {
      throw InvalidArgument("evaluate: --observed-box needs finite corners with min <= max on every axis");
    }
    return {min, max};
  }
  if (regions.use_box_filter) return {regions.box.min_corner, regions.box.max_corner};
  return {};
}

nlohmann::ordered_json box_json(const Eigen::AlignedBox3d& box) {
  if (box.isEmpty()) return nullptr;
  return {{box.min().x(), box.min().y(), box.min().z()}, {box.max().x(), box.max().y(), box.max().z()}};
}

// Scans written in their sensor frame (--sensor-frame) are moved to the world frame, where the
// ground truth and the regions (computed with the poses) are.
void to_world_frame(Simulation& simulation) {
  if (!simulation.config.points_in_sensor_frame) return;
  for (auto& scan : simulation.scans) {
    PointCloud& cloud = scan.cloud;
    const Eigen::Matrix3f R = scan.T_world_sensor.rotation().cast<float>();
    for (auto& p : cloud.points) p = R * p;
    cloud.origin = scan.T_world_sensor * cloud.origin;
    cloud.sensor_pose = scan.T_world_sensor * cloud.sensor_pose;
  }
}

nlohmann::ordered_json to_json(const EvaluateOptions& options, const Simulation& simulation, const RegionEvaluation& e) {
  const RegionEvaluationSettings& s = options.settings;
  nlohmann::ordered_json out;
  out["format"] = "planemap.evaluation/1";
  out["simulation"] = options.simulation.string();
  out["regions"] = options.regions.string();
  out["labels"] = options.labels.string();
  out["scene"] = std::string(to_string(simulation.config.scene));
  out["sensor"] = std::string(to_string(simulation.config.sensor));
  out["scans"] = simulation.scans.size();
  out["settings"] = {{"sample_spacing", s.sample_spacing},     {"max_face_distance", s.max_face_distance},
                     {"outline_tolerance", s.outline_tolerance}, {"ground_id", s.ground_id},
                     {"min_face_points", s.min_face_points},     {"min_majority", s.min_majority},
                     {"joined_face_angle_deg", s.joined_face_angle_deg}, {"joined_face_distance", s.joined_face_distance},
                     {"observed_region", box_json(s.observed_region)}};
  out["num_regions"] = e.num_regions;
  out["polygon_area"] = e.polygon_area;
  out["off_ground_area"] = e.off_ground_area;
  out["off_ground_on_true_face"] = e.off_ground_on_true_face;
  out["over_nothing"] = e.over_nothing;
  out["mean_steppable_coverage"] = e.mean_steppable_coverage;
  out["scored_steppable_faces"] = e.scored_steppable_faces;
  out["median_normal_error_deg"] = e.median_normal_error_deg;
  out["regions_spanning_two_faces"] = e.regions_spanning_two_faces;
  out["regions_on_joined_faces"] = e.regions_on_joined_faces;
  out["faces_split"] = e.faces_split;
  out["faces"] = nlohmann::ordered_json::array();
  for (const FaceScore& face : e.faces) {
    const GroundTruthFace* truth = simulation.truth.find_face(face.face_id);
    out["faces"].push_back({{"id", face.face_id},
                            {"object", truth ? truth->object : std::string()},
                            {"observed_points", face.observed_points},
                            {"observed_area", face.observed_area},
                            {"coverage", face.coverage},
                            {"regions", face.regions}});
  }
  return out;
}

void print_text(const Simulation& simulation, std::size_t points, const RegionEvaluation& e) {
  char line[512];
  std::cout << "evaluation of " << e.num_regions << " regions on " << to_string(simulation.config.scene) << " ("
            << simulation.scans.size() << " scan(s), " << points << " points)\n";
  std::snprintf(line, sizeof(line),
                "  polygon area:               %.4f m^2 (off the ground %.4f m^2)\n"
                "  off-ground on a true face:  %.4f\n"
                "  over nothing:               %.4f\n"
                "  steppable coverage:         %.4f (mean over %d faces)\n"
                "  median normal error:        %.3f deg\n"
                "  regions spanning two faces: %d (and %d on two faces of one surface)\n"
                "  faces split:                %d\n",
                e.polygon_area, e.off_ground_area, e.off_ground_on_true_face, e.over_nothing, e.mean_steppable_coverage,
                e.scored_steppable_faces, e.median_normal_error_deg, e.regions_spanning_two_faces, e.regions_on_joined_faces, e.faces_split);
  std::cout << line;
  for (const FaceScore& face : e.faces) {
    const GroundTruthFace* truth = simulation.truth.find_face(face.face_id);
    std::snprintf(line, sizeof(line), "    %-24s %7zu points, %.4f m^2 observed, coverage %.4f, %d region(s)\n",
                  (truth ? truth->object : std::to_string(face.face_id)).c_str(), face.observed_points,
                  face.observed_area, face.coverage, face.regions);
    std::cout << line;
  }
}

}  // namespace

void add_evaluate_command(CLI::App& app, Context& context) {
  auto* command = app.add_subcommand("evaluate", "Score regions and labels against a simulation's ground truth");
  static EvaluateOptions options;
  RegionEvaluationSettings& s = options.settings;
  command->add_option("SIMULATION_DIR", options.simulation, "Directory written by `planemap simulate`")->required();
  command->add_option("--regions", options.regions, "Regions JSON (planemap.regions/1), world frame")->required();
  command->add_option("--labels", options.labels,
                      "int32 region id per point of all the simulation's scans, concatenated in its order "
                      "(what `planemap regions sim/scan_*.pcd --labels-out` writes)")
      ->required();
  command->add_option("--json", options.json, "Also write the figures as JSON (planemap.evaluation/1)");
  command->add_option("--sample-spacing", s.sample_spacing, "Grid step of the area samples [m]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_option("--max-face-distance", s.max_face_distance, "A sample is on a face within this of its plane [m]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_option("--outline-tolerance", s.outline_tolerance, "... and within this of its outline [m]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command->add_option("--ground-id", s.ground_id, "Ground-truth id of the ground face (excluded off the ground)")
      ->capture_default_str();
  command->add_option("--min-face-points", s.min_face_points, "Faces with fewer observed points are not scored")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command->add_option("--observed-box", options.observed_box,
                      "Where the pipeline was asked to map: only face points inside count as observed "
                      "(default: the --config file's bounding box when use_box_filter is on, else everywhere)")
      ->expected(6)
      ->type_name("XMIN YMIN ZMIN XMAX YMAX ZMAX");
  command->add_option("--min-majority", s.min_majority, "A region spans two faces when its top face holds less")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  command->footer(
      "Examples:\n"
      "  planemap simulate stairs --noise 0.01 --num-scans 4 -o sim/stairs\n"
      "  planemap regions sim/stairs/scan_*.pcd -o stairs.json --labels-out stairs.bin\n"
      "  planemap evaluate sim/stairs --regions stairs.json --labels stairs.bin --json stairs-eval.json\n"
      "  planemap --config terrain.yaml evaluate sim/stairs --regions stairs.json --labels stairs.bin"
      "   # observed = its box");
  command->callback([&context] {
    options.settings.observed_region = observed_region(options, context.config.regions);
    Simulation simulation = read_simulation(options.simulation);
    RegionsDocument regions = read_regions(options.regions);
    // The file rounds normals to 6 decimals, so |n| is 1 to ~1e-6; near 0.5 deg that alone moves a
    // normal error by ~0.002 deg. Unit normals again give the figures of the in-memory result.
    for (auto& region : regions.regions) {
      if (region.normal.norm() > 0.0) region.normal.normalize();
    }
    const std::vector<std::int32_t> labels = read_labels(options.labels);
    std::size_t points = 0;
    for (const auto& scan : simulation.scans) points += scan.cloud.size();
    if (labels.size() != points) {
      throw InputError(options.labels, std::to_string(labels.size()) + " labels, but the " +
                                           std::to_string(simulation.scans.size()) + " scan(s) of " +
                                           options.simulation.string() + " have " + std::to_string(points) +
                                           " points in all (one label per point of every scan, in order)");
    }
    to_world_frame(simulation);
    std::vector<PointCloud> clouds;
    clouds.reserve(simulation.scans.size());
    for (auto& scan : simulation.scans) clouds.push_back(std::move(scan.cloud));
    const RegionEvaluation evaluation = evaluate_regions(regions, clouds, labels, simulation.truth, options.settings);
    if (!options.json.empty()) {
      write_text_file_atomically(options.json, to_json(options, simulation, evaluation).dump(1) + "\n");
    }
    if (!context.quiet) print_text(simulation, points, evaluation);
  });
}

}  // namespace planemap::cli
