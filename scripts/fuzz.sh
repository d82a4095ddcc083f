#!/usr/bin/env bash
# libFuzzer runs of every input reader (docs/ROBUSTNESS.md, "Fuzzing"):
# builds the torch-free libraries and fuzz/ with clang, ASan and UBSan in
# build-fuzz/, then runs each target for RUNS executions (default 10^6) on a
# working copy of its committed corpus (fuzz/corpus/<target>/).
#   scripts/fuzz.sh                      all targets, 10^6 runs each
#   RUNS=20000 scripts/fuzz.sh safetensors   one target, a short run
#   MERGE=1 scripts/fuzz.sh              also minimise the findings into the committed corpus
# A crash stops that target, leaves crash-<sha1> in build-fuzz/findings/ and
# makes the script exit 1.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-1000000}
BUILD=build-fuzz
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ missing (apt install clang libclang-rt-14-dev)"; exit 1; }
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSCENEGLUE_FUZZ=ON >/dev/null
ninja -C "$BUILD" >/dev/null
targets=(safetensors text_lists colmap_model feature_matches_h5 colmap_database)
[ $# -gt 0 ] && targets=("$@")
if [ ! -e fuzz/corpus/fuzz_colmap_database/seed_3.8.db ]; then
  "$BUILD/fuzz/write_seed_databases" fuzz/corpus/fuzz_colmap_database >/dev/null
fi
mkdir -p "$BUILD/findings" "$BUILD/logs"
# Findings inside uninstrumented libraries are listed in docs/ROBUSTNESS.md;
# leaks are not findings here (HDF5 keeps its caches for the process).
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for t in "${targets[@]}"; do
  name=fuzz_$t
  work="$BUILD/corpus/$name"
  mkdir -p "$work"
  max_len=4096
  [ "$t" = colmap_database ] && max_len=32768  # SQLite files: a few 512-byte pages per table
  start=$(date +%s)
  if "$BUILD/fuzz/$name" -runs="$RUNS" -max_len=$max_len -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$BUILD/findings/$name-" "$work" "fuzz/corpus/$name" > "$BUILD/logs/$name.log" 2>&1; then
    result=ok
  else
    result=CRASH
    status=1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$BUILD/logs/$name.log" | grep -o '[0-9]*$' || echo "?")
  printf '%-26s %-6s %10s runs in %5d s  (log: %s)\n' "$name" "$result" "$runs" $(( $(date +%s) - start )) \
    "$BUILD/logs/$name.log"
  if [ "${MERGE:-0}" = 1 ]; then
    "$BUILD/fuzz/$name" -merge=1 "fuzz/corpus/$name" "$work" >/dev/null 2>&1
  fi
done
exit $status
