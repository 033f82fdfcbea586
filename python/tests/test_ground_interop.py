"""segment_ground on a simulated Velodyne street, Open3D interop."""

import numpy as np
import pytest

import planemap


@pytest.fixture(scope="module")
def street():
    return planemap.simulate("street", "velodyne", seed=2, width=1024)


def test_segment_ground_finds_the_road(street):
    scan = street.scans[0]
    result = planemap.segment_ground(scan.cloud)
    assert result.mask.dtype == np.bool_ and result.mask.shape == (len(scan.cloud),)
    assert result.method == "piecewise"
    assert len(result.planes) > 0
    ground_ids = [f.id for f in street.faces if f.steppable and f.normal[2] > 0.99]
    truth = np.isin(scan.labels, ground_ids)
    precision = (truth & result.mask).sum() / result.mask.sum()
    recall = (truth & result.mask).sum() / truth.sum()
    assert precision > 0.9 and recall > 0.8, (precision, recall)
    np.testing.assert_array_equal(result.indices, np.flatnonzero(result.mask))


def test_segment_ground_on_an_array_with_rings_equals_the_cloud(street):
    scan = street.scans[0]
    finite = np.isfinite(scan.points).all(axis=1)
    rows = np.repeat(np.arange(scan.cloud.height), scan.cloud.width)
    from_cloud = planemap.segment_ground(scan.cloud).mask[finite]
    from_array = planemap.segment_ground(scan.points[finite], sensor_pose=scan.T_world_sensor, rings=rows[finite]).mask
    np.testing.assert_array_equal(from_array, from_cloud)


def test_ground_errors():
    with pytest.raises(ValueError, match="sensor_height_m"):
        planemap.segment_ground(np.random.default_rng(0).uniform(-5, 5, (100, 3)),
                                planemap.GroundSettings(sensor_height_m=-1.0))
    with pytest.raises(ValueError, match="rings: expected one integer per point"):
        planemap.segment_ground(np.zeros((10, 3)), rings=np.zeros(3))
    with pytest.raises(ValueError):
        planemap.segment_ground(np.zeros((0, 3)))


def test_open3d_round_trip(stairs):
    o3d = pytest.importorskip("open3d")
    cloud = stairs.scans[0].cloud
    pcd = planemap.to_open3d(cloud)
    assert isinstance(pcd, o3d.geometry.PointCloud)
    finite = np.isfinite(cloud.points).all(axis=1)
    np.testing.assert_array_equal(planemap.from_open3d(pcd), cloud.points[finite])
    with pytest.raises(TypeError, match="expected an open3d.geometry.PointCloud"):
        planemap.from_open3d(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="colors must have the points' shape"):
        planemap.to_open3d(np.zeros((3, 3)), colors=np.zeros((2, 3)))
