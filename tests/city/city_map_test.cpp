// The local and global city map (issue 4, step 4) on the simulated street and on KITTI.
//
// Facades: the street's facade faces are the strips of wall between the windows of each building,
// and the buildings of a row stand wall to wall on one facade line. As in street_test.cpp, coplanar
// facade faces (same rounded normal and offset) count as one facade wall: there are two, the north
// and the south row. A segment "spans two facades" when it holds points of two different walls.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>

#include "planemap/city_map.hpp"
#include "planemap/error.hpp"
#include "planemap/io.hpp"
#include "planemap/semantic_kitti.hpp"
#include "planemap/simulate.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }
bool is_true_ground(const GroundTruthFace& f) {
  return f.object == "road" || starts_with(f.object, "sidewalk") || starts_with(f.object, "kerb");
}
bool is_facade(const GroundTruthFace& f) { return f.object.find(" facade ") != std::string::npos; }
bool is_target(const GroundTruthFace& f) { return is_facade(f) || starts_with(f.object, "sidewalk"); }

// The wall a facade face belongs to: its rounded normal and offset.
std::string wall_of(const GroundTruthFace& f) {
  const auto r = [](double v) { return std::to_string(std::lround(v * 100.0)); };
  return r(f.normal.x()) + " " + r(f.normal.y()) + " " + r(f.normal.z()) + " " + r(f.offset);
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / kPi;
}

const PlanarRegion* find_region(const RegionsDocument& doc, std::int32_t id) {
  for (const auto& r : doc.regions)
    if (r.id == id) return &r;
  return nullptr;
}

Simulation street(bool trajectory, int scans, double step_m) {
  SimulationConfig config;
  config.scene = SceneKind::kStreet;
  config.sensor = SensorKind::kVelodyneHdl64;
  config.seed = 1;
  config.trajectory = trajectory;
  config.num_scans = scans;
  config.step_m = step_m;
  return simulate(config);
}

