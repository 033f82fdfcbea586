#pragma once
// The C++ settings structs as nested Python dicts (the dataclasses in python/planemap/ are built
// from and checked against these), and back.

#include <pybind11/pybind11.h>

#include <string>

#include "planemap/city_map.hpp"
#include "planemap/ground_segmentation.hpp"
#include "planemap/mean_shift.hpp"
#include "planemap/navigable_space.hpp"
#include "planemap/odometry.hpp"
#include "planemap/planar_region_pipeline.hpp"
#include "planemap/plane_extraction.hpp"

namespace planemap::python {

namespace py = pybind11;

/// Every user-facing member of @p config, nested like the C++ struct (box, flying_points, map,
/// growing, hull, decomposition). Vectors are 3-tuples, enums their names.
[[nodiscard]] py::dict region_config_to_dict(const PlanarRegionConfig& config);
/// The defaults with the keys of @p values applied, then validated.
/// @throws py::value_error for an unknown key or a value of the wrong type (naming "section.key");
///         planemap::InvalidArgument from validate() for an out-of-range value.
[[nodiscard]] PlanarRegionConfig region_config_from_dict(const py::dict& values);

/// "auto", "piecewise", "ring_plane" or "grid".
[[nodiscard]] std::string ground_method_name(GroundMethod method);

[[nodiscard]] py::dict ground_settings_to_dict(const GroundSegmentationSettings& settings);
/// @throws py::value_error for an unknown key or a wrong type.
[[nodiscard]] GroundSegmentationSettings ground_settings_from_dict(const py::dict& values);

[[nodiscard]] py::dict navigable_config_to_dict(const NavigableSpaceConfig& config);
/// The defaults with the keys of @p values applied, then validated.
/// @throws py::value_error for an unknown key or a wrong type; planemap::InvalidArgument when out of range.
[[nodiscard]] NavigableSpaceConfig navigable_config_from_dict(const py::dict& values);
[[nodiscard]] py::dict odometry_config_to_dict(const OdometryConfig& config);
/// @throws InvalidArgument (validate()) or py::value_error for an unknown key.
[[nodiscard]] OdometryConfig odometry_config_from_dict(const py::dict& values);

[[nodiscard]] py::dict plane_settings_to_dict(const PlaneExtractionSettings& settings);
/// @throws py::value_error for an unknown key or a wrong type.
[[nodiscard]] PlaneExtractionSettings plane_settings_from_dict(const py::dict& values);

/// Kernel names "flat" | "gaussian".
[[nodiscard]] py::dict mean_shift_settings_to_dict(const MeanShiftSettings& settings);
/// The defaults with the keys of @p values applied, then validated.
/// @throws py::value_error for an unknown key or a wrong type; planemap::InvalidArgument when out of range.
[[nodiscard]] MeanShiftSettings mean_shift_settings_from_dict(const py::dict& values);

/// Nested like CityMapConfig: ground, planes, segments (mean_shift), ground_planes, ground_segments,
/// ground_sample_stride, outline, merge.
[[nodiscard]] py::dict city_config_to_dict(const CityMapConfig& config);
/// The defaults with the keys of @p values applied, then validated (CityMapConfig::validate()).
/// @throws py::value_error for an unknown key or a wrong type; planemap::InvalidArgument when out of range.
[[nodiscard]] CityMapConfig city_config_from_dict(const py::dict& values);

}  // namespace planemap::python
