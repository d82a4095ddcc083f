#!/usr/bin/env bash
# Issue #15's engine gates in one run (pause every other process first: the
# ratios are only meaningful on a quiet machine):
#   [1/3] default architecture, 2,048 keypoints, bf16: reference vs fast engine, and the bf16 GEMM rate
#         in the same process (GEMM-bound time = 217 GFLOP / rate)
#   [2/3] shipped model, 4,096 keypoints, bf16: reference vs fast engine, median of 5
#   [3/3] peak RSS of one pair at 4,096 keypoints (shipped model, default engine, no GEMM probe)
#   scripts/check_engine_gates.sh [WEIGHTS]      (default: the shipped weights)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${BUILD_DIR:-build}"
SG="${SG:-$BUILD/apps/sceneglue}"
WEIGHTS=()
[ $# -gt 0 ] && WEIGHTS=(--weights "$1")
echo "cpu: $(lscpu | sed -n 's/^Model name: *//p' | head -1)"
echo "[1/3] default architecture, 2,048 keypoints, bf16 (Google Benchmark, median of 3)"
OMP_NUM_THREADS=2 "$BUILD/bench/bench_matcher" \
  --benchmark_filter='BM_SceneGlueForward/bf16/2048/[01]/|BM_GemmBf16' --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true 2>/dev/null | grep -E '_median' | sed 's/^/  /'
echo "  (…/2048/0: reference engine, …/2048/1: fast engine)"
echo "[2/3] shipped model, 4,096 keypoints, bf16"
for engine in reference fast; do
  printf '  %-9s %s\n' "$engine" "$("$SG" bench matcher "${WEIGHTS[@]}" --keypoints 4096 --precision bf16 \
    --engine "$engine" --gemm-size 0 | grep '^median')"
done
echo "[3/3] peak RSS, one pair at 4,096 keypoints (default engine)"
"$SG" bench matcher "${WEIGHTS[@]}" --keypoints 4096 --gemm-size 0 --repeats 1 | grep -E '^(peak RSS|threads|weights)' | sed 's/^/  /'