TEST(CityMap, StreetScanFacadesAndSidewalksAreSegmentsAndGroundIsRecalled) {
  const Simulation sim = street(false, 1, 0.5);
  const PointCloud& cloud = sim.scans.at(0).cloud;
  CityMapper mapper;
  const CityScanResult r = mapper.update(cloud, sim.scans[0].T_world_sensor);
  ASSERT_EQ(r.labels.size(), cloud.size());

  // Every facade / sidewalk face with >= 200 points: the region holding most of them, its normal.
  std::map<std::int32_t, std::map<std::int32_t, std::size_t>> per_face;  // face -> region -> points
  std::size_t ground_points = 0, ground_recalled = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const GroundTruthFace* face = sim.truth.find_face(cloud.label[i]);
    if (face == nullptr || !cloud.points[i].allFinite()) continue;
    if (is_target(*face)) ++per_face[face->id][r.labels[i]];
    if (is_true_ground(*face)) {
      ++ground_points;
      const PlanarRegion* region = find_region(r.local, r.labels[i]);
      ground_recalled += region != nullptr && region->kind == "ground" ? 1 : 0;
    }
  }
  std::size_t targets = 0;
  double worst_error = 0.0;
  for (const auto& [face_id, regions] : per_face) {
    std::size_t total = 0, best = 0;
    std::int32_t best_id = -1;
    for (const auto& [id, n] : regions) {
      total += n;
      if (id >= 0 && n > best) best = n, best_id = id;
    }
    if (total < 200) continue;
    ++targets;
    const GroundTruthFace& face = *sim.truth.find_face(face_id);
    const PlanarRegion* region = find_region(r.local, best_id);
    ASSERT_NE(region, nullptr) << face.object << ": none of its " << total << " points is in a region";
    EXPECT_GE(best, total / 2) << face.object << ": its best region holds " << best << " of " << total;
    EXPECT_FALSE(region->boundary.empty()) << face.object;
    const double error = angle_deg(region->normal, face.normal);
    worst_error = std::max(worst_error, error);
    EXPECT_LE(error, 1.0) << face.object;
  }
  // No plane segment spans two facade walls (at most 5 stray points on a second one).
  std::map<std::int32_t, std::map<std::string, std::size_t>> walls_of_region;
  std::size_t facade_as_ground = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const GroundTruthFace* face = sim.truth.find_face(cloud.label[i]);
    if (face == nullptr || !is_facade(*face) || r.labels[i] < 0) continue;
    // Ground regions: the ground segmentation's false positives at the foot of walls, counted apart.
    if (find_region(r.local, r.labels[i])->kind == "ground") ++facade_as_ground;
    else ++walls_of_region[r.labels[i]][wall_of(*face)];
  }
  for (const auto& [id, walls] : walls_of_region) {
    std::vector<std::size_t> counts;
    for (const auto& [wall, n] : walls) counts.push_back(n);
    std::sort(counts.rbegin(), counts.rend());
    EXPECT_LE(counts.size() > 1 ? counts[1] : 0U, 5U) << "region " << id << " spans two facade walls";
  }
  // Nor does a ground region hold both the road and a sidewalk (15 cm above it): at most 2 % of its
  // points on a second of these faces (ground points in no segment join the largest ground region).
  std::map<std::int32_t, std::map<std::int32_t, std::size_t>> faces_of_ground;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const GroundTruthFace* face = sim.truth.find_face(cloud.label[i]);
    if (face == nullptr || r.labels[i] < 0 || !(face->object == "road" || starts_with(face->object, "sidewalk"))) continue;
    if (find_region(r.local, r.labels[i])->kind == "ground") ++faces_of_ground[r.labels[i]][face->id];
  }
  for (const auto& [id, faces] : faces_of_ground) {
    std::vector<std::size_t> counts;
    for (const auto& [face, n] : faces) counts.push_back(n);
    std::sort(counts.rbegin(), counts.rend());
    EXPECT_LE(counts.size() > 1 ? static_cast<double>(counts[1]) : 0.0, 0.02 * static_cast<double>(counts[0]))
        << "ground region " << id << " holds " << counts[0] << " and " << counts[1] << " points of two ground faces";
  }
  const double recall = static_cast<double>(ground_recalled) / static_cast<double>(ground_points);
  std::printf("[ measure  ] street scan: %zu regions, %zu facade/sidewalk faces >= 200 points, worst normal error "
              "%.3f deg, ground recall %.2f %%, %zu facade points in ground regions, %zu obstacle points; total %.1f ms (ground %.1f, planes %.1f, ground "
              "planes %.1f, merge %.1f, outlines %.1f)\n",
              r.local.regions.size(), targets, worst_error, 100.0 * recall, facade_as_ground, r.obstacles.size(),
              r.local.timings_ms.at("total"), r.local.timings_ms.at("ground"), r.local.timings_ms.at("planes"),
              r.local.timings_ms.at("ground_planes"), r.local.timings_ms.at("merge"), r.local.timings_ms.at("outlines"));
  EXPECT_GE(targets, 30U);  // the scan sees many facade faces and both sidewalks
  EXPECT_GE(recall, 0.98);
  // Obstacles: exactly the finite points without a region.
  for (const std::size_t i : r.obstacles) EXPECT_EQ(r.labels[i], -1);
  EXPECT_TRUE(std::is_sorted(r.obstacles.begin(), r.obstacles.end()));
  // A ground region leads the document, with an outline and an upward plane.
  ASSERT_FALSE(r.local.regions.empty());
  EXPECT_EQ(r.local.regions.front().kind, "ground");
  EXPECT_GT(r.local.regions.front().normal.z(), 0.99);
  EXPECT_FALSE(r.local.regions.front().convex_polygons.empty());
  // Deterministic.
  CityMapper again;
  RegionsDocument first = r.local, second = again.update(cloud, sim.scans[0].T_world_sensor).local;
  first.timings_ms.clear();
  second.timings_ms.clear();
  EXPECT_EQ(to_json(first), to_json(second));
}

