#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "planemap/poses.hpp"
#include "planemap/error.hpp"

namespace planemap::cli {

Progress::Progress(std::string label, std::size_t total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet), interactive_(::isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() {
  if (!quiet_ && total_ > 1) draw(true);
}

void Progress::advance(std::size_t steps) {
  done_ += steps;
  if (!quiet_ && interactive_) draw(false);
}

void Progress::draw(bool final_line) {
  constexpr int kWidth = 30;
  const double fraction = total_ == 0 ? 1.0 : static_cast<double>(done_) / static_cast<double>(total_);
  const int filled = static_cast<int>(fraction * kWidth);
  const double seconds = elapsed_ms(start_) / 1000.0;
  std::fprintf(stderr, "%s%s [%-*s] %zu/%zu %.1fs%s", interactive_ ? "\r" : "", label_.c_str(), kWidth,
               std::string(static_cast<std::size_t>(filled), '#').c_str(), done_, total_, seconds,
               final_line ? "\n" : "");
  std::fflush(stderr);
}

double elapsed_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void ensure_directory(const std::filesystem::path& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory)) {
    throw OutputError(directory.string() + ": cannot create output directory: " + ec.message());
  }
}

std::vector<Eigen::Isometry3d> read_poses_for_inputs(const std::filesystem::path& file, std::size_t inputs) {
  if (file.empty()) return {};
  std::vector<Eigen::Isometry3d> poses = read_kitti_poses(file);
  if (poses.size() != inputs) {
    throw InputError(file, std::to_string(poses.size()) + " poses for " + std::to_string(inputs) + " inputs");
  }
  return poses;
}

}  // namespace planemap::cli
