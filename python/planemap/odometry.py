"""Scan alignment and LIDAR odometry (C++ ``odometry.hpp``): the 6D-SLAM paper's voxel descriptors,
Bhattacharyya matching and rigid transform, refined by point-to-plane ICP on a bounded voxel map."""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass, field
from typing import Dict, Optional, Union

import numpy as np

from . import _planemap
from .cloud import Cloud, native_or_array
from .regions import CheckedConfig


@dataclass
class VoxelGeometrySettings:
    """Planes and descriptors of the map's voxels (C++ ``VoxelGeometrySettings``).

    Attributes
    ----------
    min_points : int
        Fewer points: no plane, no descriptor.
    max_plane_rms_m : float
        Planar voxels: RMS distance of their points to the least-squares plane below this [m] (eq. 3).
    histogram_bins : int
        Bins of the normal-pair histogram descriptor (the paper: 1000).
    normal_neighbors : int
        Points behind each local normal.
    """

    min_points: int = 5
    max_plane_rms_m: float = 0.04
    histogram_bins: int = 32
    normal_neighbors: int = 6


@dataclass
class DescriptorMatchSettings:
    """Descriptor matching (C++ ``DescriptorMatchSettings``): Bhattacharyya distance (eq. 4)."""

    search_radius_m: float = 1.0
    max_distance: float = 0.3
    ratio: float = 0.9
    mutual: bool = True


@dataclass
class RansacSettings:
    """RANSAC over matched voxel centroids (C++ ``RansacSettings``)."""

    max_iterations: int = 500
    inlier_threshold_m: float = 0.3
    min_inliers: int = 6
    confidence: float = 0.999
    seed: int = 0


@dataclass
class IcpSettings:
    """Point-to-plane ICP (C++ ``IcpSettings``; the correspondence bound and kernel adapt per scan)."""

    max_iterations: int = 100
    convergence_step: float = 1e-4
    point_to_plane: bool = True


@dataclass
class OdometryConfig(CheckedConfig):
    """Every parameter of the odometry (C++ ``OdometryConfig``); defaults for a car-mounted 64-ring
    LIDAR. The test suite checks that they match the C++ defaults.

    Attributes
    ----------
    voxel_size_m : float
        Map voxel [m] (indoors 0.25-0.5).
    min_range_m, max_range_m : float
        Points outside are dropped [m].
    max_points_per_voxel : int
        Bound on the map's points per voxel.
    frame_cell_ratio : float
        The scan joins the map downsampled to this fraction of a voxel.
    source_cell_ratio : float
        ICP registers the scan downsampled to this many voxels.
    local_map_radius_m : float
        Voxels farther from the sensor are forgotten [m].
    geometry : VoxelGeometrySettings
    use_descriptors : bool
        Run the paper's descriptor matching + RANSAC before ICP.
    matching : DescriptorMatchSettings
    ransac : RansacSettings
    max_descriptor_correction_m : float
        Larger descriptor corrections are refused [m].
    icp : IcpSettings
    initial_threshold_m : float
        Correspondence sigma before any motion is seen [m].
    min_motion_m : float
        Smaller model errors do not adapt the bound [m].
    global_map_cell_m : float
        Cell of :meth:`Odometry.global_map`, one mean point each [m]; 0: none.
    scan_period_s : float
        Time between scans [s].
    """

    voxel_size_m: float = 1.0
    min_range_m: float = 2.5
    max_range_m: float = 100.0
    max_points_per_voxel: int = 20
    frame_cell_ratio: float = 0.25
    source_cell_ratio: float = 1.5
    local_map_radius_m: float = 100.0
    geometry: VoxelGeometrySettings = field(default_factory=VoxelGeometrySettings)
    use_descriptors: bool = True
    matching: DescriptorMatchSettings = field(default_factory=DescriptorMatchSettings)
    ransac: RansacSettings = field(default_factory=RansacSettings)
    max_descriptor_correction_m: float = 2.0
    icp: IcpSettings = field(default_factory=IcpSettings)
    initial_threshold_m: float = 2.0
    min_motion_m: float = 0.1
    global_map_cell_m: float = 0.2
    scan_period_s: float = 0.1

    _check = staticmethod(_planemap.check_odometry_config)


