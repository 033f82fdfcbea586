"""The Python API gives what the C++ CLI gives on the same input."""

import json
import subprocess

import numpy as np
import pytest

import planemap


def run_cli(cli, *args):
    completed = subprocess.run([cli, "--quiet", *map(str, args)], capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr
    return completed


def compare(document, labels, result):
    """Regions JSON (rounded to 1e-6 by the writer) and labels vs a RegionResult."""
    regions = document["regions"]
    assert len(result.regions) == len(regions) > 0
    for ours, theirs in zip(result.regions, regions):
        assert ours.id == theirs["id"]
        assert ours.kind == theirs["kind"]
        np.testing.assert_allclose(ours.normal, theirs["normal"], rtol=0, atol=1e-6)
        assert ours.offset == pytest.approx(theirs["offset"], abs=1e-6)
        assert ours.area == pytest.approx(theirs["area"], abs=1e-6)
        assert ours.num_points == theirs["num_points"]
        np.testing.assert_allclose(ours.boundary, np.array(theirs["boundary"]).reshape(-1, 3), rtol=0, atol=1e-6)
        assert len(ours.convex_polygons) == len(theirs["convex_polygons"])
        assert len(ours.holes) == len(theirs["holes"])
    np.testing.assert_array_equal(result.labels, labels)


def test_regions_equal_cli_on_a_simulated_scan(cli, stairs, tmp_path):
    scan = tmp_path / "scan.pcd"
    planemap.write_cloud(scan, stairs.scans[0].cloud)
    run_cli(cli, "regions", scan, "-o", tmp_path / "r.json", "--labels-out", tmp_path / "l.bin")
    document = json.loads((tmp_path / "r.json").read_text())
    labels = np.fromfile(tmp_path / "l.bin", dtype="<i4")
    # the same cloud read back, and the simulated cloud itself (no file in between)
    compare(document, labels, planemap.RegionPipeline().update(planemap.read_cloud(scan)))
    compare(document, labels, planemap.RegionPipeline().update(stairs.scans[0].cloud))


def test_incremental_regions_equal_cli_over_two_scans(cli, stairs, tmp_path):
    files = []
    for i, s in enumerate(stairs.scans):
        files.append(tmp_path / f"scan_{i}.pcd")
        planemap.write_cloud(files[-1], s.cloud)
    run_cli(cli, "regions", *files, "-o", tmp_path / "r.json", "--labels-out", tmp_path / "l.bin")
    pipeline = planemap.RegionPipeline()
    labels = []
    for f in files:
        result = pipeline.update(planemap.read_cloud(f))
        labels.append(result.labels)
    compare(json.loads((tmp_path / "r.json").read_text()), np.fromfile(tmp_path / "l.bin", dtype="<i4"),
            planemap.RegionResult(result.regions, np.concatenate(labels)))


def test_box_filter_and_sensor_origin_equal_cli(cli, stairs, tmp_path):
    """An unorganized XYZ file without a pose: --sensor-origin on the CLI, sensor_pose= in Python."""
    scan = stairs.scans[0]
    points = scan.points[np.isfinite(scan.points).all(axis=1)]
    xyz = tmp_path / "scan.xyz"
    planemap.write_cloud(xyz, points)
    sensor = scan.T_world_sensor[:3, 3]
    config = planemap.RegionConfig(use_box_filter=True)
    config.box.min_corner = (-0.5, -1.5, -0.5)
    config.box.max_corner = (3.0, 1.5, 2.0)
    (tmp_path / "c.yaml").write_text("filters:\n  use_box_filter: true\n  box_min: [-0.5, -1.5, -0.5]\n"
                                     "  box_max: [3.0, 1.5, 2.0]\n")
    run_cli(cli, "--config", tmp_path / "c.yaml", "regions", xyz, "--sensor-origin", *sensor,
            "-o", tmp_path / "r.json", "--labels-out", tmp_path / "l.bin")
    result = planemap.RegionPipeline(config).update(planemap.read_cloud(xyz), sensor_pose=sensor)
    compare(json.loads((tmp_path / "r.json").read_text()), np.fromfile(tmp_path / "l.bin", dtype="<i4"), result)
    assert (result.labels[(points[:, 0] > 3.0)] == -1).all()  # outside the box
