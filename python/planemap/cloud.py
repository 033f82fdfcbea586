"""Point clouds: reading, writing and building them from numpy arrays."""

from __future__ import annotations

import os
from typing import List, Optional, Union

import numpy as np

from . import _planemap

PathLike = Union[str, "os.PathLike[str]"]


class Cloud:
    """A point cloud as planemap's C++ core holds it.

    Coordinates are stored as float32 relative to a float64 ``origin`` (georeferenced data keeps
    millimetres); :attr:`points` gives the world coordinates.  An organized cloud (``height > 1``,
    e.g. a simulated scan or an organized PCD) keeps its ``width x height`` image, with NaN points
    for missing returns, which the flying-point filter of :class:`~planemap.RegionPipeline` uses.

    Build one with :func:`read_cloud`, :func:`simulate` or :meth:`Cloud.from_points`; pass it to
    :meth:`RegionPipeline.update` or :func:`segment_ground` to process it without conversion.

    Attributes
    ----------
    points : numpy.ndarray
        (N, 3) float64 world coordinates (``origin`` added), a new array on each access.
    points_relative : numpy.ndarray
        (N, 3) float32 view of the stored coordinates, relative to ``origin`` (no copy; read only
        as long as the cloud lives).
    origin : numpy.ndarray
        (3,) float64 offset added to every point [m].
    sensor_pose : numpy.ndarray
        (4, 4) float64 pose of the sensor in the points' world frame (PCD VIEWPOINT).
    intensity, ring, time, label : numpy.ndarray or None
        Optional per-point fields (float32, uint16, float32 seconds, int32), views without copy.
    extra_fields : list of str
        Names of the fields kept but not interpreted (rgb, normals, ...).
    width, height : int
        Image size: ``width * height == len(cloud)``; ``height == 1`` when unorganized.
    """

    __slots__ = ("_native",)

    def __init__(self, native: "_planemap.Cloud") -> None:
        if not isinstance(native, _planemap.Cloud):
            raise TypeError("Cloud wraps a native cloud; use Cloud.from_points(points) or read_cloud(path)")
        self._native = native

    @classmethod
    def from_points(
        cls,
        points: np.ndarray,
        sensor_pose: Optional[np.ndarray] = None,
        width: int = 0,
        height: int = 1,
    ) -> "Cloud":
        """Builds a cloud from an (N, 3) array.

        Parameters
        ----------
        points : numpy.ndarray
            (N, 3) float32 or float64, any memory order (read through its strides). NaN rows are
            kept (missing returns); Inf is refused. float64 coordinates beyond 1e4 m are re-centred
            on the first finite point floored to whole metres, as the file readers do.
        sensor_pose : numpy.ndarray, optional
            (3,) sensor position or (4, 4) rigid pose in the points' frame; default: the origin.
        width, height : int, optional
            Organized image size (``width * height == N``); default unorganized.

        Raises
        ------
        ValueError
            Wrong shape, dtype, Inf coordinates, a non-rigid pose or a size mismatch.
        """
        return cls(_planemap.cloud_from_points(points, sensor_pose, width, height))

    @property
    def points(self) -> np.ndarray:
        return self._native.points

    @property
    def points_relative(self) -> np.ndarray:
        return self._native.points_relative

    @property
    def origin(self) -> np.ndarray:
        return self._native.origin

    @property
    def sensor_pose(self) -> np.ndarray:
        return self._native.sensor_pose

    @property
    def intensity(self) -> Optional[np.ndarray]:
        return self._native.intensity

    @property
    def ring(self) -> Optional[np.ndarray]:
        return self._native.ring

    @property
    def time(self) -> Optional[np.ndarray]:
        return self._native.time

    @property
    def label(self) -> Optional[np.ndarray]:
        return self._native.label

    @property
    def extra_fields(self) -> List[str]:
        return self._native.extra_fields

    @property
    def width(self) -> int:
        return self._native.width

    @property
    def height(self) -> int:
        return self._native.height

    @property
    def is_organized(self) -> bool:
        """True when the cloud keeps a ``width x height`` image (``height > 1``)."""
        return self._native.height > 1

    def __len__(self) -> int:
        return len(self._native)

    def __repr__(self) -> str:
        return f"Cloud({len(self)} points, {self.width} x {self.height}, fields {self._fields()})"

    def _fields(self) -> List[str]:
        names = ["x", "y", "z"]
        names += [n for n in ("intensity", "ring", "time", "label") if getattr(self._native, n) is not None]
        return names + list(self.extra_fields)


def read_cloud(path: PathLike, allow_nan: bool = True) -> Cloud:
    """Reads a point cloud file: PCD, PLY, KITTI ``.bin``, XYZ/CSV text or LAS.

    Parameters
    ----------
    path : str or os.PathLike
        The file; the format comes from its extension.
    allow_nan : bool, optional
        Accept NaN points (organized clouds need them). When False a NaN point is an error naming
        its index.

    Returns
    -------
    Cloud
        ``cloud.points`` is (N, 3) float64 with the origin applied; optional fields as numpy arrays.

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    OSError
        It cannot be opened.
    planemap.InputError
        (a ValueError) Truncated or malformed data; the message names the file and what is wrong.
    ValueError
        Unknown extension.
    """
    return Cloud(_planemap.read_cloud(os.fspath(path), allow_nan))


def write_cloud(path: PathLike, cloud: Union[Cloud, np.ndarray]) -> None:
    """Writes a cloud atomically (temporary file + rename); the format comes from the extension.

    Parameters
    ----------
    path : str or os.PathLike
        ``.pcd`` (binary), ``.ply`` (binary little endian), ``.bin`` (KITTI) or ``.xyz``.
    cloud : Cloud or numpy.ndarray
        A cloud, or (N, 3) points.

    Raises
    ------
    OSError
        The file cannot be written.
    ValueError
        The format cannot hold the cloud (e.g. LAS, which planemap does not write).
    """
    native = as_native_cloud(cloud)
    _planemap.write_cloud(os.fspath(path), native)


def as_native_cloud(points: Union[Cloud, np.ndarray]) -> "_planemap.Cloud":
    """The native cloud of a Cloud, or a new one from (N, 3) points (internal helper)."""
    if isinstance(points, Cloud):
        return points._native
    return _planemap.cloud_from_points(points, None, 0, 1)


def native_or_array(points: Union[Cloud, np.ndarray]):
    """What the extension accepts: a native cloud as it is, an array otherwise (internal helper)."""
    if isinstance(points, Cloud):
        return points._native
    if isinstance(points, np.ndarray):
        return points
    raise TypeError(f"points: expected an (N, 3) numpy array or a planemap.Cloud, got {type(points).__name__}")