// A drive of several scans with their true poses: each facade wall ends up as one global segment,
// whose id is the one it got in the first scan.
TEST(CityMap, StreetDriveMergesEachFacadeWallIntoOneSegmentWithAStableId) {
  constexpr int kScans = 6;
  const Simulation sim = street(true, kScans, 6.0);
  CityMapper mapper;
  std::map<std::string, std::map<std::int32_t, std::size_t>> wall_ids;  // wall -> final id -> points
  std::map<std::string, std::vector<std::int32_t>> first_id_per_scan;   // wall -> each scan's main id
  std::map<std::string, Eigen::Vector3d> wall_normal;
  std::size_t local_wall_segments = 0;
  std::vector<std::vector<std::int32_t>> labels;
  for (const SimulatedScan& scan : sim.scans) {
    const CityScanResult r = mapper.update(scan.cloud, scan.T_world_sensor);
    std::map<std::string, std::map<std::int32_t, std::size_t>> here;
    for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
      const GroundTruthFace* face = sim.truth.find_face(scan.cloud.label[i]);
      if (face != nullptr && is_facade(*face) && r.labels[i] >= 0) {
        ++here[wall_of(*face)][r.labels[i]];
        wall_normal[wall_of(*face)] = face->normal;
      }
    }
    for (const auto& [wall, ids] : here) {
      std::int32_t main = -1;
      std::size_t most = 0;
      for (const auto& [id, n] : ids) {
        if (n > most) main = id, most = n;
        local_wall_segments += n >= 200 ? 1 : 0;
      }
      first_id_per_scan[wall].push_back(main);
    }
    labels.push_back(r.labels);
  }
  // Count with the ids as they are now (later merges redirect older ids).
  for (std::size_t s = 0; s < sim.scans.size(); ++s) {
    const PointCloud& cloud = sim.scans[s].cloud;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const GroundTruthFace* face = sim.truth.find_face(cloud.label[i]);
      if (face != nullptr && is_facade(*face) && labels[s][i] >= 0) ++wall_ids[wall_of(*face)][mapper.current_id(labels[s][i])];
    }
  }
  const RegionsDocument global = mapper.global_map();
  ASSERT_EQ(wall_ids.size(), 2U);  // north and south rows
  for (const auto& [wall, ids] : wall_ids) {
    std::size_t total = 0, big = 0, most = 0;
    std::int32_t main = -1;
    for (const auto& [id, n] : ids) {
      total += n;
      if (n > most) main = id, most = n;
      // A segment of the wall: a plane region parallel to it (ground regions and tilted planes that
      // took a few of its points are not) with 200 of its points.
      const PlanarRegion* region = find_region(global, id);
      big += n >= 200 && region != nullptr && region->kind == "plane" && angle_deg(region->normal, wall_normal[wall]) < 5.0 ? 1 : 0;
    }
    std::printf("[ measure  ] wall %s: %zu global segments hold its %zu points, %zu of them >= 200 points, the largest "
                "%.2f %%\n", wall.c_str(), ids.size(), total, big, 100.0 * static_cast<double>(most) / static_cast<double>(total));
    EXPECT_EQ(big, 1U) << wall;
    // The rest: foot-of-wall points the ground segmentation took for ground, a few tilted planes.
    EXPECT_GE(static_cast<double>(most), 0.95 * static_cast<double>(total)) << wall;
    // Stable: every scan's main segment of this wall carried the final id already.
    for (const std::int32_t id : first_id_per_scan[wall]) EXPECT_EQ(id, main) << wall;
    const PlanarRegion* region = find_region(global, main);
    ASSERT_NE(region, nullptr);
    EXPECT_EQ(region->kind, "plane");
    EXPECT_FALSE(region->boundary.empty());
  }
  std::printf("[ measure  ] %d scans: %zu local wall segments (>= 200 points) fused into %zu; %zu global segments, %zu "
              "regions, %.2f MB\n", kScans, local_wall_segments, wall_ids.size(), mapper.num_segments(),
              global.regions.size(), static_cast<double>(mapper.memory_bytes()) / 1e6);
  EXPECT_GE(local_wall_segments, static_cast<std::size_t>(2 * kScans));  // each scan saw both walls
  EXPECT_EQ(mapper.num_scans(), static_cast<std::size_t>(kScans));
  ASSERT_FALSE(global.regions.empty());
  EXPECT_EQ(global.regions.front().kind, "ground");
  // The ground merges too: without fusion each scan would add its road and sidewalks (3 regions
  // per scan, 18 in all); fused there are at most 3 for the whole drive. Known defect: here they are
  // 2, the road and the south sidewalk in one region (its plane tilted 0.7 deg across the kerb): some
  // scan's ground plane straddles the 15 cm kerb (the single-scan test above does not see this).
  std::size_t large_ground = 0;
  for (const auto& region : global.regions) large_ground += region.kind == "ground" && region.num_points >= 1000 ? 1 : 0;
  std::printf("[ measure  ] %zu ground regions with >= 1000 points after %d scans\n", large_ground, kScans);
  EXPECT_GE(large_ground, 1U);
  EXPECT_LE(large_ground, 3U);
}

