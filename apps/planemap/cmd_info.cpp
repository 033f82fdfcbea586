#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "planemap/io.hpp"

namespace planemap::cli {
namespace {

std::string format_vector(const Eigen::Vector3d& v) {
  char text[128];
  std::snprintf(text, sizeof(text), "%.3f %.3f %.3f", v.x(), v.y(), v.z());
  return text;
}

nlohmann::ordered_json vector_json(const Eigen::Vector3d& v) { return nlohmann::ordered_json::array({v.x(), v.y(), v.z()}); }

nlohmann::ordered_json describe(const std::filesystem::path& file) {
  const CloudFileInfo file_info = read_cloud_file_info(file);
  const PointCloud cloud = read_cloud(file);
  const Bounds bounds = compute_bounds(cloud);
  const Eigen::Quaterniond q(cloud.sensor_pose.rotation());
  nlohmann::ordered_json info;
  info["file"] = file.string();
  info["format"] = file_info.format;
  info["fields"] = file_info.fields;
  info["points"] = cloud.size();
  info["organized"] = cloud.is_organized();
  info["width"] = cloud.width;
  info["height"] = cloud.height;
  info["nan_points"] = cloud.size() - cloud.count_finite();
  info["origin"] = vector_json(cloud.origin);
  if (bounds.valid()) {
    const Eigen::Vector3d min = cloud.origin + bounds.min.cast<double>(), max = cloud.origin + bounds.max.cast<double>();
    info["bounds_min"] = vector_json(min);
    info["bounds_max"] = vector_json(max);
  }
  const Eigen::Vector3d t = cloud.sensor_pose.translation();
  info["sensor_pose"] = nlohmann::ordered_json::array({t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()});
  return info;
}

void print_text(const nlohmann::ordered_json& info) {
  std::cout << info["file"].get<std::string>() << "\n"
            << "  format:      " << info["format"].get<std::string>() << "\n"
            << "  fields:      " << info["fields"].get<std::string>() << "\n"
            << "  points:      " << info["points"] << " (" << info["nan_points"] << " NaN)\n"
            << "  organized:   "
            << (info["organized"].get<bool>() ? info["width"].dump() + " x " + info["height"].dump() : std::string("no"))
            << "\n";
  if (info.contains("bounds_min")) {
    const auto v = [](const nlohmann::ordered_json& a) { return format_vector({a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}); };
    std::cout << "  bounds:      [" << v(info["bounds_min"]) << "] .. [" << v(info["bounds_max"]) << "] m\n";
  } else {
    std::cout << "  bounds:      none (no finite point)\n";
  }
  const auto& pose = info["sensor_pose"];
  std::cout << "  sensor pose: t = [" << format_vector({pose[0].get<double>(), pose[1].get<double>(), pose[2].get<double>()}) << "], q(wxyz) = ["
            << pose[3].get<double>() << " " << pose[4].get<double>() << " " << pose[5].get<double>() << " "
            << pose[6].get<double>() << "]\n";
}

}  // namespace

void add_info_command(CLI::App& app, Context& context) {
  auto* command = app.add_subcommand("info", "Describe point-cloud files: format, fields, size, bounds, sensor pose");
  static std::vector<std::filesystem::path> files;
  static bool json = false;
  command->add_option("FILE", files, "PCD, PLY, KITTI .bin, XYZ/CSV or LAS files")->required();
  command->add_flag("--json", json, "One JSON object per line instead of text");
  command->footer(
      "Examples:\n"
      "  planemap info ../shared/data/kinect/test0.pcd\n"
      "  planemap info --json sim/stairs/scan_000000.pcd");
  command->callback([&context] {
    for (const auto& file : files) {
      const auto info = describe(file);
      if (context.quiet) continue;
      if (json) std::cout << info.dump() << "\n";
      else print_text(info);
    }
  });
}

}  // namespace planemap::cli
