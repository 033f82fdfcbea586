#pragma once
/// @file config.hpp
/// @brief Every tunable parameter of planemap in one YAML document: `planemap config` prints the
/// defaults, `--config FILE.yaml` overrides any of them. Sections mirror the library's config structs.

#include <filesystem>
#include <string>

#include "planemap/city_map.hpp"
#include "planemap/navigable_space.hpp"
#include "planemap/odometry.hpp"
#include "planemap/planar_region_pipeline.hpp"
#include "planemap/render.hpp"
#include "planemap/simulate.hpp"

namespace planemap {

/// All settings, one member per section of the YAML document.
struct PlanemapConfig {
  SimulationConfig simulation;
  PlanarRegionConfig regions;  ///< Sections filters, map, growing, polygons.
  RenderSettings render;
  CityMapConfig city;          ///< Section city (`planemap city`).
  NavigableSpaceConfig navigable;  ///< Section navigable (`planemap navigable`).
  OdometryConfig odometry;         ///< Section odometry (`planemap odometry`).
};

/// The YAML text of @p config, one commented line per parameter (units and meaning).
[[nodiscard]] std::string to_yaml(const PlanemapConfig& config);

/// Applies the keys of a YAML document on top of @p base. Keys that are absent keep base's value.
/// @throws InputError naming @p source for malformed YAML, an unknown section or key, or a value of
///         the wrong type (e.g. "config.yaml: simulation.seed: expected an unsigned integer, got 'abc'").
[[nodiscard]] PlanemapConfig config_from_yaml(const std::string& text, const std::string& source,
                                              const PlanemapConfig& base = {});

/// Reads a YAML config file on top of the defaults. @throws InputError naming the file.
[[nodiscard]] PlanemapConfig load_config(const std::filesystem::path& file);

}  // namespace planemap
