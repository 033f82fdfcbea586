"""City maps after "3D City Models: Mapping Approach using LIDAR technology" (C++ ``plane_extraction.hpp``,
``mean_shift.hpp``, ``city_map.hpp``): random plane extraction from the non-ground points of a
LIDAR scan (Section III-B / Table III), Mean Shift clustering (Section IV), and the local and
global city maps of many scans with poses."""

from __future__ import annotations

import copy
import os
import dataclasses
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence, Union

import numpy as np

from . import _planemap
from .cloud import Cloud, native_or_array
from .ground import GroundResult, GroundSettings, _ground_result
from .regions import CheckedConfig, Region


@dataclass
class PlaneExtractionSettings:
    """Parameters of random plane extraction (C++ ``PlaneExtractionSettings``). Metres.

    The paper names N, epsilon and M without values; the defaults are planemap's, for HDL-64E
    street scans.

    Attributes
    ----------
    num_neighbors : int
        Points of a seed's neighbourhood, the seed included (k nearest); >= 3.
    inlier_distance : float
        epsilon: largest inlier distance from the plane [m]; > 0.
    min_inliers : int
        N: a plane is accepted with more inliers than this; >= 3.
    min_remaining : int
        M: extraction stops when fewer points remain.
    max_consecutive_failures : int
        ... or after this many failed tries in a row; >= 1.
    max_seed_rms : float
        Seed check: RMS distance of the neighbourhood from its own plane at most this [m].
    refine_iterations : int
        Refits on the inliers; >= 1.
    seed : int
        Seed of the random draws (deterministic on every platform).
    """

    num_neighbors: int = 20
    inlier_distance: float = 0.10
    min_inliers: int = 100
    min_remaining: int = 100
    max_consecutive_failures: int = 100
    max_seed_rms: float = 0.03
    refine_iterations: int = 2
    seed: int = 0

    def to_dict(self) -> dict:
        """The dict the C++ side reads."""
        return dataclasses.asdict(self)


@dataclass
class ExtractedPlane:
    """One plane ``normal . p == offset`` in the points' world coordinates.

    Attributes
    ----------
    normal : numpy.ndarray
        (3,) unit normal, oriented toward the sensor.
    offset : float
        [m]
    centroid : numpy.ndarray
        (3,) of the inliers [m].
    rms : float
        RMS distance of the inliers to the plane [m].
    inliers : numpy.ndarray
        Point indices (uint64, ascending).
    """

    normal: np.ndarray
    offset: float
    centroid: np.ndarray
    rms: float
    inliers: np.ndarray


@dataclass
class PlaneExtractionResult:
    """The result of :func:`extract_planes`.

    Attributes
    ----------
    planes : list of ExtractedPlane
        In the order they were found (largest usually first).
    remaining : numpy.ndarray
        Considered finite points in no plane (uint64, ascending).
    tries, failed_tries : int
        Seeds drawn, and how many gave no plane.
    """

    planes: List[ExtractedPlane]
    remaining: np.ndarray
    tries: int
    failed_tries: int


