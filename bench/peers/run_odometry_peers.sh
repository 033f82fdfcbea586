#!/usr/bin/env bash
# Scan alignment / odometry (issue 6): planemap odometry (its defaults) against its peers, Open3D
# point-to-plane ICP (open3d_odometry.py) and PCL GICP (planemap_pcl_gicp_peer), one thread each, on
#   1. ../shared/data/scan_pair: both directions of the pair against relative.txt ("target <- source"),
#   2. ../shared/data/kitti/000000-000005.bin: sequence mode (no trusted poses: the peers are compared
#      with each other, and their per-frame motion printed),
#   3. a simulated street (planemap simulate street --sensor velodyne --trajectory, NUM_SCANS scans,
#      1 m apart, sensor frame): KITTI metric against the simulator's poses.txt.
# Prints the figures of docs/BENCHMARKS.md "Scan alignment peers (issue 6)".
#
# Usage: bench/peers/run_odometry_peers.sh BUILD_DIR OUT_DIR
#   BUILD_DIR: a Release build with benchmarks (planemap, bench/planemap_evaluate_trajectory,
#   bench/planemap_pcl_gicp_peer). Environment: NUM_SCANS (200), LENGTHS (auto: see
#   planemap_evaluate_trajectory), PYTHON (/usr/bin/python3, with numpy and open3d), OPEN3D_ARGS and
#   PCL_ARGS (extra options for the peers).
set -euo pipefail
if [[ $# -ne 2 ]]; then
  echo "usage: $0 BUILD_DIR OUT_DIR" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
mkdir -p "$2"
out=$(cd "$2" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
data=$here/../../../shared/data
python=${PYTHON:-/usr/bin/python3}
num_scans=${NUM_SCANS:-200}
lengths=${LENGTHS:-auto}
read -r -a open3d_args <<<"${OPEN3D_ARGS:-}"
read -r -a pcl_args <<<"${PCL_ARGS:-}"
export OMP_NUM_THREADS=1
for tool in planemap bench/planemap_evaluate_trajectory bench/planemap_pcl_gicp_peer; do
  [[ -x $build/$tool ]] || { echo "$0: $build/$tool is missing (a Release build with PLANEMAP_BUILD_BENCHMARKS=ON and PCL)" >&2; exit 2; }
done
evaluate=$build/bench/planemap_evaluate_trajectory
[[ -d $data/scan_pair && -d $data/kitti ]] || { echo "$0: $data (../shared/data) is absent" >&2; exit 2; }

# planemap_pair A B: planemap odometry on the two scans (the first defines the map frame; the second
# starts from the identity), printed as a --pair peer prints: the 4x4 T with p_A = T p_B, time_ms.
planemap_pair() {
  nice -n 19 "$build/planemap" odometry "$1" "$2" --poses-out "$out/pair-planemap-poses.txt" >"$out/pair-planemap.log" 2>&1
  awk 'NR == 2 { printf "%s %s %s %s\n%s %s %s %s\n%s %s %s %s\n0 0 0 1\n", $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12 }' \
    "$out/pair-planemap-poses.txt"
  echo "time_ms $(sed -n 's/.*total \([0-9.]*\).*/\1/p' "$out/pair-planemap.log")"
}

# planemap_sequence TAG SCANS...: planemap odometry -> OUT/TAG-planemap.txt; prints its stage medians.
planemap_sequence() {
  local tag=$1
  shift
  nice -n 19 "$build/planemap" odometry "$@" --poses-out "$out/$tag-planemap.txt" 2>/dev/null | grep "median ms"
}

# peer NAME ARGS...: runs one peer (open3d or pcl) with the given mode arguments.
peer() {
  local name=$1
  shift
  if [[ $name == open3d ]]; then
    nice -n 19 "$python" "$here/open3d_odometry.py" "${open3d_args[@]}" "$@"
  else
    nice -n 19 "$build/bench/planemap_pcl_gicp_peer" "${pcl_args[@]}" "$@"
  fi
}

echo "# machine: $(nproc --all) cores; $(uptime)"
echo "## scan_pair vs relative.txt (target <- source)"
pair=$data/scan_pair
for order in "251370668 251371071" "251371071 251370668"; do
  read -r a b <<<"$order"
  planemap_pair "$pair/$a.pcd" "$pair/$b.pcd" >"$out/pair-planemap-$a-$b.txt"
  echo "planemap A=$a (target) B=$b (source): $("$python" "$here/compare_transform.py" "$out/pair-planemap-$a-$b.txt" "$pair/relative.txt")"
done
for name in open3d pcl; do
  for order in "251370668 251371071" "251371071 251370668"; do
    read -r a b <<<"$order"
    peer $name --pair "$pair/$a.pcd" "$pair/$b.pcd" >"$out/pair-$name-$a-$b.txt"
    echo "$name A=$a (target) B=$b (source): $("$python" "$here/compare_transform.py" "$out/pair-$name-$a-$b.txt" "$pair/relative.txt")"
  done
done

# sequence NAME TAG SCANS...: sequence mode -> OUT/TAG-NAME.txt and OUT/TAG-NAME-times.json.
sequence() {
  local name=$1 tag=$2
  shift 2
  peer "$name" --poses-out "$out/$tag-$name.txt" --times-out "$out/$tag-$name-times.json" "$@"
}

echo "## KITTI 000000-000005"
kitti=("$data"/kitti/00000[0-5].bin)
echo "planemap: $(planemap_sequence kitti "${kitti[@]}")"
echo "planemap per-frame motion [m]: $(awk 'NR > 1 { d = sqrt(($4 - x) ^ 2 + ($8 - y) ^ 2 + ($12 - z) ^ 2); printf "%.3f ", d } { x = $4; y = $8; z = $12 }' "$out/kitti-planemap.txt")"
for name in open3d pcl; do
  sequence $name kitti "${kitti[@]}"
  echo "$name per-frame motion [m]: $(awk 'NR > 1 { d = sqrt(($4 - x) ^ 2 + ($8 - y) ^ 2 + ($12 - z) ^ 2); printf "%.3f ", d } { x = $4; y = $8; z = $12 }' "$out/kitti-$name.txt")"
done
echo "pcl vs open3d (open3d as reference): $("$evaluate" "$out/kitti-open3d.txt" "$out/kitti-pcl.txt" --lengths auto)"
echo "planemap vs pcl (pcl as reference): $("$evaluate" "$out/kitti-pcl.txt" "$out/kitti-planemap.txt" --lengths auto)"

echo "## street, $num_scans scans"
street=$out/street$num_scans
if [[ ! -f $street/poses.txt ]]; then
  nice -n 19 "$build/planemap" simulate street --sensor velodyne --trajectory --num-scans "$num_scans" --step 1 \
    --sensor-frame -o "$street" >/dev/null
fi
scans=("$street"/scan_*.pcd)
echo "planemap: $(planemap_sequence street "${scans[@]}")"
echo "planemap: $("$evaluate" "$street/poses.txt" "$out/street-planemap.txt" --lengths "$lengths")"
for name in open3d pcl; do
  sequence $name street "${scans[@]}"
  echo "$name: $("$evaluate" "$street/poses.txt" "$out/street-$name.txt" --lengths "$lengths")"
done
echo "# after: $(uptime)"
