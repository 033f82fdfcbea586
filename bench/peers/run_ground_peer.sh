#!/usr/bin/env bash
# Ground segmentation of one KITTI scan, planemap vs Open3D segment_plane, same file, same run, one
# core each. Usage: bench/peers/run_ground_peer.sh [BUILD_DIR] [SCAN.bin]   (labels: SCAN.label)
set -euo pipefail
build=${1:-build-ground}
scan=${2:-$(dirname "$0")/../../../shared/data/kitti/000000.bin}
labels=${scan%.bin}.label
reps=${REPETITIONS:-15}
echo "load: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
export OMP_NUM_THREADS=1  # Open3D on one core; planemap is single-threaded
out=$(PLANEMAP_GROUND_BENCH_SCAN="$scan" "$build/bench/planemap_ground_bench" \
      --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true 2>&1)
echo "$out" | grep -E "median"
ours=$(echo "$out" | awk '/BM_GroundPiecewise\/real_time_median/ {print $2}')
peer=$(/usr/bin/python3 "$(dirname "$0")/open3d_ground.py" "$scan" --labels "$labels" --repetitions "$reps")
echo "$peer" | grep -v OPEN3D_MEDIAN_MS
theirs=$(echo "$peer" | awk '/OPEN3D_MEDIAN_MS/ {print $2}')
echo "planemap piecewise median ${ours} ms, open3d segment_plane median ${theirs} ms: $(awk -v a="$theirs" -v b="$ours" 'BEGIN {printf "%.1f", a / b}')x faster"
