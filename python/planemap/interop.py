"""Open3D interoperability, available when Open3D is importable (never a dependency)."""

from __future__ import annotations

from typing import Union

import numpy as np

from .cloud import Cloud


def _open3d():
    try:
        import open3d  # noqa: F401  (optional)
    except ImportError as error:  # pragma: no cover - depends on the machine
        raise ImportError("planemap.from_open3d / to_open3d need Open3D (pip install open3d, or "
                          "Debian's python3-open3d)") from error
    return open3d


def from_open3d(pcd) -> np.ndarray:
    """The points of an ``open3d.geometry.PointCloud`` as an (N, 3) float64 array.

    Parameters
    ----------
    pcd : open3d.geometry.PointCloud

    Returns
    -------
    numpy.ndarray
        (N, 3) float64, ready for :meth:`RegionPipeline.update` or :func:`segment_ground`.

    Raises
    ------
    TypeError
        ``pcd`` is not an Open3D point cloud.
    """
    o3d = _open3d()
    if not isinstance(pcd, o3d.geometry.PointCloud):
        raise TypeError(f"from_open3d: expected an open3d.geometry.PointCloud, got {type(pcd).__name__}")
    return np.asarray(pcd.points, dtype=np.float64)


def to_open3d(points: Union[Cloud, np.ndarray], colors: Union[np.ndarray, None] = None):
    """An ``open3d.geometry.PointCloud`` of (N, 3) points or a :class:`Cloud` (NaN rows dropped).

    Parameters
    ----------
    points : Cloud or numpy.ndarray
        (N, 3) coordinates.
    colors : numpy.ndarray, optional
        (N, 3) RGB in [0, 1], per input point.

    Returns
    -------
    open3d.geometry.PointCloud

    Raises
    ------
    ValueError
        Wrong shapes.
    """
    o3d = _open3d()
    xyz = points.points if isinstance(points, Cloud) else np.asarray(points, dtype=np.float64)
    if xyz.ndim != 2 or xyz.shape[1] != 3:
        raise ValueError(f"to_open3d: expected (N, 3) points, got shape {xyz.shape}")
    finite = np.isfinite(xyz).all(axis=1)
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.ascontiguousarray(xyz[finite])))
    if colors is not None:
        colors = np.asarray(colors, dtype=np.float64)
        if colors.shape != xyz.shape:
            raise ValueError(f"to_open3d: colors must have the points' shape {xyz.shape}, got {colors.shape}")
        pcd.colors = o3d.utility.Vector3dVector(np.ascontiguousarray(colors[finite]))
    return pcd
