#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "planemap/config.hpp"
#include "planemap/error.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

std::string error_of(const std::string& yaml) {
  try {
    (void)config_from_yaml(yaml, "my.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsRoundTripThroughYaml) {
  PlanemapConfig defaults;
  const PlanemapConfig back = config_from_yaml(to_yaml(defaults), "defaults");
  EXPECT_EQ(to_yaml(back), to_yaml(defaults));
  EXPECT_EQ(back.simulation.scene, defaults.simulation.scene);
  EXPECT_DOUBLE_EQ(back.simulation.range_noise_sigma, defaults.simulation.range_noise_sigma);
}

TEST(Config, KeysOverrideOnlyWhatTheyName) {
  const PlanemapConfig config = config_from_yaml(
      "simulation:\n  scene: street\n  seed: 42\n  trajectory: true\nrender:\n  color_by: height\n", "my.yaml");
  EXPECT_EQ(config.simulation.scene, SceneKind::kStreet);
  EXPECT_EQ(config.simulation.seed, 42U);
  EXPECT_TRUE(config.simulation.trajectory);
  EXPECT_EQ(config.render.color_by, ColorBy::kHeight);
  EXPECT_EQ(config.simulation.sensor, PlanemapConfig{}.simulation.sensor);
}

TEST(Config, EveryDefaultIsDocumented) {
  const std::string yaml = to_yaml(PlanemapConfig{});
  std::istringstream lines(yaml);
  std::string line;
  int parameters = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("  ", 0) != 0) continue;
    ++parameters;
    EXPECT_NE(line.find("  # "), std::string::npos) << "undocumented: " << line;
  }
  EXPECT_GE(parameters, 10);
}

