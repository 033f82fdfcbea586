#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "planemap/error.hpp"
#include "planemap/regions.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

RegionsDocument example_document() {
  RegionsDocument document;
  document.frame = "map";
  PlanarRegion region;
  region.id = 7;
  region.normal = {0, 0, 1};
  region.offset = 0.25;
  region.centroid = {0.5, 0.5, 0.25};
  region.num_points = 812;
  region.area = 0.84;
  region.boundary = {{0, 0, 0.25}, {1, 0, 0.25}, {1, 1, 0.25}, {0, 1, 0.25}};
  region.holes = {{{0.4, 0.4, 0.25}, {0.4, 0.6, 0.25}, {0.6, 0.6, 0.25}, {0.6, 0.4, 0.25}}};
  region.convex_polygons = {{{0, 0, 0.25}, {1, 0, 0.25}, {1, 0.4, 0.25}, {0, 0.4, 0.25}}};
  document.regions.push_back(region);
  document.timings_ms = {{"filter", 0.5}, {"total", 9.25}};
  return document;
}

TEST(RegionsJson, RoundTripKeepsEveryField) {
  const RegionsDocument document = example_document();
  const RegionsDocument back = regions_from_json(to_json(document));
  ASSERT_EQ(back.regions.size(), 1U);
  const PlanarRegion& region = back.regions[0];
  EXPECT_EQ(region.id, 7);
  EXPECT_EQ(region.kind, "plane");
  EXPECT_EQ(region.num_points, 812);
  EXPECT_DOUBLE_EQ(region.offset, 0.25);
  EXPECT_DOUBLE_EQ(region.area, 0.84);
  ASSERT_EQ(region.boundary.size(), 4U);
  EXPECT_TRUE(region.boundary[2].isApprox(Eigen::Vector3d(1, 1, 0.25)));
  ASSERT_EQ(region.holes.size(), 1U);
  EXPECT_EQ(region.holes[0].size(), 4U);
  ASSERT_EQ(region.convex_polygons.size(), 1U);
  EXPECT_DOUBLE_EQ(back.timings_ms.at("total"), 9.25);
  EXPECT_EQ(back.frame, "map");
}

TEST(RegionsJson, OutputFollowsTheContractKeys) {
  const std::string text = to_json(example_document());
  for (const char* key : {"\"format\": \"planemap.regions/1\"", "\"frame\"", "\"regions\"", "\"normal\"", "\"offset\"",
                          "\"centroid\"", "\"num_points\"", "\"area\"", "\"boundary\"", "\"holes\"",
                          "\"convex_polygons\"", "\"timings_ms\""}) {
    EXPECT_NE(text.find(key), std::string::npos) << key;
  }
}

TEST(RegionsJson, EmptyDocumentRoundTrips) {
  const RegionsDocument back = regions_from_json(to_json(RegionsDocument{}));
  EXPECT_TRUE(back.regions.empty());
}

TEST(RegionsJson, MalformedInputNamesTheSourceAndProblem) {
  const auto expect_error = [](const std::string& text, const std::string& fragment) {
    try {
      (void)regions_from_json(text, "bad.json");
      ADD_FAILURE() << "expected InputError for " << text;
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("bad.json"), std::string::npos) << message;
      EXPECT_NE(message.find(fragment), std::string::npos) << message;
    }
  };
  expect_error("{", "not a valid regions file");
  expect_error(R"({"format": "other/1", "frame": "map", "regions": []})", "format");
  expect_error(R"({"format": "planemap.regions/1", "regions": []})", "frame");
  expect_error(R"({"format": "planemap.regions/1", "frame": "map", "regions": [{"id": 1}]})", "normal");
  expect_error(R"({"format": "planemap.regions/1", "frame": "map", "regions": [{"id": 1, "normal": [0, 1]}]})",
               "regions[0].normal");
}

