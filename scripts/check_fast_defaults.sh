#!/usr/bin/env bash
# Issue #30's gate in one run, per scene (sacre_coeur, fountain-P11): COLMAP's
# own pipeline (feature_extractor + exhaustive_matcher + mapper) timed stage by
# stage; `sceneglue colmap-match --exhaustive` at its defaults on a copy of
# COLMAP's SIFT database, then the same mapper; `sceneglue sfm` at its
# defaults. One line per run: wall, registered, points, track, reprojection
# (fountain-P11: and the median camera position error against Strecha's GT).
#   scripts/check_fast_defaults.sh OUT          (SCENES="sacre fountain"; EXTRA_MATCH/EXTRA_SFM pass options;
#                                               REFINE=1 adds `colmap-match --refine` (issue #27), SFM=0 skips sfm)
set -uo pipefail
cd "$(dirname "$0")/.."
SG=${SG:-build/apps/sceneglue}
OUT=$(realpath -m "${1:?usage: $0 OUT}")
SHARED=$(realpath "${SCENEGLUE_SHARED:-../shared}")
SCENES=${SCENES:-sacre fountain}
EXTRA_MATCH=${EXTRA_MATCH:-}
EXTRA_SFM=${EXTRA_SFM:-}
mkdir -p "$OUT"

now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
analyze() {  # $1: model folder -> "reg points track reprojection"
  colmap model_analyzer --path "$1" 2>&1 | awk '/Registered images/ {r=$NF} /Points:/ {p=$NF} /Mean track length/ {t=$NF}
    /Mean reprojection error/ {e=$NF} END { printf "%s registered, %s points, track %s, reprojection %s", r, p, t, e }'
}
camera_error() {  # $1: scene, $2: model folder -> ", median camera position error E" (fountain-P11's GT)
  [ "$1" = fountain ] || return 0
  "$SG" eval model --model "$2" --gt-strecha "$SHARED/data/posed/strecha_fountain-P11/gt_dense_cameras" 2>&1 |
    awk '/position error: median/ { sub(",", "", $4); printf ", median camera position error %s", $4 }'
}
for scene in $SCENES; do
  case $scene in
    sacre) images="$SHARED/data/sacre_coeur/mapping" ;;
    fountain) images="$SHARED/data/posed/strecha_fountain-P11/images" ;;
    *) echo "unknown scene $scene"; exit 1 ;;
  esac
  n=$(find "$images" -maxdepth 1 -iname '*.jpg' -o -maxdepth 1 -iname '*.png' | wc -l)
  d="$OUT/$scene" && rm -rf "$d" && mkdir -p "$d"
  t0=$(now)
  colmap feature_extractor --database_path "$d/sift.db" --image_path "$images" --SiftExtraction.use_gpu 0 > "$d/extract.log" 2>&1 ||
    { echo "$scene: feature_extractor failed ($d/extract.log)"; continue; }
  t_extract=$(since "$t0")
  cp "$d/sift.db" "$d/colmap.db" && cp "$d/sift.db" "$d/sceneglue.db"
  t0=$(now)
  colmap exhaustive_matcher --database_path "$d/colmap.db" --SiftMatching.use_gpu 0 > "$d/colmap_match.log" 2>&1
  t_match=$(since "$t0")
  mkdir -p "$d/colmap_sparse" && t0=$(now)
  colmap mapper --database_path "$d/colmap.db" --image_path "$images" --output_path "$d/colmap_sparse" > "$d/colmap_mapper.log" 2>&1
  t_map=$(since "$t0")
  echo "$scene ($n images) COLMAP: extract $t_extract s + match $t_match s + mapper $t_map s: $(analyze "$d/colmap_sparse/0")$(camera_error "$scene" "$d/colmap_sparse/0")"
  t0=$(now)
  # shellcheck disable=SC2086 # EXTRA_MATCH is a list of options
  "$SG" colmap-match --database_path "$d/sceneglue.db" --exhaustive $EXTRA_MATCH > "$d/sceneglue_match.log" 2>&1 ||
    { echo "$scene: colmap-match failed ($d/sceneglue_match.log)"; continue; }
  t_sg=$(since "$t0")
  mkdir -p "$d/sceneglue_sparse" && t0=$(now)
  colmap mapper --database_path "$d/sceneglue.db" --image_path "$images" --output_path "$d/sceneglue_sparse" > "$d/sceneglue_mapper.log" 2>&1
  t_sgmap=$(since "$t0")
  echo "$scene colmap-match (defaults): match $t_sg s (COLMAP's $t_match s) + mapper $t_sgmap s: $(analyze "$d/sceneglue_sparse/0")$(camera_error "$scene" "$d/sceneglue_sparse/0")"
  if [ "${REFINE:-0}" = 1 ]; then
    cp "$d/sift.db" "$d/refine.db" && t0=$(now)
    # shellcheck disable=SC2086 # EXTRA_MATCH is a list of options
    "$SG" colmap-match --database_path "$d/refine.db" --exhaustive --refine --image_path "$images" $EXTRA_MATCH \
      > "$d/refine_match.log" 2>&1 || { echo "$scene: colmap-match --refine failed ($d/refine_match.log)"; continue; }
    t_ref=$(since "$t0")
    mkdir -p "$d/refine_sparse"
    colmap mapper --database_path "$d/refine.refined.db" --image_path "$images" --output_path "$d/refine_sparse" > "$d/refine_mapper.log" 2>&1
    echo "$scene colmap-match --refine: match + refine $t_ref s ($(grep -o 'observations moved.*' "$d/refine_match.log")): $(analyze "$d/refine_sparse/0")"
  fi
  [ "${SFM:-1}" = 1 ] || continue
  t0=$(now)
  # shellcheck disable=SC2086 # EXTRA_SFM is a list of options
  "$SG" sfm --images "$images" --out "$d/sfm" $EXTRA_SFM > "$d/sfm.log" 2>&1 || { echo "$scene: sfm failed ($d/sfm.log)"; continue; }
  t_sfm=$(since "$t0")
  best=$(python3 -c "import json; print(json.load(open('$d/sfm/summary.json'))['best_model'])" 2>/dev/null)
  model=${best:-$d/sfm/sparse/0}
  echo "$scene sfm (defaults): $t_sfm s (COLMAP's pipeline $(awk -v a="$t_extract" -v b="$t_match" -v c="$t_map" 'BEGIN{printf "%.1f", a+b+c}') s): $(analyze "$model")$(camera_error "$scene" "$model")"
done
