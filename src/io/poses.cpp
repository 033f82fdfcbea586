#include "planemap/poses.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <utility>

#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"

namespace planemap {
namespace {

bool skipped_line(const std::string& line) {
  const std::size_t first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == '#';
}

// "timestamp tx ty tz qx qy qz qw" -> timestamp and pose; @p where prefixes the messages.
std::pair<double, Eigen::Isometry3d> parse_tum_line(const std::filesystem::path& file, const std::string& line,
                                                    const std::string& where) {
  std::istringstream numbers(line);
  double v[8];
  int count = 0;
  for (double value = 0; count < 9 && numbers >> value; ++count) {
    if (count < 8) v[count] = value;
  }
  if (count != 8 || !(numbers >> std::ws).eof()) {
    throw InputError(file, where + "expected 8 numbers (timestamp tx ty tz qx qy qz qw)");
  }
  for (const double value : v) {
    if (!std::isfinite(value)) throw InputError(file, where + "non-finite value");
  }
  Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    throw InputError(file, where + "the quaternion (qx qy qz qw) has norm " + std::to_string(q.norm()) + ", not 1");
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
  return {v[0], pose};
}

}  // namespace

std::vector<Eigen::Isometry3d> read_kitti_poses(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open pose file");
  std::vector<Eigen::Isometry3d> poses;
  std::string line;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    std::istringstream numbers(line);
    Eigen::Matrix<double, 3, 4> m;
    int count = 0;
    for (double value = 0; count < 13 && numbers >> value; ++count) {
      if (count < 12) m(count / 4, count % 4) = value;
    }
    const std::string where = "line " + std::to_string(line_number) + ": ";
    if (count != 12 || !(numbers >> std::ws).eof()) throw InputError(file, where + "expected 12 numbers (a row-major 3x4 pose)");
    if (!m.allFinite()) throw InputError(file, where + "non-finite pose");
    const Eigen::Matrix3d rotation = m.leftCols<3>();
    if (!(rotation * rotation.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-3)) {
      throw InputError(file, where + "the rotation part is not orthonormal");
    }
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = rotation;
    pose.translation() = m.col(3);
    poses.push_back(pose);
  }
  return poses;
}

void write_kitti_poses(const std::filesystem::path& file, const std::vector<Eigen::Isometry3d>& poses) {
  std::ostringstream out;
  out.precision(12);
  for (const auto& pose : poses) {
    const Eigen::Matrix<double, 3, 4> m = pose.matrix().topRows<3>();
    for (int i = 0; i < 12; ++i) out << (i ? " " : "") << m(i / 4, i % 4);
    out << "\n";
  }
  write_text_file_atomically(file, out.str());
}

TumTrajectory read_tum_poses(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open pose file");
  TumTrajectory trajectory;
  std::string line;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    if (skipped_line(line)) continue;
    auto [timestamp, pose] = parse_tum_line(file, line, "line " + std::to_string(line_number) + ": ");
    trajectory.timestamps.push_back(timestamp);
    trajectory.poses.push_back(pose);
  }
  return trajectory;
}

void write_tum_poses(const std::filesystem::path& file, const std::vector<Eigen::Isometry3d>& poses,
                     const std::vector<double>& timestamps) {
  if (poses.size() != timestamps.size()) {
    throw InvalidArgument("write_tum_poses: " + std::to_string(poses.size()) + " poses but " +
                          std::to_string(timestamps.size()) + " timestamps");
  }
  std::ostringstream out;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!std::isfinite(timestamps[i]) || !poses[i].matrix().allFinite()) {
      throw InvalidArgument("write_tum_poses: pose " + std::to_string(i) + " or its timestamp is not finite");
    }
    const Eigen::Quaterniond q(poses[i].linear());
    const Eigen::Vector3d t = poses[i].translation();
    out << std::fixed << std::setprecision(9) << timestamps[i] << std::defaultfloat << std::setprecision(12);
    for (const double value : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) out << ' ' << value;
    out << '\n';
  }
  write_text_file_atomically(file, out.str());
}

}  // namespace planemap
