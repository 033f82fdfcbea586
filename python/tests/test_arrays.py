"""Points in: (N, 3) float32 / float64 in any memory order, clear ValueErrors otherwise."""

import numpy as np
import pytest

import planemap


def test_shape_and_dtype_errors():
    pipeline = planemap.RegionPipeline()
    with pytest.raises(ValueError, match=r"expected an \(N, 3\) array, got shape \(10, 2\)"):
        pipeline.update(np.zeros((10, 2)))
    with pytest.raises(ValueError, match=r"got shape \(30,\)"):
        pipeline.update(np.zeros(30))
    with pytest.raises(ValueError, match="expected float32 or float64 coordinates, got dtype int64"):
        pipeline.update(np.zeros((10, 3), dtype=np.int64))
    with pytest.raises(TypeError, match="expected an \\(N, 3\\) numpy array or a planemap.Cloud, got list"):
        pipeline.update([[0.0, 0.0, 0.0]])


def test_inf_is_refused_nan_is_skipped():
    points = np.random.default_rng(0).uniform(-1, 1, (100, 3))
    points[7, 1] = np.inf
    with pytest.raises(ValueError, match="point 7 has an infinite coordinate"):
        planemap.RegionPipeline().update(points)
    points[7, 1] = np.nan
    result = planemap.RegionPipeline().update(points)
    assert result.labels.shape == (100,) and result.labels.dtype == np.int32
    assert result.labels[7] == -1


def test_pose_errors():
    points = np.zeros((5, 3))
    with pytest.raises(ValueError, match=r"sensor_pose: expected a \(3,\) position or a \(4, 4\) transform"):
        planemap.RegionPipeline().update(points, sensor_pose=np.zeros(2))
    with pytest.raises(ValueError, match="sensor_pose: the .4, 4. transform must be rigid"):
        planemap.RegionPipeline().update(points, sensor_pose=2.0 * np.eye(4))
    with pytest.raises(ValueError, match="T_map_cloud: the transform must be finite"):
        planemap.RegionPipeline().update(points, T_map_cloud=np.full((4, 4), np.nan))


def _regions(result):
    return [(r.id, tuple(np.round(r.normal, 9)), round(r.offset, 9), r.boundary.shape) for r in result.regions]


def test_float32_float64_c_and_f_order_give_the_same_regions(stairs):
    scan = stairs.scans[0]
    finite = np.isfinite(scan.points).all(axis=1)
    points = scan.points[finite]  # world coordinates near the origin: float32 is exact for the C++ side
    sensor = scan.T_world_sensor
    reference = planemap.RegionPipeline().update(points.astype(np.float32), sensor_pose=sensor)
    assert len(reference.regions) >= 5
    strided = np.empty((2 * len(points), 3))
    strided[::2] = points
    variants = [points, np.asfortranarray(points), np.asfortranarray(points.astype(np.float32)), strided[::2]]
    assert not variants[1].flags.c_contiguous and not variants[3].flags.c_contiguous
    for variant in variants:
        result = planemap.RegionPipeline().update(variant, sensor_pose=sensor)
        assert _regions(result) == _regions(reference)
        np.testing.assert_array_equal(result.labels, reference.labels)


def test_cloud_from_points_keeps_far_coordinates():
    points = np.array([[500000.25, 4000000.5, 10.0], [500001.0, 4000002.0, 11.5]])
    cloud = planemap.Cloud.from_points(points)
    np.testing.assert_array_equal(cloud.origin, [500000.0, 4000000.0, 10.0])
    np.testing.assert_allclose(cloud.points, points, atol=1e-6)
    assert cloud.points_relative.dtype == np.float32
    with pytest.raises(ValueError, match="width x height = 3 x 1 does not match 2 points"):
        planemap.Cloud.from_points(points, width=3, height=1)


def test_points_relative_is_a_view_without_copy(stairs):
    cloud = stairs.scans[0].cloud
    view = cloud.points_relative
    assert view.base is not None and not view.flags.owndata
    assert view.shape == (len(cloud), 3)
    np.testing.assert_array_equal(view.astype(np.float64) + cloud.origin, cloud.points)
    with pytest.raises(ValueError, match="read-only"):
        view[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        cloud.label[0] = 5
