#!/usr/bin/env bash
# Runs one fuzz target for a given time on one core, niced, with its corpus and dictionary:
#   bash fuzz/run_fuzzer.sh TARGET SECONDS [BUILD_DIR]     # TARGET e.g. pcd_ascii (binary fuzz_pcd_ascii)
# The corpus grows in BUILD_DIR/corpus/TARGET, starting from the seeds in BUILD_DIR/seeds/TARGET
# (fuzz/make_corpus.sh), which libFuzzer only reads; crashes, leaks, timeouts and out-of-memory inputs are
# written to BUILD_DIR/artifacts/TARGET/; the log is BUILD_DIR/logs/TARGET.log (its last lines give
# executions and corpus size). Limits: 2 GiB RSS, no single allocation over 256 MiB (an input of at
# most 64 KiB has no business asking for more: a size taken from a header unchecked), 5 s per input,
# max_len per target below. libFuzzer runs in-process: one thread, one core.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
target="$1"
seconds="$2"
build="${3:-$repo/build/fuzz}"
case "$target" in
  pcd_*) dict=pcd.dict; max_len=65536 ;;
  ply) dict=ply.dict; max_len=65536 ;;
  config) dict=yaml.dict; max_len=16384 ;;
  regions_json) dict=json.dict; max_len=16384 ;;
  las) dict=; max_len=16384 ;;
  *) dict=; max_len=16384 ;;
esac
mkdir -p "$build/corpus/$target" "$build/seeds/$target" "$build/artifacts/$target/" "$build/logs"
args=(-max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=256 -timeout=5 -max_len="$max_len"
      -print_final_stats=1 -artifact_prefix="$build/artifacts/$target/")
[[ -n "$dict" ]] && args+=(-dict="$repo/fuzz/dict/$dict")
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
exec nice -n 19 "$build/fuzz/fuzz_$target" "${args[@]}" "$build/corpus/$target" "$build/seeds/$target" > "$build/logs/$target.log" 2>&1
