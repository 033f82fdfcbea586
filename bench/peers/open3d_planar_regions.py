#!/usr/bin/python3
"""Open3D peer of planemap's planar-region pipeline, for docs/BENCHMARKS.md.

Pipeline (the classic Open3D recipe the planar-regions issue names):
  crop to --box (and drop NaN points)
  -> voxel grid, --voxel (mean of the points of each voxel, the rule of Open3D's voxel_down_sample;
     done in numpy so that every input point keeps its voxel and gets a label; --voxel 0: off)
  -> estimate_normals (KDTreeSearchParamHybrid(--normal-radius, --normal-max-nn))
  -> repeated segment_plane(--distance, ransac_n=3, --iterations) on the points left, until fewer
     than --min-remaining points remain or a plane has fewer than --min-plane-points inliers
     (with --max-normal-angle > 0, the inliers whose estimated normal is further than that from
     the plane's normal are used up but go to no region: the plane through the nosings of a stair
     keeps no points; 0, the default, is plain segment_plane, and the normals are estimated, as
     the recipe does, but not used)
  -> each plane's inliers split with cluster_dbscan(--eps, --min-points); clusters with fewer than
     --min-cluster-points points are dropped
  -> each cluster: 2D convex hull of its points projected on the RANSAC plane (Andrew's monotone
     chain) -> one region whose boundary and single convex polygon is that hull.

Input: scan files written by `planemap simulate` (PCD, binary or ascii, points in the world frame,
VIEWPOINT = sensor pose), accumulated in the given order. Output: regions JSON in the regions
contract (planemap.regions/1, the fields and order planemap's writer uses; normals point toward the
mean sensor position) and labels.bin (int32 little endian, one per input point of every scan, in
input order: region id or -1), so that `planemap evaluate` scores it like planemap's own output.

--time-runs N: runs the pipeline N times and prints the median per-stage wall times (ms) as one
JSON line (reading the files is not timed). Run with OMP_NUM_THREADS=1 for one thread.

Run with /usr/bin/python3 (python3-open3d, numpy).
"""

import argparse
import json
import math
import os
import sys
import time

import numpy as np

try:
    import open3d as o3d
except ImportError as error:  # pragma: no cover - the message is the point
    sys.exit(f"open3d_planar_regions.py: cannot import open3d ({error}); run it with /usr/bin/python3")

PCD_TYPES = {("F", 4): "<f4", ("F", 8): "<f8", ("I", 1): "<i1", ("I", 2): "<i2", ("I", 4): "<i4", ("I", 8): "<i8",
             ("U", 1): "<u1", ("U", 2): "<u2", ("U", 4): "<u4", ("U", 8): "<u8"}


class InputError(Exception):
    pass


