"""The planar-region pipeline: filters -> occupancy map with normals -> region growing ->
alpha-shape concave hulls -> convex polygons, updated scan after scan."""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple, Union

import numpy as np

from . import _planemap
from .cloud import Cloud, native_or_array

Vector3 = Tuple[float, float, float]
_INF = math.inf


@dataclass
class BoxFilterConfig:
    """Axis-aligned crop box in the cloud's frame (C++ ``BoxFilterConfig``).

    Attributes
    ----------
    min_corner, max_corner : tuple of 3 float
        Box corners [m]; the defaults keep everything.
    keep_inside : bool
        False: keep the points outside the box instead.
    """

    min_corner: Vector3 = (-_INF, -_INF, -_INF)
    max_corner: Vector3 = (_INF, _INF, _INF)
    keep_inside: bool = True


@dataclass
class FlyingPointFilterConfig:
    """Flying-point (mixed pixel) filter (C++ ``FlyingPointFilterConfig``).

    Attributes
    ----------
    max_angle_deg : float
        Segment-to-ray angle below which a neighbour pair is "in line" [deg], in (0, 90).
    min_depth_jump : float
        Range difference above which a pair is a jump [m], >= 0.
    use_columns : bool
        Organized clouds: also test vertical neighbours.
    max_neighbors : int
        Unorganized clouds: nearest angular neighbours tested, >= 1.
    max_neighbor_angle_deg : float
        Unorganized clouds: angular search radius [deg], in (0, 10].
    min_surface_run : int
        Organized clouds: a run of at least this many in-line pairs in a row along a scan line,
        with steady range steps, is a surface seen at a grazing angle and keeps its points; 0: off.
    surface_max_step_ratio : float
        Organized clouds: consecutive range steps of such a run differ by at most this factor, >= 1.
    keep_continued_surfaces : bool
        Organized clouds: the farther point of a jump pair is kept when the surface goes on beyond
        it along the same line: its next neighbour lies within ``min_depth_jump`` of it, or the two
        range steps beyond it are steady within a factor of 2 (a true return beside an occluding
        edge); off: the paper's test.
    """

    max_angle_deg: float = 10.0
    min_depth_jump: float = 0.05
    use_columns: bool = False
    max_neighbors: int = 4
    max_neighbor_angle_deg: float = 0.5
    min_surface_run: int = 4
    surface_max_step_ratio: float = 1.5
    keep_continued_surfaces: bool = False


@dataclass
class OccupancyMapConfig:
    """Probabilistic occupancy map with per-node normals (C++ ``OccupancyMapConfig``).

    Attributes
    ----------
    resolution : float
        Cell edge [m] (the paper: 0.02), > 0; region growing uses it too.
    max_range : float
        Farther points are no hits; their rays are cut here [m].
    prob_hit, prob_miss, prob_near_miss : float
        P(occupied | hit) in (0.5, 1), | miss in (0, 0.5), | near miss in [prob_miss, 0.5].
    near_miss_radius : float
        Crossed cells this close to the hit get prob_near_miss [m]; 0 disables.
    clamp_min, clamp_max : float
        Probability clamps (OctoMap's defaults).
    occupancy_threshold : float
        A cell is occupied when P >= this.
    cast_rays : bool
        Free-space updates along each ray.
    discretize : bool
        One ray per distinct end cell (OctoMap's discretize=true).
    normal_mode : str
        ``"ransac"`` (the paper: one RANSAC iteration per update + least squares) or ``"pca"``.
    ransac_inlier_distance : float
        Point-to-plane distance of an inlier [m].
    reservoir_size : int
        Recent points kept per node for RANSAC, in [3, 16].
    seed : int
        Seed of the RANSAC sampling.
    """

    resolution: float = 0.02
    max_range: float = 10.0
    prob_hit: float = 0.7
    prob_miss: float = 0.4
    prob_near_miss: float = 0.45
    near_miss_radius: float = 0.04
    clamp_min: float = 0.1192
    clamp_max: float = 0.971
    occupancy_threshold: float = 0.5
    cast_rays: bool = True
    discretize: bool = False
    normal_mode: str = "ransac"
    ransac_inlier_distance: float = 0.005
    reservoir_size: int = 16
    seed: int = 0


