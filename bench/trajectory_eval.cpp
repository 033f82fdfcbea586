// Scores an estimated trajectory against ground truth with planemap::evaluate_trajectory, for the
// odometry peer scripts (bench/peers/run_odometry_peers.sh):
//
//   planemap_evaluate_trajectory GROUND_TRUTH ESTIMATE [--lengths auto|kitti|L1,L2,...]
//
// Both files are KITTI poses (one row-major 3x4 T_world_sensor per line, one line per frame). Segment
// lengths: kitti = 100, 200, ..., 800 m; L1,L2,... = those [m]; auto (the default) = kitti when the
// ground-truth path is longer than 800 m, else segment_lengths_for_path() (10 %, 20 %, ..., 80 % of
// the path). Prints one JSON object: the lengths used, the KITTI errors (total and per length), RPE
// and ATE. Exit codes as the planemap tool: 2 usage, 3 bad input.

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "planemap/error.hpp"
#include "planemap/poses.hpp"
#include "planemap/trajectory_evaluation.hpp"

namespace {

std::vector<double> parse_lengths(const std::string& text, const std::vector<Eigen::Isometry3d>& ground_truth) {
  if (text == "kitti") return planemap::TrajectoryEvaluationSettings{}.segment_lengths;
  if (text == "auto") {
    const double path = planemap::trajectory_length(ground_truth);
    return path > 800.0 ? planemap::TrajectoryEvaluationSettings{}.segment_lengths : planemap::segment_lengths_for_path(path);
  }
  std::vector<double> lengths;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    std::size_t used = 0;
    try {
      lengths.push_back(std::stod(item, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) throw planemap::InvalidArgument("--lengths: '" + item + "' is not a number");
  }
  return lengths;
}

void print_json(const planemap::TrajectoryEvaluation& r) {
  std::cout.precision(6);
  std::cout << "{\"path_length_m\": " << r.path_length << ", \"num_segments\": " << r.num_segments
            << ", \"translation_error_percent\": " << r.translation_error_percent
            << ", \"rotation_error_deg_per_m\": " << r.rotation_error_deg_per_m
            << ", \"rpe_translation_rmse_m\": " << r.rpe_translation_rmse
            << ", \"rpe_rotation_rmse_deg\": " << r.rpe_rotation_rmse_deg << ", \"ate_rmse_m\": " << r.ate_rmse
            << ", \"per_length\": [";
  for (std::size_t i = 0; i < r.per_length.size(); ++i) {
    const auto& l = r.per_length[i];
    std::cout << (i ? ", " : "") << "{\"length_m\": " << l.length << ", \"segments\": " << l.segments
              << ", \"translation_error_percent\": " << l.translation_error_percent
              << ", \"rotation_error_deg_per_m\": " << l.rotation_error_deg_per_m << "}";
  }
  std::cout << "]}\n";
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (!(argc == 3 || (argc == 5 && std::string(argv[3]) == "--lengths"))) {
      throw planemap::InvalidArgument("usage: planemap_evaluate_trajectory GROUND_TRUTH ESTIMATE [--lengths auto|kitti|L1,L2,...]");
    }
    const auto ground_truth = planemap::read_kitti_poses(argv[1]);
    const auto estimate = planemap::read_kitti_poses(argv[2]);
    planemap::TrajectoryEvaluationSettings settings;
    settings.segment_lengths = parse_lengths(argc == 5 ? argv[4] : "auto", ground_truth);
    print_json(planemap::evaluate_trajectory(ground_truth, estimate, settings));
  } catch (const planemap::InvalidArgument& e) {
    std::cerr << "planemap_evaluate_trajectory: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "planemap_evaluate_trajectory: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
