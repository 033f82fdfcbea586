// Navigable space (issue 5): accuracy on the simulated scenes against ground truth, and the time of
// planes + merging + obstacle mesh (the map insert excluded) per 120k-point scan, with each stage's share.
//
//   build/ci/bench/planemap_navigable_bench --benchmark_min_time=2s     (Google Benchmark, medians)
//   build/ci/bench/planemap_navigable_bench --accuracy                    (prints the accuracy table)
//   build/ci/bench/planemap_navigable_bench --mesh-peer                   (obstacle mesh vs CGAL Delaunay, advancing front, PCL GP3)

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <benchmark/benchmark.h>

#include <Eigen/Eigenvalues>

#include <chrono>
#include <cmath>
#include <ctime>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <sys/resource.h>
#include <algorithm>
#include <array>
#include <string>

#if defined(PLANEMAP_HAVE_PCL)
#include "peers/pcl_greedy_projection.hpp"
#endif
#include "planemap/navigable_evaluation.hpp"
#include "planemap/navigable_space.hpp"
#include "planemap/simulate.hpp"
#include "point_kd_tree.hpp"

namespace {

using namespace planemap;

struct Scene {
  SceneKind kind;
  SensorKind sensor;
};

const std::map<std::string, Scene>& scenes() {
  static const std::map<std::string, Scene> all{{"mixed", {SceneKind::kMixed, SensorKind::kSpinningLidar}},
                                                {"room", {SceneKind::kRoom, SensorKind::kSpinningLidar}},
                                                {"street", {SceneKind::kStreet, SensorKind::kVelodyneHdl64}}};
  return all;
}

Simulation simulate_scene(const Scene& scene) {
  SimulationConfig config;
  config.scene = scene.kind;
  config.sensor = scene.sensor;
  return simulate(config);
}

// The config under test: defaults, or overrides from --leaf-levels, --mesh-max-edge,
// --mesh-sparse-max-edge and --mesh-sparse-spacing-ratio (see main()).
NavigableSpaceConfig g_config;

// The peer: CGAL's advancing-front surface reconstruction on the same obstacle points.
TriangleMesh advancing_front(const std::vector<Eigen::Vector3d>& points) {
  using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
  std::vector<Point> input;
  input.reserve(points.size());
  for (const auto& p : points) input.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::array<std::size_t, 3>> facets;
  CGAL::advancing_front_surface_reconstruction(input.begin(), input.end(), std::back_inserter(facets));
  TriangleMesh mesh;
  mesh.vertices = points;
  for (const auto& f : facets) mesh.triangles.push_back({static_cast<std::int32_t>(f[0]), static_cast<std::int32_t>(f[1]), static_cast<std::int32_t>(f[2])});
  return mesh;
}

// Share of the scene's obstacle points within 2 cm of a mesh, over the objects with >= 300 points.
double meshed_fraction(const NavigableEvaluation& e) {
  std::size_t points = 0;
  double near = 0.0;
  for (const ObstacleScore& o : e.obstacles) {
    if (o.points < 300) continue;
    points += o.points;
    near += o.within_distance * static_cast<double>(o.points);
  }
  return points == 0 ? 0.0 : near / static_cast<double>(points);
}

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// Triangles as sorted vertex triples, for comparing two meshes of the same points.
std::set<std::array<std::int32_t, 3>> triangle_set(const TriangleMesh& mesh) {
  std::set<std::array<std::int32_t, 3>> out;
  for (auto t : mesh.triangles) {
    std::sort(t.begin(), t.end());
    out.insert(t);
  }
  return out;
}

// The pipeline's mesh (local Gabriel facets of the non-planar obstacle leaves' points, plus the
// planar obstacle leaves' patches), the CGAL Delaunay mesher it replaced on the same points (same
// facets?), and two peers on all obstacle points: CGAL's advancing front and, with PCL, its greedy
// projection triangulation (9 cm search radius, the tutorial's other parameters).
struct Scored {
  double ms = NAN;
  double within = NAN;        // meshed_fraction: the objects' observed points within 2 cm of the mesh
  double on_truth = NAN;      // the mesh's area within 2 cm of a true surface
  double median_cm = NAN;     // ... and the median distance of its area to one [cm]
};

// The true surfaces of a scene as seen from its first scan's pose: the same scan without range
// noise, dropouts or flying points, every point on a true surface. A point's distance to them is
// its distance to the plane of its 12 nearest such points (to the nearest one where they do not
// span a plane: a single scan line).
class TrueSurfaces {
 public:
  explicit TrueSurfaces(const Scene& scene) {
    SimulationConfig config;
    config.scene = scene.kind;
    config.sensor = scene.sensor;
    config.range_noise_sigma = 0.0;
    config.dropout_probability = 0.0;
    config.flying_point_probability = 0.0;
    const PointCloud cloud = simulate(config).scans[0].cloud;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud.points[i].allFinite() && cloud.label[i] >= 0) points_.push_back(cloud.world_point(i));
    tree_.buildIndex();
  }
  TrueSurfaces(const TrueSurfaces&) = delete;  // the tree refers to its own members
  TrueSurfaces& operator=(const TrueSurfaces&) = delete;

