"""planemap: planar regions, ground and maps from 3D point clouds, with numpy in and out.

A thin typed layer over planemap's C++ library (the private extension ``planemap._planemap``).

Main entry points
-----------------
read_cloud, write_cloud, Cloud
    Point cloud files (PCD, PLY, KITTI .bin, XYZ, LAS) and numpy arrays.
simulate
    Simulated LIDAR / depth-camera scans of scenes with ground truth.
RegionPipeline, RegionConfig
    Planar regions (concave boundaries + convex polygons) for legged locomotion, incremental.
segment_ground, GroundSettings
    Ground points of a LIDAR scan.
navigable, NavigableConfig
    Navigable space, obstacle mesh and traversability grid of a scan.
Odometry, OdometryConfig, align_scans
    Scan alignment and LIDAR odometry: trajectory and global map.
extract_planes, PlaneExtractionSettings
    City planes: random plane extraction from the non-ground points of a scan.
CityMapper, CityConfig, city
    City maps: ground and facade segments with outlines per scan, fused into a global map.
mean_shift, MeanShiftSettings
    Mean Shift clustering of 2D points.
from_open3d, to_open3d
    Open3D interop (when Open3D is importable).

Errors: bad parameters and bad data raise ``ValueError`` (malformed input data raises
:class:`InputError`, a ``ValueError`` subclass) with the C++ message; files that cannot be opened
raise ``OSError`` (``FileNotFoundError`` when missing).
"""

from ._planemap import InputError
from .city import (
    CityConfig,
    CityMapper,
    CityMergeSettings,
    CityOutlineSettings,
    CityResult,
    CityScanResult,
    ExtractedPlane,
    MeanShiftResult,
    MeanShiftSettings,
    PlaneExtractionResult,
    PlaneExtractionSettings,
    SegmentationSettings,
    city,
    extract_planes,
    mean_shift,
)
from .cloud import Cloud, read_cloud, write_cloud
from .ground import GroundCell, GroundResult, GroundSettings, RingRecoverySettings, segment_ground
from .interop import from_open3d, to_open3d
from .navigable import NavigableConfig, NavigableResult, navigable
from .odometry import (
    DescriptorMatchSettings,
    IcpSettings,
    Odometry,
    OdometryConfig,
    OdometryStep,
    RansacSettings,
    VoxelGeometrySettings,
    align_scans,
)
from .regions import (
    BoxFilterConfig,
    ConcaveHullSettings,
    ConvexDecompositionSettings,
    FlyingPointFilterConfig,
    OccupancyMapConfig,
    Region,
    RegionConfig,
    RegionGrowingConfig,
    RegionPipeline,
    RegionResult,
    SharedEdgeSettings,
)
from .simulation import SCENES, SENSORS, Face, Scan, Simulation, simulate

InputError.__module__ = "planemap"
InputError.__doc__ = ("Unusable input data (truncated or malformed file, NaN where not allowed, empty cloud); "
                      "a ValueError whose message names the file and what is wrong.")

__version__ = "0.1.0"

__all__ = [
    "BoxFilterConfig", "CityConfig", "CityMapper", "CityMergeSettings", "CityOutlineSettings", "CityResult",
    "CityScanResult", "Cloud", "ConcaveHullSettings", "ConvexDecompositionSettings", "DescriptorMatchSettings",
    "ExtractedPlane", "Face", "FlyingPointFilterConfig", "GroundCell", "GroundResult", "GroundSettings", "IcpSettings",
    "InputError", "MeanShiftResult", "MeanShiftSettings", "NavigableConfig", "NavigableResult", "OccupancyMapConfig",
    "Odometry", "OdometryConfig", "OdometryStep", "PlaneExtractionResult", "PlaneExtractionSettings", "RansacSettings",
    "Region", "RegionConfig", "RegionGrowingConfig", "RegionPipeline", "RegionResult", "RingRecoverySettings", "SCENES",
    "SENSORS", "Scan", "SegmentationSettings", "SharedEdgeSettings", "Simulation", "VoxelGeometrySettings", "align_scans", "city",
    "extract_planes", "from_open3d", "mean_shift", "navigable", "read_cloud", "segment_ground", "simulate",
    "to_open3d", "write_cloud",
]
