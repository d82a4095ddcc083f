#!/usr/bin/env bash
# Several SceneGlue weights side by side, with one binary and one engine, on the
# issue #12 held-out sets: broad homography pairs (200, seed 42) and rendered 3D
# pairs (100, seed 42) from sun_hays80 at 512 keypoints, then fountain-P11
# relative pose (scripts/eval_relpose_fountain.sh). nn + ratio 0.8 once. Each
# weights file is used at the match threshold stored in it (set it with
# `sceneglue model-info --set-match-threshold`, chosen on validation pairs).
#   scripts/eval_heldout_models.sh OUT WEIGHTS [WEIGHTS ...]
set -euo pipefail
cd "$(dirname "$0")/.."
SG="${SG:-build/apps/sceneglue}"
OUT="${1:?usage: $0 OUT WEIGHTS [WEIGHTS ...]}"; shift
[ $# -gt 0 ] || { echo "error: give at least one weights file" >&2; exit 1; }
D="${SCENEGLUE_SHARED:-../shared}/data/train_images/sun_hays80"
[ -d "$D" ] || { echo "error: $D not found (../shared is needed)" >&2; exit 1; }
mkdir -p "$OUT"
echo "[1/3] broad held-out homography pairs (sun_hays80, 200, seed 42, 512 keypoints)"
"$SG" eval homography --images "$D" --sampler broad --num-pairs 200 --seed 42 --matcher nn --ratio 0.8 \
  --out "$OUT/heldout_nn_ratio.json" 2>/dev/null | tail -1 | sed 's/^/  nn+ratio: /'
for w in "$@"; do
  tag=$(basename "$w" .safetensors)
  "$SG" eval homography --images "$D" --sampler broad --num-pairs 200 --seed 42 --matcher sceneglue --weights "$w" \
    --out "$OUT/heldout_$tag.json" 2>/dev/null | tail -1 | sed "s/^/  $tag: /"
done
echo "[2/3] rendered 3D held-out pairs (100, seed 42, 512 keypoints)"
"$SG" eval homography --images "$D" --sampler broad --rendered --num-pairs 100 --seed 42 --matcher nn --ratio 0.8 \
  --out "$OUT/rendered_nn_ratio.json" 2>/dev/null | tail -1 | sed 's/^/  nn+ratio: /'
for w in "$@"; do
  tag=$(basename "$w" .safetensors)
  "$SG" eval homography --images "$D" --sampler broad --rendered --num-pairs 100 --seed 42 --matcher sceneglue \
    --weights "$w" --out "$OUT/rendered_$tag.json" 2>/dev/null | tail -1 | sed "s/^/  $tag: /"
done
echo "[3/3] fountain-P11 relative pose (55 pairs, 3 RANSAC seeds)"
bash scripts/eval_relpose_fountain.sh "$OUT/fountain" "$@" 2>/dev/null | grep -v "^\[\|relpose:\|pairs in\|extracted" || true