  [[nodiscard]] double distance(const Eigen::Vector3d& p) const {
    constexpr std::size_t kNeighbours = 12;
    std::array<unsigned int, kNeighbours> index{};
    std::array<double, kNeighbours> d2{};
    const std::size_t n = tree_.knnSearch(p.data(), kNeighbours, index.data(), d2.data());
    if (n == 0) return INFINITY;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < n; ++k) mean += points_[index[k]];
    mean /= static_cast<double>(n);
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < n; ++k) scatter += (points_[index[k]] - mean) * (points_[index[k]] - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
    if (n < 3 || eigen.eigenvalues()(1) < 1e-4 * eigen.eigenvalues()(2)) return std::sqrt(d2[0]);
    return std::abs(eigen.eigenvectors().col(0).dot(p - mean));
  }

 private:
  std::vector<Eigen::Vector3d> points_;
  bench::PointsAdaptor adaptor_{&points_};
  bench::PointKdTree tree_{3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(16, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)};
};

// The mesh's area against the true surfaces: uniform samples on each triangle, one per
// 5 cm x 5 cm of its area and at least one (a fixed seed), each weighted by its share of the area.
void score_against_truth(const TriangleMesh& mesh, const TrueSurfaces& truth, Scored& out) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::pair<double, double>> distance_area;  // (distance, area)
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (!(area > 0.0)) continue;
    const auto samples = static_cast<std::size_t>(std::max(1.0, std::ceil(area / (0.05 * 0.05))));
    for (std::size_t k = 0; k < samples; ++k) {
      double u = unit(rng), v = unit(rng);
      if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
      distance_area.emplace_back(truth.distance(a + u * (b - a) + v * (c - a)), area / static_cast<double>(samples));
    }
  }
  if (distance_area.empty()) return;
  std::sort(distance_area.begin(), distance_area.end());
  double total = 0.0, near = 0.0;
  for (const auto& [d, w] : distance_area) total += w, near += d <= 0.02 ? w : 0.0;
  double half = 0.0;
  for (const auto& [d, w] : distance_area) {
    half += w;
    if (half >= 0.5 * total) {
      out.median_cm = 100.0 * d;
      break;
    }
  }
  out.on_truth = near / total;
}

// Times @p mesher and scores @p result with the mesh it returns in place of the pipeline's.
template <typename Mesher>
Scored timed_and_scored(NavigableSpaceResult result, const Simulation& sim, const TrueSurfaces& truth, Mesher&& mesher) {
  const auto start = std::chrono::steady_clock::now();
  result.obstacle_mesh = mesher();
  const double ms = ms_since(start);
  NavigableEvaluationSettings settings;
  settings.max_range = g_config.map.max_range;
  Scored scored{ms, meshed_fraction(evaluate_navigable(result, sim.truth, {sim.scans[0].cloud}, settings))};
  score_against_truth(result.obstacle_mesh, truth, scored);
  return scored;
}