def extract_planes(
    points: Union[Cloud, np.ndarray],
    settings: Optional[PlaneExtractionSettings] = None,
    sensor_pose: Optional[np.ndarray] = None,
    indices: Optional[np.ndarray] = None,
) -> PlaneExtractionResult:
    """Extracts planes one after the other (3D City Models, Table III).

    Parameters
    ----------
    points : Cloud or numpy.ndarray
        A :class:`Cloud` or (N, 3) float32 / float64 points (any memory order).
    settings : PlaneExtractionSettings, optional
    sensor_pose : numpy.ndarray, optional
        (3,) position or (4, 4) pose of the sensor; plane normals point toward it. Default: the
        cloud's own, or the origin for an array.
    indices : numpy.ndarray, optional
        The points to use: indices, or an (N,) bool mask (e.g. ``~segment_ground(...).mask``).
        Default: every finite point.

    Returns
    -------
    PlaneExtractionResult

    Raises
    ------
    ValueError
        Bad settings (the message names the parameter), wrong shapes or dtypes, an index out of
        range.

    Examples
    --------
    >>> scan = planemap.simulate("street", "velodyne").scans[0]
    >>> ground = planemap.segment_ground(scan.cloud)
    >>> planes = planemap.extract_planes(scan.cloud, indices=~ground.mask).planes
    """
    if settings is not None and not isinstance(settings, PlaneExtractionSettings):
        raise TypeError(f"settings: expected a planemap.PlaneExtractionSettings, got {type(settings).__name__}")
    settings = settings if settings is not None else PlaneExtractionSettings()
    if indices is not None:
        indices = np.asarray(indices)
        if indices.dtype == np.bool_:
            if indices.shape != (len(points),):
                raise ValueError(f"indices: a bool mask needs one value per point ({len(points)}), got shape "
                                 f"{indices.shape}")
            indices = np.flatnonzero(indices)
        elif not np.issubdtype(indices.dtype, np.integer):
            raise ValueError(f"indices: expected integer indices or a bool mask, got dtype {indices.dtype}")
    raw = _planemap.extract_planes(native_or_array(points), settings.to_dict(), sensor_pose, indices)
    planes = [ExtractedPlane(**p) for p in raw["planes"]]
    return PlaneExtractionResult(planes, raw["remaining"], raw["tries"], raw["failed_tries"])


@dataclass
class MeanShiftSettings(CheckedConfig):
    """Mean Shift clustering of 2D points (C++ ``MeanShiftSettings``). Metres.

    Attributes
    ----------
    bandwidth : float
        Kernel radius (flat) or standard deviation (Gaussian) [m]; finite and > 0. Gaps wider than
        about this split the points into clusters.
    kernel : str
        ``"flat"`` (K = 1 within the bandwidth, the shadow of the Epanechnikov kernel) or
        ``"gaussian"`` (truncated at 3 bandwidths).
    merge_fraction : float
        Modes closer than this fraction of the bandwidth are merged (transitively); in (0, 2].
    min_saddle_ratio : float
        Persistence merge: clusters within reach merge when the density between them stays at
        least this fraction of the lower peak; in [0, 1] (0: every pair within one bandwidth, 1: none).
    convergence_fraction : float
        A climb stops when it moves less than this fraction of the bandwidth; in (0, 1).
    max_iterations : int
        Most steps of one climb; >= 1.
    max_cells : int
        Grid cells are bandwidth / 3 (flat) or / 2 (Gaussian), larger when the points' extent
        would need more cells than this; >= 1.
    """

    bandwidth: float = 1.0
    kernel: str = "flat"
    merge_fraction: float = 0.5
    min_saddle_ratio: float = 0.5
    convergence_fraction: float = 0.01
    max_iterations: int = 100
    max_cells: int = 4_000_000

    _check = staticmethod(_planemap.check_mean_shift_settings)


@dataclass
class MeanShiftResult:
    """The result of :func:`mean_shift`.

    Attributes
    ----------
    modes : numpy.ndarray
        (K, 2) float64: one per cluster, the point-weighted mean of its merged modes [m].
    cluster_sizes : numpy.ndarray
        (K,) uint64: points per cluster, parallel to ``modes``.
    labels : numpy.ndarray
        (N,) int32: cluster of every input point; -1 for a non-finite point.
    """

    modes: np.ndarray
    cluster_sizes: np.ndarray
    labels: np.ndarray


