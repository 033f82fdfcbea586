#!/usr/bin/python3
"""Error of an estimated 4x4 transform against a reference, for run_odometry_peers.sh.

Usage: compare_transform.py ESTIMATE REFERENCE
  ESTIMATE: the output of a peer's --pair mode (4 rows of 4 numbers, then "time_ms T"); REFERENCE: a
  4x4 matrix (e.g. ../shared/data/scan_pair/relative.txt). Prints one JSON line: translation error
  ||t(inv(REFERENCE) * ESTIMATE)|| [cm], rotation error = its angle [deg], and the peer's time_ms.
"""

import json
import math
import sys

import numpy as np


def read_matrix(path):
    rows, time_ms = [], None
    with open(path) as f:
        for line in f:
            words = line.split()
            if len(words) == 2 and words[0] == "time_ms":
                time_ms = float(words[1])
            elif len(words) == 4:
                rows.append([float(w) for w in words])
    if len(rows) != 4:
        sys.exit(f"compare_transform.py: {path}: expected 4 rows of 4 numbers, found {len(rows)}")
    return np.array(rows), time_ms


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    estimate, time_ms = read_matrix(sys.argv[1])
    reference, _ = read_matrix(sys.argv[2])
    error = np.linalg.inv(reference) @ estimate
    angle = math.degrees(math.acos(max(-1.0, min(1.0, 0.5 * (np.trace(error[:3, :3]) - 1.0)))))
    print(json.dumps({"translation_error_cm": round(100 * float(np.linalg.norm(error[:3, 3])), 3),
                      "rotation_error_deg": round(angle, 4), "time_ms": time_ms}))


if __name__ == "__main__":
    main()
