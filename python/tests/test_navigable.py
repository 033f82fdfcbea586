"""planemap.navigable: same result as `planemap navigable`, defaults equal to C++, errors as ValueError."""

import json
import subprocess

import numpy as np
import pytest

import planemap
from planemap import _planemap


def test_config_defaults_match_cpp():
    assert planemap.NavigableConfig().to_dict() == _planemap.default_navigable_config()


def test_bad_parameters_raise_value_error_naming_them():
    config = planemap.NavigableConfig(max_step_height=-1.0)
    with pytest.raises(ValueError, match="max_step_height"):
        config.validate()
    with pytest.raises(ValueError, match="max_step_height"):
        planemap.navigable(np.zeros((10, 3)), config)
    with pytest.raises(ValueError, match="leaf_levels"):
        planemap.navigable(np.zeros((10, 3)), planemap.NavigableConfig(leaf_levels="two"))
    with pytest.raises(ValueError):
        planemap.navigable(np.zeros((10, 2)))
    with pytest.raises(ValueError, match="mesh_sparse_spacing_ratio"):
        planemap.NavigableConfig(mesh_sparse_spacing_ratio=0.5).validate()
    with pytest.raises(ValueError, match="mesh_boundary_extension"):
        planemap.NavigableConfig(mesh_boundary_extension=3.0).validate()
    with pytest.raises(ValueError, match="mesh_sparse_max_edge"):
        planemap.NavigableConfig(mesh_sparse_max_edge=float("nan")).validate()
    with pytest.raises(ValueError, match="max_angle_deg"):
        planemap.NavigableConfig(flying_points=planemap.FlyingPointFilterConfig(max_angle_deg=0.0)).validate()


def test_navigable_equals_cli(cli, tmp_path):
    sim = planemap.simulate("mixed")
    scan = tmp_path / "scan.pcd"
    planemap.write_cloud(scan, sim.scans[0].cloud)
    completed = subprocess.run([cli, "--quiet", "navigable", str(scan), "-o", str(tmp_path / "nav"), "--labels-out"],
                               capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr
    document = json.loads((tmp_path / "nav" / "navigable.json").read_text())
    labels = np.fromfile(tmp_path / "nav" / "labels.bin", dtype="<i4")
    result = planemap.navigable(planemap.read_cloud(scan))
    assert len(result.spaces) == len(document["regions"]) >= 1
    for ours, theirs in zip(result.spaces, document["regions"]):
        assert ours.kind == theirs["kind"] == "navigable"
        assert ours.id == theirs["id"]
        assert ours.area == pytest.approx(theirs["area"], abs=1e-6)
        np.testing.assert_allclose(ours.normal, theirs["normal"], rtol=0, atol=1e-6)
    np.testing.assert_array_equal(result.labels, labels)
    assert result.patches.shape[1:] == (4, 3) and len(result.patch_space) == len(result.patches)
    assert result.mesh_triangles.shape[1] == 3 and result.mesh_triangles.max() < len(result.mesh_vertices)
    assert result.grid.dtype == np.uint8 and set(np.unique(result.grid)) <= {0, 205, 254}
    assert (result.grid == 254).sum() > 1000 and (result.grid == 0).sum() > 100
    # most of the ground's points are in a navigable space
    ground = sim.scans[0].cloud.label == 0
    assert (result.labels[ground] >= 0).mean() > 0.9
