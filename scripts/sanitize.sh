#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (docs/ROBUSTNESS.md, "Sanitizers"): builds build-asan/ with
# SCENEGLUE_SANITIZE=ON (gcc, like the normal build) and runs ctest there.
# Every UB report is fatal (-fno-sanitize-recover); the only suppressions
# are leak reports from inside uninstrumented third-party libraries
# (scripts/sanitizer/lsan.supp, each entry explained there).
#   scripts/sanitize.sh            build + all tests
#   scripts/sanitize.sh -L unit    build + the unit subset (ctest arguments pass through)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=build-asan
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS="-g1" -DSCENEGLUE_SANITIZE=ON \
  -DSCENEGLUE_BUILD_BENCHMARKS=OFF >/dev/null
ninja -C "$BUILD" -j "$JOBS"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0"
export LSAN_OPTIONS="suppressions=$PWD/scripts/sanitizer/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd "$BUILD"
ctest -j "$JOBS" --output-on-failure --timeout 1800 "$@"
