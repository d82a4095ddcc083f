#!/usr/bin/env bash
# Issue #14's "defaults work" check on sacre_coeur (10 Internet photos):
# `sfm` with every option at its default, for each matcher: one full run,
# then RERUNS more runs of COLMAP's mapper on the same database (the mapper is
# the random part; extraction and matching are deterministic), then one
# `batch` run over a one-scene list. Prints one line per run.
#   scripts/check_sfm_defaults.sh [OUT]        (RERUNS=4 by default: 5 mapper runs per matcher;
#                                               MATCHERS="nn sceneglue"; BATCH=0 skips the batch runs)
set -uo pipefail
cd "$(dirname "$0")/.."
SG=${SG:-build/apps/sceneglue}
OUT=$(realpath -m "${1:-runs/sfm_defaults}")
SCENE=$(realpath "${SCENEGLUE_SHARED:-../shared}/data/sacre_coeur")  # absolute: batch resolves list paths beside the list
RERUNS=${RERUNS:-4}
MATCHERS=${MATCHERS:-nn sceneglue}
mkdir -p "$OUT"
report() {  # $1: label, $2: log
  local best
  best=$(grep -o 'best model .*' "$2" | sed 's/best model [^:]*: //')
  printf '%-28s %s\n' "$1" "${best:-no model ($(grep -m1 '^error' "$2"))}"
}
for matcher in $MATCHERS; do
  ws="$OUT/$matcher"
  rm -rf "$ws"
  start=$(date +%s)
  "$SG" sfm --images "$SCENE/mapping" --out "$ws" --matcher "$matcher" > "$ws.run1.log" 2>&1
  report "sfm $matcher run 1 ($(( $(date +%s) - start )) s)" "$ws.run1.log"
  for r in $(seq 2 $((RERUNS + 1))); do
    rm -rf "$ws/sparse"
    "$SG" sfm --images "$SCENE/mapping" --out "$ws" --matcher "$matcher" > "$ws.run$r.log" 2>&1
    report "sfm $matcher mapper run $r" "$ws.run$r.log"
  done
  [ "${BATCH:-1}" = 1 ] || continue
  rm -rf "$OUT/batch_$matcher"
  mkdir -p "$OUT/batch_$matcher"
  printf '%s/mapping %s/batch_%s/sacre_coeur\n' "$SCENE" "$OUT" "$matcher" > "$OUT/batch_$matcher/scenes.txt"
  "$SG" batch --scenes "$OUT/batch_$matcher/scenes.txt" --matcher "$matcher" > "$OUT/batch_$matcher.log" 2>&1
  printf '%-28s %s\n' "batch $matcher" "$(grep -i 'sacre_coeur' "$OUT/batch_$matcher.log" | tail -1)"
done