TEST(Config, ErrorsNameTheFileAndTheKey) {
  EXPECT_NE(error_of("simulation:\n  seed: abc\n").find("my.yaml: simulation.seed: expected an unsigned integer, got 'abc'"),
            std::string::npos);
  EXPECT_NE(error_of("simulation:\n  sede: 1\n").find("simulation.sede: unknown parameter"), std::string::npos);
  EXPECT_NE(error_of("simulaton:\n  seed: 1\n").find("simulaton: unknown section"), std::string::npos);
  EXPECT_NE(error_of("simulation:\n  scene: moon\n").find("simulation.scene"), std::string::npos);
  EXPECT_NE(error_of("simulation: [1, 2\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(error_of("- 1\n- 2\n").find("expected a mapping"), std::string::npos);
}

// A key that is not a plain name (YAML allows lists, mappings and null as keys) escaped as
// yaml-cpp's own BadConversion instead of an InputError (fuzz/regressions/config/*_key.yaml).
TEST(Config, KeysThatAreNotNamesAreInputErrors) {
  EXPECT_NE(error_of("? [a, b]\n: 1\n").find("my.yaml: the key at line 1 is not a name"), std::string::npos);
  EXPECT_NE(error_of("growing:\n  ? [a]\n  : 1\n").find("my.yaml: growing.the key at line 2 is not a name"),
            std::string::npos);
  EXPECT_NE(error_of("~: 1\n").find("is not a name"), std::string::npos);
  EXPECT_NE(error_of("growing:\n  {a: 1}: 2\n").find("is not a name"), std::string::npos);
}

// .nan was accepted but written back as "nan", which yaml-cpp does not read as a number
// (fuzz_config's round-trip property; fuzz/regressions/config/nan.yaml).
TEST(Config, NotANumberAndInfinityReadBack) {
  const PlanemapConfig config =
      config_from_yaml("growing:\n  max_plane_distance: .nan\nmap:\n  resolution: .inf\n", "my.yaml");
  EXPECT_TRUE(std::isnan(config.regions.growing.max_plane_distance));
  const std::string yaml = to_yaml(config);
  EXPECT_NE(yaml.find("max_plane_distance: .nan"), std::string::npos);
  const PlanemapConfig back = config_from_yaml(yaml, "printed");
  EXPECT_TRUE(std::isnan(back.regions.growing.max_plane_distance));
  EXPECT_EQ(to_yaml(back), yaml);
}

TEST(Config, SelfFilterBodiesReadWriteAndRoundTrip) {
  const PlanemapConfig config = config_from_yaml(
      "filters:\n  self_filter_in_sensor_frame: true\n  self_filter_padding: 0.03\n"
      "  self_filter_bodies: [{shape: box, xyz: [0.1, 0, -0.4], rpy_deg: [0, 0, 90], half_extents: [0.2, 0.15, 0.3]},\n"
      "                       {shape: capsule, xyz: [0, 0.3, -0.6], radius: 0.08, half_length: 0.2}]\n",
      "robot.yaml");
  const SelfFilterConfig& self = config.regions.self_filter;
  EXPECT_TRUE(self.frame_is_sensor);
  EXPECT_DOUBLE_EQ(self.padding, 0.03);
  ASSERT_EQ(self.bodies.size(), 2U);
  EXPECT_EQ(self.bodies[0].shape, ConvexBody::Shape::kBox);
  EXPECT_TRUE(self.bodies[0].T_frame_body.translation().isApprox(Eigen::Vector3d(0.1, 0, -0.4)));
  EXPECT_TRUE((self.bodies[0].T_frame_body.rotation() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(self.bodies[0].half_extents.isApprox(Eigen::Vector3d(0.2, 0.15, 0.3)));
  EXPECT_EQ(self.bodies[1].shape, ConvexBody::Shape::kCapsule);
  EXPECT_DOUBLE_EQ(self.bodies[1].radius, 0.08);
  EXPECT_DOUBLE_EQ(self.bodies[1].half_length, 0.2);
  // What to_yaml writes reads back to the same bodies.
  const PlanemapConfig back = config_from_yaml(to_yaml(config), "back.yaml");
  ASSERT_EQ(back.regions.self_filter.bodies.size(), 2U);
  for (std::size_t b = 0; b < 2; ++b) {
    EXPECT_TRUE(back.regions.self_filter.bodies[b].T_frame_body.isApprox(self.bodies[b].T_frame_body, 1e-9)) << b;
    EXPECT_EQ(back.regions.self_filter.bodies[b].shape, self.bodies[b].shape);
  }
  EXPECT_EQ(to_yaml(back), to_yaml(config));
}

TEST(Config, BadSelfFilterBodiesNameTheBodyAndTheKey) {
  EXPECT_NE(error_of("filters:\n  self_filter_bodies: [{shape: cone}]\n").find("my.yaml: filters.self_filter_bodies: body 0: unknown shape 'cone'"),
            std::string::npos);
  EXPECT_NE(error_of("filters:\n  self_filter_bodies: [{shape: box}, {radius: 1}]\n").find("body 1: shape is missing"),
            std::string::npos);
  EXPECT_NE(error_of("filters:\n  self_filter_bodies: [{shape: box, xyz: [1, 2]}]\n").find("xyz: expected a list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(error_of("filters:\n  self_filter_bodies: [{shape: box, colour: red}]\n").find("unknown key 'colour'"), std::string::npos);
  EXPECT_NE(error_of("filters:\n  self_filter_bodies: {shape: box}\n").find("expected a list of bodies"), std::string::npos);
}

TEST(Config, EmptyDocumentKeepsDefaults) {
  EXPECT_EQ(to_yaml(config_from_yaml("", "empty.yaml")), to_yaml(PlanemapConfig{}));
}

TEST(Config, LoadConfigNamesAMissingFile) {
  test::ScratchDir dir;
  EXPECT_THROW((void)load_config(dir / "missing.yaml"), InputError);
  std::ofstream(dir / "ok.yaml") << "simulation:\n  num_scans: 7\n";
  EXPECT_EQ(load_config(dir / "ok.yaml").simulation.num_scans, 7);
}

}  // namespace
}  // namespace planemap
