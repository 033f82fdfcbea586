"""Overhead of the Python API over the C++ planar-region pipeline on a 120k-point scan (issue 7).

Not a timed test: run it by hand on an idle machine (numbers go to docs/BENCHMARKS.md).

    PYTHONPATH=build/ci/python /usr/bin/python3 bench/python_overhead.py [--repeats 9]

Each repetition runs the first update of a fresh pipeline (the pipeline is built outside the
timing in both cases): the C++ side is timed inside the extension around PlanarRegionPipeline::update
alone (planemap._planemap._time_region_update_cpp), the Python side around
RegionPipeline.update(...) as a user calls it: argument conversion, the same C++ update, and the
conversion of the regions and labels to numpy. Two inputs: the organized simulated Cloud object
(what read_cloud / simulate return), and the same scan as an (N, 3) float64 numpy array (copied
into a C++ cloud on each call; unorganized, so the C++ reference runs on the same unorganized cloud).

Two figures per input: "same call" compares each Python call's wall time with the C++ pipeline's
own `total` timing of that very update (result.timings_ms, what the CLI reports), which is immune
to the load of a shared machine; "separate runs" compares the medians of the Python calls and of
separate C++-only updates (interleaved), which also sees the machine's noise.
The scan: the head LIDAR in the room (every ray hits), 1000 x 120 = 120,000 points.
"""

import argparse
import statistics
import time

import numpy as np

import planemap
from planemap import _planemap


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9)
    args = parser.parse_args()

    scan = planemap.simulate("room", "spinning", seed=1, width=1000, height=120).scans[0]
    cloud = scan.cloud
    finite = np.isfinite(cloud.points).all(axis=1)
    array = np.ascontiguousarray(cloud.points[finite])
    array_cloud = planemap.Cloud.from_points(array, sensor_pose=cloud.sensor_pose)
    config = planemap.RegionConfig()
    print(f"scan: {len(cloud)} points ({cloud.width} x {cloud.height}), {len(array)} finite")

    rows = []
    for name, py_input, cpp_input in (("Cloud (organized)", cloud, cloud),
                                      ("numpy (N, 3) float64", array, array_cloud)):
        cpp, py, same_call = [], [], []
        for _ in range(args.repeats):  # interleaved so that load changes hit both alike
            cpp += _planemap._time_region_update_cpp(cpp_input._native, config.to_dict(), 1)
            kwargs = {"sensor_pose": cloud.sensor_pose} if py_input is array else {}
            pipeline = planemap.RegionPipeline(config)
            start = time.perf_counter()
            result = pipeline.update(py_input, **kwargs)
            py.append((time.perf_counter() - start) * 1e3)
            same_call.append(100.0 * (py[-1] - result.timings_ms["total"]) / result.timings_ms["total"])
        cpp_ms, py_ms = statistics.median(cpp), statistics.median(py)
        rows.append((name, cpp_ms, py_ms, 100.0 * (py_ms - cpp_ms) / cpp_ms, statistics.median(same_call),
                     max(same_call), len(result.regions)))

    print(f"median of {args.repeats} first updates of a fresh pipeline")
    print("| input | C++ update (separate runs) | Python API update | overhead, separate runs | "
          "overhead, same call (median / max) | regions |")
    print("|---|---|---|---|---|---|")
    for name, cpp_ms, py_ms, overhead, same, same_max, regions in rows:
        print(f"| {name} | {cpp_ms:.1f} ms | {py_ms:.1f} ms | {overhead:+.1f} % | {same:+.2f} % / {same_max:+.2f} % "
              f"| {regions} |")


if __name__ == "__main__":
    main()
