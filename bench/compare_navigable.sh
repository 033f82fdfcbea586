#!/bin/bash
# Alternates navigable-space extraction benchmarks of two or more builds in the same minutes (the
# machines are shared and noisy: compare builds only within one run of this script).
#   bench/compare_navigable.sh ROUNDS BENCH_BINARY [BENCH_BINARY ...]
# e.g. bench/compare_navigable.sh 3 /tmp/base/build/bench/planemap_navigable_bench build/ci/bench/planemap_navigable_bench
# Prints, per round, binary and scene, the medians of 5 repetitions of BM_NavigableExtract.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 ROUNDS BENCH_BINARY [BENCH_BINARY ...]" >&2
  exit 2
fi
rounds=$1
shift
json=$(mktemp)
trap 'rm -f "$json"' EXIT
for round in $(seq "$rounds"); do
  for binary in "$@"; do
    "$binary" --benchmark_filter='BM_NavigableExtract/' --benchmark_repetitions=5 \
      --benchmark_report_aggregates_only=true --benchmark_format=json > "$json" 2> /dev/null
    python3 - "$json" "$binary" "$round" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"]
for run in runs:
    if run.get("aggregate_name") != "median":
        continue
    scene = run["run_name"].split("/")[-1]
    stages = " ".join(f"{k[:-3]} {run[k]:6.1f}" for k in ("budget_cpu_ms", "leaves_ms", "merge_ms", "mesh_ms", "polygons_ms", "total_ms"))
    print(f"round {sys.argv[3]} {sys.argv[2]} {scene:7s} {stages}")
PY
  done
done