TEST(CityMap, ObjCityModelHasOneObjectPerRegionAndItsFaces) {
  RegionsDocument doc;
  PlanarRegion square;
  square.id = 7;
  square.kind = "ground";
  square.boundary = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.convex_polygons = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {{0, 0, 0}, {1, 1, 0}, {0, 1, 0}}};
  PlanarRegion wall;
  wall.id = 9;
  wall.boundary = {{0, 2, 0}, {1, 2, 0}, {1, 2, 1}, {0, 2, 1}};  // no convex pieces: the outline is the face
  doc.regions = {square, wall};
  const test::ScratchDir dir;
  write_regions_obj(dir / "city.obj", doc);
  std::ifstream in(dir / "city.obj");
  std::string line, faces;
  std::size_t vertices = 0;
  std::vector<std::string> objects;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) ++vertices;
    if (line.rfind("o ", 0) == 0) objects.push_back(line);
    if (line.rfind("f ", 0) == 0) faces += line + ";";
  }
  EXPECT_EQ(objects, (std::vector<std::string>{"o region_7_ground", "o region_9_plane"}));
  EXPECT_EQ(vertices, 10U);
  EXPECT_EQ(faces, "f 1 2 3;f 4 5 6;f 7 8 9 10;");
}

class KittiCity : public ::testing::TestWithParam<std::string> {};

TEST_P(KittiCity, OneScanEndToEnd) {
  PLANEMAP_REQUIRE_SHARED_DATA("kitti/" + GetParam() + ".label");
  const PointCloud cloud = read_cloud(test::shared_data_dir() / ("kitti/" + GetParam() + ".bin"));
  const auto truth = read_semantic_kitti_labels(test::shared_data_dir() / ("kitti/" + GetParam() + ".label"), cloud.size());
  CityMapper mapper;
  const CityScanResult r = mapper.update(cloud);
  ASSERT_EQ(r.labels.size(), cloud.size());
  std::vector<std::uint8_t> ground(cloud.size(), 0);
  std::size_t planes = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (r.labels[i] < 0) continue;
    const PlanarRegion* region = find_region(r.local, r.labels[i]);
    ASSERT_NE(region, nullptr) << "label " << r.labels[i] << " names no region";
    ground[i] = region->kind == "ground" ? 1 : 0;
  }
  for (const auto& region : r.local.regions) {
    planes += region.kind == "plane" ? 1 : 0;
    EXPECT_FALSE(region.boundary.empty()) << region.id;
  }
  const GroundScore score = score_ground(ground, truth);
  std::printf("[ measure  ] KITTI %s: %zu regions (%zu planes), %zu obstacle points, ground P %.2f %% R %.2f %%; total "
              "%.1f ms\n", GetParam().c_str(), r.local.regions.size(), planes, r.obstacles.size(),
              100 * score.precision(), 100 * score.recall(), r.local.timings_ms.at("total"));
  EXPECT_GE(score.f1(), 0.99);  // the ground regions label exactly segment_ground()'s ground
  EXPECT_GE(planes, 20U);
  EXPECT_EQ(mapper.global_map().regions.size(), r.local.regions.size());  // one scan: global == local
}