// Numbers the contract cannot hold were converted with a cast: a double id out of int32 range is
// undefined behaviour (UBSan in fuzz/fuzz_regions_json), 3000000000 wrapped to a negative id, 2.5
// points were truncated to 2.
TEST(RegionsJson, NumbersOutOfRangeOrNotFiniteAreRefused) {
  const auto region_with = [](const std::string& key, const std::string& value) {
    std::string region = R"({"id": 1, "normal": [0, 0, 1], "offset": 0, "centroid": [0, 0, 0], "num_points": 3,
                            "area": 1, "boundary": [], "holes": [], "convex_polygons": []})";
    const std::size_t at = region.find("\"" + key + "\": ") + key.size() + 4;
    region.replace(at, region.find_first_of(",}", at) - at, value);
    return R"({"format": "planemap.regions/1", "frame": "map", "regions": [)" + region + "]}";
  };
  EXPECT_EQ(regions_from_json(region_with("id", "2147483647")).regions.at(0).id, 2147483647);
  EXPECT_EQ(regions_from_json(region_with("id", "-1")).regions.at(0).id, -1);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"id", "1e10"}, {"id", "3000000000"}, {"id", "-2147483649"}, {"id", "1.5"}, {"id", "\"7\""},
      {"num_points", "-1"}, {"num_points", "2.5"}, {"num_points", "18446744073709551615"},
      {"offset", "null"}, {"area", "\"1\""}};
  for (const auto& [key, value] : bad) {
    try {
      (void)regions_from_json(region_with(key, value), "bad.json");
      ADD_FAILURE() << key << ": " << value << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("regions[0]." + key), std::string::npos) << e.what();
    }
  }
  // nlohmann refuses 1e400 itself (number overflow): still an InputError naming the source.
  EXPECT_THROW((void)regions_from_json(region_with("offset", "1e400")), InputError);
  EXPECT_THROW((void)regions_from_json(
                   R"({"format": "planemap.regions/1", "frame": "map", "regions": [], "timings_ms": {"map": "x"}})"),
               InputError);
}

// A coordinate beyond 1.8e302 became infinity when rounded to the micrometre and was written as
// null, so the file could not be read back (fuzz/fuzz_regions_json's round-trip property).
TEST(RegionsJson, HugeFiniteValuesRoundTrip) {
  RegionsDocument document = example_document();
  document.regions[0].offset = 1e303;
  document.regions[0].centroid = {-1.5e305, 2e20, 0.5};
  const RegionsDocument back = regions_from_json(to_json(document));
  EXPECT_EQ(back.regions.at(0).offset, 1e303);
  EXPECT_EQ(back.regions.at(0).centroid, Eigen::Vector3d(-1.5e305, 2e20, 0.5));
  EXPECT_EQ(to_json(back), to_json(document));
}

TEST(Labels, RoundTripAndBadSize) {
  test::ScratchDir dir;
  const std::vector<std::int32_t> labels = {-1, 0, 3, 3, -1, 12};
  write_labels(dir / "labels.bin", labels);
  EXPECT_EQ(read_labels(dir / "labels.bin"), labels);
  std::ofstream(dir / "odd.bin", std::ios::binary) << "abcde";
  EXPECT_THROW((void)read_labels(dir / "odd.bin"), InputError);
  EXPECT_THROW((void)read_labels(dir / "missing.bin"), InputError);
}

}  // namespace
}  // namespace planemap

namespace planemap {
namespace {

TEST(RegionsPly, OneFacePerConvexPolygonWithItsRegionId) {
  test::ScratchDir dir;
  RegionsDocument document = example_document();
  write_regions_ply(dir / "regions.ply", document);
  std::ifstream in(dir / "regions.ply");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("element vertex 4\n"), std::string::npos) << text;
  EXPECT_NE(text.find("element face 1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n4 0 1 2 3 7\n"), std::string::npos) << text;
}

}  // namespace
}  // namespace planemap
