// Determinism (issue 9): the same input and configuration give bit-identical regions and labels,
// run after run in fresh pipelines, and whatever the thread count. The simulator's ray casting is the
// only multi-threaded stage (SimulationConfig::num_threads); the pipeline itself is single-threaded.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "planemap/planar_region_pipeline.hpp"
#include "planemap/regions.hpp"
#include "planemap/simulate.hpp"

namespace planemap {
namespace {

std::vector<PointCloud> simulated_scans(int num_threads) {
  SimulationConfig c;  // stairs + cinder blocks, head LIDAR
  c.seed = 11;
  c.num_scans = 2;
  c.width = 400;
  c.height = 60;
  c.num_threads = num_threads;
  std::vector<PointCloud> clouds;
  for (auto& scan : simulate(c).scans) clouds.push_back(std::move(scan.cloud));
  return clouds;
}

// Every double of the document as its bits, so that a difference below the JSON's micrometre
// rounding still shows.
std::vector<std::uint64_t> bits_of(const RegionsDocument& document) {
  std::vector<std::uint64_t> bits;
  const auto add = [&](double v) { bits.push_back(std::bit_cast<std::uint64_t>(v)); };
  const auto add_polygon = [&](const Polygon3d& polygon) {
    bits.push_back(polygon.size());
    for (const auto& p : polygon) {
      for (int k = 0; k < 3; ++k) add(p[k]);
    }
  };
  for (const auto& r : document.regions) {
    bits.push_back(static_cast<std::uint64_t>(r.id));
    bits.push_back(static_cast<std::uint64_t>(r.num_points));
    for (int k = 0; k < 3; ++k) add(r.normal[k]);
    add(r.offset);
    for (int k = 0; k < 3; ++k) add(r.centroid[k]);
    add(r.area);
    add_polygon(r.boundary);
    for (const auto& h : r.holes) add_polygon(h);
    for (const auto& c : r.convex_polygons) add_polygon(c);
  }
  return bits;
}

struct PipelineRun {
  std::string json;  ///< to_json without the timings (wall times differ run to run).
  std::vector<std::uint64_t> bits;
  std::vector<std::int32_t> labels;
  std::size_t regions = 0;
};

PipelineRun run_pipeline(const std::vector<PointCloud>& clouds) {
  PlanarRegionPipeline pipeline;
  PlanarRegionSequenceResult result = update_sequence(pipeline, clouds);
  result.last.document.timings_ms.clear();
  return {to_json(result.last.document), bits_of(result.last.document), result.labels,
          result.last.document.regions.size()};
}

TEST(PipelineDeterminism, SameInputGivesBitIdenticalRegionsAndLabelsRunAfterRun) {
  const std::vector<PointCloud> clouds = simulated_scans(1);
  const PipelineRun first = run_pipeline(clouds);
  ASSERT_GE(first.regions, 3U) << "the scene should give several regions, or the test proves little";
  ASSERT_EQ(first.labels.size(), clouds[0].size() + clouds[1].size());
  for (int again = 0; again < 2; ++again) {
    const PipelineRun next = run_pipeline(clouds);
    EXPECT_EQ(next.json, first.json) << "run " << again + 2;
    EXPECT_EQ(next.bits, first.bits) << "run " << again + 2;
    EXPECT_EQ(next.labels, first.labels) << "run " << again + 2;
  }
}

TEST(PipelineDeterminism, SimulatorThreadCountDoesNotChangeTheRegions) {
  const PipelineRun one = run_pipeline(simulated_scans(1));
  const PipelineRun two = run_pipeline(simulated_scans(2));
  ASSERT_GE(one.regions, 3U);
  EXPECT_EQ(two.json, one.json);
  EXPECT_EQ(two.bits, one.bits);
  EXPECT_EQ(two.labels, one.labels);
}

}  // namespace
}  // namespace planemap
