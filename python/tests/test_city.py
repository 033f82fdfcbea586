"""Random plane extraction on the non-ground points of a simulated Velodyne street scan; the city map
(planemap.CityMapper, planemap.city: same regions and labels as `planemap city`, defaults equal to C++,
errors as ValueError); Mean Shift on known clusters."""

import dataclasses
import json
import subprocess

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


# --- the city map (CityMapper, city) and Mean Shift ---------------------------------------------


@pytest.fixture(scope="module")
def drive():
    """Two HDL-64E scans 2 m apart along the simulated street, points in the sensor frame."""
    return planemap.simulate("street", sensor="velodyne", trajectory=True, num_scans=2, step_m=2.0, sensor_frame=True,
                             seed=2)


def test_city_config_defaults_match_cpp():
    assert planemap.CityConfig().to_dict() == _planemap.default_city_config()
    assert planemap.MeanShiftSettings().to_dict() == _planemap.default_mean_shift_settings()
    # the sections that differ from their structs' defaults, as CityMapConfig sets them
    config = planemap.CityConfig()
    assert config.ground_planes.inlier_distance == 0.05 and config.ground_planes.min_inliers == 200
    assert config.ground_segments.mean_shift.bandwidth == 2.0 and config.ground_segments.min_segment_points == 50
    assert planemap.CityMapper(config).config.to_dict() == config.to_dict()


def test_city_config_round_trips_through_cpp_and_is_documented():
    config = planemap.CityConfig(ground_sample_stride=2)
    config.ground.method = "grid"
    config.segments.mean_shift.kernel = "gaussian"
    config.segments.mean_shift.max_cells = 1000
    config.merge.max_gap_m = 1.5
    config.outline.min_cells = 6
    assert _planemap.check_city_config(config.to_dict()) == config.to_dict()
    assert _planemap.check_city_config({"merge": {"max_gap_m": 1.5}})["merge"]["max_gap_m"] == 1.5
    with pytest.raises(ValueError, match=r"merge\.max_gap: unknown parameter"):
        _planemap.check_city_config({"merge": {"max_gap": 1.5}})
    for cls in (planemap.CityConfig, planemap.CityOutlineSettings, planemap.CityMergeSettings,
                planemap.SegmentationSettings, planemap.MeanShiftSettings, planemap.CityScanResult,
                planemap.CityResult, planemap.MeanShiftResult):
        for f in dataclasses.fields(cls):
            assert f.name in cls.__doc__, f"{cls.__name__}.{f.name} is not in its docstring"


def test_city_bad_parameters_raise_value_error_naming_them():
    with pytest.raises(ValueError, match=r"city: merge\.max_angle_deg must be in \(0, 90\)"):
        planemap.CityMapper(planemap.CityConfig(merge=planemap.CityMergeSettings(max_angle_deg=95.0)))
    config = planemap.CityConfig()
    config.outline.min_cells = 2
    with pytest.raises(ValueError, match=r"outline\.min_cells must be >= 3"):
        config.validate()
    config = planemap.CityConfig(ground_sample_stride=0)
    with pytest.raises(ValueError, match="ground_sample_stride"):
        planemap.CityMapper(config)
    with pytest.raises(ValueError, match=r"city: num_threads must be in \[0, 256\]"):
        planemap.CityMapper(planemap.CityConfig(num_threads=-1))
    config = planemap.CityConfig()
    config.segments.mean_shift.bandwidth = -1.0
    with pytest.raises(ValueError, match=r"city: segments: .*bandwidth"):
        config.validate()
    config = planemap.CityConfig()
    config.ground_segments.mean_shift.kernel = "box"
    with pytest.raises(ValueError, match=r"ground_segments\.mean_shift\.kernel: unknown Mean Shift kernel 'box'"):
        planemap.CityMapper(config)
    config = planemap.CityConfig()
    config.planes.min_inliers = "many"
    with pytest.raises(ValueError, match=r"planes\.min_inliers: expected an integer"):
        planemap.CityMapper(config)
    with pytest.raises(TypeError):
        planemap.CityMapper(planemap.OdometryConfig())
    mapper = planemap.CityMapper()
    with pytest.raises(ValueError, match="points"):
        mapper.add_scan(np.zeros((10, 2)))
    nan_pose = np.eye(4)
    nan_pose[0, 3] = np.nan
    with pytest.raises(ValueError, match="T_map_sensor"):
        mapper.add_scan(np.ones((10, 3)), nan_pose)
    with pytest.raises(ValueError, match=r"poses: expected one pose per scan \(2\), got 1"):
        planemap.city([np.ones((10, 3)), np.ones((10, 3))], [np.eye(4)])
    # a scan without three finite points: an empty local map, the global map untouched
    empty = mapper.add_scan(np.full((5, 3), np.nan))
    assert empty.local == [] and np.array_equal(empty.labels, np.full(5, -1, dtype=np.int32))
    assert mapper.num_scans == 0 and mapper.global_map() == []
    with pytest.raises(ValueError, match="labels: expected a 1-D array of integer region ids"):
        mapper.current_ids(np.array([0.5, 1.0]))
    np.testing.assert_array_equal(mapper.current_ids(np.array([-1, 7])), [-1, 7])  # unknown ids stay as they are


