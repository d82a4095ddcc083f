#!/usr/bin/env bash
# Aachen Day-Night v1.1 -> submission file (HLoc's pipeline_Aachen_v1_1).
# Layout of DATASET (the official release):
#   images/images_upright/{db,query,sequences}/...  images
#   3D-models/aachen_v_1_1/{cameras,images,points3D}.bin   reference model
#   queries/{day,night}_time_queries_with_intrinsics.txt
# Optional: PAIRS_DB, PAIRS_QUERY (HLoc's lists), MATCHER=sceneglue|nn,
# NAMES=basename|camera|full (names written in the submission).
# Usage: scripts/pipeline_aachen_v1_1.sh DATASET OUTPUTS
source "$(dirname "$0")/pipeline_common.sh"
DATASET="$1"; OUT="$2"; mkdir -p "$OUT"
IMAGES="$DATASET/images/images_upright"
REFERENCE="$DATASET/3D-models/aachen_v_1_1"
NUM_COVIS="${NUM_COVIS:-20}"; NUM_LOC="${NUM_LOC:-50}"; NAMES="${NAMES:-basename}"
N=7

step $N "features of all images"
"$SG" extract --images "$IMAGES" --max-keypoints "$MAX_KEYPOINTS" --out "$OUT/features.h5"
step $N "database pairs"
db_pairs "$REFERENCE" "$OUT/pairs-db.txt" "$NUM_COVIS"
step $N "matching database pairs"
"$SG" match --pairs "$OUT/pairs-db.txt" --features "$OUT/features.h5" $(match_args) --out "$OUT/matches-db.h5"
step $N "triangulation with the reference poses"
[ -d "$OUT/sfm/model" ] || "$SG" triangulate --reference "$REFERENCE" --images "$IMAGES" --pairs "$OUT/pairs-db.txt" \
  --features "$OUT/features.h5" --matches "$OUT/matches-db.h5" --out "$OUT/sfm"
step $N "query pairs"
query_names "$DATASET"/queries/*_time_queries_with_intrinsics.txt > "$OUT/queries.txt"
# Reference images: everything outside query/ (db/ and, in v1.1, sequences/).
(cd "$IMAGES" && find . -type f \( -iname '*.jpg' -o -iname '*.png' \) ! -path './query/*' | sed 's|^\./||' | sort) > "$OUT/db.txt"
query_pairs "$OUT/features.h5" "$OUT/queries.txt" "$OUT/db.txt" "$OUT/pairs-query.txt" "$NUM_LOC"
step $N "matching query pairs"
"$SG" match --pairs "$OUT/pairs-query.txt" --features "$OUT/features.h5" $(match_args) --out "$OUT/matches-query.h5"
step $N "localization"
"$SG" localize --reference "$OUT/sfm/model" --queries "$DATASET/queries/*_time_queries_with_intrinsics.txt" \
  --pairs "$OUT/pairs-query.txt" --features "$OUT/features.h5" --matches "$OUT/matches-query.h5" \
  --threshold 12 --names "$NAMES" --out "$OUT/Aachen-v1.1_sift+${MATCHER}.txt"
echo "submission: $OUT/Aachen-v1.1_sift+${MATCHER}.txt"
