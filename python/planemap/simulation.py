"""Simulated LIDAR / depth-camera scans of scenes with ground truth."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Tuple

import numpy as np

from . import _planemap
from .cloud import Cloud

SCENES = ("default", "stairs", "cinder", "stones", "mixed", "room", "street")
SENSORS = ("spinning", "velodyne", "depth")


@dataclass
class Face:
    """A planar face of the scene: ``normal . x == offset``, normal toward free space.

    Attributes
    ----------
    id : int
        Label of its points in the simulated scans.
    object : str
        What it belongs to ("stair 3 tread", "block 12 top", ...).
    normal : numpy.ndarray
        (3,) unit normal.
    offset : float
        [m].
    outline : numpy.ndarray
        (M, 3) convex outline, CCW seen from the normal, world frame [m].
    steppable : bool
        Normal within 30 degrees of up.
    """

    id: int
    object: str
    normal: np.ndarray
    offset: float
    outline: np.ndarray
    steppable: bool


@dataclass
class Scan:
    """One simulated scan.

    Attributes
    ----------
    cloud : Cloud
        Organized scan; ``cloud.label`` holds the ground-truth face / object id of every point
        (-1: flying point or no return, a NaN point); ``cloud.sensor_pose`` is the sensor pose.
    T_world_sensor : numpy.ndarray
        (4, 4) pose of the sensor in the world.
    """

    cloud: Cloud
    T_world_sensor: np.ndarray

    @property
    def points(self) -> np.ndarray:
        """(N, 3) float64 world coordinates (NaN for no return)."""
        return self.cloud.points

    @property
    def labels(self) -> np.ndarray:
        """(N,) int32 ground-truth labels."""
        return self.cloud.label


@dataclass
class Simulation:
    """Scans and the scene's ground truth (faces and non-planar objects share one id space).

    Attributes
    ----------
    scans : list of Scan
    faces : list of Face
        Every planar face of the scene, seen or not.
    objects : list of (int, str)
        Non-planar objects (barrels, poles, trees, cars): id and name.
    """

    scans: List[Scan]
    faces: List[Face] = field(default_factory=list)
    objects: List[Tuple[int, str]] = field(default_factory=list)


def simulate(
    scene: str = "default",
    sensor: str = "spinning",
    noise: float = 0.005,
    seed: int = 0,
    num_scans: int = 1,
    trajectory: bool = False,
    step_m: float = 0.5,
    dropout: float = 0.01,
    flying_points: float = 0.3,
    sensor_frame: bool = False,
    width: int = 0,
    height: int = 0,
    num_threads: int = 1,
) -> Simulation:
    """Simulates scans of a scene with ground truth (deterministic for a seed, on any thread count).

    Parameters
    ----------
    scene : str
        ``default`` (stairs beside a cinder-block field), ``stairs``, ``cinder``, ``stones``,
        ``mixed``, ``room`` or ``street``.
    sensor : str
        ``spinning`` (MultiSense SL-like head LIDAR), ``velodyne`` (HDL-64E) or ``depth``
        (640 x 480 camera).
    noise : float
        Gaussian range noise along the ray, 1 sigma [m].
    seed : int
        Seed of the noise, dropouts and flying points (the geometry does not depend on it).
    num_scans : int
        Scans: sweeps from one pose, or poses along the scene's path with ``trajectory``.
    trajectory : bool
        Moving sensor, one scan per pose ``step_m`` apart.
    step_m : float
        Distance between trajectory poses [m].
    dropout : float
        Chance that a return is lost (NaN point, label -1), in [0, 1].
    flying_points : float
        Chance of a mixed return at a depth jump (label -1), in [0, 1].
    sensor_frame : bool
        Points in the sensor frame (``sensor_pose`` identity) instead of the world frame.
    width, height : int
        Image size override (0: the sensor's own).
    num_threads : int
        Ray-casting threads (0: all cores); the output does not depend on it.

    Returns
    -------
    Simulation

    Raises
    ------
    ValueError
        Unknown scene or sensor (the message lists the valid names), or out-of-range settings.

    Examples
    --------
    >>> sim = planemap.simulate("stairs", seed=1)
    >>> sim.scans[0].points.shape
    (129720, 3)
    """
    raw = _planemap.simulate(scene, sensor, float(noise), int(seed), int(num_scans), bool(trajectory), float(step_m),
                             float(dropout), float(flying_points), bool(sensor_frame), int(width), int(height),
                             int(num_threads))
    scans = [Scan(Cloud(s["cloud"]), s["T_world_sensor"]) for s in raw["scans"]]
    faces = [Face(**f) for f in raw["faces"]]
    return Simulation(scans, faces, [tuple(o) for o in raw["objects"]])
