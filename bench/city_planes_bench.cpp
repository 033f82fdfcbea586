// City maps (issue 4): random plane extraction (III-B) + Mean Shift segments (IV) on the
// non-ground points of one scan. Ground is removed with the truth here (SemanticKITTI labels,
// simulator face ids): ground segmentation is measured on its own.
//
//   build-planes/bench/planemap_city_planes_bench --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true
// (one command line) and read the *_median rows. The KITTI case is skipped without ../shared.

#include <benchmark/benchmark.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "planemap/io.hpp"
#include "planemap/mean_shift.hpp"
#include "planemap/plane_extraction.hpp"
#include "planemap/simulate.hpp"

namespace {

using planemap::PointCloud;

struct Scan {
  PointCloud cloud;
  std::vector<std::size_t> non_ground;
};

// SemanticKITTI ground classes (low 16 bits of the label): road, parking, sidewalk, other-ground,
// lane-marking, terrain.
bool kitti_ground(std::uint32_t label) {
  const std::uint32_t c = label & 0xffffU;
  return c == 40 || c == 44 || c == 48 || c == 49 || c == 60 || c == 72;
}

// KITTI 000000.bin with its .label file; empty when ../shared is absent.
Scan kitti_scan() {
  const std::filesystem::path dir = std::filesystem::path(PLANEMAP_SHARED_DATA_DIR) / "kitti";
  Scan scan;
  if (!std::filesystem::exists(dir / "000000.bin") || !std::filesystem::exists(dir / "000000.label")) return scan;
  scan.cloud = planemap::read_cloud(dir / "000000.bin");
  std::ifstream in(dir / "000000.label", std::ios::binary);
  std::vector<std::uint32_t> labels(scan.cloud.size());
  in.read(reinterpret_cast<char*>(labels.data()), static_cast<std::streamsize>(labels.size() * sizeof(std::uint32_t)));
  if (!in) return {};
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (!kitti_ground(labels[i]) && scan.cloud.points[i].allFinite()) scan.non_ground.push_back(i);
  }
  return scan;
}

// One HDL-64E scan of the simulated street, road, sidewalks and kerbs removed by their labels.
Scan street_scan() {
  planemap::SimulationConfig config;
  config.scene = planemap::SceneKind::kStreet;
  config.sensor = planemap::SensorKind::kVelodyneHdl64;
  config.seed = 1;
  const planemap::Simulation sim = planemap::simulate(config);
  Scan scan;
  scan.cloud = sim.scans.at(0).cloud;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    if (!scan.cloud.points[i].allFinite()) continue;
    const planemap::GroundTruthFace* face = sim.truth.find_face(scan.cloud.label[i]);
    const bool ground = face != nullptr && (face->object == "road" || face->object.rfind("sidewalk", 0) == 0 ||
                                            face->object.rfind("kerb", 0) == 0);
    if (!ground) scan.non_ground.push_back(i);
  }
  return scan;
}

// range(0): 0 = planes + Mean Shift, 1 = planes only, 2 = Mean Shift only (planes found once).
void run(benchmark::State& state, const Scan& scan) {
  if (scan.non_ground.empty()) {
    state.SkipWithError("../shared/data/kitti/000000.{bin,label} absent: skipped");
    return;
  }
  const planemap::PlaneExtractionSettings extraction;
  const planemap::SegmentationSettings segmentation;
  const planemap::PlaneExtractionResult once = planemap::extract_planes(scan.cloud, scan.non_ground, extraction);
  std::size_t segments = 0;
  for (auto _ : state) {
    if (state.range(0) == 2) {
      segments = planemap::segment_planes(scan.cloud.points, once, segmentation).segments.size();
      continue;
    }
    const auto planes = planemap::extract_planes(scan.cloud, scan.non_ground, extraction);
    if (state.range(0) == 0) segments = planemap::segment_planes(scan.cloud.points, planes, segmentation).segments.size();
    benchmark::DoNotOptimize(planes);
  }
  state.counters["points"] = static_cast<double>(scan.non_ground.size());
  state.counters["planes"] = static_cast<double>(once.planes.size());
  state.counters["segments"] = static_cast<double>(segments);
}

void BM_CityPlanesKitti(benchmark::State& state) {
  static const Scan scan = kitti_scan();
  run(state, scan);
}
void BM_CityPlanesStreet(benchmark::State& state) {
  static const Scan scan = street_scan();
  run(state, scan);
}

}  // namespace

BENCHMARK(BM_CityPlanesKitti)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CityPlanesStreet)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
