#!/usr/bin/env bash
# End-to-end tests of the planemap CLI: exit codes (0 ok, 2 usage, 3 bad input), messages that name
# the file, every command on simulated data. Usage: cli_test.sh PATH/TO/planemap
set -u
planemap=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
passed=0 failed=0

# expect CODE DESCRIPTION -- COMMAND...: runs COMMAND, checks its exit code.
expect() {
  local code=$1 what=$2; shift 3
  "$@" >"$work/out" 2>"$work/err"
  local got=$?
  if [[ $got -eq $code ]]; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: $what: exit $got, expected $code"; cat "$work/err" | head -5
  fi
}
# check DESCRIPTION CONDITION...: a test on what the last command left.
check() {
  local what=$1; shift
  if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: $what"; fi
}

expect 0 "help" -- "$planemap" --help
check "help lists the commands" grep -q "regions" "$work/out"
expect 0 "command help has examples" -- "$planemap" regions --help
check "examples in help" grep -q "Examples:" "$work/out"
expect 2 "unknown command" -- "$planemap" bogus
expect 2 "no command" -- "$planemap"
expect 2 "unknown scene" -- "$planemap" simulate moon -o "$work/x"
expect 2 "absurd parameter" -- "$planemap" simulate stairs --noise -1 -o "$work/x"
expect 3 "missing input" -- "$planemap" info "$work/missing.pcd"
check "the message names the file" grep -q "missing.pcd" "$work/err"

printf 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100\nHEIGHT 1\nPOINTS 100\nDATA binary\nabc' >"$work/truncated.pcd"
expect 3 "truncated PCD" -- "$planemap" info "$work/truncated.pcd"
check "truncated: message names the file" grep -q "truncated.pcd" "$work/err"
printf 'simulation:\n  seed: abc\n' >"$work/bad.yaml"
expect 3 "bad config value" -- "$planemap" config --config "$work/bad.yaml"
check "config error names file and key" grep -q "bad.yaml: simulation.seed" "$work/err"

expect 0 "config prints defaults" -- "$planemap" config
cp "$work/out" "$work/defaults.yaml"
expect 0 "defaults read back" -- "$planemap" config --config "$work/defaults.yaml"
check "config round trip" cmp -s "$work/out" "$work/defaults.yaml"
printf 'simulation:\n  seed: 7\n' >"$work/seed.yaml"
expect 0 "config override" -- "$planemap" config --config "$work/seed.yaml"
check "override applied" grep -q "seed: 7" "$work/out"

expect 0 "simulate" -- "$planemap" simulate stairs --seed 3 -o "$work/sim"
check "simulate wrote scan and truth" test -s "$work/sim/scan_000000.pcd" -a -s "$work/sim/ground_truth.json"
expect 0 "simulate trajectory" -- "$planemap" --quiet simulate street --sensor velodyne --trajectory --num-scans 2 -o "$work/street"
check "quiet prints nothing" test ! -s "$work/out"
check "poses written" test "$(wc -l <"$work/street/poses.txt")" -eq 2
expect 0 "info" -- "$planemap" info "$work/sim/scan_000000.pcd"
check "info shows organized size" grep -q "1081 x 120" "$work/out"
expect 0 "info json" -- "$planemap" info --json "$work/sim/scan_000000.pcd"
check "info json is json" grep -q '"points":129720' "$work/out"

expect 0 "regions" -- "$planemap" regions "$work/sim/scan_000000.pcd" -o "$work/r.json" --labels-out "$work/l.bin" \
  --png "$work/r.png" --ply "$work/r.ply" --octomap "$work/map.bt"
check "regions json" grep -q '"format": "planemap.regions/1"' "$work/r.json"
check "labels: one int32 per input point" test "$(stat -c %s "$work/l.bin")" -eq $((129720 * 4))
check "png, ply, octomap written" test -s "$work/r.png" -a -s "$work/r.ply" -a -s "$work/map.bt"
expect 0 "regions with a KITTI pose file" -- "$planemap" regions "$work/street"/scan_00000[01].pcd --poses "$work/street/poses.txt" \
  -o "$work/street.json" --png "$work/street.png"
