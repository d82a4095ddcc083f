#!/usr/bin/env bash
# Issue #30's "no accuracy lost" check of an engine change: the same weights
# through two `sceneglue` binaries (before / after), on the rows the issue names:
#   [1/3] broad held-out homography pairs (sun_hays80, 200, seed 42, 512 keypoints): F1
#   [2/3] fountain-P11 relative pose (55 pairs, 2,048 SIFT at 1,024 px, 3 and 20 RANSAC seeds): AUC@5/10/20
#   [3/3] the fountain-P11 matches of the two binaries, keypoint by keypoint, and each against
#         the reference engine of the new binary (the fast == reference clause)
#   scripts/check_engine_accuracy.sh OUT BEFORE_SCENEGLUE [AFTER_SCENEGLUE] [WEIGHTS]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:?usage: $0 OUT BEFORE_SCENEGLUE [AFTER_SCENEGLUE] [WEIGHTS]}"
BEFORE="${2:?usage: $0 OUT BEFORE_SCENEGLUE [AFTER_SCENEGLUE] [WEIGHTS]}"
AFTER="${3:-build/apps/sceneglue}"
W="${4:-models/sceneglue_sift_round15.safetensors}"
SHARED="${SCENEGLUE_SHARED:-../shared}"
D="$SHARED/data/train_images/sun_hays80"
S="$SHARED/data/posed/strecha_fountain-P11"
for p in "$D" "$S" "$W" "$BEFORE" "$AFTER"; do [ -e "$p" ] || { echo "error: $p not found" >&2; exit 1; }; done
mkdir -p "$OUT"
echo "cpu: $(lscpu | sed -n 's/^Model name: *//p' | head -1)"

echo "[1/3] sun_hays80 homography (200 pairs, seed 42, 512 keypoints)"
for tag in before after; do
  sg=$BEFORE; [ $tag = after ] && sg=$AFTER
  "$sg" eval homography --images "$D" --sampler broad --num-pairs 200 --seed 42 --matcher sceneglue --weights "$W" \
    --out "$OUT/homography_$tag.json" 2>/dev/null | sed "s/^/  $tag: /"
done

echo "[2/3] fountain-P11 relative pose (55 pairs, 2,048 SIFT at 1,024 px, 3 and 20 RANSAC seeds)"
[ -f "$OUT/gt_pairs.txt" ] || "$AFTER" eval relpose-pairs --gt-strecha "$S/gt_dense_cameras" --out "$OUT/gt_pairs.txt" >/dev/null
awk '{ print $1, $2 }' "$OUT/gt_pairs.txt" > "$OUT/pairs.txt"
[ -f "$OUT/features.h5" ] || "$AFTER" extract --images "$S/images" --conf sift --max-keypoints 2048 --resize-max 1024 \
  --out "$OUT/features.h5" >/dev/null 2>&1
match() {  # TAG SCENEGLUE ENGINE
  rm -f "$OUT/matches_$1.h5"
  "$2" match --pairs "$OUT/pairs.txt" --features "$OUT/features.h5" --matcher sceneglue --weights "$W" --engine "$3" \
    --out "$OUT/matches_$1.h5" >/dev/null 2>&1
}
match before "$BEFORE" fast
match after "$AFTER" fast
match reference "$AFTER" reference
# 3 seeds is the standard row; 20 seeds average out the RANSAC noise that moves AUC@10 by ~0.7 between
# match sets that agree on 99.9% of keypoints (measured, docs/BENCHMARKS.md).
for seeds in 3 20; do
  for tag in before after reference; do
    "$AFTER" eval relpose --pairs "$OUT/gt_pairs.txt" --features "$OUT/features.h5" --matches "$OUT/matches_$tag.h5" \
      --seeds $seeds --out "$OUT/relpose_${tag}_$seeds.json" 2>/dev/null | head -2 | tr '\n' ' ' | sed "s/^/  $tag: /"
    echo
  done
done

echo "[3/3] fountain-P11 matches compared"
PY=/usr/bin/python3
echo "  after vs before:    $($PY scripts/compare_matches.py "$OUT/matches_after.h5" "$OUT/matches_before.h5")"
echo "  after vs reference: $($PY scripts/compare_matches.py "$OUT/matches_after.h5" "$OUT/matches_reference.h5")"
echo "  before vs reference: $($PY scripts/compare_matches.py "$OUT/matches_before.h5" "$OUT/matches_reference.h5")"
