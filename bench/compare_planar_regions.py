#!/usr/bin/env python3
"""Alternates the planar-region benchmark of two or more builds in the same minutes.

The machines are shared and their speed drifts in phases of a minute or more (the same binary runs
20-30 % slower in a slow phase), so a comparison of two builds run one after the other measures the
phase as much as the builds. This script runs each binary for a short burst (one repetition of a
few iterations), alternating, for many rounds, and prints for each binary the minimum, the first
quartile and the median of the bursts' mean CPU time and of each stage: the minimum and the quartile
are the figures to compare (the median still mixes in the slow phases).

    bench/compare_planar_regions.py ROUNDS BENCH_BINARY [BENCH_BINARY ...]
    bench/compare_planar_regions.py 10 /tmp/start/planemap_planar_region_bench build/ci/bench/planemap_planar_region_bench

FILTER (environment) picks the benchmark, ours_hits_only/head_120k by default; ITERATIONS the burst.
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile

STAGES = ("cpu_time", "filter_ms", "map_ms", "normals_ms", "segment_ms", "polygons_ms")


def main() -> int:
    if len(sys.argv) < 3 or not sys.argv[1].isdigit():
        print("usage: compare_planar_regions.py ROUNDS BENCH_BINARY [BENCH_BINARY ...]", file=sys.stderr)
        return 2
    rounds, binaries = int(sys.argv[1]), sys.argv[2:]
    bench_filter = os.environ.get("FILTER", "ours_hits_only/head_120k")
    iterations = os.environ.get("ITERATIONS", "6")
    samples = {binary: {stage: [] for stage in STAGES} for binary in binaries}
    with tempfile.TemporaryDirectory() as scratch:
        out = os.path.join(scratch, "run.json")
        for _ in range(rounds):
            for binary in binaries:
                run = subprocess.run([binary, f"--benchmark_filter={bench_filter}", "--benchmark_repetitions=1",
                                      f"--benchmark_min_time={iterations}x", f"--benchmark_out={out}",
                                      "--benchmark_out_format=json"], capture_output=True, text=True)
                if run.returncode != 0:
                    print(f"{binary} failed (exit {run.returncode}):\n{run.stderr[-2000:]}", file=sys.stderr)
                    return 1
                for run in json.load(open(out))["benchmarks"]:
                    for stage in STAGES:
                        if stage in run:
                            samples[binary][stage].append(run[stage])
    for binary in binaries:
        figures = []
        for stage, values in samples[binary].items():
            if len(values) >= 2:
                quartile = statistics.quantiles(values, n=4, method="inclusive")[0]
                figures.append(f"{stage.removesuffix('_ms')} {min(values):.2f} / {quartile:.2f} / {statistics.median(values):.2f}")
        print(f"{binary} ({rounds} bursts; min / p25 / median ms)\n  " + "\n  ".join(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