def mean_shift(points: np.ndarray, settings: Optional[MeanShiftSettings] = None) -> MeanShiftResult:
    """Mean Shift clustering of 2D points (C++ ``mean_shift()``; Comaniciu and Meer).

    Every point climbs the kernel density of the points to a mode; points whose climbs end at the
    same mode are one cluster. Accelerated on a grid of cells (one seed per occupied cell); close
    modes, and clusters joined by a shallow density dip (persistence), are merged.

    Parameters
    ----------
    points : numpy.ndarray
        (N, 2) numbers [m]; rows with NaN or Inf get label -1.
    settings : MeanShiftSettings, optional

    Returns
    -------
    MeanShiftResult
        Clusters ordered by size, largest first (ties by mode x then y). Empty input gives an
        empty result.

    Raises
    ------
    ValueError
        Bad settings (the message names the parameter), or points that are not (N, 2) numbers.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> xy = np.vstack([rng.normal((0, 0), 0.2, (100, 2)), rng.normal((5, 0), 0.2, (50, 2))])
    >>> planemap.mean_shift(xy, planemap.MeanShiftSettings(bandwidth=1.0)).cluster_sizes
    array([100,  50], dtype=uint64)
    """
    if settings is not None and not isinstance(settings, MeanShiftSettings):
        raise TypeError(f"settings: expected a planemap.MeanShiftSettings, got {type(settings).__name__}")
    settings = settings if settings is not None else MeanShiftSettings()
    return MeanShiftResult(**_planemap.mean_shift(points, settings.to_dict()))


@dataclass
class SegmentationSettings:
    """Mean Shift segments of extracted planes (C++ ``SegmentationSettings``).

    Attributes
    ----------
    mean_shift : MeanShiftSettings
        Clustering in each plane's 2D frame.
    min_segment_points : int
        Smaller segments are dropped; >= 1.
    """

    mean_shift: MeanShiftSettings = field(default_factory=MeanShiftSettings)
    min_segment_points: int = 30


@dataclass
class CityOutlineSettings:
    """Outline polygons of the segments (C++ ``CityOutlineSettings``). Metres.

    Attributes
    ----------
    segment_cell_m : float
        Cell side on a plane segment's plane [m], > 0: one hull sample per cell.
    ground_cell_m : float
        Cell side on ground regions [m], > 0.
    alpha_cells : float
        Alpha radius of the concave hull in cells, > 0.71 (a full grid of cells needs 1 / sqrt(2)).
    simplify_cells : float
        Douglas-Peucker tolerance of the outline in cells, >= 0.
    concavity_tolerance_m : float
        Lien-Amato tau [m], >= 0: notches shallower than this do not split a convex piece.
    min_cells : int
        Segments with fewer occupied cells get no outline (and no region), >= 3.
    """

    segment_cell_m: float = 0.25
    ground_cell_m: float = 1.0
    alpha_cells: float = 2.5
    simplify_cells: float = 0.25
    concavity_tolerance_m: float = 0.1
    min_cells: int = 4


@dataclass
class CityMergeSettings:
    """When a local segment and a global segment are the same surface (C++ ``CityMergeSettings``).
    Degrees and metres, in the map frame.

    Attributes
    ----------
    max_angle_deg : float
        Largest angle between their normals [deg], in (0, 90); normals point toward the sensor, so
        the two faces of a thin wall never merge.
    max_offset_m : float
        Largest distance of the local segment's centroid from the global segment's plane [m], > 0.
    max_gap_m : float
        Outline proximity [m], > 0: outlines that overlap or come within this much of each other
        always merge, up to twice this sometimes.
    """

    max_angle_deg: float = 5.0
    max_offset_m: float = 0.1
    max_gap_m: float = 2.0


def _ground_planes() -> PlaneExtractionSettings:
    # Epsilon 5 cm separates the road from a 15 cm kerb-high sidewalk; 200 inliers (C++ CityMapConfig).
    return PlaneExtractionSettings(num_neighbors=30, inlier_distance=0.05, min_inliers=200, min_remaining=200,
                                   max_consecutive_failures=50, max_seed_rms=0.03, refine_iterations=2, seed=0)


