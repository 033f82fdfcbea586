#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/poses.hpp"
#include "planemap/viewer.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

PointCloud square_cloud(std::size_t n) {
  PointCloud cloud;
  for (std::size_t i = 0; i < n; ++i) cloud.points.emplace_back(static_cast<float>(i), 0.0f, 0.0f);
  cloud.set_unorganized();
  return cloud;
}

RegionsDocument one_region() {
  RegionsDocument document;
  PlanarRegion region;
  region.id = 3;
  region.area = 1.0;
  region.boundary = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  region.convex_polygons = {region.boundary};
  document.regions.push_back(region);
  return document;
}

TEST(ViewerInputKind, DecidedByExtensionAndContent) {
  test::ScratchDir dir;
  write_text(dir / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  write_text(dir / "points.txt", "1 2 3\n4 5 6\n");
  write_text(dir / "mesh.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                               "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  write_cloud(dir / "cloud.ply", square_cloud(3));
  for (const char* name : {"r.json", "labels.bin", "a.labels", "scan.bin", "m.obj", "s.pcd"}) write_text(dir / name, "");
  EXPECT_EQ(viewer_input_kind(dir / "poses.txt"), ViewerInputKind::kPoses);
  EXPECT_EQ(viewer_input_kind(dir / "points.txt"), ViewerInputKind::kCloud);
  EXPECT_EQ(viewer_input_kind(dir / "mesh.ply"), ViewerInputKind::kMesh);
  EXPECT_EQ(viewer_input_kind(dir / "cloud.ply"), ViewerInputKind::kCloud);
  EXPECT_EQ(viewer_input_kind(dir / "r.json"), ViewerInputKind::kRegions);
  EXPECT_EQ(viewer_input_kind(dir / "labels.bin"), ViewerInputKind::kLabels);
  EXPECT_EQ(viewer_input_kind(dir / "a.labels"), ViewerInputKind::kLabels);
  EXPECT_EQ(viewer_input_kind(dir / "scan.bin"), ViewerInputKind::kCloud);
  EXPECT_EQ(viewer_input_kind(dir / "m.obj"), ViewerInputKind::kMesh);
  EXPECT_EQ(viewer_input_kind(dir / "s.pcd"), ViewerInputKind::kCloud);
  EXPECT_THROW((void)viewer_input_kind(dir / "missing.pcd"), InputError);
  write_text(dir / "x.doc", "");
  EXPECT_THROW((void)viewer_input_kind(dir / "x.doc"), InputError);
}

TEST(ViewerMesh, ReadsObjAndPlyFaces) {
  test::ScratchDir dir;
  write_text(dir / "quad.obj", "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1 2/2 3/3 4/4\nf -4 -3 -2\n");
  const ViewerMesh obj = read_viewer_mesh(dir / "quad.obj");
  EXPECT_EQ(obj.vertices.size(), 4u);
  EXPECT_EQ(obj.triangles.size(), 3u);  // the quad fanned, and one triangle
  write_text(dir / "bad.obj", "v 0 0 0\nf 1 2 3\n");
  EXPECT_THROW((void)read_viewer_mesh(dir / "bad.obj"), InputError);

  // Binary big-endian PLY with colours.
  std::string ply = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  auto put_float = [&ply](float v) { std::uint32_t b; std::memcpy(&b, &v, 4); for (int s = 24; s >= 0; s -= 8) ply += static_cast<char>((b >> s) & 0xff); };
  for (int i = 0; i < 3; ++i) {
    put_float(static_cast<float>(i)); put_float(2.0f); put_float(-1.0f);
    ply += static_cast<char>(10 * i); ply += static_cast<char>(200); ply += static_cast<char>(0);
  }
  ply += static_cast<char>(3);
  for (int i = 0; i < 3; ++i) ply += std::string({0, 0, 0, static_cast<char>(i)});
  write_text(dir / "tri.ply", ply);
  const ViewerMesh mesh = read_viewer_mesh(dir / "tri.ply");
  ASSERT_EQ(mesh.vertices.size(), 3u);
  EXPECT_FLOAT_EQ(mesh.vertices[2].x(), 2.0f);
  EXPECT_FLOAT_EQ(mesh.vertices[2].z(), -1.0f);
  ASSERT_EQ(mesh.colors.size(), 3u);
  EXPECT_EQ(mesh.colors[1][0], 10);
  ASSERT_EQ(mesh.triangles.size(), 1u);
  EXPECT_EQ(mesh.triangles[0][2], 2u);
}

TEST(ViewerScene, LabelsMatchCloudsBySize) {
  test::ScratchDir dir;
  PointCloud a = square_cloud(4), b = square_cloud(6);
  a.points[1].x() = std::numeric_limits<float>::quiet_NaN();  // dropped, but counted by the labels
  write_cloud(dir / "a.pcd", a);
  write_cloud(dir / "b.pcd", b);
  write_labels(dir / "all.labels", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
  write_regions(dir / "r.json", one_region());
  const ViewerScene all = load_viewer_scene({dir / "r.json", dir / "a.pcd", dir / "b.pcd", dir / "all.labels"});
  ASSERT_EQ(all.clouds.size(), 2u);
  EXPECT_EQ(all.clouds[0].points.size(), 3u);
  EXPECT_EQ(all.clouds[0].regions, (std::vector<std::int32_t>{0, 2, 3}));
  EXPECT_EQ(all.clouds[1].regions, (std::vector<std::int32_t>{4, 5, 6, 7, 8, 9}));

  write_labels(dir / "b.label", {1, 1, 1, 1, 1, 1});
  const ViewerScene one = load_viewer_scene({dir / "a.pcd", dir / "b.pcd", dir / "b.label"});
  EXPECT_TRUE(one.clouds[0].regions.empty());
  EXPECT_EQ(one.clouds[1].regions.size(), 6u);

  write_labels(dir / "odd.labels", {1, 2, 3});
  try {
    (void)load_viewer_scene({dir / "a.pcd", dir / "odd.labels"});
    FAIL() << "a labels file that fits no cloud must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("odd.labels: 3 labels fit no"), std::string::npos) << e.what();
  }
}

TEST(ViewerScene, JsonIsCompactAndHtmlEmbedsIt) {
  ViewerScene scene;
  PointCloud cloud = square_cloud(5);
  cloud.origin = {500000.0, 4000000.0, 10.0};  // UTM: coordinates stay relative to the origin
  add_viewer_cloud(scene, cloud, "utm.pcd", {3, 3, -1, 3, 3});
  scene.regions.push_back({"a</script>.json", one_region()});
  const nlohmann::json json = nlohmann::json::parse(viewer_scene_json(scene));
  EXPECT_EQ(json["format"], "planemap.viewer/1");
  EXPECT_DOUBLE_EQ(json["origin"][0].get<double>(), 500000.0);
  EXPECT_TRUE(json["clouds"][0]["positions"].is_string());           // base64, not numbers
  EXPECT_EQ(json["clouds"][0]["positions"].get<std::string>().size(), 80u);  // 60 bytes
  EXPECT_EQ(json["clouds"][0]["count"], 5);
  EXPECT_TRUE(json["regions"][0]["regions"][0]["boundary"].is_string());
  if (!viewer_page_available()) GTEST_SKIP() << "this build has no viewer page (npm ci in viewer/)";
  const std::string html = viewer_html(viewer_scene_json(scene), "t<i>tle");
  EXPECT_NE(html.find("t&lt;i&gt;tle"), std::string::npos);
  EXPECT_EQ(html.find("a</script>"), std::string::npos);
  EXPECT_NE(html.find("a<\\/script>"), std::string::npos);
}

TEST(ViewerScene, ApplyPosesPlacesSensorFrameClouds) {
  test::ScratchDir dir;
  write_cloud(dir / "s.pcd", square_cloud(2));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0, 0, 5);
  write_kitti_poses(dir / "poses.txt", {pose});
  ViewerLoadOptions options;
  options.apply_poses = true;
  const ViewerScene scene = load_viewer_scene({dir / "s.pcd", dir / "poses.txt"}, options);
  ASSERT_EQ(scene.trajectories.size(), 1u);
  EXPECT_FLOAT_EQ(scene.clouds[0].points[1].z(), 5.0f);
  EXPECT_THROW((void)load_viewer_scene({dir / "s.pcd"}, options), InvalidArgument);
}

}  // namespace
}  // namespace planemap
