"""Where the ground segmentation errs on KITTI 000000-000002 (issue 4; docs/BENCHMARKS.md "Ground
segmentation"): precision, recall and F1 under the issue's protocol (ground = SemanticKITTI classes
40 44 48 49 60 72; classes 0 1 70 left out), then the false positives and negatives by class, by
range and by 10-degree azimuth x 2 m range cell, with the default settings or the ones given.

    PYTHONPATH=build/ci/python /usr/bin/python3 bench/ground_error_analysis.py [--set NAME=VALUE ...]
"""
import argparse
import os
from collections import Counter

import numpy as np

import planemap

GROUND = [40, 44, 48, 49, 60, 72]
LEFT_OUT = [0, 1, 70]
NAMES = {10: "car", 11: "bicycle", 13: "bus", 15: "motorcycle", 18: "truck", 20: "other-vehicle", 30: "person",
         40: "road", 44: "parking", 48: "sidewalk", 49: "other-ground", 50: "building", 51: "fence",
         52: "other-structure", 60: "lane-marking", 71: "trunk", 72: "terrain", 80: "pole", 81: "traffic-sign",
         99: "other-object", 252: "moving-car"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data", "kitti"))
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="a GroundSettings field")
    args = parser.parse_args()
    def number(text: str):
        try:
            return int(text)
        except ValueError:
            return float(text)

    settings = planemap.GroundSettings(**{k: number(v) for k, v in (s.split("=", 1) for s in args.set)})
    for scan in ("000000", "000001", "000002"):
        points = np.fromfile(os.path.join(args.data, f"{scan}.bin"), dtype=np.float32).reshape(-1, 4)[:, :3]
        labels = np.fromfile(os.path.join(args.data, f"{scan}.label"), dtype=np.uint32) & 0xFFFF
        ours = np.asarray(planemap.segment_ground(points, settings).mask).astype(bool)
        scored = ~np.isin(labels, LEFT_OUT)
        truth = np.isin(labels, GROUND)
        fp, fn = ours & ~truth & scored, ~ours & truth & scored
        tp = int((ours & truth & scored).sum())
        p, r = tp / (tp + fp.sum()), tp / (tp + fn.sum())
        print(f"{scan}: P {100 * p:.2f} % R {100 * r:.2f} % F1 {200 * p * r / (p + r):.2f} % (fp {fp.sum()}, fn {fn.sum()})")
        for what, wrong in (("false positives", fp), ("false negatives", fn)):
            by_class = Counter(labels[wrong]).most_common(6)
            print(f"  {what} by class: " + ", ".join(f"{NAMES.get(k, k)} {n}" for k, n in by_class))
            rng = np.linalg.norm(points[:, :2], axis=1)
            print(f"  {what} by range: " + ", ".join(f"{lo}-{hi} m {int((wrong & (rng >= lo) & (rng < hi)).sum())}"
                                                   for lo, hi in ((0, 10), (10, 20), (20, 30), (30, 80))))
            azimuth = np.degrees(np.arctan2(points[:, 1], points[:, 0]))
            cells = Counter((int(azimuth[i] // 10) * 10, int(rng[i] // 2) * 2) for i in np.nonzero(wrong)[0])
            print(f"  {what}, worst cells (azimuth deg, range m): " + ", ".join(f"{c} {n}" for c, n in cells.most_common(5)))


if __name__ == "__main__":
    main()
