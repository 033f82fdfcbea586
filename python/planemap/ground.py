"""Ground points of a LIDAR scan: piecewise polar cells (default), the 3D City Models paper's
single ring plane, or square grid cells for clouds without a sensor geometry."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import List, Optional, Tuple, Union

import numpy as np

from . import _planemap
from .cloud import Cloud, native_or_array


def _hdl64e_elevations() -> List[float]:
    return list(_planemap.default_ground_settings()["rings"]["elevations_deg"])


@dataclass
class RingRecoverySettings:
    """How rings are recovered for clouds without a ring field (C++ ``RingRecoverySettings``).

    Attributes
    ----------
    elevations_deg : list of float
        Laser elevations [deg] in ring order (default: the HDL-64E table), strictly monotone.
    elevation_tolerance_deg : float
        A point farther than this from its nearest laser gets no ring [deg].
    min_matched_fraction : float
        The elevation table is accepted when this fraction of the points match, in (0, 1].
    wrap_min_jump_deg : float
        Scan order: azimuth drop that marks a new ring [deg], in (0, 360).
    """

    elevations_deg: List[float] = field(default_factory=_hdl64e_elevations)
    elevation_tolerance_deg: float = 0.05
    min_matched_fraction: float = 0.9
    wrap_min_jump_deg: float = 180.0


@dataclass
class GroundSettings:
    """Settings of :func:`segment_ground` (C++ ``GroundSegmentationSettings``). Metres, degrees.

    The defaults are tuned on KITTI HDL-64E scans (1.73 m mount) and SemanticKITTI's ground classes.

    Attributes
    ----------
    method : str
        ``"auto"`` (piecewise when rings are known or recovered, else grid), ``"piecewise"``,
        ``"ring_plane"`` (the paper's single plane) or ``"grid"``.
    rings : RingRecoverySettings
    sensor_height_m : float
        Expected sensor height over the ground below it, > 0.
    min_range_m, max_range_m : float
        Horizontal range of the first polar cell; points farther than max_range_m are never ground.
    cell_min_length_m, cell_length_fraction, cell_min_arc_m : float
        Piecewise: radial length and arc width of a cell near the sensor, growing with range.
    min_sectors, max_sectors : int
        Piecewise: sectors per zone.
    seed_count : int
        Lowest points whose mean height seeds a cell's fit.
    seed_margin_m, fit_inlier_m : float
        Seeds below that mean + margin; refit with points this close to the plane.
    fit_iterations : int
        Refits per cell.
    min_normal_z : float
        Cell planes steeper than acos(this) are rejected, in (0, 1].
    step_tolerance_m, step_slope : float
        Height a cell may differ from its inner neighbour's border, plus slope times distance.
    ground_above_m, ground_below_m : float
        Ground: at most this far above / below the cell plane.
    vertical_check : bool
        Points under vertical structures (walls, cars, trunks) are not ground (needs rings).
    vertical_max_step_m, vertical_min_height_m : float
    vertical_max_rings, azimuth_columns : int
    ring_fit_azimuth_bins, ring_fit_min_rows, ring_fit_extrapolation_bins : int
        Ring plane (the paper's Table II).
    ring_fit_max_elevation_deg, ring_plane_epsilon_m : float
    grid_cell_m, grid_step_tolerance_m, grid_ground_above_m : float
        Grid method (no sensor geometry).
    grid_window : int
    """

    method: str = "auto"
    rings: RingRecoverySettings = field(default_factory=RingRecoverySettings)
    sensor_height_m: float = 1.73
    min_range_m: float = 2.7
    max_range_m: float = 80.0
    cell_min_length_m: float = 0.8
    cell_length_fraction: float = 0.1
    cell_min_arc_m: float = 1.0
    min_sectors: int = 16
    max_sectors: int = 128
    seed_count: int = 10
    seed_margin_m: float = 0.15
    fit_inlier_m: float = 0.1
    fit_iterations: int = 3
    min_normal_z: float = 0.94
    step_tolerance_m: float = 0.3
    step_slope: float = 0.15
    ground_above_m: float = 0.2
    ground_below_m: float = 1.0
    vertical_check: bool = True
    vertical_max_step_m: float = 0.25
    vertical_min_height_m: float = 0.3
    vertical_max_rings: int = 4
    azimuth_columns: int = 2048
    ring_fit_azimuth_bins: int = 360
    ring_fit_max_elevation_deg: float = -8.0
    ring_fit_min_rows: int = 6
    ring_fit_extrapolation_bins: int = 5
    ring_plane_epsilon_m: float = 0.2
    grid_cell_m: float = 10.0
    grid_window: int = 3
    grid_step_tolerance_m: float = 1.0
    grid_ground_above_m: float = 0.5

    def to_dict(self) -> dict:
        """The nested dict the C++ side reads."""
        return dataclasses.asdict(self)


@dataclass
class GroundCell:
    """A cell with its plane ``normal . p + offset == 0`` (upward normal).

    Attributes
    ----------
    r0, r1 : float
        Piecewise: horizontal range [m]; grid: x extent.
    a0, a1 : float
        Piecewise: azimuth [rad, 0 .. 2 pi); grid: y extent.
    normal : numpy.ndarray
    offset : float
    fitted : bool
        True: fitted to its own points; False: inherited from a neighbour.
    num_points : int
    """

    r0: float
    r1: float
    a0: float
    a1: float
    normal: np.ndarray
    offset: float
    fitted: bool
    num_points: int


@dataclass
class GroundResult:
    """The result of :func:`segment_ground`.

    Attributes
    ----------
    mask : numpy.ndarray
        (N,) bool, True for ground (NaN points: False).
    method : str
        The method that ran (never ``"auto"``).
    cells : list of GroundCell
        Piecewise (sensor frame) or grid (cloud frame, relative to the origin) cells and planes.
    ring_plane : tuple of (numpy.ndarray, float) or None
        The ring-plane method's principal plane (normal, offset) when it ran and was found.
    """

    mask: np.ndarray
    method: str
    cells: List[GroundCell]
    ring_plane: Optional[Tuple[np.ndarray, float]]

    @property
    def planes(self) -> List[Tuple[np.ndarray, float]]:
        """(normal, offset) of every cell fitted to its own points."""
        return [(c.normal, c.offset) for c in self.cells if c.fitted]

    @property
    def indices(self) -> np.ndarray:
        """Indices of the ground points, ascending."""
        return np.flatnonzero(self.mask)


def segment_ground(
    points: Union[Cloud, np.ndarray],
    settings: Optional[GroundSettings] = None,
    sensor_pose: Optional[np.ndarray] = None,
    rings: Optional[np.ndarray] = None,
) -> GroundResult:
    """Segments the ground points of a LIDAR scan.

    Parameters
    ----------
    points : Cloud or numpy.ndarray
        A :class:`Cloud` (its ring field and sensor pose are used), or (N, 3) float32 / float64.
    settings : GroundSettings, optional
    sensor_pose : numpy.ndarray, optional
        (3,) position or (4, 4) pose of the sensor in the points' frame (z up); default: the
        cloud's own, or the origin for an array.
    rings : numpy.ndarray, optional
        (N,) laser index per point; without it rings are recovered (organized rows, scan order or
        the elevation table), or the grid method runs.

    Returns
    -------
    GroundResult

    Raises
    ------
    ValueError
        Bad settings (the message names the setting), wrong shape / dtype, an empty cloud, or a
        method that needs rings on a cloud whose rings cannot be recovered.
    """
    if settings is not None and not isinstance(settings, GroundSettings):
        raise TypeError(f"settings: expected a planemap.GroundSettings, got {type(settings).__name__}")
    settings = settings if settings is not None else GroundSettings()
    return _ground_result(_planemap.segment_ground(native_or_array(points), settings.to_dict(), sensor_pose, rings))


def _ground_result(raw: dict) -> GroundResult:
    cells = [GroundCell(**c) for c in raw["cells"]]
    return GroundResult(raw["mask"], raw["method"], cells, raw["ring_plane"])