def test_city_equals_cli(drive, cli, tmp_path):
    files = []
    for i, scan in enumerate(drive.scans):
        files.append(tmp_path / f"scan_{i}.pcd")
        planemap.write_cloud(files[-1], scan.cloud)
    poses_file = tmp_path / "poses.txt"
    np.savetxt(poses_file, np.stack([scan.T_world_sensor[:3, :].ravel() for scan in drive.scans]), fmt="%.17g")
    completed = subprocess.run([cli, "--quiet", "city", *map(str, files), "--poses", str(poses_file), "-o",
                                str(tmp_path / "city"), "--labels-out"], capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr
    document = json.loads((tmp_path / "city" / "regions.json").read_text())
    poses = np.loadtxt(poses_file).reshape(-1, 3, 4)  # the same doubles the CLI read
    clouds = [planemap.read_cloud(f) for f in files]
    result = planemap.city(clouds, poses)

    kinds = [r.kind for r in result.regions]
    assert "ground" in kinds and kinds.count("plane") >= 5
    assert len(result.regions) == len(document["regions"])
    for ours, theirs in zip(result.regions, document["regions"]):
        assert (ours.id, ours.kind) == (theirs["id"], theirs["kind"])
        assert ours.area == pytest.approx(theirs["area"], abs=1e-6)
        np.testing.assert_allclose(ours.normal, theirs["normal"], rtol=0, atol=1e-6)
        assert ours.boundary.shape[1] == 3 and len(ours.convex_polygons) >= 1
    assert len(result.labels) == 2
    for i, labels in enumerate(result.labels):
        cli_labels = np.fromfile(tmp_path / "city" / "labels" / f"{i:06d}.label", dtype="<i4")
        assert labels.dtype == np.int32 and len(labels) == len(clouds[i])
        np.testing.assert_array_equal(labels, cli_labels)
        assert set(np.unique(labels)) - {-1} <= {r.id for r in result.regions}
    # scan 1 merges segments that scan 0 saw apart: scan 0's labels as returned then have ids the final map
    # no longer has, and the CLI's label files (equal to result.labels) have the surviving ids
    assert (result.scans[0].labels != result.labels[0]).sum() > 1000

    # the per-scan results: labels of this scan's regions, obstacles = finite points in no region
    for scan, cloud in zip(result.scans, clouds):
        assert scan.frame == "map" and {"ground", "planes", "ground_planes", "outlines", "merge", "total"} <= set(scan.timings_ms)
        assert {r.id for r in scan.local} >= set(np.unique(scan.labels)) - {-1}
        finite = np.isfinite(cloud.points).all(axis=1)
        np.testing.assert_array_equal(scan.obstacles, np.flatnonzero((scan.labels < 0) & finite).astype(np.uint64))
        assert scan.ground.mask.shape == (len(cloud),) and scan.ground.method == "piecewise"
        ground_ids = {r.id for r in scan.local if r.kind == "ground"}
        assert np.isin(scan.labels[scan.ground.mask], list(ground_ids)).all()  # every ground point is ground

    # scan by scan with CityMapper: the same map; the map frame is the world (poses = truth)
    mapper = planemap.CityMapper()
    for cloud, T in zip(clouds, poses):
        mapper.add_scan(cloud, np.vstack([T, [0, 0, 0, 1]]))
    assert mapper.num_scans == 2 and mapper.num_segments >= len(result.regions) and mapper.memory_bytes > 0
    assert [(r.id, r.area) for r in mapper.global_map()] == [(r.id, r.area) for r in result.regions]
    road = max((r for r in result.regions if r.kind == "ground"), key=lambda r: r.area)
    np.testing.assert_allclose(road.normal, [0.0, 0.0, 1.0], atol=0.02)


def test_mean_shift_finds_known_clusters():
    rng = np.random.default_rng(5)
    centres = np.array([[0.0, 0.0], [6.0, 0.0], [0.0, 8.0]])
    sizes = [300, 200, 100]
    truth = np.repeat(np.arange(3), sizes)
    xy = np.vstack([rng.normal(c, 0.3, (n, 2)) for c, n in zip(centres, sizes)])
    order = rng.permutation(len(xy))
    xy, truth = xy[order], truth[order]
    xy[7] = np.nan
    for kernel in ("flat", "gaussian"):
        result = planemap.mean_shift(xy, planemap.MeanShiftSettings(bandwidth=1.0, kernel=kernel))
        assert result.modes.shape == (3, 2) and result.labels.dtype == np.int32
        assert result.labels[7] == -1
        keep = np.arange(len(xy)) != 7
        expected = np.array(sizes) - np.bincount([truth[7]], minlength=3)
        np.testing.assert_array_equal(result.cluster_sizes, expected)  # largest first
        np.testing.assert_allclose(result.modes, centres, atol=0.15)
        np.testing.assert_array_equal(result.labels[keep], truth[keep])  # clusters in size order = truth's order
    # a bandwidth wider than the gaps joins them; empty input gives an empty result
    assert len(planemap.mean_shift(xy, planemap.MeanShiftSettings(bandwidth=10.0, min_saddle_ratio=0.0)).modes) == 1
    empty = planemap.mean_shift(np.zeros((0, 2)))
    assert empty.modes.shape == (0, 2) and len(empty.labels) == 0


def test_mean_shift_errors():
    with pytest.raises(ValueError, match="bandwidth"):
        planemap.mean_shift(np.zeros((4, 2)), planemap.MeanShiftSettings(bandwidth=0.0))
    with pytest.raises(ValueError, match="merge_fraction"):
        planemap.MeanShiftSettings(merge_fraction=3.0).validate()
    with pytest.raises(ValueError, match="kernel: unknown Mean Shift kernel 'box'"):
        planemap.mean_shift(np.zeros((4, 2)), planemap.MeanShiftSettings(kernel="box"))
    with pytest.raises(ValueError, match=r"points: expected an \(N, 2\) array of numbers, got shape \(4, 3\)"):
        planemap.mean_shift(np.zeros((4, 3)))
    with pytest.raises(TypeError):
        planemap.mean_shift(np.zeros((4, 2)), planemap.PlaneExtractionSettings())


def test_city_mapper_state_resumes_the_same_map(drive, tmp_path):
    whole = planemap.CityMapper()
    for scan in drive.scans:
        whole.add_scan(scan.cloud, scan.T_world_sensor)
    first = planemap.CityMapper()
    first.add_scan(drive.scans[0].cloud, drive.scans[0].T_world_sensor)
    first.save_state(tmp_path / "city.state")
    resumed = planemap.CityMapper()
    resumed.load_state(tmp_path / "city.state")
    assert resumed.num_scans == 1
    resumed.add_scan(drive.scans[1].cloud, drive.scans[1].T_world_sensor)
    assert [r.id for r in resumed.global_map()] == [r.id for r in whole.global_map()]
    assert [r.area for r in resumed.global_map()] == [r.area for r in whole.global_map()]
    (tmp_path / "cut.state").write_bytes((tmp_path / "city.state").read_bytes()[:60])
    with pytest.raises(planemap.InputError, match="cut.state"):
        resumed.load_state(tmp_path / "cut.state")
    assert resumed.num_scans == 2
