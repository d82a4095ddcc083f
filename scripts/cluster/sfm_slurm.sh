#!/usr/bin/env bash
# Structure from motion on a Slurm cluster: extract and match as array jobs,
# then one job that merges, imports (the single database writer) and maps.
#   scripts/cluster/sfm_slurm.sh IMAGES WORKSPACE N_WORKERS [PAIRS]
# Submits three jobs chained with --dependency=afterok (prints their ids) and
# returns; with WAIT=1 it waits for the last. WORKSPACE must be on a file
# system every node sees. Extra sbatch options: SBATCH_ARGS="--partition=x".
# Each worker writes its own complete-or-absent files (features.wKofN.h5,
# matches.wKofN.h5), so a failed or preempted task is simply resubmitted:
# it redoes only what it had not finished.
set -euo pipefail
IMAGES="$(cd "${1:?usage: $0 IMAGES WORKSPACE N [PAIRS]}" && pwd)"
WS="$(mkdir -p "${2:?usage: $0 IMAGES WORKSPACE N [PAIRS]}" && cd "$2" && pwd)"
N="${3:?usage: $0 IMAGES WORKSPACE N [PAIRS]}"
PAIRS="${4:-}"
SG="${SG:-$(cd "$(dirname "$0")/../.." && pwd)/build/apps/sceneglue}"
MATCHER="${MATCHER:-sceneglue}"
KEYPOINTS="${KEYPOINTS:-4096}"
read -r -a EXTRA <<< "${SBATCH_ARGS:-}"
mkdir -p "$WS/logs"
if [ -z "$PAIRS" ]; then
  PAIRS="$WS/pairs.txt"
  [ -f "$PAIRS" ] || "$SG" pairs exhaustive --images "$IMAGES" --out "$PAIRS"
fi
last=$((N - 1))
extract=$(sbatch --parsable "${EXTRA[@]}" --job-name=sg-extract --array="0-$last" -o "$WS/logs/extract_%a.log" \
  --wrap "$SG extract --images $IMAGES --max-keypoints $KEYPOINTS --out $WS/features.h5 --worker auto")
match=$(sbatch --parsable "${EXTRA[@]}" --job-name=sg-match --array="0-$last" --dependency="afterok:$extract" \
  -o "$WS/logs/match_%a.log" \
  --wrap "$SG merge --out $WS/features.h5 --workers $N --images $IMAGES && \
          $SG match --pairs $PAIRS --features $WS/features.h5 --matcher $MATCHER --out $WS/matches.h5 --worker auto")
map=$(sbatch --parsable "${EXTRA[@]}" --job-name=sg-map --dependency="afterok:$match" -o "$WS/logs/map.log" \
  --wrap "$SG merge --out $WS/matches.h5 --workers $N --pairs $PAIRS && \
          $SG import --database $WS/database.db --features $WS/features.h5 --matches $WS/matches.h5 --pairs $PAIRS && \
          colmap matches_importer --database_path $WS/database.db --match_list_path $PAIRS --match_type pairs \
            --SiftMatching.use_gpu 0 && \
          mkdir -p $WS/sparse && colmap mapper --database_path $WS/database.db --image_path $IMAGES --output_path $WS/sparse")
echo "submitted: extract $extract (array 0-$last), match $match (array), merge+import+map $map; logs in $WS/logs"
if [ "${WAIT:-0}" = 1 ]; then
  while squeue -h -j "$extract,$match,$map" 2>/dev/null | grep -q .; do sleep 2; done
  sacct -n -j "$map" -o State 2>/dev/null | head -1 || true
  [ -d "$WS/sparse/0" ] || { echo "no model in $WS/sparse (see $WS/logs)" >&2; exit 1; }
  echo "model: $WS/sparse/0"
fi
