// TUM trajectory files: write then read, and every malformed line refused with its file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include "planemap/error.hpp"
#include "planemap/poses.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

std::vector<Eigen::Isometry3d> sample_poses() {
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 5; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.3 * i - 0.7, Eigen::Vector3d(1.0, -0.5, 2.0 + i).normalized()).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(1.5 * i, -2.25 + i, 1e3 + 0.125 * i);
    poses.push_back(pose);
  }
  return poses;
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file) << text;
}

// The InputError message read_tum_poses gives for @p text.
std::string error_for(const test::ScratchDir& dir, const std::string& text) {
  const auto file = dir / "bad.txt";
  write_text(file, text);
  try {
    (void)read_tum_poses(file);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    return e.what();
  }
  ADD_FAILURE() << "no InputError for: " << text;
  return {};
}

TEST(TumPoses, RoundTrip) {
  test::ScratchDir dir;
  const auto poses = sample_poses();
  const std::vector<double> timestamps{1305031102.175304, 1305031102.211214, 1305031102.243211, 1305031102.275326, 1305031102.311267};
  write_tum_poses(dir / "t.txt", poses, timestamps);
  const TumTrajectory back = read_tum_poses(dir / "t.txt");
  ASSERT_EQ(back.poses.size(), poses.size());
  ASSERT_EQ(back.timestamps.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR(back.timestamps[i], timestamps[i], 1e-9) << i;
    EXPECT_TRUE(back.poses[i].matrix().isApprox(poses[i].matrix(), 1e-10)) << i << "\n" << back.poses[i].matrix();
  }
}

TEST(TumPoses, LineLayoutIsTimestampTranslationQuaternionXyzw) {
  test::ScratchDir dir;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(1, 2, 3);
  write_tum_poses(dir / "t.txt", {pose}, {0.5});
  std::ifstream in(dir / "t.txt");
  double v[8];
  for (double& value : v) ASSERT_TRUE(in >> value);
  EXPECT_EQ(v[0], 0.5);
  EXPECT_EQ(v[1], 1.0);
  EXPECT_EQ(v[3], 3.0);
  EXPECT_NEAR(v[4], 0.0, 1e-12);                   // qx
  EXPECT_NEAR(v[6], std::sqrt(0.5), 1e-12);        // qz
  EXPECT_NEAR(v[7], std::sqrt(0.5), 1e-12);        // qw last
}

TEST(TumPoses, CommentsAndBlankLinesAreSkipped) {
  test::ScratchDir dir;
  write_text(dir / "t.txt", "# timestamp tx ty tz qx qy qz qw\n\n  # indented comment\n1.0 1 2 3 0 0 0 1\n\n2.0 4 5 6 0 0 0 1\n");
  const TumTrajectory trajectory = read_tum_poses(dir / "t.txt");
  ASSERT_EQ(trajectory.poses.size(), 2U);
  EXPECT_EQ(trajectory.timestamps[1], 2.0);
  EXPECT_EQ(trajectory.poses[1].translation(), Eigen::Vector3d(4, 5, 6));
}

TEST(TumPoses, MalformedLinesNameFileAndLine) {
  test::ScratchDir dir;
  EXPECT_NE(error_for(dir, "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n").find("line 2: expected 8 numbers"), std::string::npos);
  EXPECT_NE(error_for(dir, "# c\n1 0 0 0 0 0 0 1 9\n").find("line 2: expected 8 numbers"), std::string::npos);
  EXPECT_NE(error_for(dir, "1 0 0 x 0 0 0 1\n").find("line 1: expected 8 numbers"), std::string::npos);
  EXPECT_NE(error_for(dir, "1 0 0 0 0 0 0 2\n").find("line 1: the quaternion"), std::string::npos);
  EXPECT_NE(error_for(dir, "1 0 0 0 0 0 0 0\n").find("norm 0.0"), std::string::npos);
  EXPECT_NE(error_for(dir, "1 0 0 1e400 0 0 0 1\n").find("line 1:"), std::string::npos);
  EXPECT_NE(error_for(dir, "1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n3 nan 0 0 0 0 0 1\n").find("bad.txt: line 3:"), std::string::npos);
}

TEST(TumPoses, MissingFileAndBadWritesThrow) {
  test::ScratchDir dir;
  EXPECT_THROW((void)read_tum_poses(dir / "absent.txt"), InputError);
  EXPECT_THROW(write_tum_poses(dir / "t.txt", sample_poses(), {1.0}), InvalidArgument);
  EXPECT_THROW(write_tum_poses(dir / "t.txt", {Eigen::Isometry3d::Identity()}, {std::nan("")}), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir / "t.txt"));
  EXPECT_THROW(write_tum_poses(dir / "no_dir" / "t.txt", sample_poses(), std::vector<double>(5, 0.0)), OutputError);
}

}  // namespace
}  // namespace planemap