def read_pcd(path):
    """Returns (xyz float64 array of every point in file order, NaN included; sensor position)."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as error:
        raise InputError(f"{path}: cannot open file: {error.strerror}")
    header, offset = {}, 0
    while True:
        end = data.find(b"\n", offset)
        if end < 0:
            raise InputError(f"{path}: no DATA line in the header")
        line = data[offset:end].decode("ascii", "replace").strip()
        offset = end + 1
        if not line or line.startswith("#"):
            continue
        key, _, value = line.partition(" ")
        header[key.upper()] = value.split()
        if key.upper() == "DATA":
            break
    try:
        names = header["FIELDS"]
        sizes = [int(s) for s in header["SIZE"]]
        types = header["TYPE"]
        counts = [int(c) for c in header.get("COUNT", ["1"] * len(names))]
        points = int(header["POINTS"][0]) if "POINTS" in header else int(header["WIDTH"][0]) * int(header["HEIGHT"][0])
        viewpoint = [float(v) for v in header.get("VIEWPOINT", ["0", "0", "0", "1", "0", "0", "0"])]
    except (KeyError, ValueError, IndexError) as error:
        raise InputError(f"{path}: malformed PCD header ({error})")
    kind = header["DATA"][0].lower()
    if not all(n in names for n in "xyz"):
        raise InputError(f"{path}: no x y z fields")
    if kind == "binary":
        try:
            dtype = np.dtype([(n, PCD_TYPES[(t, s)], (c,)) if c > 1 else (n, PCD_TYPES[(t, s)])
                              for n, s, t, c in zip(names, sizes, types, counts)])
        except KeyError as error:
            raise InputError(f"{path}: unsupported field type {error}")
        if len(data) - offset < dtype.itemsize * points:
            raise InputError(f"{path}: truncated: {len(data) - offset} bytes of data for {points} points")
        table = np.frombuffer(data, dtype=dtype, count=points, offset=offset)
        xyz = np.stack([table[n].astype(np.float64) for n in "xyz"], axis=1)
    elif kind == "ascii":
        columns, column = {}, 0
        for n, c in zip(names, counts):
            columns[n] = column
            column += c
        text = data[offset:].decode("ascii", "replace").split()
        values = np.array(text, dtype=np.float64).reshape(-1, column) if text else np.zeros((0, column))
        if len(values) != points:
            raise InputError(f"{path}: {len(values)} points in the data, {points} in the header")
        xyz = values[:, [columns["x"], columns["y"], columns["z"]]]
    else:
        raise InputError(f"{path}: DATA {kind} is not supported here (binary or ascii; "
                         "convert with planemap's writer)")
    return xyz, np.array(viewpoint[:3])


def voxel_grid(xyz, voxel):
    """Open3D's voxel_down_sample rule (voxel index floor((p - (min - voxel/2)) / voxel), mean of its
    points), keeping the voxel of every point. Returns (voxel means, voxel index per point)."""
    if voxel <= 0:
        return xyz, np.arange(len(xyz))
    origin = xyz.min(axis=0) - 0.5 * voxel
    keys = np.floor((xyz - origin) / voxel).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    means = np.zeros((len(counts), 3))
    np.add.at(means, inverse, xyz)
    return means / counts[:, None], inverse


def hull_2d(xy):
    """Convex hull, counter-clockwise, no repeated vertex (Andrew's monotone chain after dropping the
    points inside the octagon of extreme points, Akl-Toussaint)."""
    if len(xy) > 64:
        s, d = xy[:, 0] + xy[:, 1], xy[:, 0] - xy[:, 1]
        octagon = xy[[np.argmin(xy[:, 0]), np.argmin(s), np.argmin(xy[:, 1]), np.argmax(d),
                      np.argmax(xy[:, 0]), np.argmax(s), np.argmax(xy[:, 1]), np.argmin(d)]]
        inside = np.ones(len(xy), dtype=bool)
        for i in range(len(octagon)):
            a, b = octagon[i], octagon[(i + 1) % len(octagon)]
            inside &= (b[0] - a[0]) * (xy[:, 1] - a[1]) - (b[1] - a[1]) * (xy[:, 0] - a[0]) > 1e-12
        xy = np.concatenate([xy[~inside], octagon])
    points = sorted(set(map(tuple, xy.tolist())))
    if len(points) < 3:
        return points

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in points:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(points):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def plane_basis(normal):
    """u, v with u x v = normal, so CCW in (u, v) is CCW seen from the normal."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(helper, normal)
    u /= np.linalg.norm(u)
    return u, np.cross(normal, u)