check "street regions written" grep -q '"frame": "map"' "$work/street.json"
expect 0 "regions with the sensor origin given" -- "$planemap" regions "$work/sim/scan_000000.pcd" --sensor-origin -2.1 0 1.6 \
  -o "$work/r_origin.json"
check "same regions as from the VIEWPOINT" test "$(grep -c '"id"' "$work/r_origin.json")" -eq "$(grep -c '"id"' "$work/r.json")"
expect 0 "regions with the sensor 1 km away" -- "$planemap" regions "$work/sim/scan_000000.pcd" --sensor-origin 1000 0 0 \
  -o "$work/r_far.json"
check "no hits within the map's range of a sensor 1 km away" test "$(grep -c '"id"' "$work/r_far.json")" -eq 0
expect 2 "--sensor-origin needs 3 numbers" -- "$planemap" regions "$work/sim/scan_000000.pcd" --sensor-origin 1 2 -o "$work/r3.json"
expect 3 "poses count mismatch" -- "$planemap" regions "$work/sim/scan_000000.pcd" --poses "$work/street/poses.txt" -o "$work/r2.json"
check "no output on failure" test ! -e "$work/r2.json"

# evaluate: the regions and labels of the stairs scan above against the simulation's ground truth.
# in_range FILE KEY MIN MAX: the number after "KEY:" on a line of FILE is within [MIN, MAX].
in_range() {
  awk -v key="$2" -v lo="$3" -v hi="$4" 'index($0, key ":") { v = substr($0, index($0, key ":") + length(key) + 1)
    split(v, f, " "); if (f[1] ~ /^[0-9.eE+-]+$/ && f[1] + 0 >= lo && f[1] + 0 <= hi) ok = 1 } END { exit !ok }' "$1"
}
expect 0 "evaluate" -- "$planemap" evaluate "$work/sim" --regions "$work/r.json" --labels "$work/l.bin" --json "$work/e.json"
check "evaluate: regions counted" grep -q "evaluation of $(grep -c '"kind": "plane"' "$work/r.json") regions on stairs" "$work/out"
check "evaluate: on a true face in [0, 1]" in_range "$work/out" "off-ground on a true face" 0 1
check "evaluate: over nothing in [0, 1]" in_range "$work/out" "over nothing" 0 1
check "evaluate: coverage in (0, 1]" in_range "$work/out" "steppable coverage" 1e-9 1
check "evaluate: normal error in [0, 90] deg" in_range "$work/out" "median normal error" 0 90
check "evaluate: json written" grep -q '"format": "planemap.evaluation/1"' "$work/e.json"
check "evaluate: json figures" in_range <(tr -d '",' <"$work/e.json") "mean_steppable_coverage" 1e-9 1
check "evaluate: no box, observed everywhere" grep -q '"observed_region": null' "$work/e.json"
printf 'filters:\n  use_box_filter: true\n  box_min: [0, -1.5, -0.5]\n  box_max: [4, 1.5, 2]\n' >"$work/box.yaml"
expect 0 "evaluate with the config's box" -- "$planemap" --config "$work/box.yaml" evaluate "$work/sim" --regions "$work/r.json" \
  --labels "$work/l.bin" --sample-spacing 0.02 --json "$work/e2.json"
