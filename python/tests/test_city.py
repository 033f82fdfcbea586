"""Random plane extraction on the non-ground points of a simulated Velodyne street scan."""

import numpy as np
import pytest

import planemap
from planemap import _planemap


@pytest.fixture(scope="module")
def street():
    return planemap.simulate("street", "velodyne", seed=1, width=1024)


def test_plane_settings_defaults_match_cpp():
    assert planemap.PlaneExtractionSettings().to_dict() == _planemap.default_plane_settings()


def test_planes_are_facades_of_the_truth(street):
    scan = street.scans[0]
    ground = planemap.segment_ground(scan.cloud)
    result = planemap.extract_planes(scan.cloud, indices=~ground.mask)
    assert len(result.planes) >= 5 and result.tries >= len(result.planes)
    faces = {f.id: f for f in street.faces}
    points, labels = scan.points, scan.labels
    checked = 0
    for plane in result.planes:
        assert plane.inliers.dtype == np.uint64 and np.all(np.diff(plane.inliers.astype(np.int64)) > 0)
        assert not ground.mask[plane.inliers].any()
        inlier_points = points[plane.inliers]
        distances = inlier_points @ plane.normal - plane.offset  # world coordinates, as the plane
        assert np.sqrt(np.mean(distances ** 2)) == pytest.approx(plane.rms, abs=1e-4)
        assert np.abs(distances).max() < 2 * 0.1  # inliers of the plane before its last refit
        np.testing.assert_allclose(plane.centroid, inlier_points.mean(axis=0), atol=1e-3)
        ids, counts = np.unique(labels[plane.inliers], return_counts=True)
        face = faces.get(int(ids[np.argmax(counts)]))
        if len(plane.inliers) >= 900 and face is not None:
            angle = np.degrees(np.arccos(min(1.0, abs(float(plane.normal @ face.normal)))))
            assert angle < 1.0, (face.object, angle)
            checked += 1
    assert checked >= 4
    # a mask and the same indices give the same planes (the draws are deterministic)
    again = planemap.extract_planes(scan.cloud, indices=np.flatnonzero(~ground.mask))
    assert [len(p.inliers) for p in again.planes] == [len(p.inliers) for p in result.planes]


def test_planes_of_far_coordinates_are_in_world_coordinates():
    rng = np.random.default_rng(4)
    xy = rng.uniform(0, 20, (3000, 2))
    wall = np.column_stack([np.full(3000, 5.0), xy]) + [651000.0, 5120000.0, 100.0]  # the plane x = 651005
    result = planemap.extract_planes(wall, sensor_pose=np.array([651000.0, 5120010.0, 110.0]))
    assert len(result.planes) == 1
    plane = result.planes[0]
    np.testing.assert_allclose(plane.normal, [-1.0, 0.0, 0.0], atol=1e-6)  # toward the sensor
    assert plane.offset == pytest.approx(-651005.0, abs=1e-3)


def test_plane_extraction_errors():
    points = np.zeros((10, 3))
    with pytest.raises(ValueError, match="inlier_distance"):
        planemap.extract_planes(points, planemap.PlaneExtractionSettings(inlier_distance=0.0))
    with pytest.raises(ValueError, match=r"indices: 12 at position 1 is outside \[0, 10\)"):
        planemap.extract_planes(points, indices=np.array([0, 12]))
    with pytest.raises(ValueError, match="a bool mask needs one value per point"):
        planemap.extract_planes(points, indices=np.ones(3, dtype=bool))
    with pytest.raises(ValueError, match="min_inliers: expected a non-negative integer"):
        planemap.extract_planes(points, planemap.PlaneExtractionSettings(min_inliers=-1))
