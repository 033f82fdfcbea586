#!/usr/bin/env bash
# planemap's planar-region pipeline vs the Open3D peer (open3d_planar_regions.py) on the simulated
# scenes of tests/evaluation/scene_accuracy_test.cpp, scored the same way by `planemap evaluate`,
# and both timed on the same scan, one thread. Prints the tables of docs/BENCHMARKS.md.
#
# Usage: bench/peers/run_open3d_peer.sh BUILD_DIR OUT_DIR
#   BUILD_DIR holds the planemap tool (a Release build); OUT_DIR receives, per scene, sim/ (the
#   scans and ground truth), planemap.yaml (the terrain box), {planemap,open3d}.{json,bin} and their
#   *-eval.json. Environment: SCENES (default "stairs cinder stones mixed"), TIME_RUNS (5),
#   TIME_SCENES (scenes timed on their first scan, default all four), PYTHON (/usr/bin/python3,
#   which needs python3-open3d and numpy), OPEN3D_ARGS (extra options for the peer),
#   NORMAL_CHECK_DEG (20: also runs the peer variant that drops inliers whose estimated normal is
#   further than this from the plane's, "open3d-normals"; 0: only the plain recipe).
#
# Setup, as the test: scene at seed 0, 4 sweeps of the standing head LIDAR, 1 cm range noise,
# default flying points and dropouts; bounding box = every face but the ground (id 0), +-0.5 m, given
# to planemap through a config file (filters.box_min/box_max) and to the peer as --box; the
# evaluation samples the polygons every 2 cm and counts only face points inside the box as observed
# (`planemap --config planemap.yaml evaluate`), for both.
set -euo pipefail
if [[ $# -ne 2 ]]; then
  echo "usage: $0 BUILD_DIR OUT_DIR" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
mkdir -p "$2"
out=$(cd "$2" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
planemap=$build/planemap
python=${PYTHON:-/usr/bin/python3}
scenes=${SCENES:-stairs cinder stones mixed}
time_scenes=${TIME_SCENES:-stairs cinder stones mixed}
runs=${TIME_RUNS:-5}
normal_check=${NORMAL_CHECK_DEG:-20}
read -r -a open3d_args <<<"${OPEN3D_ARGS:-}"
peers=(open3d)
[[ $normal_check != 0 ]] && peers+=(open3d-normals)
# peer_args PEER: the peer script's options of a variant.
peer_args() {
  if [[ $1 == open3d-normals ]]; then echo "--max-normal-angle $normal_check"; fi
}
[[ -x $planemap ]] || { echo "$0: no planemap tool in $build" >&2; exit 2; }
"$python" -c 'import open3d, numpy' || { echo "$0: $python has no open3d/numpy" >&2; exit 2; }
# One thread for both: Open3D's OpenMP loops and numpy's BLAS; planemap's pipeline is single-threaded.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1

# terrain_box SIM_DIR: "xmin ymin zmin xmax ymax zmax", as terrain_box() in the accuracy test.
terrain_box() {
  "$python" - "$1/ground_truth.json" <<'EOF'
import json, sys
faces = [f for f in json.load(open(sys.argv[1]))["faces"] if f["id"] != 0]
lo = [min(v[i] - 0.5 for f in faces for v in f["outline"]) for i in range(3)]
hi = [max(v[i] + 0.5 for f in faces for v in f["outline"]) for i in range(3)]
print(" ".join(repr(x) for x in lo + hi))
EOF
}

# What was measured: the source tree of BUILD_DIR (its commit when it is a git checkout), when, and how busy.
source_dir=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt" 2>/dev/null || true)
commit=$(git -C "${source_dir:-/nonexistent}" describe --always --dirty 2>/dev/null || echo "not a git checkout")
echo "planemap from ${source_dir:-?} ($commit), Open3D peer $here, $(date -u +%FT%TZ), load average $(cut -d' ' -f1-3 /proc/loadavg)"
for scene in $scenes; do
  dir=$out/$scene
  mkdir -p "$dir"
  echo "== $scene" >&2
  "$planemap" --quiet simulate "$scene" --seed 0 --noise 0.01 --num-scans 4 -o "$dir/sim"
  read -r -a box <<<"$(terrain_box "$dir/sim")"
  printf 'filters:\n  use_box_filter: true\n  box_min: [%s, %s, %s]\n  box_max: [%s, %s, %s]\n' "${box[@]}" >"$dir/planemap.yaml"
  scans=("$dir"/sim/scan_*.pcd)
  "$planemap" --config "$dir/planemap.yaml" regions "${scans[@]}" -o "$dir/planemap.json" \
    --labels-out "$dir/planemap.bin" >&2
  for peer in "${peers[@]}"; do
    read -r -a variant <<<"$(peer_args "$peer")"
    "$python" "$here/open3d_planar_regions.py" "${scans[@]}" --box "${box[@]}" "${variant[@]}" "${open3d_args[@]}" \
      -o "$dir/$peer.json" --labels-out "$dir/$peer.bin" >&2
  done
  for result in planemap "${peers[@]}"; do
    "$planemap" --quiet --config "$dir/planemap.yaml" evaluate "$dir/sim" --regions "$dir/$result.json" \
      --labels "$dir/$result.bin" --sample-spacing 0.02 --json "$dir/$result-eval.json"
  done
done

echo
echo "Accuracy (planemap evaluate, 4 sweeps, polygon samples every 2 cm):"
echo
"$python" - "$out" "$normal_check" $scenes <<'EOF'
import json, os, sys
out, normal_check, scenes = sys.argv[1], sys.argv[2], sys.argv[3:]
results = ["planemap", "open3d"] + (["open3d-normals"] if normal_check != "0" else [])
names = {"planemap": "planemap", "open3d": "Open3D", "open3d-normals": f"Open3D, normal check {normal_check} deg"}
print("| scene | pipeline | regions | off-ground area on a true face | area over nothing | mean steppable coverage "
      "| median normal error | regions spanning two faces | steppable faces split |")
print("|---|---|---|---|---|---|---|---|---|")
for scene in scenes:
    for result in results:
        e = json.load(open(os.path.join(out, scene, f"{result}-eval.json")))
        print(f"| {scene} | {names[result]} | {e['num_regions']} | {100 * e['off_ground_on_true_face']:.1f} % "
              f"| {100 * e['over_nothing']:.2f} % | {100 * e['mean_steppable_coverage']:.0f} % of "
              f"{e['scored_steppable_faces']} faces | {e['median_normal_error_deg']:.2f} deg "
              f"| {e['regions_spanning_two_faces']} | {e['faces_split']} |")
# The same figures in full, in the format tests/evaluation/scene_accuracy_test.cpp prints (to check
# that the CLI reproduces the test's setup).
print()
for result in results:
    for scene in scenes:
        e = json.load(open(os.path.join(out, scene, f"{result}-eval.json")))
        print(f"{result} {scene}: {e['num_regions']} regions, off-ground on true face {e['off_ground_on_true_face']:.6g}, "
              f"over nothing {e['over_nothing']:.6g}, steppable coverage {e['mean_steppable_coverage']:.6g} over "
              f"{e['scored_steppable_faces']} faces, median normal error {e['median_normal_error_deg']:.6g} deg, "
              f"spanning {e['regions_spanning_two_faces']}, split {e['faces_split']}")
EOF

[[ -z ${time_scenes// /} ]] && exit 0
echo
echo "Speed on one scan (the first sweep of each scene, median of $runs runs, one thread; file reading not timed):"
echo
for scene in $time_scenes; do
  dir=$out/$scene
  scan=$dir/sim/scan_000000.pcd
  read -r -a box <<<"$(terrain_box "$dir/sim")"
  for ((i = 0; i < runs; ++i)); do
    "$planemap" --quiet --config "$dir/planemap.yaml" regions "$scan" -o "$dir/time-planemap-$i.json"
  done
  for peer in "${peers[@]}"; do
    read -r -a variant <<<"$(peer_args "$peer")"
    "$python" "$here/open3d_planar_regions.py" "$scan" --box "${box[@]}" "${variant[@]}" "${open3d_args[@]}" \
      --time-runs "$runs" >"$dir/time-$peer.json"
  done
done
"$python" - "$out" "$runs" "$normal_check" $time_scenes <<'EOF'
import json, os, statistics, sys
out, runs, normal_check, scenes = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
peers = ["open3d"] + (["open3d-normals"] if normal_check != "0" else [])
names = {"open3d": "Open3D", "open3d-normals": f"Open3D, normal check {normal_check} deg"}
def row(scene, name, points, regions, times):
    stages = ", ".join(f"{k} {v:.1f}" for k, v in times.items() if k != "total")
    return f"| {scene} | {name} | {points} | {regions} | {stages} | {times['total']:.1f} |"
print("| scene | pipeline | points in the scan (finite, in the box) | regions | stages (ms) | total (ms) |")
print("|---|---|---|---|---|---|")
ratios = []
for scene in scenes:
    dir = os.path.join(out, scene)
    ours = [json.load(open(os.path.join(dir, f"time-planemap-{i}.json"))) for i in range(runs)]
    median = {s: statistics.median(d["timings_ms"][s] for d in ours) for s in ours[0]["timings_ms"]}
    timed = {peer: json.load(open(os.path.join(dir, f"time-{peer}.json"))) for peer in peers}
    points = f"{timed['open3d']['points']} ({timed['open3d']['points_in_box']})"
    print(row(scene, "planemap", points, len(ours[0]["regions"]), median))
    for peer in peers:
        t = timed[peer]
        print(row(scene, f"{names[peer]} ({t['open3d']})", points, t["regions"], t["median_ms"]))
    ratios.append(f"{scene} {timed['open3d']['median_ms']['total'] / median['total']:.1f}x")
print("\nOpen3D time / planemap time: " + ", ".join(ratios))
EOF