check "evaluate: the config's box is the observed region" grep -q '"observed_region": \[' "$work/e2.json"
expect 3 "evaluate: missing simulation" -- "$planemap" evaluate "$work/nosim" --regions "$work/r.json" --labels "$work/l.bin"
check "evaluate: message names the ground truth" grep -q "nosim/ground_truth.json" "$work/err"
expect 3 "evaluate: missing regions" -- "$planemap" evaluate "$work/sim" --regions "$work/missing.json" --labels "$work/l.bin"
check "evaluate: message names the regions file" grep -q "missing.json" "$work/err"
printf '{"format": "planemap.regions/1", "frame": "map", "regions": [{"id": 0}]}' >"$work/bad.json"
expect 3 "evaluate: malformed regions" -- "$planemap" evaluate "$work/sim" --regions "$work/bad.json" --labels "$work/l.bin"
check "evaluate: malformed: message names the file" grep -q "bad.json" "$work/err"
expect 3 "evaluate: missing labels" -- "$planemap" evaluate "$work/sim" --regions "$work/r.json" --labels "$work/missing.bin"
check "evaluate: message names the labels file" grep -q "missing.bin" "$work/err"
head -c 400 "$work/l.bin" >"$work/short.bin"
expect 3 "evaluate: label count mismatch" -- "$planemap" evaluate "$work/sim" --regions "$work/r.json" --labels "$work/short.bin"
check "evaluate: mismatch names both counts" grep -q "short.bin: 100 labels, .* 129720 points" "$work/err"
head -c 401 "$work/l.bin" >"$work/odd.bin"
expect 3 "evaluate: labels not int32" -- "$planemap" evaluate "$work/sim" --regions "$work/r.json" --labels "$work/odd.bin"
expect 2 "evaluate: no --labels" -- "$planemap" evaluate "$work/sim" --regions "$work/r.json"
expect 2 "evaluate: sample spacing 0" -- "$planemap" evaluate "$work/sim" --regions "$work/r.json" --labels "$work/l.bin" --sample-spacing 0
expect 2 "evaluate: inverted observed box" -- "$planemap" evaluate "$work/sim" --regions "$work/r.json" --labels "$work/l.bin" \
  --observed-box 1 0 0 0 1 1
expect 3 "evaluate: unwritable json" -- "$planemap" evaluate "$work/sim" --regions "$work/r.json" --labels "$work/l.bin" \
  --sample-spacing 0.05 --json "$work/no/such/dir/e.json"
check "evaluate: no json on failure" test ! -e "$work/no/such/dir/e.json"

# city: the two-scan street drive above, with its poses.
expect 0 "city" -- "$planemap" city "$work/street"/scan_00000[01].pcd --poses "$work/street/poses.txt" -o "$work/city" --labels-out
check "city wrote every output" test -s "$work/city/regions.json" -a -s "$work/city/city.ply" -a -s "$work/city/city.obj" \
  -a -s "$work/city/city.png" -a -s "$work/city/labels/000000.label" -a -s "$work/city/labels/000001.label"
check "city map has a ground region" grep -q '"kind": "ground"' "$work/city/regions.json"
check "city map has plane segments" test "$(grep -c '"kind": "plane"' "$work/city/regions.json")" -ge 10
check "city labels: one int32 per point" test "$(stat -c %s "$work/city/labels/000000.label")" -eq $((2083 * 64 * 4))
check "city: no temporary files left" test -z "$(find "$work/city" -name '.*.tmp.*')"
expect 0 "city without poses (VIEWPOINT)" -- "$planemap" --quiet city "$work/street/scan_000000.pcd" -o "$work/city1"
check "city without poses wrote the map" grep -q '"format": "planemap.regions/1"' "$work/city1/regions.json"
expect 3 "city: missing input" -- "$planemap" city "$work/street/scan_000000.pcd" "$work/missing_scan.pcd" -o "$work/city2"
check "city: message names the missing file" grep -q "missing_scan.pcd" "$work/err"
expect 2 "city: bad option" -- "$planemap" city "$work/street/scan_000000.pcd" --bogus -o "$work/city3"
expect 2 "city: no input" -- "$planemap" city -o "$work/city3"
printf 'city:\n  merge_max_angle_deg: 0\n' >"$work/city_bad.yaml"
expect 2 "city: out-of-range config" -- "$planemap" --config "$work/city_bad.yaml" city "$work/street/scan_000000.pcd" -o "$work/city3"
check "city: message names the parameter" grep -q "merge.max_angle_deg" "$work/err"
expect 0 "city with 2 threads" -- "$planemap" --quiet city "$work/street"/scan_00000[01].pcd --poses "$work/street/poses.txt" \
  -o "$work/city_threads" --labels-out --threads 2
