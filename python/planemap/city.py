"""City planes (3D City Models, Section III-B / Table III): random plane extraction from the
non-ground points of a LIDAR scan."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import List, Optional, Union

import numpy as np

from . import _planemap
from .cloud import Cloud, native_or_array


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
