#!/usr/bin/env bash
# Installs every Debian 12 package SceneGlue-C++ builds, tests or runs with.
# Idempotent: re-running only re-checks. Leaves OpenBLAS (OpenMP build) as the
# active BLAS/LAPACK because `colmap` pulls ATLAS, which is 6-10x slower for fp32.
set -euo pipefail

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libtorch-dev libdnnl-dev  # oneDNN's C API: the fast engine's float32 GEMMs
  libopenblas0-openmp libopenblas-openmp-dev
  libopencv-dev libeigen3-dev libceres-dev libsqlite3-dev libflann-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev
  libhdf5-dev libmatio-dev
  libjemalloc2 libjemalloc-dev
  colmap sqlite3
  python3-h5py  # scripts/compare_matches.py
  pybind11-dev python3-dev python3-numpy python3-pytest python3-torch  # the Python package (python/, tests/python)
  chromium  # tests/report: the report page opened in headless Chromium
  openmpi-bin slurmd slurmctld slurm-client munge
  clang libclang-rt-14-dev  # scripts/fuzz.sh (libFuzzer)
  clang-format  # scripts/format.sh (CTest format_check)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -gt 0 ]; then
  echo "[setup] installing: ${missing[*]}"
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "[setup] all ${#PACKAGES[@]} packages already installed"
fi

# Make OpenBLAS (OpenMP threading) the BLAS and LAPACK that libtorch and colmap load.
arch_dir="/usr/lib/$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)"
for lib in libblas.so.3 liblapack.so.3 libopenblas.so.0; do
  alt="${lib}-$(basename "$arch_dir")"
  target="$arch_dir/openblas-openmp/$lib"
  if [ -e "$target" ]; then
    current=$(update-alternatives --query "$alt" 2>/dev/null | awk '/^Value:/{print $2}')
    if [ "$current" != "$target" ]; then
      $SUDO update-alternatives --set "$alt" "$target"
    fi
  fi
done
echo "[setup] BLAS: $(readlink -f "$arch_dir/libblas.so.3")"