// The mesh of @p triangulated (on the first vertices of @p pipeline_mesh) plus the pipeline's patches.
TriangleMesh with_patches(TriangleMesh triangulated, const TriangleMesh& pipeline_mesh) {
  const auto first_patch_vertex = static_cast<std::int32_t>(triangulated.vertices.size());
  for (const auto& t : pipeline_mesh.triangles)
    if (t[0] >= first_patch_vertex) triangulated.triangles.push_back(t);
  triangulated.vertices = pipeline_mesh.vertices;
  return triangulated;
}

void print_mesh_comparison() {
  std::printf("Per mesher: time [ms], the objects' observed points within 2 cm of the mesh, the mesh's area within 2 cm of a true\n"
              "surface and the median distance of its area to one [cm].\n");
  std::printf("%-7s %8s %7s | %28s | %28s %8s | %28s | %28s\n", "scene", "obstacle", "meshed", "ours", "CGAL Delaunay (DT)", "same",
              "CGAL advancing front (AFSR)", "PCL greedy projection (GP3)");
  for (const auto& [name, scene] : scenes()) {
    const Simulation sim = simulate_scene(scene);
    const TrueSurfaces truth(scene);
    NavigableSpacePipeline pipeline(g_config);
    const NavigableSpaceResult result = pipeline.update(sim.scans[0].cloud).result;
    Scored ours = timed_and_scored(result, sim, truth, [&] { return result.obstacle_mesh; });
    // The non-planar leaves' points, what the triangulation gets (the planar ones are patches),
    // meshed by CGAL's Delaunay triangulation: the same triangles?
    const std::vector<Eigen::Vector3d> meshed(result.obstacle_mesh.vertices.begin(),
                                              result.obstacle_mesh.vertices.begin() + static_cast<std::ptrdiff_t>(result.num_obstacle_points));
    TriangleMesh delaunay;
    const Scored dt = timed_and_scored(result, sim, truth, [&] {
      delaunay = delaunay_surface_mesh(meshed, g_config.mesh_max_edge, g_config.mesh_min_angle_deg);
      return with_patches(delaunay, result.obstacle_mesh);
    });
    const auto a = triangle_set(gabriel_surface_mesh(meshed, g_config.mesh_max_edge, g_config.mesh_min_angle_deg)), b = triangle_set(delaunay);
    std::size_t same = 0;
    for (const auto& t : a) same += b.count(t);
    // The peers, on all obstacle points.
    const Scored afsr = timed_and_scored(result, sim, truth, [&] { return advancing_front(result.obstacle_points); });
    Scored gp3;
#if defined(PLANEMAP_HAVE_PCL)
    gp3 = timed_and_scored(result, sim, truth, [&] { return planemap_bench::pcl_greedy_projection(result.obstacle_points); });
#endif
    const auto cells = [](const Scored& m) {
      char text[64];
      std::snprintf(text, sizeof text, "%7.1f %6.2f%% %6.2f%% %4.1f", m.ms, 100 * m.within, 100 * m.on_truth, m.median_cm);
      return std::string(text);
    };
    ours.ms = result.document.timings_ms.at("mesh");
    std::printf("%-7s %8zu %7zu | %28s | %28s %zu/%zu/%zu | %28s | %28s\n", name.c_str(), result.obstacle_points.size(), meshed.size(),
                cells(ours).c_str(), cells(dt).c_str(), same, a.size(), b.size(), cells(afsr).c_str(), cells(gp3).c_str());
  }
}