@dataclass
class RegionGrowingConfig:
    """Node propagation, Algorithm 1 of the paper (C++ ``RegionGrowingConfig``; the resolution is
    the map's).

    Attributes
    ----------
    search_radius : float
        Growth: neighbour radius between node centres [m], >= resolution.
    neighbourhood_radius : float
        A node's local plane: PCA of node means within this [m].
    max_plane_distance : float
        Additive rule: node mean to region plane [m].
    max_normal_angle_deg : float
        Additive rule: node to region normal [deg].
    flat_node_max_normal_angle_deg : float
        ... for a node flat enough to seed (its close neighbourhood defines a plane with surface
        variance below ``seed_max_surface_variance``) [deg]; at most ``max_normal_angle_deg`` applies.
    sparse_refit_surface_variance : float
        A sparse node's plane (from 5-12 cm around it) with a surface variance above this holds two
        surfaces (a far tread and its riser): it is refit from the neighbours within one cell of it,
        up to twice; 1/3 or more: never.
    seed_max_surface_variance : float
        Seeds are flatter than this (lambda_min / trace).
    min_neighbourhood_points : int
        Points a node's local plane needs to seed or propagate.
    min_reliable_node_fraction : float
        Regions mostly made of sparse nodes are clutter.
    min_region_nodes : int
        Smaller regions are dropped (the paper: 50-100 at 2 cm).
    max_thickness_std : float
        Std of the points along the normal [m].
    min_ellipse_coverage : float
        Node area / 2-sigma ellipse area.
    max_curvature : float
        Regions whose node means bend more than this are dropped [1/m] (largest principal
        curvature of a quadric fitted over the region's plane); 0: no test.
    scan_line_join_distance : float
        Coplanar regions, one of them a strip, whose nodes lie in the same or neighbouring cells
        of a grid this size [m] join before the thresholds (scan lines across a far tread); 0: off.
    scan_line_max_width_std : float
        A strip: std of its node means across it at most this [m].
    line_node_attach_distance : float
        After merging, a free node on a lone scan line (no plane of its own) joins the region whose
        plane it lies on with nodes in the same or a neighbouring cell of a grid this size [m], when
        two of its neighbours lie on that plane too; it shapes polygons and labels, not the plane.
        0: off.
    merge_max_angle_deg, merge_max_distance : float
        Touching regions with normals closer than this [deg] and centroids this close to each
        other's plane [m] merge.
    refit_interval : int
        Refit the region plane every N added nodes while growing.
    border_refinement_passes : int
        After merging, a node on a region's border moves to the touching region whose plane its
        mean lies closer to (by a quarter of ``max_plane_distance``) when that region's additive
        rule accepts it; each pass reaches one node deeper. In [0, 16]; 0: off.
    """

    search_radius: float = 0.05
    neighbourhood_radius: float = 0.03
    max_plane_distance: float = 0.015
    max_normal_angle_deg: float = 20.0
    flat_node_max_normal_angle_deg: float = 10.0
    sparse_refit_surface_variance: float = 0.1
    seed_max_surface_variance: float = 0.01
    min_neighbourhood_points: int = 8
    min_reliable_node_fraction: float = 0.5
    min_region_nodes: int = 50
    max_thickness_std: float = 0.012
    min_ellipse_coverage: float = 0.25
    max_curvature: float = 1.5
    scan_line_join_distance: float = 0.2
    scan_line_max_width_std: float = 0.05
    line_node_attach_distance: float = 0.1
    merge_max_angle_deg: float = 5.0
    merge_max_distance: float = 0.02
    refit_interval: int = 32
    border_refinement_passes: int = 3


@dataclass
class ConcaveHullSettings:
    """Alpha-shape concave hull of each region (C++ ``geometry::ConcaveHullSettings`` as the
    pipeline sets it).

    Attributes
    ----------
    alpha_radius : float
        Largest circumradius of a kept Delaunay triangle [m] (2.5 cells), > 0.
    simplify_tolerance : float
        Douglas-Peucker tolerance of the rings [m] (a quarter cell); 0 keeps every point.
    min_component_area : float
        Smaller components are dropped [m^2].
    """

    alpha_radius: float = 0.05
    simplify_tolerance: float = 0.005
    min_component_area: float = 0.0


@dataclass
class ConvexDecompositionSettings:
    """Approximate convex decomposition (Lien & Amato) of each region (C++
    ``geometry::ConvexDecompositionSettings`` as the pipeline sets it).

    Attributes
    ----------
    concavity_tolerance : float
        tau: largest pocket depth a piece may keep [m] (half a cell); 0 is exact.
    concavity_weight : float
        s_c of the cut score.
    distance_weight : float
        s_d of the cut score, > 0.
    """

    concavity_tolerance: float = 0.01
    concavity_weight: float = 10.0
    distance_weight: float = 1.0


