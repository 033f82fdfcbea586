#!/usr/bin/env python3
"""Open3D segment_plane as a ground segmenter on a KITTI scan: median time over repetitions
(time.perf_counter) and precision / recall against SemanticKITTI labels, under the same protocol as
planemap's score_ground (ground 40 44 48 49 60 72; 0 1 70 excluded). Seeded for reproducibility."""
import argparse
import statistics
import time

import numpy as np
import open3d as o3d

GROUND = [40, 44, 48, 49, 60, 72]
EXCLUDED = [0, 1, 70]

ap = argparse.ArgumentParser()
ap.add_argument("scan")
ap.add_argument("--labels")
ap.add_argument("--distance", type=float, default=0.2)
ap.add_argument("--ransac-n", type=int, default=3)
ap.add_argument("--iterations", type=int, default=1000)
ap.add_argument("--repetitions", type=int, default=15)
a = ap.parse_args()

xyz = np.fromfile(a.scan, dtype=np.float32).reshape(-1, 4)[:, :3].astype(np.float64)
pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz))
o3d.utility.random.seed(0)
times, inliers = [], None
for _ in range(a.repetitions):
    t = time.perf_counter()
    _, inliers = pcd.segment_plane(a.distance, a.ransac_n, a.iterations)
    times.append(time.perf_counter() - t)
print(f"open3d segment_plane (distance {a.distance} m, ransac_n {a.ransac_n}, {a.iterations} iterations): "
      f"median {1e3 * statistics.median(times):.2f} ms over {a.repetitions}")
if a.labels:
    cls = np.fromfile(a.labels, dtype=np.uint32) & 0xFFFF
    pred = np.zeros(len(xyz), bool)
    pred[np.asarray(inliers)] = True
    truth, keep = np.isin(cls, GROUND), ~np.isin(cls, EXCLUDED)
    tp, fp, fn = np.sum(pred & truth & keep), np.sum(pred & ~truth & keep), np.sum(~pred & truth & keep)
    p, r = tp / (tp + fp), tp / (tp + fn)
    print(f"open3d precision {100 * p:.2f} % recall {100 * r:.2f} % F1 {200 * p * r / (p + r):.2f} %")
print(f"OPEN3D_MEDIAN_MS {1e3 * statistics.median(times):.4f}")
