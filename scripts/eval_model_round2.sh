#!/usr/bin/env bash
# The issue #12 evaluation of SceneGlue weights against nn + ratio 0.8:
#  1. match threshold chosen on validation pairs (the trainer's split.txt, seed 7, broad sampler);
#  2. broad homography pairs from the held-out folder sun_hays80 (200 pairs, seed 42, 512 keypoints);
#     2b. rendered 3D pairs textured with the same held-out photos (100 pairs, seed 42, 512 keypoints);
#  3. fountain-P11 relative pose (scripts/eval_relpose_fountain.sh);
#  4. v_churchill and graf (GT homographies, 4,096 keypoints).
#   scripts/eval_model_round2.sh OUT WEIGHTS SPLIT [THRESHOLD]   (THRESHOLD skips step 1)
set -euo pipefail
cd "$(dirname "$0")/.."
SG="${SG:-build/apps/sceneglue}"
OUT="${1:?usage: $0 OUT WEIGHTS SPLIT [THRESHOLD]}"; W="${2:?}"; SPLIT="${3:?}"; T="${4:-}"
D="${SCENEGLUE_SHARED:-../shared}/data"
mkdir -p "$OUT"
tag=$(basename "$W" .safetensors)
if [ -z "$T" ]; then
  echo "[1/4] threshold on validation pairs"
  best=0
  for t in 0.1 0.2 0.3 0.4 0.5; do
    f1=$("$SG" eval homography --split "$SPLIT" --sampler broad --num-pairs 100 --seed 7 --matcher sceneglue \
      --weights "$W" --match-threshold "$t" --out "$OUT/val_$t.json" 2>/dev/null | sed -n 's/.*F1 \([0-9.]*\)%.*/\1/p')
    echo "  threshold $t: F1 $f1"
    if awk "BEGIN { exit !($f1 > $best) }"; then best=$f1; T=$t; fi
  done
  echo "  chosen: $T"
fi
echo "[2/4] broad held-out pairs (sun_hays80)"
"$SG" eval homography --images "$D/train_images/sun_hays80" --sampler broad --num-pairs 200 --seed 42 --matcher nn \
  --out "$OUT/heldout_nn.json" 2>/dev/null | tail -1
"$SG" eval homography --images "$D/train_images/sun_hays80" --sampler broad --num-pairs 200 --seed 42 --matcher sceneglue \
  --weights "$W" --match-threshold "$T" --out "$OUT/heldout_$tag.json" 2>/dev/null | tail -1
echo "[2b/4] rendered 3D held-out pairs (sun_hays80 textures; occlusions, wide baselines)"
"$SG" eval homography --images "$D/train_images/sun_hays80" --sampler broad --rendered --num-pairs 100 --seed 42 \
  --matcher nn --out "$OUT/rendered_nn.json" 2>/dev/null | tail -1
"$SG" eval homography --images "$D/train_images/sun_hays80" --sampler broad --rendered --num-pairs 100 --seed 42 \
  --matcher sceneglue --weights "$W" --match-threshold "$T" --out "$OUT/rendered_$tag.json" 2>/dev/null | tail -1
echo "[3/4] fountain-P11 relative pose"
cp "$W" "$OUT/$tag.safetensors"
"$SG" model-info --weights "$W" --set-match-threshold "$T" --out "$OUT/${tag}_t.safetensors" > /dev/null
bash scripts/eval_relpose_fountain.sh runs/fountain "$OUT/${tag}_t.safetensors" 2>/dev/null | grep -E "^(nn\+ratio|${tag}_t): relative|precision"
echo "[4/4] v_churchill and graf"
for ds in hpatches_v_churchill oxford_graf; do
  S="$D/homography/$ds"
  [ -f "$OUT/$ds.pairs.txt" ] || "$SG" eval homography-dataset --dataset "$S" --write-pairs "$OUT/$ds.pairs.txt" > /dev/null
  "$SG" extract --images "$S" --conf sift --out "$OUT/$ds.features.h5" > /dev/null
  "$SG" match --pairs "$OUT/$ds.pairs.txt" --features "$OUT/$ds.features.h5" --matcher nn --ratio 0.8 \
    --out "$OUT/$ds.nn.h5" > /dev/null
  "$SG" match --pairs "$OUT/$ds.pairs.txt" --features "$OUT/$ds.features.h5" --matcher sceneglue \
    --weights "$OUT/${tag}_t.safetensors" --out "$OUT/$ds.$tag.h5" > /dev/null
  for m in nn "$tag"; do
    echo "  $ds $m:"
    "$SG" eval homography-dataset --dataset "$S" --features "$OUT/$ds.features.h5" --matches "$OUT/$ds.$m.h5" | sed 's/^/    /'
  done
done
