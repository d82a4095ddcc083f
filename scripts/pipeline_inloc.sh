#!/usr/bin/env bash
# InLoc -> submission file (HLoc's pipeline_InLoc). Layout of DATASET:
#   database/cutouts/<floor>/<scan>/<name>.jpg (+ <name>.jpg.mat with XYZcut)
#   database/alignments/<floor>/transformations/<building>_trans_<scan>.txt
#   query/iphone7/*.JPG
# Optional: PAIRS_QUERY (HLoc's pairs-query-netvlad40-temporal.txt; default:
# our VLAD retrieval, top NUM_LOC=40), MATCHER=sceneglue|nn, QUERY_FOCAL
# (pixels; default 4032*28/36 for the full-resolution iPhone 7 queries).
# Usage: scripts/pipeline_inloc.sh DATASET OUTPUTS
source "$(dirname "$0")/pipeline_common.sh"
DATASET="$1"; OUT="$2"; mkdir -p "$OUT"
NUM_LOC="${NUM_LOC:-40}"
N=4

step $N "features of queries and cutouts"
(cd "$DATASET" && find query database/cutouts -type f \( -iname '*.jpg' -o -iname '*.png' \) | sort) > "$OUT/images.txt"
"$SG" extract --images "$DATASET" --image-list "$OUT/images.txt" --max-keypoints "$MAX_KEYPOINTS" --out "$OUT/features.h5"
step $N "query pairs"
grep '^query/' "$OUT/images.txt" > "$OUT/queries.txt"
grep '^database/' "$OUT/images.txt" > "$OUT/db.txt"
query_pairs "$OUT/features.h5" "$OUT/queries.txt" "$OUT/db.txt" "$OUT/pairs-query.txt" "$NUM_LOC"
step $N "matching query pairs"
"$SG" match --pairs "$OUT/pairs-query.txt" --features "$OUT/features.h5" $(match_args) --out "$OUT/matches-query.h5"
step $N "localization against the cutouts"
"$SG" localize-inloc --dataset "$DATASET" --pairs "$OUT/pairs-query.txt" --features "$OUT/features.h5" \
  --matches "$OUT/matches-query.h5" --threshold 48 ${QUERY_FOCAL:+--query-focal "$QUERY_FOCAL"} \
  --out "$OUT/InLoc_sift+${MATCHER}.txt"
echo "submission: $OUT/InLoc_sift+${MATCHER}.txt"
