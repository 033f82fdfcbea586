"""Navigable space, obstacle mesh and traversability grid (C++ ``navigable_space.hpp``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple, Union

import numpy as np

from . import _planemap
from .cloud import Cloud, native_or_array
from .regions import CheckedConfig, ConcaveHullSettings, ConvexDecompositionSettings, FlyingPointFilterConfig, OccupancyMapConfig, Region


def _navigable_map() -> OccupancyMapConfig:
    # A wheeled robot's map: 5 cm cells, 30 m range, PCA normals (the C++ NavigableSpaceConfig::map).
    return OccupancyMapConfig(resolution=0.05, max_range=30.0, near_miss_radius=0.1, normal_mode="pca")


def _navigable_flying_points() -> FlyingPointFilterConfig:
    # Keeps the true returns beside an occluding edge (the C++ NavigableSpaceConfig::flying_points).
    return FlyingPointFilterConfig(keep_continued_surfaces=True)


@dataclass
class NavigableConfig(CheckedConfig):
    """Every parameter of navigable-space extraction (C++ ``NavigableSpaceConfig``).

    The defaults are the C++ defaults, for a small wheeled robot and LIDAR noise of about 1 cm; the
    test suite checks that they match. The map frame must have z up.

    Attributes
    ----------
    map : OccupancyMapConfig
        The occupancy map; its cells are the finest octree leaves (5 cm).
    use_flying_point_filter : bool
        Organized scans: drop mixed returns at depth jumps before the map (they float in the gaps
        between objects, where the mesh would join them).
    flying_points : FlyingPointFilterConfig
        The filter's settings; it keeps the true returns beside an occluding edge
        (``keep_continued_surfaces``), which the mesh needs.
    leaf_levels : int
        Top leaves are ``2 ** leaf_levels`` cells wide (1.6 m), in [0, 6].
    max_plane_mse : float
        sigma of the MSE planarity test (eq. 3) [m^2].
    max_cell_distance : float
        A planar leaf also has every cell mean this close to its plane [m].
    min_leaf_points : int
        Fewer points: the leaf is sparse.
    min_leaf_spread : float
        Second-direction spread / leaf edge below which a leaf is a line (one scan line).
    max_slope_deg : float
        Steepest drivable surface [deg].
    max_step_height : float
        Highest step between neighbouring leaves the robot crosses [m].
    face_tolerance : float
        Cut polygons meet when they reach the shared face within this [m].
    min_space_area : float
        Smaller flat spaces (box lids, table tops) are obstacles [m^2].
    sparse_obstacle_height : float
        Sparse leaves reaching this high, or standing this high above the ground, are obstacles [m].
    mesh_max_edge : float
        Obstacle-mesh triangles with a longer edge are dropped [m].
    mesh_sparse_max_edge : float
        Obstacle points no such triangle holds (far scan lines), with no other obstacle point within
        mesh_max_edge / mesh_sparse_spacing_ratio, are meshed among themselves with edges up to
        this [m], never across cells the rays showed free; <= mesh_max_edge: off.
    mesh_sparse_spacing_ratio : float
        ... each edge at most this many times the spacing at both its ends (>= 1).
    mesh_min_angle_deg : float
        Obstacle-mesh triangles with a smaller angle are dropped [deg].
    mesh_boundary_extension : float
        The mesh's vertices are cell means, half a cell inside the outline the cells sample: each
        boundary edge is extended outward in its triangle's plane by this many map cells, in [0, 2];
        0: off. A point no triangle holds (a lone scan line) is joined to its nearest points along
        its line by strips as wide on either side, facing the sensor: within mesh_max_edge, or up to
        mesh_sparse_max_edge to another such point under the sparse triangles' rules.
    hull : ConcaveHullSettings
        Boundary of each space (alpha shape in x-y).
    decomposition : ConvexDecompositionSettings
        Convex pieces of each space.
    grid_resolution : float
        Traversability grid cell [m].
    robot_height : float
        Obstacles higher above the ground do not block the grid [m].
    """

    map: OccupancyMapConfig = field(default_factory=_navigable_map)
    use_flying_point_filter: bool = True
    flying_points: FlyingPointFilterConfig = field(default_factory=_navigable_flying_points)
    leaf_levels: int = 5
    max_plane_mse: float = 1.0e-4
    max_cell_distance: float = 0.02
    min_leaf_points: int = 8
    min_leaf_spread: float = 0.1
    max_slope_deg: float = 20.0
    max_step_height: float = 0.05
    face_tolerance: float = 0.02
    min_space_area: float = 1.0
    sparse_obstacle_height: float = 0.1
    mesh_max_edge: float = 0.09
    mesh_sparse_max_edge: float = 0.35
    mesh_sparse_spacing_ratio: float = 3.0
    mesh_min_angle_deg: float = 3.0
    mesh_boundary_extension: float = 0.5
    hull: ConcaveHullSettings = field(default_factory=lambda: ConcaveHullSettings(alpha_radius=0.15, simplify_tolerance=0.01))
    decomposition: ConvexDecompositionSettings = field(default_factory=lambda: ConvexDecompositionSettings(concavity_tolerance=0.02))
    grid_resolution: float = 0.05
    robot_height: float = 1.0

    _check = staticmethod(_planemap.check_navigable_config)


@dataclass
class NavigableResult:
    """What :func:`navigable` finds (map frame, metres).

    Attributes
    ----------
    spaces : list of Region
        One ``kind == "navigable"`` region per space (ids 0.. by decreasing area): boundary and
        convex polygons lifted onto the surface.
    labels : numpy.ndarray
        (N,) int32: navigable space of every input point, -1 for obstacles and unknown.
    patches : numpy.ndarray
        (P, 4, 3) float64: each planar leaf's square patch on its plane.
    patch_space : numpy.ndarray
        (P,) int32: the space of each patch.
    mesh_vertices : numpy.ndarray
        (V, 3) float64: the obstacle mesh's vertices.
    mesh_triangles : numpy.ndarray
        (T, 3) int32: its triangles (vertex indices).
    grid : numpy.ndarray
        (H, W) uint8 traversability, row 0 at ``grid_origin[1]``: 254 free, 0 occupied, 205 unknown.
    grid_resolution : float
    grid_origin : tuple of float
        x, y of cell (0, 0)'s lower-left corner [m].
    timings_ms : dict of str to float
    """

    spaces: List[Region]
    labels: np.ndarray
    patches: np.ndarray
    patch_space: np.ndarray
    mesh_vertices: np.ndarray
    mesh_triangles: np.ndarray
    grid: np.ndarray
    grid_resolution: float
    grid_origin: Tuple[float, float]
    timings_ms: Dict[str, float] = field(default_factory=dict)


def navigable(
    points: Union[Cloud, np.ndarray],
    config: Optional[NavigableConfig] = None,
    sensor_pose: Optional[np.ndarray] = None,
) -> NavigableResult:
    """Navigable space and obstacles of one scan (the 6D-SLAM navigable-space paper, Sections III-IV).

    Octree leaves over an occupancy map get least-squares planes and the MSE planarity test;
    touching planar leaves within the slope and step limits merge into navigable spaces; the rest
    becomes an obstacle mesh (Delaunay, CGAL); a ROS-style traversability grid comes with it.

    Parameters
    ----------
    points : Cloud or numpy.ndarray
        A :class:`Cloud` (its sensor pose casts the rays), or (N, 3) float32 / float64 in a z-up frame.
    config : NavigableConfig, optional
    sensor_pose : numpy.ndarray, optional
        (3,) position or (4, 4) pose of the sensor in the points' frame; default: the cloud's own,
        or the origin for an array.

    Returns
    -------
    NavigableResult

    Raises
    ------
    ValueError
        Bad parameters (the message names the parameter), wrong shape / dtype, Inf coordinates.
    """
    if config is not None and not isinstance(config, NavigableConfig):
        raise TypeError(f"config: expected a planemap.NavigableConfig, got {type(config).__name__}")
    config = config if config is not None else NavigableConfig()
    raw = _planemap.navigable(native_or_array(points), config.to_dict(), sensor_pose)
    spaces = [Region(**r) for r in raw["regions"]]
    return NavigableResult(spaces, raw["labels"], raw["patches"], raw["patch_space"], raw["mesh_vertices"], raw["mesh_triangles"],
                           raw["grid"], raw["grid_resolution"], tuple(raw["grid_origin"]), dict(raw["timings_ms"]))