def polygon_area(ring):
    x, y = np.asarray(ring).T
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def run_pipeline(xyz, sensor, args):
    """Returns (regions as dicts without final ids, label per input point, stage timings in ms)."""
    timings = {}
    t0 = t = time.perf_counter()
    keep = np.isfinite(xyz).all(axis=1)
    if args.box is not None:
        keep &= (xyz >= np.array(args.box[:3])).all(axis=1) & (xyz <= np.array(args.box[3:])).all(axis=1)
    kept_index = np.flatnonzero(keep)
    kept = xyz[kept_index]
    now = time.perf_counter(); timings["filter"] = (now - t) * 1e3; t = now
    labels = np.full(len(xyz), -1, dtype=np.int32)
    regions = []
    if len(kept) == 0:
        timings.update(downsample=0.0, normals=0.0, segment=0.0, cluster=0.0, polygons=0.0)
        timings["total"] = (time.perf_counter() - t0) * 1e3
        return regions, labels, timings
    points, voxel_of = voxel_grid(kept, args.voxel)
    now = time.perf_counter(); timings["downsample"] = (now - t) * 1e3; t = now
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=args.normal_radius, max_nn=args.normal_max_nn))
    normals = np.asarray(cloud.normals)
    now = time.perf_counter(); timings["normals"] = (now - t) * 1e3; t = now

    # Repeated RANSAC on what is left: (plane model, indices into points) per plane.
    o3d.utility.random.seed(args.seed)
    planes, remaining = [], np.arange(len(points))
    cos_max = math.cos(math.radians(args.max_normal_angle)) if args.max_normal_angle > 0 else None
    while len(remaining) >= args.min_remaining and len(planes) < args.max_planes:
        rest = cloud.select_by_index(remaining.tolist()) if len(remaining) < len(points) else cloud
        model, inliers = rest.segment_plane(distance_threshold=args.distance, ransac_n=3,
                                            num_iterations=args.iterations)
        model = np.asarray(model, dtype=np.float64)
        norm = np.linalg.norm(model[:3])
        if not np.isfinite(norm) or norm == 0:
            break
        model /= norm
        inliers = remaining[np.asarray(inliers, dtype=np.int64)]
        if len(inliers) < args.min_plane_points:
            break
        remaining = np.setdiff1d(remaining, inliers, assume_unique=True)
        if cos_max is not None:
            # The inliers across the plane (edges of other surfaces) are used up but in no region.
            inliers = inliers[np.abs(normals[inliers] @ model[:3]) >= cos_max]
        planes.append((model, inliers))
    now = time.perf_counter(); timings["segment"] = (now - t) * 1e3; t = now

    # DBSCAN splits each plane's inliers into connected pieces.
    clusters = []
    for model, inliers in planes:
        piece = cloud.select_by_index(inliers.tolist())
        cluster_of = np.asarray(piece.cluster_dbscan(eps=args.eps, min_points=args.min_points, print_progress=False))
        for c in range(cluster_of.max() + 1 if len(cluster_of) else 0):
            members = inliers[cluster_of == c]
            if len(members) >= args.min_cluster_points:
                clusters.append((model, members))
    now = time.perf_counter(); timings["cluster"] = (now - t) * 1e3; t = now

    # One convex polygon per cluster, on its plane; labels back to every input point.
    voxel_label = np.full(len(points), -1, dtype=np.int32)
    for model, members in clusters:
        normal, offset = model[:3].copy(), -model[3]
        centre = points[members].mean(axis=0)
        if np.dot(normal, sensor - centre) < 0:
            normal, offset = -normal, -offset
        origin = centre - (np.dot(normal, centre) - offset) * normal
        u, v = plane_basis(normal)
        local = points[members] - origin
        ring = hull_2d(np.stack([local @ u, local @ v], axis=1))
        if len(ring) < 3:
            continue
        area = polygon_area(ring)
        if area <= 0:
            continue
        voxel_label[members] = len(regions)
        polygon = [origin + x * u + y * v for x, y in ring]
        regions.append({"normal": normal, "offset": offset, "boundary": polygon, "area": area})
    labels[kept_index] = voxel_label[voxel_of]
    for index, region in enumerate(regions):
        mine = labels == index
        region["num_points"] = int(mine.sum())
        region["centroid"] = xyz[mine].mean(axis=0)
    now = time.perf_counter(); timings["polygons"] = (now - t) * 1e3
    timings["total"] = (now - t0) * 1e3
    return regions, labels, timings


def rounded(value, scale=1e6):
    """std::round(value * scale) / scale: planemap's writer rounds half away from zero."""
    scaled = value * scale
    return math.copysign(math.floor(abs(scaled) + 0.5), scaled) / scale + 0.0


def regions_document(regions, timings):
    """The regions contract as planemap's writer lays it out (keys in its order, micrometres)."""
    def vector(v):
        return [rounded(float(x)) for x in v]

    out = {"format": "planemap.regions/1", "frame": "map", "regions": []}
    for index, region in enumerate(regions):
        boundary = [vector(p) for p in region["boundary"]]
        out["regions"].append({
            "id": index, "kind": "plane", "normal": vector(region["normal"]), "offset": rounded(region["offset"]),
            "centroid": vector(region["centroid"]), "num_points": region["num_points"],
            "area": rounded(region["area"]), "boundary": boundary, "holes": [], "convex_polygons": [boundary]})
    out["timings_ms"] = {stage: rounded(ms, 1e3) for stage, ms in sorted(timings.items())}
    return out