@dataclass
class OdometryStep:
    """What one :meth:`Odometry.register` did.

    Attributes
    ----------
    T_map_sensor : numpy.ndarray
        (4, 4) pose of this scan; the map frame is the first scan's sensor frame.
    T_map_sensor_predicted : numpy.ndarray
        (4, 4) the constant-velocity (or given) prediction it started from.
    num_points_used : int
        Points registered after cropping and downsampling.
    num_descriptor_voxels, num_matches, num_match_inliers : int
        The descriptor stage: non-planar voxels of the scan, their matches, RANSAC's inliers.
    descriptor_correction_applied : bool
    converged : bool
    iterations : int
    num_correspondences, num_plane_correspondences : int
    rmse_m : float
    correspondence_bound_m : float
    timings_ms : dict of str to float
        preprocess, descriptors, matching, ransac, icp, map_update, total.
    """

    T_map_sensor: np.ndarray
    T_map_sensor_predicted: np.ndarray
    num_points_used: int
    num_descriptor_voxels: int
    num_matches: int
    num_match_inliers: int
    descriptor_correction_applied: bool
    converged: bool
    iterations: int
    num_correspondences: int
    num_plane_correspondences: int
    rmse_m: float
    correspondence_bound_m: float
    timings_ms: Dict[str, float] = field(default_factory=dict)


class Odometry:
    """LIDAR odometry, scan after scan (C++ ``OdometryPipeline``).

    Parameters
    ----------
    config : OdometryConfig, optional

    Raises
    ------
    ValueError
        An out-of-range parameter (the message names it).

    Notes
    -----
    Not thread-safe: one pipeline per sequence. :meth:`register` releases the GIL while it runs.

    Examples
    --------
    >>> sim = planemap.simulate("street", sensor="velodyne", trajectory=True, num_scans=3, step_m=1.0,
    ...                         sensor_frame=True)
    >>> odometry = planemap.Odometry()
    >>> for scan in sim.scans:
    ...     step = odometry.register(scan.cloud)
    >>> odometry.poses.shape
    (3, 4, 4)
    """

    def __init__(self, config: Optional[OdometryConfig] = None) -> None:
        if config is not None and not isinstance(config, OdometryConfig):
            raise TypeError(f"config: expected a planemap.OdometryConfig, got {type(config).__name__}")
        self._config = copy.deepcopy(config) if config is not None else OdometryConfig()
        self._native = _planemap.OdometryPipeline(self._config.to_dict())

    @property
    def config(self) -> OdometryConfig:
        """A copy of the configuration."""
        return copy.deepcopy(self._config)

    def register(self, points: Union[Cloud, np.ndarray], sensor_pose: Optional[np.ndarray] = None,
                 T_map_sensor_guess: Optional[np.ndarray] = None) -> OdometryStep:
        """Registers the next scan and adds it to the map.

        Parameters
        ----------
        points : Cloud or numpy.ndarray
            A :class:`Cloud` (brought into its sensor frame by its sensor pose) or (N, 3) float32 /
            float64 points in the sensor frame; NaN rows are skipped.
        sensor_pose : numpy.ndarray, optional
            (4, 4) pose of the sensor in the points' frame, when they are not in the sensor frame.
        T_map_sensor_guess : numpy.ndarray, optional
            (4, 4) replaces the constant-velocity prediction (e.g. wheel odometry).

        Raises
        ------
        InputError
            No finite point within the range limits.
        ValueError
            Wrong shape or dtype, Inf coordinates, a non-rigid pose.
        """
        raw = self._native.register_scan(native_or_array(points), sensor_pose, T_map_sensor_guess)
        return OdometryStep(**raw)

    @property
    def poses(self) -> np.ndarray:
        """(N, 4, 4) float64: T_map_sensor of every registered scan."""
        return self._native.poses

    def global_map(self) -> Cloud:
        """The global map: one mean point per ``global_map_cell_m`` cell of every registered scan."""
        return Cloud(self._native.global_map())

    def local_map_points(self) -> np.ndarray:
        """(M, 3) float64: the points of the local voxel map (map frame)."""
        return self._native.local_map_points()

    def save_state(self, path: Union[str, os.PathLike]) -> None:
        """Writes the run's state (poses, maps, adaptive bound) atomically, to go on later."""
        self._native.save_state(os.fspath(path))

    def load_state(self, path: Union[str, os.PathLike]) -> None:
        """Restores a :meth:`save_state` file written with the same configuration.

        Raises
        ------
        InputError
            Truncated, malformed, or written with another configuration (names the file).
        """
        self._native.load_state(os.fspath(path))


def align_scans(source: Union[Cloud, np.ndarray], target: Union[Cloud, np.ndarray], config: Optional[OdometryConfig] = None,
                initial_T_target_source: Optional[np.ndarray] = None) -> OdometryStep:
    """Aligns two scans: ``step.T_map_sensor`` is T_target_source (p_target = T p_source).

    The target is the first scan of an :class:`Odometry`, the source its second, predicted at the
    initial guess (identity by default).
    """
    odometry = Odometry(config)
    odometry.register(target)
    return odometry.register(source, T_map_sensor_guess=initial_T_target_source)
