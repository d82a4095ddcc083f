#!/usr/bin/env bash
# Matching a pair list with N MPI ranks on the machines of an MPI host file,
# then merging (the ranks need nothing but a shared file system: no MPI calls,
# each rank reads its K/N from Open MPI's variables):
#   NP=8 HOSTFILE=hosts scripts/cluster/match_mpirun.sh PAIRS FEATURES.h5 OUT_MATCHES.h5 [sceneglue match options]
# Here (one machine, as root): NP=2 scripts/cluster/match_mpirun.sh ...
set -euo pipefail
PAIRS="${1:?usage: $0 PAIRS FEATURES OUT [options]}"; FEATURES="${2:?}"; OUT="${3:?}"; shift 3
SG="${SG:-$(cd "$(dirname "$0")/../.." && pwd)/build/apps/sceneglue}"
NP="${NP:-2}"
args=(--oversubscribe -np "$NP")
[ -n "${HOSTFILE:-}" ] && args+=(--hostfile "$HOSTFILE")
[ "$(id -u)" = 0 ] && args+=(--allow-run-as-root)
# One intra-op thread per rank when ranks share a machine's cores.
mpirun "${args[@]}" -x OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" \
  "$SG" match --pairs "$PAIRS" --features "$FEATURES" --out "$OUT" --worker auto "$@"
"$SG" merge --out "$OUT" --workers "$NP" --pairs "$PAIRS"
