#!/usr/bin/env bash
# Builds the seed corpora of the fuzz targets in a build directory (never in the repository):
#   bash fuzz/make_corpus.sh [BUILD_DIR]          # default build/fuzz; seeds in BUILD_DIR/seeds/TARGET
# (rewritten each time; run_fuzzer.sh reads them next to the corpus it grows, BUILD_DIR/corpus/TARGET,
# which this script never touches).
# Sources: small simulated scans (planemap::simulate, what `planemap simulate` runs) written in every
# format and encoding by fuzz_make_seeds (also LAS files, KITTI poses of a simulated trajectory, a
# regions document of ground-truth faces); the default YAML config (`planemap config`, when a
# planemap binary is found: $PLANEMAP, else build/*/apps/planemap); the hand-written seeds in
# fuzz/seeds/ and the presets in config/; and,
# when ../shared/data exists, every real cloud there: a subsample rewritten in every format, plus the
# first bytes of the file as it is (its own header layout: PCL's padding fields, old versions...).
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$repo/build/fuzz}"
corpus="$build/seeds"
seeds_tool="$build/fuzz/fuzz_make_seeds"
[[ -x "$seeds_tool" ]] || { echo "make_corpus: build $seeds_tool first (cmake --build --preset fuzz)" >&2; exit 1; }

rm -rf "$corpus"
mkdir -p "$corpus"
real=()
shared="$repo/../shared/data"
if [[ -d "$shared" ]]; then
  while IFS= read -r f; do real+=("$f"); done < <(find "$shared" -type f \( -name '*.pcd' -o -name '*.bin' -o -name '*.ply' -o -name '*.las' -o -name '*.xyz' \) | sort)
fi
# The instrumented build is slow and leak-checks at exit; neither matters for writing seeds.
ASAN_OPTIONS=detect_leaks=0 "$seeds_tool" "$corpus" "${real[@]}"

cli="${PLANEMAP:-}"
if [[ -z "$cli" ]]; then
  for c in "$repo"/build/*/apps/planemap; do [[ -x "$c" ]] && { cli="$c"; break; }; done
fi
if [[ -n "$cli" ]]; then
  ASAN_OPTIONS=detect_leaks=0 "$cli" config > "$corpus/config/defaults.yaml"
else
  echo "make_corpus: no planemap binary found (set PLANEMAP): no defaults.yaml seed" >&2
fi

for dir in "$repo"/fuzz/seeds/*/; do
  cp "$dir"* "$corpus/$(basename "$dir")/"
done
cp "$repo"/config/*.yaml "$corpus/config/"   # the shipped presets

# Real files as they are, cut to a prefix (the targets run with -max_len 65536 at most).
for f in "${real[@]}"; do
  name="real_$(basename "$(dirname "$f")")_$(basename "$f")"
  case "$f" in
    *.pcd)
      kind=$(grep -a -m1 '^DATA ' "$f" | tr -d '\r' | awk '{print $2}')
      case "$kind" in
        binary_compressed) target=pcd_compressed ;;
        binary) target=pcd_binary ;;
        *) target=pcd_ascii ;;
      esac
      head -c 4096 "$f" > "$corpus/$target/$name" ;;
    *.bin) head -c 1024 "$f" > "$corpus/kitti/$name" ;;   # 64 points: still a valid KITTI file
  esac
done
for d in "$corpus"/*/; do printf '%-16s %4d files %8d bytes\n' "$(basename "$d")" "$(ls "$d" | wc -l)" "$(cat "$d"* | wc -c)"; done
