#!/usr/bin/env bash
# Peak memory and time of the CLI on 20 million points (issue 9, docs/HARDENING.md "Large input").
# Usage: bench/large_cloud.sh [PLANEMAP] [WORKDIR]   (needs /usr/bin/time and a Python with NumPy: $PYTHON, default /usr/bin/python3)
set -euo pipefail
planemap=${1:-build/ci/planemap}
work=${2:-$(mktemp -d)}
mkdir -p "$work"
# Four 1 m^2 steps 15 cm apart, 2236^2 points each (0.45 mm apart), 2 mm noise, as a binary PCD.
"${PYTHON:-/usr/bin/python3}" - "$work/big20m.pcd" <<'PY'
import sys
import numpy as np
rng = np.random.default_rng(7)
k = 2236
i, j = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
steps = [np.stack([1.2 * s + i.ravel() / k, j.ravel() / k, 0.15 * s + rng.normal(0, 0.002, k * k)], 1) for s in range(4)]
points = np.concatenate(steps).astype(np.float32)
header = (f"# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {len(points)}\nHEIGHT 1\n"
          f"VIEWPOINT 2.4 0.5 2.0 1 0 0 0\nPOINTS {len(points)}\nDATA binary\n")
with open(sys.argv[1], "wb") as f:
    f.write(header.encode())
    f.write(points.tobytes())
PY
printf 'map:\n  discretize: true\n' >"$work/discretize.yaml"
run() {
  echo "== $*"
  /usr/bin/time -v "$@" 2>&1 | grep -E "regions|navigable space|city map|Maximum resident|Elapsed|timings"
}
run "$planemap" --config "$work/discretize.yaml" regions "$work/big20m.pcd" -o "$work/big.json" --labels-out "$work/big.labels"
run "$planemap" navigable "$work/big20m.pcd" -o "$work/nav"
run "$planemap" --config "$work/discretize.yaml" city "$work/big20m.pcd" -o "$work/city"