check "city: 2 threads give the same map and labels" bash -c "cmp -s <(sed '/\"timings_ms\"/,\$d' '$work/city/regions.json') \
  <(sed '/\"timings_ms\"/,\$d' '$work/city_threads/regions.json') && diff -rq '$work/city/labels' '$work/city_threads/labels'"
expect 2 "city: negative --threads" -- "$planemap" city "$work/street/scan_000000.pcd" --threads -1 -o "$work/city3"
expect 3 "city: poses count mismatch" -- "$planemap" city "$work/street/scan_000000.pcd" --poses "$work/street/poses.txt" -o "$work/city3"

# navigable: the stairs scan above, and the two-scan street drive with its poses.
expect 0 "navigable" -- "$planemap" navigable "$work/sim/scan_000000.pcd" -o "$work/nav" --labels-out
check "navigable wrote every output" test -s "$work/nav/navigable.json" -a -s "$work/nav/patches.ply" -a -s "$work/nav/obstacles.ply" \
  -a -s "$work/nav/traversability.pgm" -a -s "$work/nav/traversability.yaml" -a -s "$work/nav/navigable.png" -a -s "$work/nav/labels.bin"
check "navigable regions are navigable" grep -q '"kind": "navigable"' "$work/nav/navigable.json"
check "navigable labels: one int32 per point" test "$(stat -c %s "$work/nav/labels.bin")" -eq $((129720 * 4))
check "traversability yaml is map_server's" grep -q "image: traversability.pgm" "$work/nav/traversability.yaml"
check "traversability pgm is binary P5" test "$(head -c 2 "$work/nav/traversability.pgm")" = "P5"
check "navigable: no temporary files left" test -z "$(find "$work/nav" -name '.*.tmp.*')"
expect 0 "navigable with poses" -- "$planemap" --quiet navigable "$work/street"/scan_00000[01].pcd --poses "$work/street/poses.txt" -o "$work/nav_street"
check "navigable street has a space" grep -q '"kind": "navigable"' "$work/nav_street/navigable.json"
expect 3 "navigable: missing input" -- "$planemap" navigable "$work/missing_scan.pcd" -o "$work/nav2"
check "navigable: message names the missing file" grep -q "missing_scan.pcd" "$work/err"
printf 'navigable:\n  max_step_height: -1\n' >"$work/nav_bad.yaml"
expect 2 "navigable: out-of-range config" -- "$planemap" --config "$work/nav_bad.yaml" navigable "$work/sim/scan_000000.pcd" -o "$work/nav2"
check "navigable: message names the parameter" grep -q "max_step_height" "$work/err"

# odometry: a 5-scan street drive (sensor frame), poses against the truth, resume, bad input.
expect 0 "simulate a drive for odometry" -- "$planemap" --quiet simulate street --sensor velodyne --trajectory --num-scans 5 --step 1 \
  --sensor-frame -o "$work/drive"
expect 0 "odometry" -- "$planemap" odometry "$work/drive"/scan_*.pcd --poses-out "$work/odo/poses.txt" --tum-out "$work/odo/poses.tum" \
  --map-out "$work/odo/map.ply" --state "$work/odo/state.bin" --checkpoint-every 2
