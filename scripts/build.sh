#!/usr/bin/env bash
# Configures and builds SceneGlue-C++ (Release, Ninja) into ./build.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build}"
JOBS="${JOBS:-$(nproc)}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}"
cmake --build "$BUILD_DIR" -j "$JOBS"
# The Python package (build/python/sceneglue, when pybind11 was found): a .pth
# file in Debian python3's site-packages puts it on the path, so
# `python3 -c "import sceneglue"` works in a fresh shell.
if [ -d "$BUILD_DIR/python/sceneglue" ] && [ -x /usr/bin/python3 ]; then
  site=$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')
  mkdir -p "$site" 2>/dev/null && echo "$(cd "$BUILD_DIR/python" && pwd)" > "$site/sceneglue.pth" \
    && echo "[build] python3: $site/sceneglue.pth -> $(cat "$site/sceneglue.pth")" \
    || echo "[build] python3: cannot write $site/sceneglue.pth (set PYTHONPATH=$BUILD_DIR/python)"
fi