void print_accuracy() {
  std::printf("%-7s %7s %9s %9s %9s %9s %9s  %s\n", "scene", "points", "coverage", "on_drive", "on_obst", "nothing", "spaces", "obstacles within 2 cm (min, worst object)");
  for (const auto& [name, scene] : scenes()) {
    const Simulation sim = simulate_scene(scene);
    NavigableSpacePipeline pipeline(g_config);
    const NavigableSpaceUpdate update = pipeline.update(sim.scans[0].cloud);
    std::vector<PointCloud> clouds{sim.scans[0].cloud};
    NavigableEvaluationSettings settings;
    settings.max_range = g_config.map.max_range;
    const NavigableEvaluation e = evaluate_navigable(update.result, sim.truth, clouds, settings);
    double worst = 1.0;
    std::string worst_name;
    for (const ObstacleScore& o : e.obstacles)
      if (o.within_distance < worst) worst = o.within_distance, worst_name = o.name;
    std::printf("%-7s %7zu %8.2f%% %8.2f%% %8.2f%% %8.2f%% %9zu  %.2f%% (%s)\n", name.c_str(), sim.scans[0].cloud.size(), 100 * e.coverage,
                100 * e.on_drivable, 100 * e.on_obstacle, 100 * e.over_nothing, update.result.spaces.size(), 100 * worst, worst_name.c_str());
    if (std::getenv("PLANEMAP_DUMP_OFF") != nullptr) {
      for (std::size_t k = 0; k < e.over_nothing_samples.size(); k += 7)
        std::printf("    off %.2f %.2f %.2f\n", e.over_nothing_samples[k].x(), e.over_nothing_samples[k].y(), e.over_nothing_samples[k].z());
    }
    for (const ObstacleScore& o : e.obstacles)
      std::printf("    %-28s %7zu points %6.2f%% (%zu beyond range)\n", o.name.c_str(), o.points, 100 * o.within_distance, o.beyond_range);
    std::printf("    triangles bridging objects > %.0f cm apart: %zu of %zu\n", 100 * settings.bridge_gap, e.bridging.size(),
                update.result.obstacle_mesh.triangles.size());
    for (std::size_t k = 0; k < e.bridging.size() && k < 10; ++k)
    {
      std::printf("      %s - %s, %.1f cm apart\n", e.bridging[k].first.c_str(), e.bridging[k].second.c_str(), 100 * e.bridging[k].gap);
      if (std::getenv("PLANEMAP_DUMP_BRIDGES") != nullptr)
        for (const std::int32_t v : update.result.obstacle_mesh.triangles[e.bridging[k].triangle]) {
          const Eigen::Vector3d& p = update.result.obstacle_mesh.vertices[static_cast<std::size_t>(v)];
          std::printf("        %.3f %.3f %.3f\n", p.x(), p.y(), p.z());
        }
    }
    std::printf("    timings (ms):");
    for (const auto& [stage, ms] : update.result.document.timings_ms) std::printf(" %s %.1f", stage.c_str(), ms);
    std::printf("\n");
  }
}

