#!/usr/bin/python3
"""Open3D peer of planemap's scan alignment / LIDAR odometry (issue 6), for docs/BENCHMARKS.md.

Frame-to-frame point-to-plane ICP, the classic Open3D recipe:
  read the scan (PCD through open3d.io.read_point_cloud, which reads the simulator's PCDs with their
  extra ring/time/label fields: the same finite points as a plain numpy PCD reader; KITTI .bin = float32 x y z intensity per
  point, read with numpy), drop non-finite points and points nearer than --min-range
  -> voxel_down_sample(--voxel)
  -> estimate_normals(KDTreeSearchParamHybrid(--normal-radius, --normal-max-nn))
  -> registration_icp(source = this scan, target = the previous scan, --max-correspondence,
     TransformationEstimationPointToPlane, at most --max-iterations iterations, relative fitness
     and RMSE 1e-6), initial guess = the previous relative motion (constant velocity; identity for
     the second scan).
Defaults for KITTI-like Velodyne scans: voxel 0.5 m, normals within 1.0 m (at most 30 neighbours),
max correspondence distance 1.0 m, 50 iterations, min range 0 (off).

Sequence mode: SCANS... (in order) -> --poses-out: KITTI poses, one row-major 3x4 T_first_sensor per
line (the first scan is the identity), and --times-out: JSON with the wall time of each scan from the
second on (down-sampling + normals of the new scan + ICP; reading the file is not counted), their
median and mean in ms.

Pair mode: --pair A B estimates T with p_A = T p_B (A is the target, B the source), from the
identity, and prints T as 4 rows of 4 numbers, then "time_ms T" (preprocessing of both + ICP).
On ../shared/data/scan_pair, relative.txt ("target <- source") is T for A = 251370668.pcd and
B = 251371071.pcd: both peers agree with it in that direction (see run_odometry_peers.sh).

Run with /usr/bin/python3 (python3-open3d, numpy); OMP_NUM_THREADS=1 for one thread.
"""

import argparse
import json
import statistics
import sys
import time

import numpy as np

try:
    import open3d as o3d
except ImportError as error:  # pragma: no cover - the message is the point
    sys.exit(f"open3d_odometry.py: cannot import open3d ({error}); run it with /usr/bin/python3")


class InputError(Exception):
    pass


def read_scan(path, min_range):
    """Points of a .pcd or KITTI .bin file as an Open3D cloud (finite points beyond min_range)."""
    if path.endswith(".bin"):
        try:
            raw = np.fromfile(path, dtype="<f4")
        except OSError as error:
            raise InputError(f"{path}: cannot read: {error.strerror}")
        if raw.size == 0 or raw.size % 4:
            raise InputError(f"{path}: {raw.size * 4} bytes is not a whole number of 16-byte KITTI points")
        xyz = raw.reshape(-1, 4)[:, :3].astype(np.float64)
    elif path.endswith(".pcd"):
        xyz = np.asarray(o3d.io.read_point_cloud(path, format="pcd").points)
    else:
        raise InputError(f"{path}: not a .pcd or .bin scan")
    xyz = xyz[np.isfinite(xyz).all(axis=1)]
    if min_range > 0:
        xyz = xyz[np.linalg.norm(xyz, axis=1) >= min_range]
    if len(xyz) < 10:
        raise InputError(f"{path}: only {len(xyz)} usable points (unreadable or empty scan?)")
    return o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz))


def preprocess(cloud, args):
    down = cloud.voxel_down_sample(args.voxel)
    down.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=args.normal_radius, max_nn=args.normal_max_nn))
    return down


def align(source, target, guess, args):
    """T with p_target = T p_source, point-to-plane ICP from guess."""
    criteria = o3d.pipelines.registration.ICPConvergenceCriteria(
        relative_fitness=1e-6, relative_rmse=1e-6, max_iteration=args.max_iterations)
    result = o3d.pipelines.registration.registration_icp(
        source, target, args.max_correspondence, guess,
        o3d.pipelines.registration.TransformationEstimationPointToPlane(), criteria)
    return result.transformation


def run_sequence(args):
    poses, times = [np.eye(4)], []
    previous, motion = None, np.eye(4)
    for path in args.scans:
        cloud = read_scan(path, args.min_range)
        start = time.perf_counter()
        current = preprocess(cloud, args)
        if previous is not None:
            motion = align(current, previous, motion, args)  # T_previous_current
            poses.append(poses[-1] @ motion)
            times.append(1e3 * (time.perf_counter() - start))
        previous = current
    with open(args.poses_out, "w") as out:
        for pose in poses:
            out.write(" ".join(f"{v:.9g}" for v in pose[:3].reshape(-1)) + "\n")
    summary = {"peer": "open3d point-to-plane ICP", "open3d": o3d.__version__, "scans": len(args.scans),
               "median_ms": statistics.median(times), "mean_ms": statistics.fmean(times), "per_scan_ms": times,
               "settings": {k: getattr(args, k) for k in
                            ("voxel", "normal_radius", "normal_max_nn", "max_correspondence", "max_iterations",
                             "min_range")}}
    with open(args.times_out, "w") as out:
        json.dump(summary, out, indent=1)
    print(f"open3d: {len(args.scans)} scans, median {summary['median_ms']:.1f} ms, mean {summary['mean_ms']:.1f} ms per scan")


def run_pair(args):
    target_cloud, source_cloud = (read_scan(p, args.min_range) for p in args.pair)
    start = time.perf_counter()
    target, source = preprocess(target_cloud, args), preprocess(source_cloud, args)
    transform = align(source, target, np.eye(4), args)
    elapsed = 1e3 * (time.perf_counter() - start)
    for row in transform:
        print(" ".join(f"{v:.9g}" for v in row))
    print(f"time_ms {elapsed:.3f}")


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scans", nargs="*", help="scan files in order (.pcd or KITTI .bin)")
    parser.add_argument("--pair", nargs=2, metavar=("A", "B"), help="print T with p_A = T p_B (A target, B source)")
    parser.add_argument("--poses-out", help="KITTI poses T_first_sensor (sequence mode)")
    parser.add_argument("--times-out", help="JSON of per-scan times (sequence mode)")
    parser.add_argument("--voxel", type=float, default=0.5, help="voxel size [m] (0.5)")
    parser.add_argument("--normal-radius", type=float, default=1.0, help="normal estimation radius [m] (1.0)")
    parser.add_argument("--normal-max-nn", type=int, default=30, help="normal estimation neighbours (30)")
    parser.add_argument("--max-correspondence", type=float, default=1.0, help="ICP max correspondence distance [m] (1.0)")
    parser.add_argument("--max-iterations", type=int, default=50, help="ICP iterations (50)")
    parser.add_argument("--min-range", type=float, default=0.0, help="drop points nearer than this [m] (0: off)")
    args = parser.parse_args()
    if args.pair and args.scans:
        parser.error("--pair takes exactly two scans and no others")
    if not args.pair and (len(args.scans) < 2 or not args.poses_out or not args.times_out):
        parser.error("sequence mode needs at least 2 scans, --poses-out and --times-out")
    if args.voxel <= 0 or args.normal_radius <= 0 or args.max_correspondence <= 0 or args.max_iterations < 1:
        parser.error("--voxel, --normal-radius, --max-correspondence must be > 0 and --max-iterations >= 1")
    return args


def main():
    args = parse_args()
    try:
        run_pair(args) if args.pair else run_sequence(args)
    except (InputError, OSError) as error:
        sys.exit(f"open3d_odometry.py: {error}")


if __name__ == "__main__":
    main()
