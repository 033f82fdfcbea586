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
#   which needs python3-open3d and numpy), OPEN3D_ARGS (extra options for the peer).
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
read -r -a open3d_args <<<"${OPEN3D_ARGS:-}"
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
  "$planemap" --quiet --config "$dir/planemap.yaml" evaluate "$dir/sim" --regions "$dir/planemap.json" --labels "$dir/planemap.bin" \
    --sample-spacing 0.02 --json "$dir/planemap-eval.json"
  "$python" "$here/open3d_planar_regions.py" "${scans[@]}" --box "${box[@]}" "${open3d_args[@]}" \
    -o "$dir/open3d.json" --labels-out "$dir/open3d.bin" >&2
  "$planemap" --quiet --config "$dir/planemap.yaml" evaluate "$dir/sim" --regions "$dir/open3d.json" --labels "$dir/open3d.bin" \
    --sample-spacing 0.02 --json "$dir/open3d-eval.json"
done

echo
echo "Accuracy (planemap evaluate, 4 sweeps, polygon samples every 2 cm):"
echo
"$python" - "$out" $scenes <<'EOF'
import json, os, sys
out, scenes = sys.argv[1], sys.argv[2:]
print("| scene | pipeline | regions | off-ground area on a true face | area over nothing | mean steppable coverage "
      "| median normal error | regions spanning two faces | steppable faces split |")
print("|---|---|---|---|---|---|---|---|---|")
for scene in scenes:
    for peer in ("planemap", "open3d"):
        e = json.load(open(os.path.join(out, scene, f"{peer}-eval.json")))
        name = "planemap" if peer == "planemap" else "Open3D"
        print(f"| {scene} | {name} | {e['num_regions']} | {100 * e['off_ground_on_true_face']:.1f} % "
              f"| {100 * e['over_nothing']:.2f} % | {100 * e['mean_steppable_coverage']:.0f} % of "
              f"{e['scored_steppable_faces']} faces | {e['median_normal_error_deg']:.2f} deg "
              f"| {e['regions_spanning_two_faces']} | {e['faces_split']} |")
# The same figures in full, in the format tests/evaluation/scene_accuracy_test.cpp prints (to check
# that the CLI reproduces the test's setup).
print()
for peer in ("planemap", "open3d"):
    for scene in scenes:
        e = json.load(open(os.path.join(out, scene, f"{peer}-eval.json")))
        print(f"{peer} {scene}: {e['num_regions']} regions, off-ground on true face {e['off_ground_on_true_face']:.6g}, "
              f"over nothing {e['over_nothing']:.6g}, steppable coverage {e['mean_steppable_coverage']:.6g} over "
              f"{e['scored_steppable_faces']} faces, median normal error {e['median_normal_error_deg']:.6g} deg, "
              f"spanning {e['regions_spanning_two_faces']}, split {e['faces_split']}")
EOF

echo
echo "Speed on one scan (the first sweep, median of $runs runs, one thread, ms; file reading not timed):"
echo
for scene in $time_scenes; do
  dir=$out/$scene
  scan=$dir/sim/scan_000000.pcd
  read -r -a box <<<"$(terrain_box "$dir/sim")"
  for ((i = 0; i < runs; ++i)); do
    "$planemap" --quiet --config "$dir/planemap.yaml" regions "$scan" -o "$dir/time-planemap-$i.json"
  done
  "$python" "$here/open3d_planar_regions.py" "$scan" --box "${box[@]}" "${open3d_args[@]}" --time-runs "$runs" \
    >"$dir/time-open3d.json"
  "$python" - "$dir" "$scene" "$runs" <<'EOF'
import json, os, statistics, sys
dir, scene, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
ours = [json.load(open(os.path.join(dir, f"time-planemap-{i}.json"))) for i in range(runs)]
stages = list(ours[0]["timings_ms"])
median = {s: statistics.median(d["timings_ms"][s] for d in ours) for s in stages}
peer = json.load(open(os.path.join(dir, "time-open3d.json")))
def row(name, regions, times):
    return f"| {scene} | {name} | {regions} | " + " ".join(f"{k} {v:.1f}," for k, v in times.items() if k != "total").rstrip(",") + f" | {times['total']:.1f} |"
print("| scene | pipeline | regions | stages (ms) | total (ms) |")
print("|---|---|---|---|---|")
print(row("planemap", len(ours[0]["regions"]), median))
print(row(f"Open3D {peer['open3d']}", peer["regions"], peer["median_ms"]))
print(f"\n{scene}: planemap {median['total']:.1f} ms, Open3D {peer['median_ms']['total']:.1f} ms "
      f"({peer['median_ms']['total'] / median['total']:.1f}x), {peer['points']} points in the scan\n")
EOF
done