check "odometry: one KITTI pose per scan" test "$(wc -l <"$work/odo/poses.txt")" -eq 5
check "odometry: one TUM pose per scan" test "$(wc -l <"$work/odo/poses.tum")" -eq 5
check "odometry: map and state written" test -s "$work/odo/map.ply" -a -s "$work/odo/state.bin"
check "odometry: stage timings printed" grep -q "median ms per scan" "$work/out"
# The car drives 4 m along +x: the last pose's x (4th number of line 5) is within 10 cm of it.
check "odometry: the last pose is 4 m ahead" awk 'NR == 5 { exit !($4 > 3.9 && $4 < 4.1) }' "$work/odo/poses.txt"
check "odometry: no temporary files left" test -z "$(find "$work/odo" -name '.*.tmp.*')"
expect 0 "odometry: first part" -- "$planemap" --quiet odometry "$work/drive"/scan_00000[0-2].pcd --poses-out "$work/odo2/poses.txt" \
  --state "$work/odo2/state.bin"
expect 0 "odometry: resume" -- "$planemap" --quiet odometry "$work/drive"/scan_*.pcd --poses-out "$work/odo2/poses.txt" \
  --state "$work/odo2/state.bin" --resume
check "odometry: resumed run gives the same poses" cmp -s "$work/odo/poses.txt" "$work/odo2/poses.txt"
expect 3 "odometry: state with more scans than inputs" -- "$planemap" odometry "$work/drive/scan_000000.pcd" \
  --poses-out "$work/odo2/p.txt" --state "$work/odo2/state.bin" --resume
check "odometry: message names the state" grep -q "state.bin" "$work/err"
head -c 100 "$work/odo/state.bin" >"$work/odo/cut.bin"
expect 3 "odometry: truncated state" -- "$planemap" odometry "$work/drive"/scan_*.pcd --poses-out "$work/odo2/p.txt" \
  --state "$work/odo/cut.bin" --resume
check "odometry: truncated state named" grep -q "cut.bin" "$work/err"
expect 2 "odometry: --resume without --state" -- "$planemap" odometry "$work/drive/scan_000000.pcd" --poses-out "$work/p.txt" --resume
expect 2 "odometry: no --poses-out" -- "$planemap" odometry "$work/drive/scan_000000.pcd"
expect 3 "odometry: missing scan" -- "$planemap" odometry "$work/drive/scan_000000.pcd" "$work/missing_scan.pcd" --poses-out "$work/p.txt"
check "odometry: message names the scan" grep -q "missing_scan.pcd" "$work/err"
# Nothing lost: a 40-scan run killed with SIGKILL right after its first checkpoint resumes from it and
# ends with the poses of an uninterrupted run.
expect 0 "simulate a longer drive" -- "$planemap" --quiet simulate street --sensor velodyne --trajectory --num-scans 40 --step 1 \
  --sensor-frame -o "$work/drive40"
expect 0 "odometry: uninterrupted 40 scans" -- "$planemap" --quiet odometry "$work/drive40"/scan_*.pcd --poses-out "$work/kill/whole.txt"
"$planemap" --quiet odometry "$work/drive40"/scan_*.pcd --poses-out "$work/kill/poses.txt" --state "$work/kill/state.bin" \
  --checkpoint-every 1 2>/dev/null &
victim=$!
for _ in $(seq 1000); do [[ -s "$work/kill/state.bin" ]] && break; sleep 0.01; done
kill -9 "$victim" 2>/dev/null
wait "$victim" 2>/dev/null
check "odometry: killed part-way (fewer than 40 poses saved)" test "$(wc -l <"$work/kill/poses.txt")" -lt 40
expect 0 "odometry: resume after SIGKILL" -- "$planemap" --quiet odometry "$work/drive40"/scan_*.pcd --poses-out "$work/kill/poses.txt" \
  --state "$work/kill/state.bin" --resume