@dataclass
class SharedEdgeSettings:
    """Refinement of the edges neighbouring regions share onto their planes' intersection (C++
    ``SharedEdgeSettings``): a tread's front edge and its riser's top edge both move onto the step's
    edge, which an alpha hull misses by about a cell. Off by default.

    Attributes
    ----------
    enabled : bool
    max_distance : float
        A boundary vertex moves when it lies within this of the line and within twice this of the
        neighbour's boundary [m], in (0, 1].
    min_angle_deg : float
        Only between planes at least this far apart [deg], in (0, 90].
    """

    enabled: bool = False
    max_distance: float = 0.02
    min_angle_deg: float = 30.0


class CheckedConfig:
    """What every config dataclass can do: its nested dict for the C++ side, and the C++ checks.
    Subclasses set ``_check`` to the C++ function that validates that dict."""

    _check = None

    def to_dict(self) -> dict:
        """The nested dict the C++ side reads (tuples for 3-vectors)."""
        return dataclasses.asdict(self)

    def validate(self) -> None:
        """Checks every parameter as the C++ side does.

        Raises
        ------
        ValueError
            A wrong type, or the first out-of-range parameter (the C++ message).
        """
        type(self)._check(self.to_dict())


@dataclass
class RegionConfig(CheckedConfig):
    """Every user-facing parameter of the planar-region pipeline (C++ ``PlanarRegionConfig``).

    The defaults are the C++ defaults (the paper's: 2 cm cells, alpha 2.5 cells, tau 1 cm); the
    test suite checks that they match. Nested sections are dataclasses too::

        config = RegionConfig(use_box_filter=True)
        config.box.min_corner = (-1.0, -2.0, -0.5)
        config.map.resolution = 0.03

    Attributes
    ----------
    use_box_filter : bool
        Crop to ``box`` first.
    box : BoxFilterConfig
    use_flying_point_filter : bool
        Remove mixed returns at depth jumps (organized scans).
    flying_points : FlyingPointFilterConfig
    map : OccupancyMapConfig
    growing : RegionGrowingConfig
    hull : ConcaveHullSettings
    decomposition : ConvexDecompositionSettings
    min_hull_points : int
        Regions with fewer node samples get no polygon.
    hull_alpha_spacing_factor : float
        A region sampled more sparsely than its cells gets a wider alpha: this many times the mean
        spacing of its node samples when that exceeds ``hull.alpha_radius``; 0: a fixed alpha.
    hull_node_extent : float
        Rim nodes add the ends of their points' in-plane extent to the hull samples: mean +- this
        times sqrt(3 lambda) per principal axis, at most half a cell; in [0, 1], 0: the means alone.
    shared_edges : SharedEdgeSettings
        Boundary vertices of neighbouring regions moved onto their planes' intersection (off).

    Notes
    -----
    The robot self-filter's bodies are not exposed yet (use a YAML config with the CLI).
    """

    use_box_filter: bool = False
    box: BoxFilterConfig = field(default_factory=BoxFilterConfig)
    use_flying_point_filter: bool = True
    flying_points: FlyingPointFilterConfig = field(default_factory=FlyingPointFilterConfig)
    map: OccupancyMapConfig = field(default_factory=OccupancyMapConfig)
    growing: RegionGrowingConfig = field(default_factory=RegionGrowingConfig)
    hull: ConcaveHullSettings = field(default_factory=ConcaveHullSettings)
    decomposition: ConvexDecompositionSettings = field(default_factory=ConvexDecompositionSettings)
    min_hull_points: int = 8
    hull_alpha_spacing_factor: float = 2.5
    hull_node_extent: float = 1.0
    shared_edges: SharedEdgeSettings = field(default_factory=SharedEdgeSettings)

    _check = staticmethod(_planemap.check_region_config)


@dataclass
class Region:
    """One planar region: a surface patch with its concave boundary and convex decomposition.

    The plane is ``normal . x == offset`` with the normal pointing toward the sensor; the
    boundary is CCW seen from the normal, holes CW, convex polygons CCW. Metres, map frame.

    Attributes
    ----------
    id : int
        Stable across incremental updates.
    kind : str
        ``"plane"`` (:class:`RegionPipeline`, and a city map's plane segments), ``"navigable"``
        (:func:`navigable`) or ``"ground"`` (a city map's ground segments).
    normal : numpy.ndarray
        (3,) unit normal.
    offset : float
    centroid : numpy.ndarray
        (3,)
    num_points : int
    area : float
        Boundary minus holes [m^2].
    boundary : numpy.ndarray
        (M, 3) concave boundary.
    holes : list of numpy.ndarray
        (K, 3) each.
    convex_polygons : list of numpy.ndarray
        (K, 3) each: where a footstep planner may step.
    """

    id: int
    kind: str
    normal: np.ndarray
    offset: float
    centroid: np.ndarray
    num_points: int
    area: float
    boundary: np.ndarray
    holes: List[np.ndarray]
    convex_polygons: List[np.ndarray]