def _ground_segments() -> SegmentationSettings:
    # Ground pieces split only by gaps over 2 m (C++ CityMapConfig).
    return SegmentationSettings(mean_shift=MeanShiftSettings(bandwidth=2.0), min_segment_points=50)


@dataclass
class CityConfig(CheckedConfig):
    """Every parameter of the city map (C++ ``CityMapConfig``).

    The defaults are the C++ defaults, for HDL-64E street scans; the test suite checks that they
    match. Nested sections are dataclasses too (``config.merge.max_gap_m = 1.0``).

    Attributes
    ----------
    ground : GroundSettings
        Step 1: ground points (piecewise polar cells when rings are known or recovered).
    planes : PlaneExtractionSettings
        Step 2: planes of the non-ground points (Table III).
    segments : SegmentationSettings
        Step 2: their Mean Shift segments (bandwidth 1 m): kind ``"plane"``.
    ground_planes : PlaneExtractionSettings
        Step 3: planes of the ground points (epsilon 5 cm, 200 inliers), so that the road, each
        raised sidewalk and each slope is its own kind ``"ground"`` region.
    ground_segments : SegmentationSettings
        Step 3: their Mean Shift segments (bandwidth 2 m).
    ground_sample_stride : int
        Step 3 runs on every this-many-th ground point (>= 1); the others then join the segment
        whose plane and cells hold them.
    outline : CityOutlineSettings
        Step 4: outline polygons and convex pieces.
    merge : CityMergeSettings
        Step 5: fusion of local segments into the global map.
    num_threads : int
        Threads of one update (1: the calling thread only; 0: all cores). The planes of the
        non-ground and of the ground points are found side by side, outlines in parallel; the
        result is the same for every value.
    """

    ground: GroundSettings = field(default_factory=GroundSettings)
    planes: PlaneExtractionSettings = field(default_factory=PlaneExtractionSettings)
    segments: SegmentationSettings = field(default_factory=SegmentationSettings)
    ground_planes: PlaneExtractionSettings = field(default_factory=_ground_planes)
    ground_segments: SegmentationSettings = field(default_factory=_ground_segments)
    ground_sample_stride: int = 4
    outline: CityOutlineSettings = field(default_factory=CityOutlineSettings)
    merge: CityMergeSettings = field(default_factory=CityMergeSettings)
    num_threads: int = 1

    _check = staticmethod(_planemap.check_city_config)


@dataclass
class CityScanResult:
    """The local map of one scan (C++ ``CityScanResult``), from :meth:`CityMapper.add_scan`.

    Attributes
    ----------
    local : list of Region
        Its ground (kind ``"ground"``, largest first) and plane segments (kind ``"plane"``) in the
        map frame, each with its id in the global map after this scan's merges, plane, outline
        (``boundary``) and convex pieces.
    labels : numpy.ndarray
        (N,) int32: region id of every input point (-1: none), ids as of this scan; map them to
        the final map's ids with :meth:`CityMapper.current_ids`.
    obstacles : numpy.ndarray
        (M,) uint64: finite points in no region (cars, trees, poles, people), ascending.
    ground : GroundResult
        Step 1 as it ran (a mask of length 0 and no cells for a scan without three finite points).
    frame : str
        ``"map"``.
    timings_ms : dict of str to float
        ground, planes, ground_planes, cells, outlines, merge, total.
    """

    local: List[Region]
    labels: np.ndarray
    obstacles: np.ndarray
    ground: GroundResult
    frame: str = "map"
    timings_ms: Dict[str, float] = field(default_factory=dict)


