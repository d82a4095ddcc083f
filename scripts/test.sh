#!/usr/bin/env bash
# Runs every GoogleTest suite and the Python tests (label python) through CTest. Parity tests read the fixtures in
# ../shared (or $SCENEGLUE_FIXTURES) and skip with a message when absent.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build}"
if [ ! -d ../shared ] && [ -z "${SCENEGLUE_SHARED:-}" ]; then
  echo "[test] note: ../shared not found; fixture and data tests will be skipped"
fi
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "${JOBS:-2}"