@dataclass
class RegionResult:
    """The result of :meth:`RegionPipeline.update`.

    Attributes
    ----------
    regions : list of Region
        Sorted by id.
    labels : numpy.ndarray
        (N,) int32: region id of every input point (input order), -1 for none.
    frame : str
        ``"map"``.
    timings_ms : dict of str to float
        filter, map, normals, segment, polygons, total (C++ side).
    """

    regions: List[Region]
    labels: np.ndarray
    frame: str = "map"
    timings_ms: Dict[str, float] = field(default_factory=dict)


class RegionPipeline:
    """Planar regions for legged locomotion, updated scan after scan (C++ ``PlanarRegionPipeline``).

    The pipeline of "Detecting Usable Planar Regions for Legged Robot Locomotion": NaN, box, self
    and flying-point filters -> probabilistic occupancy map whose nodes keep a RANSAC normal ->
    region growing (Algorithm 1), incremental, ids kept between updates -> alpha-shape concave
    hulls -> approximate convex decomposition. The map is kept between calls to :meth:`update`.

    Parameters
    ----------
    config : RegionConfig, optional
        Defaults: the paper's (2 cm cells).

    Raises
    ------
    ValueError
        An out-of-range parameter (the message names it).

    Notes
    -----
    Not thread-safe: one pipeline per thread. :meth:`update` releases the GIL while it runs.

    Examples
    --------
    >>> sim = planemap.simulate("stairs", num_scans=2)
    >>> pipeline = planemap.RegionPipeline()
    >>> for scan in sim.scans:
    ...     result = pipeline.update(scan.cloud)
    >>> len(result.regions) > 0, result.labels.dtype
    (True, dtype('int32'))
    """

    def __init__(self, config: Optional[RegionConfig] = None) -> None:
        if config is not None and not isinstance(config, RegionConfig):
            raise TypeError(f"config: expected a planemap.RegionConfig, got {type(config).__name__}")
        self._config = copy.deepcopy(config) if config is not None else RegionConfig()
        self._native = _planemap.RegionPipeline(self._config.to_dict())

    @property
    def config(self) -> RegionConfig:
        """The configuration (a copy; changing it does not change the pipeline)."""
        return region_config_from_dict(self._native.config)

    def update(
        self,
        points: Union[Cloud, np.ndarray],
        sensor_pose: Optional[np.ndarray] = None,
        T_map_cloud: Optional[np.ndarray] = None,
    ) -> RegionResult:
        """Adds one scan to the map and returns the updated regions.

        Parameters
        ----------
        points : Cloud or numpy.ndarray
            A :class:`Cloud` (organized scans keep their image for the flying-point filter; used
            without copy), or (N, 3) float32 / float64 points in any memory order. NaN rows are
            skipped (and labelled -1); Inf is refused.
        sensor_pose : numpy.ndarray, optional
            Where the sensor was, in the points' frame: a (3,) position or a (4, 4) rigid pose.
            Rays for free space and normal orientation start there. Default: the cloud's own
            ``sensor_pose`` (PCD VIEWPOINT), or the origin for an array.
        T_map_cloud : numpy.ndarray, optional
            (4, 4) pose of the points' frame in the map frame; default identity.

        Returns
        -------
        RegionResult
            Regions in the map frame and an int32 label per input point.

        Raises
        ------
        ValueError
            Wrong shape or dtype, Inf coordinates, a non-rigid pose, or a point outside the map's
            addressable range.
        """
        raw = self._native.update(native_or_array(points), sensor_pose, T_map_cloud)
        return _result_from_dict(raw)

    def __repr__(self) -> str:
        return f"RegionPipeline(resolution={self._config.map.resolution})"


def _result_from_dict(raw: dict) -> RegionResult:
    regions = [Region(**r) for r in raw["regions"]]
    return RegionResult(regions, raw["labels"], raw["frame"], dict(raw["timings_ms"]))


def _from_dict(cls, values: dict):
    kwargs = {}
    for f in dataclasses.fields(cls):
        value = values[f.name]
        if dataclasses.is_dataclass(f.default_factory if f.default_factory is not dataclasses.MISSING else None):
            value = _from_dict(f.default_factory, value)
        elif isinstance(value, list):
            value = tuple(value)
        kwargs[f.name] = value
    return cls(**kwargs)


def region_config_from_dict(values: dict) -> RegionConfig:
    """A RegionConfig from the nested dict of :meth:`RegionConfig.to_dict`."""
    return _from_dict(RegionConfig, values)