// Planes, merging, polygons, mesh and grid on the map of one scan (what extract_navigable_space
// does), in a workspace kept between iterations as NavigableSpacePipeline keeps it between scans;
// with @p fresh, every iteration allocates its buffers anew (the first scan of a pipeline).
void extract_repeatedly(benchmark::State& state, const std::string& name, bool fresh) {
  const Simulation sim = simulate_scene(scenes().at(name));
  NavigableSpacePipeline pipeline(g_config);
  (void)pipeline.update(sim.scans[0].cloud);
  NavigableSpaceWorkspace workspace;
  if (!fresh) (void)extract_navigable_space(pipeline.map(), pipeline.config(), workspace);  // the previous scan's
  std::map<std::string, double> stage_ms;
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  double budget_cpu_ms = 0.0;
  for (auto _ : state) {
    const double cpu_start = thread_cpu_ms();
    const NavigableSpaceResult result = fresh ? extract_navigable_space(pipeline.map(), pipeline.config())
                                              : extract_navigable_space(pipeline.map(), pipeline.config(), workspace);
    const double cpu = thread_cpu_ms() - cpu_start;
    const auto& t = result.document.timings_ms;
    budget_cpu_ms += cpu * (t.at("leaves") + t.at("merge") + t.at("mesh")) / t.at("total");
    for (const auto& [stage, ms] : result.document.timings_ms) stage_ms[stage] += ms;
    benchmark::DoNotOptimize(result.spaces.data());
  }
  for (const auto& [stage, ms] : stage_ms) state.counters[stage + "_ms"] = ms / static_cast<double>(state.iterations());
  state.counters["points"] = static_cast<double>(sim.scans[0].cloud.size());
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  state.counters["page_faults"] = static_cast<double>(after.ru_minflt - before.ru_minflt) / static_cast<double>(state.iterations());
  // The budget (planes + merge + mesh): wall clock, and the extraction's CPU time times
  // those stages' share of its wall time (the machine is shared: wall time includes waiting).
  state.counters["budget_ms"] = (stage_ms["leaves"] + stage_ms["merge"] + stage_ms["mesh"]) / static_cast<double>(state.iterations());
  state.counters["budget_cpu_ms"] = budget_cpu_ms / static_cast<double>(state.iterations());
}
// The triangulation alone, on the points of the scene's non-planar obstacle leaves: the local
// Gabriel mesher of the pipeline, or (@p delaunay) CGAL's 3D Delaunay one it replaced.
void BM_ObstacleMesh(benchmark::State& state, const std::string& name, bool delaunay) {
  const Simulation sim = simulate_scene(scenes().at(name));
  NavigableSpacePipeline pipeline(g_config);
  const NavigableSpaceUpdate update = pipeline.update(sim.scans[0].cloud);
  const auto& vertices = update.result.obstacle_mesh.vertices;
  const std::vector<Eigen::Vector3d> points(vertices.begin(), vertices.begin() + static_cast<std::ptrdiff_t>(update.result.num_obstacle_points));
  for (auto _ : state) {
    const TriangleMesh mesh = delaunay ? delaunay_surface_mesh(points, g_config.mesh_max_edge, g_config.mesh_min_angle_deg)
                                       : gabriel_surface_mesh(points, g_config.mesh_max_edge, g_config.mesh_min_angle_deg);
    benchmark::DoNotOptimize(mesh.triangles.data());
    state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
  }
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK_CAPTURE(BM_ObstacleMesh, street_gabriel, std::string("street"), false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ObstacleMesh, street_cgal_delaunay, std::string("street"), true)->Unit(benchmark::kMillisecond);

void BM_NavigableExtract(benchmark::State& state, const std::string& name) { extract_repeatedly(state, name, false); }
void BM_NavigableExtractFresh(benchmark::State& state, const std::string& name) { extract_repeatedly(state, name, true); }
BENCHMARK_CAPTURE(BM_NavigableExtract, mixed, std::string("mixed"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NavigableExtract, room, std::string("room"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NavigableExtract, street, std::string("street"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NavigableExtractFresh, mixed, std::string("mixed"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NavigableExtractFresh, room, std::string("room"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NavigableExtractFresh, street, std::string("street"))->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  bool accuracy = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--accuracy") == 0) accuracy = true;
    if (std::strcmp(argv[i], "--mesh-peer") == 0) {
      print_mesh_comparison();
      return 0;
    }
    if (std::strcmp(argv[i], "--leaf-levels") == 0 && i + 1 < argc) g_config.leaf_levels = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--mesh-max-edge") == 0 && i + 1 < argc) g_config.mesh_max_edge = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--mesh-sparse-max-edge") == 0 && i + 1 < argc) g_config.mesh_sparse_max_edge = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--mesh-sparse-spacing-ratio") == 0 && i + 1 < argc) g_config.mesh_sparse_spacing_ratio = std::atof(argv[i + 1]);
  }
  if (accuracy) {
    print_accuracy();
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