class CityMapper:
    """Builds the global city map scan by scan (C++ ``CityMapper``).

    Per scan: ground points; planes of the other points and their Mean Shift segments (kind
    ``"plane"``); planes and segments of the ground with a tighter epsilon (kind ``"ground"``:
    road, sidewalks, slopes); outlines (concave hull of the segment's cells, split into convex
    pieces); fusion into the global map, where a local segment merges with every global segment of
    the same kind whose normal, plane offset and outline are close (:class:`CityMergeSettings`);
    merged segments keep the oldest (smallest) id. Deterministic.

    Parameters
    ----------
    config : CityConfig, optional

    Raises
    ------
    ValueError
        An out-of-range parameter (the message names it, e.g. ``"city: merge.max_angle_deg ..."``).

    Notes
    -----
    Not thread-safe: one mapper per thread. :meth:`add_scan` and :meth:`global_map` release the
    GIL while they run.

    Examples
    --------
    >>> sim = planemap.simulate("street", sensor="velodyne", trajectory=True, num_scans=2, step_m=2.0)
    >>> mapper = planemap.CityMapper()
    >>> for scan in sim.scans:
    ...     local = mapper.add_scan(scan.cloud)
    >>> regions = mapper.global_map()
    >>> sorted({r.kind for r in regions})
    ['ground', 'plane']
    """

    def __init__(self, config: Optional[CityConfig] = None) -> None:
        if config is not None and not isinstance(config, CityConfig):
            raise TypeError(f"config: expected a planemap.CityConfig, got {type(config).__name__}")
        self._config = copy.deepcopy(config) if config is not None else CityConfig()
        self._native = _planemap.CityMapper(self._config.to_dict())

    @property
    def config(self) -> CityConfig:
        """A copy of the configuration."""
        return copy.deepcopy(self._config)

    def add_scan(self, points: Union[Cloud, np.ndarray], T_map_sensor: Optional[np.ndarray] = None,
                 sensor_pose: Optional[np.ndarray] = None) -> CityScanResult:
        """Adds one scan to the global map and returns its local map (C++ ``CityMapper::update``).

        The points are mapped by ``T_map_cloud = T_map_sensor @ inv(sensor_pose)``.

        Parameters
        ----------
        points : Cloud or numpy.ndarray
            A :class:`Cloud` (its ring field and sensor pose are used; not copied), or (N, 3)
            float32 / float64 points. NaN rows are labelled -1.
        T_map_sensor : numpy.ndarray, optional
            (4, 4) pose of the sensor in the map frame (e.g. a line of a KITTI pose file); default:
            the sensor pose, i.e. the map frame is the points' frame.
        sensor_pose : numpy.ndarray, optional
            (3,) position or (4, 4) pose of the sensor in the points' frame; default: the cloud's
            own (PCD VIEWPOINT), or the origin for an array.

        Returns
        -------
        CityScanResult
            An empty local map (labels all -1), the global map unchanged, for a scan with fewer
            than three finite points.

        Raises
        ------
        ValueError
            Wrong shape or dtype, Inf coordinates, a non-finite or non-rigid pose.
        """
        raw = self._native.update(native_or_array(points), sensor_pose, T_map_sensor)
        return CityScanResult([Region(**r) for r in raw["regions"]], raw["labels"], raw["obstacles"],
                              _ground_result(raw["ground"]), raw["frame"], dict(raw["timings_ms"]))

    def global_map(self) -> List[Region]:
        """The global map (frame ``"map"``): every global segment with at least ``outline.min_cells``
        cells, ground first, by id, each with its outline and convex pieces recomputed from all its
        cells.

        Returns
        -------
        list of Region
        """
        return [Region(**r) for r in self._native.global_map()["regions"]]

    def current_id(self, id: int) -> int:
        """The id that region ``id`` has now: ids of global segments merged into an older one lead
        to its id; unknown ids are returned as they are."""
        return self._native.current_id(id)

    def current_ids(self, labels: np.ndarray) -> np.ndarray:
        """(N,) int32: :meth:`current_id` of every label (-1 stays -1), e.g. a
        :attr:`CityScanResult.labels` in the final map's ids, as ``planemap city --labels-out`` writes."""
        return self._native.current_ids(labels)

    @property
    def num_scans(self) -> int:
        """Scans added (those without three finite points not counted)."""
        return self._native.num_scans

    @property
    def num_segments(self) -> int:
        """Global segments alive now (merged ones not counted)."""
        return self._native.num_segments

    @property
    def memory_bytes(self) -> int:
        """Bytes held by the global map's segments and cells (an estimate from container sizes)."""
        return self._native.memory_bytes

    def save_state(self, path: Union[str, os.PathLike]) -> None:
        """Writes the global map and the scan count atomically, to go on later with :meth:`load_state`."""
        self._native.save_state(os.fspath(path))

    def load_state(self, path: Union[str, os.PathLike]) -> None:
        """Restores a :meth:`save_state` file written with the same cell sizes and merge settings.

        Raises
        ------
        InputError
            Truncated, malformed, or written with another configuration (names the file); the
            mapper is then unchanged.
        """
        self._native.load_state(os.fspath(path))

    def __repr__(self) -> str:
        return f"CityMapper(num_scans={self.num_scans}, num_segments={self.num_segments})"


