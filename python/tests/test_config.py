"""The config dataclasses mirror the C++ structs: same fields, same defaults, same checks."""

import dataclasses

import numpy as np
import pytest

import planemap
from planemap import _planemap


def test_region_config_defaults_match_cpp():
    assert planemap.RegionConfig().to_dict() == _planemap.default_region_config()


def test_ground_settings_defaults_match_cpp():
    assert planemap.GroundSettings().to_dict() == _planemap.default_ground_settings()


def test_every_dataclass_field_is_documented():
    for cls in (planemap.RegionConfig, planemap.OccupancyMapConfig, planemap.RegionGrowingConfig,
                planemap.BoxFilterConfig, planemap.FlyingPointFilterConfig, planemap.ConcaveHullSettings,
                planemap.ConvexDecompositionSettings, planemap.GroundSettings):
        for f in dataclasses.fields(cls):
            assert f.name in cls.__doc__, f"{cls.__name__}.{f.name} is not in its docstring"


def test_config_round_trips_through_cpp():
    config = planemap.RegionConfig(use_box_filter=True)
    config.box.min_corner = (-1.0, -2.0, -0.5)
    config.map.resolution = 0.03
    config.growing.search_radius = 0.08
    config.map.normal_mode = "pca"
    assert _planemap.check_region_config(config.to_dict()) == config.to_dict()
    assert planemap.RegionPipeline(config).config == config


def test_out_of_range_parameter_is_value_error_with_cpp_message():
    config = planemap.RegionConfig()
    config.map.resolution = -0.02
    with pytest.raises(ValueError, match="resolution"):
        planemap.RegionPipeline(config)
    with pytest.raises(ValueError, match="resolution"):
        config.validate()


@pytest.mark.parametrize(
    "section, name, value, message",
    [
        ("growing", "max_curvature", -1.0, "max_curvature must be finite and >= 0"),
        ("growing", "scan_line_join_distance", 5.0, "scan_line_join_distance must be 0"),
        ("growing", "flat_node_max_normal_angle_deg", 90.0, r"flat_node_max_normal_angle_deg must be in \(0, 90\)"),
        ("growing", "sparse_refit_surface_variance", float("nan"), "sparse_refit_surface_variance must be finite"),
        ("growing", "line_node_attach_distance", 3.0, "line_node_attach_distance must be 0"),
        ("growing", "border_refinement_passes", -1, r"border_refinement_passes must be in \[0, 16\]"),
        (None, "hull_node_extent", 1.5, r"hull_node_extent must be in \[0, 1\]"),
        ("shared_edges", "max_distance", 0.0, r"shared_edges.max_distance must be in \(0, 1\] m"),
        ("shared_edges", "min_angle_deg", 120.0, r"shared_edges.min_angle_deg must be in \(0, 90\] deg"),
    ],
)
def test_region_growing_and_hull_limits_are_value_errors(section, name, value, message):
    config = planemap.RegionConfig()
    setattr(getattr(config, section) if section else config, name, value)
    with pytest.raises(ValueError, match=message):
        planemap.RegionPipeline(config)


def test_wrong_type_names_the_parameter():
    config = planemap.RegionConfig()
    config.growing.min_region_nodes = "many"
    with pytest.raises(ValueError, match=r"growing\.min_region_nodes: expected an integer, got str 'many'"):
        planemap.RegionPipeline(config)
    config = planemap.RegionConfig()
    config.use_box_filter = 1
    with pytest.raises(ValueError, match="use_box_filter: expected a bool"):
        planemap.RegionPipeline(config)
    config = planemap.RegionConfig()
    config.box.min_corner = (0.0, 1.0)
    with pytest.raises(ValueError, match=r"box\.min_corner: expected 3 numbers"):
        planemap.RegionPipeline(config)


def test_unknown_parameter_and_enum_name_are_refused():
    values = planemap.RegionConfig().to_dict()
    values["map"]["resolutoin"] = 0.02
    with pytest.raises(ValueError, match=r"map\.resolutoin: unknown parameter"):
        _planemap.check_region_config(values)
    config = planemap.RegionConfig()
    config.map.normal_mode = "svd"
    with pytest.raises(ValueError, match="unknown normal mode 'svd' \\(ransac \\| pca\\)"):
        planemap.RegionPipeline(config)
    with pytest.raises(ValueError, match="unknown ground method 'flat'"):
        planemap.segment_ground(planemap.simulate("street", "velodyne", width=512).scans[0].cloud,
                                planemap.GroundSettings(method="flat"))


def test_help_is_useful():
    doc = planemap.RegionPipeline.__doc__ + planemap.RegionPipeline.update.__doc__
    for word in ("Parameters", "Returns", "Raises", "sensor_pose", "labels", "convex"):
        assert word in doc


def test_config_of_the_wrong_type_is_type_error():
    with pytest.raises(TypeError, match="expected a planemap.RegionConfig, got dict"):
        planemap.RegionPipeline({"map": {"resolution": 0.02}})
    with pytest.raises(TypeError, match="expected a planemap.GroundSettings, got RegionConfig"):
        planemap.segment_ground(np.zeros((10, 3)), planemap.RegionConfig())


def test_pipeline_keeps_its_own_copy_of_the_config():
    config = planemap.RegionConfig()
    pipeline = planemap.RegionPipeline(config)
    config.map.resolution = 0.5
    assert pipeline.config.map.resolution == 0.02
