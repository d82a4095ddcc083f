#!/usr/bin/env bash
# The standard relative-pose row of docs/RESULTS.md: Strecha fountain-P11, all
# 55 pairs with the exact GT cameras, 2,048 RootSIFT keypoints at 1,024 px,
# nn + ratio 0.8 and SceneGlue, mean of 3 RANSAC seeds (`sceneglue eval relpose`).
#   scripts/eval_relpose_fountain.sh OUT [WEIGHTS ...]
# Every step skips outputs that exist; WEIGHTS default to the shipped model.
set -euo pipefail
cd "$(dirname "$0")/.."
SG="${SG:-build/apps/sceneglue}"
OUT="${1:?usage: $0 OUT [WEIGHTS ...]}"
shift
WEIGHTS=("$@")
[ ${#WEIGHTS[@]} -gt 0 ] || WEIGHTS=(models/sceneglue_sift_round15.safetensors)
S="${SCENEGLUE_SHARED:-../shared}/data/posed/strecha_fountain-P11"
[ -d "$S" ] || { echo "error: $S not found (../shared is needed)" >&2; exit 1; }
mkdir -p "$OUT"

echo "[1/4] GT pairs and image pairs"
[ -f "$OUT/gt_pairs.txt" ] || "$SG" eval relpose-pairs --gt-strecha "$S/gt_dense_cameras" --out "$OUT/gt_pairs.txt"
awk '{ print $1, $2 }' "$OUT/gt_pairs.txt" > "$OUT/pairs.txt"
echo "[2/4] features (SIFT, 2048 keypoints, 1024 px)"
"$SG" extract --images "$S/images" --conf sift --max-keypoints 2048 --resize-max 1024 --out "$OUT/features.h5"
echo "[3/4] matches"
"$SG" match --pairs "$OUT/pairs.txt" --features "$OUT/features.h5" --matcher nn --ratio 0.8 --out "$OUT/matches_nn_ratio.h5"
for w in "${WEIGHTS[@]}"; do
  tag=$(basename "$w" .safetensors)
  "$SG" match --pairs "$OUT/pairs.txt" --features "$OUT/features.h5" --matcher sceneglue --weights "$w" \
    --out "$OUT/matches_$tag.h5"
done
echo "[4/4] relative pose (3 RANSAC seeds)"
"$SG" eval relpose --pairs "$OUT/gt_pairs.txt" --features "$OUT/features.h5" --matches "$OUT/matches_nn_ratio.h5" \
  --out "$OUT/relpose_nn_ratio.json" | sed 's/^/nn+ratio: /'
for w in "${WEIGHTS[@]}"; do
  tag=$(basename "$w" .safetensors)
  "$SG" eval relpose --pairs "$OUT/gt_pairs.txt" --features "$OUT/features.h5" --matches "$OUT/matches_$tag.h5" \
    --out "$OUT/relpose_$tag.json" | sed "s/^/$tag: /"
done
