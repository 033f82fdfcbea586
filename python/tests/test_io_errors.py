"""Files: round trips, origin, fields, and C++ errors mapped to Python exceptions."""

import numpy as np
import pytest

import planemap


def test_missing_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.pcd"):
        planemap.read_cloud(tmp_path / "nothing.pcd")


def test_truncated_file_is_input_error_with_the_cpp_message(tmp_path):
    path = tmp_path / "cut.pcd"
    planemap.write_cloud(path, np.random.default_rng(1).uniform(0, 1, (100, 3)))
    path.write_bytes(path.read_bytes()[:-40])
    with pytest.raises(planemap.InputError, match=r"cut\.pcd: .*expected 1200 bytes of point data"):
        planemap.read_cloud(path)
    assert issubclass(planemap.InputError, ValueError)


def test_unknown_extension_is_value_error(tmp_path):
    path = tmp_path / "points.foo"
    path.write_text("1 2 3\n")
    with pytest.raises(ValueError, match="foo"):
        planemap.read_cloud(path)


def test_unwritable_output_is_os_error(tmp_path):
    with pytest.raises(OSError):
        planemap.write_cloud(tmp_path / "no" / "such" / "dir" / "x.pcd", np.zeros((3, 3)))


def test_unknown_scene_lists_the_names():
    with pytest.raises(ValueError, match="stairs"):
        planemap.simulate("moon")


def test_round_trip_with_origin_and_fields(tmp_path, stairs):
    cloud = stairs.scans[0].cloud
    path = tmp_path / "scan.pcd"
    planemap.write_cloud(path, cloud)
    back = planemap.read_cloud(path)
    assert (back.width, back.height) == (cloud.width, cloud.height) and back.is_organized
    np.testing.assert_array_equal(back.points, cloud.points)
    np.testing.assert_array_equal(back.label, cloud.label)
    np.testing.assert_allclose(back.sensor_pose, cloud.sensor_pose, atol=1e-6)
    far = np.array([[651234.125, 5123456.5, 210.0], [651235.0, 5123457.25, 211.0]])
    planemap.write_cloud(tmp_path / "far.pcd", far)
    back = planemap.read_cloud(tmp_path / "far.pcd")
    assert back.points.dtype == np.float64 and back.points.shape == (2, 3)
    np.testing.assert_allclose(back.points, far, rtol=0, atol=1e-6)  # origin applied
    assert back.origin[0] == 651234.0


def test_disallowed_nan_names_the_point(tmp_path):
    points = np.zeros((4, 3))
    points[2] = np.nan
    planemap.write_cloud(tmp_path / "nan.pcd", points)
    with pytest.raises(planemap.InputError, match="point 2 has a NaN coordinate"):
        planemap.read_cloud(tmp_path / "nan.pcd", allow_nan=False)


def test_kinect_recording(shared_data):
    cloud = planemap.read_cloud(shared_data / "kinect" / "test0.pcd")
    assert (cloud.width, cloud.height) == (640, 480)
    assert cloud.points.shape == (640 * 480, 3) and cloud.label is not None
    assert "rgba" in cloud.extra_fields
    result = planemap.RegionPipeline().update(cloud)
    assert len(result.regions) > 0
    assert result.labels.shape == (640 * 480,)
    labelled = result.labels >= 0
    assert np.isfinite(cloud.points[labelled]).all()
