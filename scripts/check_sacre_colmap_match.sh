#!/usr/bin/env bash
# Issue #15's colmap-match gate on sacre_coeur (10 Internet photos) in one run:
# COLMAP's own SIFT database, then (a) COLMAP's exhaustive_matcher and (b)
# `sceneglue colmap-match --exhaustive` for each keypoint budget, each timed
# (matching + two-view verification), each followed by COLMAP's mapper and
# model_analyzer. Prints one line per variant: wall, registered, points,
# mean track length, mean reprojection error.
#   scripts/check_sacre_colmap_match.sh OUT [BUDGET...]     (default budget 5120)
#   EXTRA="--weights W --match-threshold T" passes options to colmap-match;
#   SKIP_COLMAP=1 leaves out COLMAP's own matching (a second variant in the same OUT).
#   LABEL=name names the colmap-match databases OUT/<name>B.db (default sg).
set -uo pipefail
cd "$(dirname "$0")/.."
SG=${SG:-build/apps/sceneglue}
OUT=$(realpath -m "${1:?usage: $0 OUT [BUDGET...]}")
shift
BUDGETS=("${@:-5120}")
# IMAGES=DIR runs the same gate on another scene (e.g. fountain-P11's images).
IMAGES=$(realpath "${IMAGES:-${SCENEGLUE_SHARED:-../shared}/data/sacre_coeur/mapping}")
NUM_IMAGES=$(find "$IMAGES" -maxdepth 1 -type f | wc -l)
EXTRA=${EXTRA:-}
mkdir -p "$OUT"

if [ ! -f "$OUT/sift.db" ]; then
  colmap feature_extractor --database_path "$OUT/sift.db.part" --image_path "$IMAGES" \
    --SiftExtraction.use_gpu 0 > "$OUT/extract.log" 2>&1 || { echo "feature_extractor failed: $OUT/extract.log"; exit 1; }
  mv "$OUT/sift.db.part" "$OUT/sift.db"
fi

reconstruct() {  # $1: database, $2: label, $3: wall seconds
  local db=$1 sparse="${1%.db}_sparse"
  rm -rf "$sparse" && mkdir -p "$sparse"
  colmap mapper --database_path "$db" --image_path "$IMAGES" --output_path "$sparse" > "$sparse.log" 2>&1
  if [ ! -d "$sparse/0" ]; then printf '%-34s %8s s  no model (%s)\n' "$2" "$3" "$sparse.log"; return; fi
  colmap model_analyzer --path "$sparse/0" > "$sparse.analysis" 2>&1
  local reg pts track reproj
  reg=$(grep -m1 'Registered images' "$sparse.analysis" | grep -o '[0-9.]*$')
  pts=$(grep -m1 'Points:' "$sparse.analysis" | grep -o '[0-9.]*$')
  track=$(grep -m1 'Mean track length' "$sparse.analysis" | grep -o '[0-9.]*$')
  reproj=$(grep -m1 'Mean reprojection error' "$sparse.analysis" | grep -o '[0-9.]*px$')
  printf '%-34s %8s s  %s/%s registered  %s points  track %s  reprojection %s\n' "$2" "$3" "$reg" "$NUM_IMAGES" "$pts" "$track" "$reproj"
}

timed() {  # $1: log; runs the rest with its output in the log, prints its wall seconds
  local log=$1 start end
  shift
  start=$(date +%s.%N)
  "$@" > "$log" 2>&1 || return 1
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.2f", b - a }'
}

if [ "${SKIP_COLMAP:-0}" != 1 ]; then
  cp "$OUT/sift.db" "$OUT/colmap.db"
  wall=$(timed "$OUT/colmap_match.log" colmap exhaustive_matcher --database_path "$OUT/colmap.db" --SiftMatching.use_gpu 0) ||
    { echo "exhaustive_matcher failed: $OUT/colmap_match.log"; exit 1; }
  reconstruct "$OUT/colmap.db" "colmap exhaustive_matcher" "$wall"
fi
LABEL=${LABEL:-sg}

for budget in "${BUDGETS[@]}"; do
  db="$OUT/$LABEL$budget.db"
  cp "$OUT/sift.db" "$db"
  # shellcheck disable=SC2086 # EXTRA is a list of options
  wall=$(timed "$OUT/$LABEL$budget.log" "$SG" colmap-match --database_path "$db" --exhaustive \
    --keypoint-budget "$budget" $EXTRA) || { echo "colmap-match failed: $OUT/$LABEL$budget.log"; continue; }
  reconstruct "$db" "sceneglue colmap-match $LABEL budget $budget" "$wall"
done