def write_atomically(path, data):
    temporary = os.path.join(os.path.dirname(os.path.abspath(path)), f".{os.path.basename(path)}.tmp.{os.getpid()}")
    try:
        with open(temporary, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.remove(temporary)
        raise


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("scans", nargs="+", help="PCD scans (world frame), accumulated in order")
    parser.add_argument("-o", "--output", default="regions.json", help="regions JSON (planemap.regions/1)")
    parser.add_argument("--labels-out", help="int32 region id per input point (-1: none)")
    parser.add_argument("--box", type=float, nargs=6, metavar=("XMIN", "YMIN", "ZMIN", "XMAX", "YMAX", "ZMAX"),
                        help="keep only the points inside this axis-aligned box [m] (default: all)")
    parser.add_argument("--voxel", type=float, default=0.02, help="voxel size [m], 0: no downsampling (default 0.02)")
    parser.add_argument("--normal-radius", type=float, default=0.05, help="normal estimation radius [m] (0.05)")
    parser.add_argument("--normal-max-nn", type=int, default=30, help="normal estimation neighbours (30)")
    parser.add_argument("--distance", type=float, default=0.02, help="segment_plane distance_threshold [m] (0.02)")
    parser.add_argument("--iterations", type=int, default=1000, help="segment_plane num_iterations (1000)")
    parser.add_argument("--min-remaining", type=int, default=100, help="stop below this many points left (100)")
    parser.add_argument("--min-plane-points", type=int, default=50, help="stop at a plane with fewer inliers (50)")
    parser.add_argument("--max-planes", type=int, default=500, help="at most this many planes (500)")
    parser.add_argument("--max-normal-angle", type=float, default=0.0,
                        help="drop inliers whose normal is further from the plane's [deg]; 0: off (default)")
    parser.add_argument("--eps", type=float, default=0.05, help="cluster_dbscan eps [m] (0.05)")
    parser.add_argument("--min-points", type=int, default=10, help="cluster_dbscan min_points (10)")
    parser.add_argument("--min-cluster-points", type=int, default=30, help="drop smaller clusters (30)")
    parser.add_argument("--seed", type=int, default=0, help="Open3D random seed (RANSAC)")
    parser.add_argument("--time-runs", type=int, default=0,
                        help="time N runs, print the median stage times as JSON, write nothing")
    parser.add_argument("-q", "--quiet", action="store_true")
    args = parser.parse_args()
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    try:
        clouds = [read_pcd(path) for path in args.scans]
    except InputError as error:
        print(f"open3d_planar_regions.py: error: {error}", file=sys.stderr)
        return 3
    xyz = np.concatenate([c[0] for c in clouds])
    sensor = np.mean([c[1] for c in clouds], axis=0)

    if args.time_runs > 0:
        runs = [run_pipeline(xyz, sensor, args)[2] for _ in range(args.time_runs)]
        median = {stage: float(np.median([r[stage] for r in runs])) for stage in runs[0]}
        regions = run_pipeline(xyz, sensor, args)[0]
        inside = np.isfinite(xyz).all(axis=1)
        if args.box is not None:
            inside &= (xyz >= np.array(args.box[:3])).all(axis=1) & (xyz <= np.array(args.box[3:])).all(axis=1)
        print(json.dumps({"peer": "open3d", "open3d": o3d.__version__, "scans": args.scans, "points": len(xyz),
                          "points_in_box": int(inside.sum()),
                          "runs": args.time_runs, "regions": len(regions),
                          "median_ms": {k: round(v, 2) for k, v in median.items()}}))
        return 0

    regions, labels, timings = run_pipeline(xyz, sensor, args)
    write_atomically(args.output, (json.dumps(regions_document(regions, timings), indent=1) + "\n").encode())
    if args.labels_out:
        write_atomically(args.labels_out, labels.astype("<i4").tobytes())
    if not args.quiet:
        area = sum(r["area"] for r in regions)
        print(f"open3d peer: {len(regions)} regions, {area:.3f} m^2, from {len(clouds)} scan(s) / {len(xyz)} points\n"
              f"  timings (ms): " + " ".join(f"{k} {v:.1f}" for k, v in sorted(timings.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
