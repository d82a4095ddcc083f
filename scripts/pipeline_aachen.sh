#!/usr/bin/env bash
# Aachen Day-Night v1.0 -> submission file (HLoc's pipeline_Aachen with our
# SIFT + SceneGlue). Layout of DATASET (the official release):
#   images/images_upright/{db,query}/...           images
#   3D-models/aachen_cvpr2018_db.nvm               reference poses (NVM)
#   3D-models/database_intrinsics.txt              db intrinsics (HLoc list)
#   queries/*_time_queries_with_intrinsics.txt     day + night query lists
# Optional: PAIRS_DB (e.g. HLoc's pairs-db-covis20.txt), PAIRS_QUERY (e.g.
# pairs-query-netvlad50.txt); default: covisibility from the NVM points (poses
# when it has none) and our VLAD retrieval. MATCHER=sceneglue|nn.
# Usage: scripts/pipeline_aachen.sh DATASET OUTPUTS
source "$(dirname "$0")/pipeline_common.sh"
DATASET="$1"; OUT="$2"; mkdir -p "$OUT"
IMAGES="$DATASET/images/images_upright"
NUM_COVIS="${NUM_COVIS:-20}"; NUM_LOC="${NUM_LOC:-50}"
N=8

step $N "features of all images"
"$SG" extract --images "$IMAGES" --max-keypoints "$MAX_KEYPOINTS" --out "$OUT/features.h5"
step $N "reference model from the NVM"
[ -d "$OUT/sfm_empty" ] || "$SG" convert nvm --nvm "$DATASET/3D-models/aachen_cvpr2018_db.nvm" \
  --intrinsics "$DATASET/3D-models/database_intrinsics.txt" --out "$OUT/sfm_empty"
step $N "database pairs"
db_pairs "$OUT/sfm_empty" "$OUT/pairs-db.txt" "$NUM_COVIS"
step $N "matching database pairs"
"$SG" match --pairs "$OUT/pairs-db.txt" --features "$OUT/features.h5" $(match_args) --out "$OUT/matches-db.h5"
step $N "triangulation with the reference poses"
[ -d "$OUT/sfm/model" ] || "$SG" triangulate --reference "$OUT/sfm_empty" --images "$IMAGES" --pairs "$OUT/pairs-db.txt" \
  --features "$OUT/features.h5" --matches "$OUT/matches-db.h5" --out "$OUT/sfm"
step $N "query pairs"
query_names "$DATASET"/queries/*_time_queries_with_intrinsics.txt > "$OUT/queries.txt"
awk 'NF { print $1 }' "$DATASET/3D-models/database_intrinsics.txt" > "$OUT/db.txt"
query_pairs "$OUT/features.h5" "$OUT/queries.txt" "$OUT/db.txt" "$OUT/pairs-query.txt" "$NUM_LOC"
step $N "matching query pairs"
"$SG" match --pairs "$OUT/pairs-query.txt" --features "$OUT/features.h5" $(match_args) --out "$OUT/matches-query.h5"
step $N "localization"
"$SG" localize --reference "$OUT/sfm/model" --queries "$DATASET/queries/*_time_queries_with_intrinsics.txt" \
  --pairs "$OUT/pairs-query.txt" --features "$OUT/features.h5" --matches "$OUT/matches-query.h5" \
  --threshold 12 --out "$OUT/Aachen_sift+${MATCHER}.txt"
echo "submission: $OUT/Aachen_sift+${MATCHER}.txt"