@dataclass
class CityResult:
    """The result of :func:`city`.

    Attributes
    ----------
    regions : list of Region
        The global map (:meth:`CityMapper.global_map`), as ``regions.json`` of ``planemap city``.
    labels : list of numpy.ndarray
        Per scan, (N,) int32 region id of every point in the final map's ids (-1: none), as the
        ``labels/NNNNNN.label`` files of ``planemap city --labels-out``.
    scans : list of CityScanResult
        The local map of every scan as it was added (its labels in the ids of that moment).
    """

    regions: List[Region]
    labels: List[np.ndarray]
    scans: List[CityScanResult]


def city(
    scans: Iterable[Union[Cloud, np.ndarray]],
    poses: Optional[Union[np.ndarray, Sequence[np.ndarray]]] = None,
    config: Optional[CityConfig] = None,
) -> CityResult:
    """The city map of scans with poses, as ``planemap city INPUT... --poses P --labels-out``.

    Parameters
    ----------
    scans : iterable of Cloud or numpy.ndarray
        The scans, fused in order (see :meth:`CityMapper.add_scan`).
    poses : numpy.ndarray or sequence of numpy.ndarray, optional
        (S, 4, 4) or (S, 3, 4) (KITTI rows), one T_map_sensor per scan; default: each cloud's own
        sensor pose.
    config : CityConfig, optional

    Returns
    -------
    CityResult

    Raises
    ------
    ValueError
        Bad parameters (named), not one pose per scan, or what :meth:`CityMapper.add_scan` raises.

    Examples
    --------
    >>> sim = planemap.simulate("street", sensor="velodyne", trajectory=True, num_scans=2, sensor_frame=True)
    >>> result = planemap.city([s.cloud for s in sim.scans], [s.T_world_sensor for s in sim.scans])
    >>> len(result.labels) == 2 and len(result.regions) > 0
    True
    """
    scans = list(scans)
    matrices: List[Optional[np.ndarray]] = [None] * len(scans)
    if poses is not None:
        poses = np.asarray(poses, dtype=np.float64)
        if poses.ndim != 3 or poses.shape[1:] not in ((4, 4), (3, 4)):
            raise ValueError(f"poses: expected (S, 4, 4) or (S, 3, 4) T_map_sensor, got shape {poses.shape}")
        if len(poses) != len(scans):
            raise ValueError(f"poses: expected one pose per scan ({len(scans)}), got {len(poses)}")
        if poses.shape[1] == 3:
            poses = np.concatenate([poses, np.broadcast_to([[[0.0, 0.0, 0.0, 1.0]]], (len(poses), 1, 4))], axis=1)
        matrices = list(poses)
    mapper = CityMapper(config)
    results = [mapper.add_scan(scan, T) for scan, T in zip(scans, matrices)]
    labels = [mapper.current_ids(r.labels) for r in results]
    return CityResult(mapper.global_map(), labels, results)