INSTANTIATE_TEST_SUITE_P(Scans, KittiCity, ::testing::Values("000000", "000001", "000002"));

TEST(CityMap, EmptyAndNanCloudsGiveEmptyMaps) {
  CityMapper mapper;
  const CityScanResult empty = mapper.update(PointCloud{}, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(empty.labels.empty());
  EXPECT_TRUE(empty.local.regions.empty());
  PointCloud nan;
  nan.points.assign(10, Eigen::Vector3f::Constant(std::nanf("")));
  nan.set_unorganized();
  const CityScanResult r = mapper.update(nan);
  EXPECT_EQ(r.labels, std::vector<std::int32_t>(10, -1));
  EXPECT_TRUE(r.obstacles.empty());
  EXPECT_EQ(mapper.num_segments(), 0U);
  EXPECT_TRUE(mapper.global_map().regions.empty());
}

TEST(CityMap, BadParametersAndInputsAreNamed) {
  const auto message_of = [](const CityMapConfig& config) {
    try {
      CityMapper mapper(config);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  CityMapConfig c;
  c.merge.max_angle_deg = 0.0;
  EXPECT_NE(message_of(c).find("merge.max_angle_deg"), std::string::npos) << message_of(c);
  c = {};
  c.merge.max_offset_m = std::nan("");
  EXPECT_NE(message_of(c).find("merge.max_offset_m"), std::string::npos) << message_of(c);
  c = {};
  c.planes.inlier_distance = -1.0;
  EXPECT_NE(message_of(c).find("city: planes: "), std::string::npos) << message_of(c);
  c = {};
  c.ground.sensor_height_m = 0.0;
  EXPECT_NE(message_of(c).find("city: ground: "), std::string::npos) << message_of(c);
  c = {};
  c.outline.alpha_cells = 0.5;
  EXPECT_NE(message_of(c).find("outline.alpha_cells"), std::string::npos) << message_of(c);
  c = {};
  c.segments.mean_shift.bandwidth = 0.0;
  EXPECT_NE(message_of(c).find("city: segments: "), std::string::npos) << message_of(c);

  CityMapper mapper;
  PointCloud cloud;
  cloud.points.assign(5, Eigen::Vector3f::Ones());
  cloud.set_unorganized();
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)mapper.update(cloud, bad), InvalidArgument);
  cloud.ring.assign(3, 0);  // not one per point
  EXPECT_THROW((void)mapper.update(cloud), InvalidArgument);
  c = {};
  c.num_threads = -1;
  EXPECT_NE(message_of(c).find("num_threads"), std::string::npos) << message_of(c);
}

// Threads change the wall time only: the local maps of a drive, their labels and the global map
// with 1, 2 and 3 threads are the same, bit for bit.
TEST(CityMap, ThreadsGiveTheSameMaps) {
  const Simulation sim = street(true, 4, 6.0);
  const auto run = [&](int threads) {
    CityMapConfig config;
    config.num_threads = threads;
    CityMapper mapper(config);
    std::vector<std::string> out;
    for (const SimulatedScan& scan : sim.scans) {
      CityScanResult r = mapper.update(scan.cloud, scan.T_world_sensor);
      r.local.timings_ms.clear();
      out.push_back(to_json(r.local));
      out.emplace_back(reinterpret_cast<const char*>(r.labels.data()), r.labels.size() * sizeof(std::int32_t));
    }
    RegionsDocument global = mapper.global_map();
    global.timings_ms.clear();
    out.push_back(to_json(global));
    return out;
  };
  const std::vector<std::string> one = run(1);
  ASSERT_EQ(one.size(), 2 * sim.scans.size() + 1);
  EXPECT_GT(one.back().size(), 10000U);
  for (const int threads : {2, 3}) {
    const std::vector<std::string> many = run(threads);
    ASSERT_EQ(many.size(), one.size());
    for (std::size_t k = 0; k < one.size(); ++k) EXPECT_TRUE(many[k] == one[k]) << threads << " threads, part " << k;
  }
}


// Nothing lost: a run stopped after 3 of 6 scans and resumed from its saved state ends with the
// global map, the ids and the local maps of an uninterrupted run, bit for bit.
TEST(CityMap, ResumingFromASavedStateEqualsAnUninterruptedRun) {
  const Simulation sim = street(true, 6, 6.0);
  test::ScratchDir dir;
  CityMapper whole;
  // The local maps without their timings.
  const auto local_json = [](CityScanResult r) {
    r.local.timings_ms.clear();
    return to_json(r.local);
  };
  std::vector<std::string> whole_local;
  for (const SimulatedScan& scan : sim.scans) whole_local.push_back(local_json(whole.update(scan.cloud, scan.T_world_sensor)));
  {
    CityMapper first;
    for (std::size_t s = 0; s < 3; ++s) (void)first.update(sim.scans[s].cloud, sim.scans[s].T_world_sensor);
    first.save_state(dir / "state.bin");
  }
  CityMapper resumed;
  resumed.load_state(dir / "state.bin");
  EXPECT_EQ(resumed.num_scans(), 3U);
  for (std::size_t s = 3; s < sim.scans.size(); ++s) {
    EXPECT_TRUE(local_json(resumed.update(sim.scans[s].cloud, sim.scans[s].T_world_sensor)) == whole_local[s]) << "scan " << s;
  }
  RegionsDocument a = whole.global_map();
  RegionsDocument b = resumed.global_map();
  a.timings_ms.clear();
  b.timings_ms.clear();
  ASSERT_GT(a.regions.size(), 10U);
  EXPECT_TRUE(to_json(a) == to_json(b)) << "the global maps differ";
  EXPECT_EQ(whole.num_segments(), resumed.num_segments());
  for (std::int32_t id = 0; id < 400; ++id) EXPECT_EQ(whole.current_id(id), resumed.current_id(id)) << id;
}

TEST(CityMap, BrokenOrForeignStateFilesAreRefused) {
  const Simulation sim = street(false, 1, 1.0);
  test::ScratchDir dir;
  CityMapper mapper;
  (void)mapper.update(sim.scans.front().cloud, sim.scans.front().T_world_sensor);
  mapper.save_state(dir / "state.bin");
  std::ifstream in(dir / "state.bin", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000U);
  // Truncated anywhere (64 cuts through the file, and one byte short): refused with the file's
  // name, and the mapper it was loaded into keeps its own map.
  CityMapper other;
  (void)other.update(sim.scans.front().cloud, sim.scans.front().T_world_sensor);
  const std::size_t segments = other.num_segments();
  std::vector<std::size_t> cuts{bytes.size() - 1};
  for (std::size_t k = 0; k < 64; ++k) cuts.push_back(bytes.size() * k / 64);
  for (const std::size_t keep : cuts) {
    std::ofstream(dir / "cut.bin", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(keep));
    try {
      other.load_state(dir / "cut.bin");
      ADD_FAILURE() << "a state cut to " << keep << " bytes was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cut.bin"), std::string::npos) << e.what();
    }
    EXPECT_EQ(other.num_segments(), segments);
    EXPECT_EQ(other.num_scans(), 1U);
  }
  // Another file kind, and another configuration: its cells would not mix with this map's.
  std::ofstream(dir / "other.bin", std::ios::binary) << "planemap-odometry-state\n";
  EXPECT_THROW(other.load_state(dir / "other.bin"), InputError);
  CityMapConfig coarser;
  coarser.outline.segment_cell_m *= 2.0;
  CityMapper foreign(coarser);
  try {
    foreign.load_state(dir / "state.bin");
    ADD_FAILURE() << "a state of another configuration was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another city configuration"), std::string::npos) << e.what();
  }
  EXPECT_THROW(other.load_state(dir / "missing.bin"), InputError);
}

}  // namespace
}  // namespace planemap