check "odometry: killed and resumed run ends with the uninterrupted poses" cmp -s "$work/kill/whole.txt" "$work/kill/poses.txt"
# The same for city: killed after its first checkpoint (before any final output), resumed, it ends
# with the map and labels of an uninterrupted run (regions.json compared without its timings).
city40=("$work/drive40"/scan_*.pcd --poses "$work/drive40/poses.txt" --labels-out)
expect 0 "city: uninterrupted 40 scans" -- "$planemap" --quiet city "${city40[@]}" -o "$work/kill/city_whole"
"$planemap" --quiet city "${city40[@]}" -o "$work/kill/city" --state "$work/kill/city.state" --checkpoint-every 1 2>/dev/null &
victim=$!
for _ in $(seq 1000); do [[ -s "$work/kill/city.state" ]] && break; sleep 0.01; done
kill -9 "$victim" 2>/dev/null
wait "$victim" 2>/dev/null
check "city: killed part-way (no map written yet)" test ! -e "$work/kill/city/regions.json"
expect 0 "city: resume after SIGKILL" -- "$planemap" --quiet city "${city40[@]}" -o "$work/kill/city" --state "$work/kill/city.state" --resume
check "city: resumed map equals the uninterrupted one" cmp -s <(sed '/"timings_ms"/,$d' "$work/kill/city_whole/regions.json") \
  <(sed '/"timings_ms"/,$d' "$work/kill/city/regions.json")
check "city: resumed OBJ and labels equal the uninterrupted ones" bash -c "cmp -s '$work/kill/city_whole/city.obj' '$work/kill/city/city.obj' &&
  diff -rq '$work/kill/city_whole/labels' '$work/kill/city/labels'"
expect 3 "city: state of another input list" -- "$planemap" --quiet city "$work/drive40/scan_000000.pcd" -o "$work/kill/city1" \
  --state "$work/kill/city.state" --resume
check "city: message names the state and the counts" grep -q "city.state: was written for 40 inputs" "$work/err"
expect 2 "city: --resume without --state" -- "$planemap" city "$work/drive40/scan_000000.pcd" -o "$work/kill/city1" --resume
printf 'odometry:\n  voxel_size: 0\n' >"$work/odo_bad.yaml"
expect 2 "odometry: out-of-range config" -- "$planemap" --config "$work/odo_bad.yaml" odometry "$work/drive/scan_000000.pcd" --poses-out "$work/p.txt"
check "odometry: message names the parameter" grep -q "voxel_size" "$work/err"

expect 0 "demo" -- "$planemap" demo -o "$work/demo"
check "demo found regions" test "$(grep -c '"kind": "plane"' "$work/demo/regions.json")" -ge 5
check "demo wrote every output" test -s "$work/demo/demo.png" -a -s "$work/demo/labels.bin" -a -s "$work/demo/regions.ply" -a -s "$work/demo/scan.ply"
check "no temporary files left" test -z "$(find "$work/demo" -name '.*.tmp.*')"

# planemap view (the page itself is tested in a browser by tests/viewer/viewer_test.mjs).
expect 0 "view help" -- "$planemap" view --help
check "view help gives the input rules" grep -q "12 numbers" "$work/out"
expect 3 "view: missing input" -- "$planemap" view --html "$work/v.html" "$work/missing.pcd"
check "view: message names the file" grep -q "missing.pcd" "$work/err"
expect 3 "view: labels that fit no cloud" -- "$planemap" view --html "$work/v.html" "$work/sim/scan_000000.pcd" "$work/demo/labels.bin"
check "view: message names the labels file" grep -q "labels.bin: .* fit no" "$work/err"
expect 2 "view: bad port" -- "$planemap" view --port 70000 "$work/demo/regions.json"
if grep -q "viewer: .*viewer.html" <(cd "$work" && "$planemap" demo --scans 1 -o "$work/demo1"); then
  check "demo wrote the viewer page" test -s "$work/demo1/viewer.html"
  expect 0 "view --html" -- "$planemap" view --html "$work/v.html" "$work/demo/regions.json" "$work/demo/scan_000000.pcd"
  check "view --html wrote the page with its scene" grep -q "planemap.viewer/1" "$work/v.html"
else
  echo "cli: this planemap has no viewer page (npm ci in viewer/): view --html not tested"
fi

echo "cli: $passed passed, $failed failed"
[[ $failed -eq 0 ]]
