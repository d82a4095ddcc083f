#!/usr/bin/env bash
# Issue #27's fountain-P11 check, one run: camera accuracy against the Strecha
# GT cameras (`eval model`, median camera position error after a similarity
# alignment) of
#   (a) `sfm --no-refine` (otherwise its defaults),
#   (b) `sfm --refine` on the same features and matches (copied, so only the
#       refinement differs),
#   (c) COLMAP's own pipeline (feature_extractor + exhaustive_matcher + mapper, CPU),
# each mapper RUNS times (default 3; the median of the runs' medians is the
# figure), then relative pose on the 55 GT pairs with (a)'s matches on the
# unrefined and the refined keypoints (`eval relpose`, SEEDS RANSAC seeds,
# default 100: one seed's AUC@5 spreads by ~1.1 points, so the mean of 20 has a
# standard error of ~0.25 and a +-0.2 difference needs ~100; `eval relpose`
# prints the standard error next to each AUC).
#   scripts/check_refine.sh OUT
# REFINE_FLAGS: extra flags of (b) (e.g. "--window-sigma 0.75"); REFINED: (b)'s
# folder under OUT (default sfm_refine). A second run into the same OUT with
# another REFINED reuses (a)'s and (c)'s extraction and matching.
set -euo pipefail
cd "$(dirname "$0")/.."
SG="${SG:-build/apps/sceneglue}"
OUT=$(realpath -m "${1:?usage: $0 OUT}")
RUNS=${RUNS:-3}
SEEDS=${SEEDS:-100}
S=$(realpath "${SCENEGLUE_SHARED:-../shared}/data/posed/strecha_fountain-P11")
GT="$S/gt_dense_cameras"
mkdir -p "$OUT"
median_position() {  # $1: model folder
  "$SG" eval model --model "$1" --gt-strecha "$GT" | awk '/^position error/ { print $4 }' | tr -d ','
}
median_of() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
# RUNS mapper runs of `sfm` in workspace $1 (the first keeps the model already there); $2: log name; the rest:
# extra sfm flags. Prints each run; leaves the median position errors in ERRORS.
sfm_runs() {
  local ws=$1 log=$2 r e
  shift 2
  ERRORS=()
  for r in $(seq 1 "$RUNS"); do
    [ "$r" = 1 ] || { rm -rf "$ws/sparse"; "$SG" sfm --images "$S/images" --out "$ws" "$@" > "$OUT/$log.run$r.log" 2>&1; }
    e=$(median_position "$ws/sparse/0"); ERRORS+=("$e")
    echo "  run $r: median position error $e  $(summary "$ws/sparse/0")"
  done
}
summary() {  # $1: model folder
  colmap model_analyzer --path "$1" 2>&1 | awk -F': ' '/Registered images|Points|Mean reprojection/ { printf "%s %s  ", $1, $2 }'
}

echo "[1/4] sfm --no-refine, otherwise at its defaults (${RUNS} mapper runs)"
A="$OUT/sfm"
start=$(date +%s)
[ -f "$A/summary.json" ] || "$SG" sfm --images "$S/images" --out "$A" --no-refine > "$OUT/sfm.log" 2>&1
echo "  first run $(( $(date +%s) - start )) s"
sfm_runs "$A" sfm --no-refine
errors_a=("${ERRORS[@]}")

echo "[2/4] sfm --refine on the same features and matches (${RUNS} mapper runs)"
REFINED=${REFINED:-sfm_refine}
B="$OUT/$REFINED"
read -r -a REFINE_EXTRA <<< "${REFINE_FLAGS:-}"
mkdir -p "$B"
for f in features.h5 features.h5.items pairs.txt matches.h5 matches.h5.items; do
  [ -e "$A/$f" ] && [ ! -e "$B/$f" ] && cp "$A/$f" "$B/$f"
done
start=$(date +%s)
"$SG" sfm --images "$S/images" --out "$B" --refine "${REFINE_EXTRA[@]}" > "$OUT/$REFINED.log" 2>&1
echo "  first run $(( $(date +%s) - start )) s; $(grep -m1 ' refine ' "$OUT/$REFINED.log" || true)"
sfm_runs "$B" "$REFINED" --refine "${REFINE_EXTRA[@]}"
errors_b=("${ERRORS[@]}")

echo "[3/4] COLMAP's own pipeline (${RUNS} mapper runs)"
C="$OUT/colmap"
mkdir -p "$C"
start=$(date +%s)
if [ ! -f "$C/database.db" ]; then
  colmap feature_extractor --database_path "$C/database.db" --image_path "$S/images" --SiftExtraction.use_gpu 0 \
    > "$C/log.txt" 2>&1
  colmap exhaustive_matcher --database_path "$C/database.db" --SiftMatching.use_gpu 0 >> "$C/log.txt" 2>&1
fi
echo "  extraction + matching $(( $(date +%s) - start )) s"
errors_c=()
for r in $(seq 1 "$RUNS"); do
  rm -rf "$C/sparse"
  mkdir -p "$C/sparse"
  colmap mapper --database_path "$C/database.db" --image_path "$S/images" --output_path "$C/sparse" >> "$C/log.txt" 2>&1
  e=$(median_position "$C/sparse/0"); errors_c+=("$e")
  echo "  run $r: median position error $e  $(summary "$C/sparse/0")"
done

echo "[4/4] relative pose on the 55 GT pairs, sfm's matches on unrefined / refined keypoints"
[ -f "$OUT/gt_pairs.txt" ] || "$SG" eval relpose-pairs --gt-strecha "$GT" --out "$OUT/gt_pairs.txt" > /dev/null
"$SG" eval relpose --pairs "$OUT/gt_pairs.txt" --features "$A/features.h5" --matches "$A/matches.h5" --seeds "$SEEDS" \
  --out "$OUT/relpose_unrefined.json" | sed 's/^/  unrefined: /'
"$SG" eval relpose --pairs "$OUT/gt_pairs.txt" --features "$B/features_refined.h5" --matches "$A/matches.h5" --seeds "$SEEDS" \
  --out "$OUT/relpose_refined.json" | sed 's/^/  refined:   /'
echo "median over runs of the median camera position error: sfm $(median_of "${errors_a[@]}"), sfm --refine $(median_of "${errors_b[@]}"), COLMAP $(median_of "${errors_c[@]}")"
