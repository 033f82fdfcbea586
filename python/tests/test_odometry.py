"""planemap.Odometry: same poses as `planemap odometry`, defaults equal to C++, errors as ValueError."""

import subprocess

import numpy as np
import pytest

import planemap
from planemap import _planemap


@pytest.fixture(scope="module")
def drive():
    return planemap.simulate("street", sensor="velodyne", trajectory=True, num_scans=4, step_m=1.0, sensor_frame=True)


def test_config_defaults_match_cpp():
    assert planemap.OdometryConfig().to_dict() == _planemap.default_odometry_config()


def test_bad_parameters_raise_value_error_naming_them():
    with pytest.raises(ValueError, match="voxel_size_m"):
        planemap.Odometry(planemap.OdometryConfig(voxel_size_m=0.0))
    config = planemap.OdometryConfig()
    config.geometry.histogram_bins = 0
    with pytest.raises(ValueError, match="histogram_bins"):
        config.validate()
    with pytest.raises(TypeError):
        planemap.Odometry(planemap.RegionConfig())
    odometry = planemap.Odometry()
    with pytest.raises(planemap.InputError, match="no finite point"):
        odometry.register(np.zeros((10, 3)))  # all at the sensor: inside min_range_m
    with pytest.raises(ValueError):
        odometry.register(np.zeros((10, 2)))
    assert odometry.poses.shape == (0, 4, 4)


def test_drive_follows_the_truth_and_equals_cli(drive, cli, tmp_path):
    odometry = planemap.Odometry()
    steps = [odometry.register(scan.cloud) for scan in drive.scans]
    assert odometry.poses.shape == (4, 4, 4)
    truth = [np.linalg.inv(drive.scans[0].T_world_sensor) @ scan.T_world_sensor for scan in drive.scans]
    assert np.linalg.norm(odometry.poses[-1][:3, 3] - truth[-1][:3, 3]) < 0.2
    assert all(step.converged for step in steps[1:])
    assert set(steps[1].timings_ms) == {"preprocess", "descriptors", "matching", "ransac", "icp", "map_update", "total"}
    assert len(odometry.global_map()) > 10000
    # the CLI on the same scans writes the same poses (KITTI: the first 3 rows)
    files = []
    for i, scan in enumerate(drive.scans):
        files.append(tmp_path / f"scan_{i}.pcd")
        planemap.write_cloud(files[-1], scan.cloud)
    completed = subprocess.run([cli, "--quiet", "odometry", *map(str, files), "--poses-out", str(tmp_path / "poses.txt")],
                               capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr
    cli_poses = np.loadtxt(tmp_path / "poses.txt").reshape(-1, 3, 4)
    np.testing.assert_allclose(odometry.poses[:, :3, :], cli_poses, atol=1e-6)


def test_align_scans_and_resume(drive, tmp_path):
    step = planemap.align_scans(drive.scans[1].cloud, drive.scans[0].cloud)
    truth = np.linalg.inv(drive.scans[0].T_world_sensor) @ drive.scans[1].T_world_sensor
    assert np.linalg.norm(step.T_map_sensor[:3, 3] - truth[:3, 3]) < 0.2
    first = planemap.Odometry()
    for scan in drive.scans[:2]:
        first.register(scan.cloud)
    first.save_state(tmp_path / "state.bin")
    resumed = planemap.Odometry()
    resumed.load_state(tmp_path / "state.bin")
    np.testing.assert_array_equal(resumed.poses, first.poses)
    (tmp_path / "cut.bin").write_bytes((tmp_path / "state.bin").read_bytes()[:50])
    with pytest.raises(planemap.InputError, match="cut.bin"):
        planemap.Odometry().load_state(tmp_path / "cut.bin")
