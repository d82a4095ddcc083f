#!/usr/bin/env bash
# Visibility-guided pruning (issue #15) of one SceneGlue weights file at several
# thresholds against dense, with one binary:
#   [1/4] validation pairs of the training run's split (choose T here, never on the rows below)
#   [2/4] broad held-out homography pairs (sun_hays80, 200, seed 42, 512 keypoints)
#   [3/4] fountain-P11 relative pose (55 pairs, 2,048 SIFT at 1,024 px, 3 RANSAC seeds)
#   [4/4] fountain-P11 `match` wall time with up to 4,096 SIFT per image
# Each row gives the share of keypoints pruned. Pause other processes for [4/4]'s times.
#   [SIGNAL=assignment|visibility] scripts/eval_pruning.sh OUT WEIGHTS SPLIT T [T ...]
set -euo pipefail
cd "$(dirname "$0")/.."
SG="${SG:-build/apps/sceneglue}"
OUT="${1:?usage: $0 OUT WEIGHTS SPLIT T [T ...]}"
W="${2:?usage: $0 OUT WEIGHTS SPLIT T [T ...]}"
SPLIT="${3:?usage: $0 OUT WEIGHTS SPLIT T [T ...]}"
shift 3
[ $# -gt 0 ] || { echo "error: give at least one pruning threshold" >&2; exit 1; }
SIGNAL="${SIGNAL:-assignment}"  # --prune-signal
SHARED="${SCENEGLUE_SHARED:-../shared}"
D="$SHARED/data/train_images/sun_hays80"
S="$SHARED/data/posed/strecha_fountain-P11"
for p in "$D" "$S" "$W" "$SPLIT"; do [ -e "$p" ] || { echo "error: $p not found" >&2; exit 1; }; done
mkdir -p "$OUT"
THRESHOLDS=(0 "$@")  # 0: dense

homography() {  # NAME ARGS...: one eval homography per threshold
  local name=$1; shift
  for t in "${THRESHOLDS[@]}"; do
    "$SG" eval homography "$@" --matcher sceneglue --weights "$W" --prune-visibility "$t" \
      --prune-signal "$SIGNAL" --out "$OUT/${name}_T$t.json" 2>/dev/null | grep -v "^visibility pruning" | sed "s/^/  T=$t: /"
  done
}

echo "[1/4] validation pairs ($SPLIT, 200, seed 7, 512 keypoints)"
homography validation --split "$SPLIT" --sampler broad --num-pairs 200 --seed 7
echo "[2/4] broad held-out homography pairs (sun_hays80, 200, seed 42, 512 keypoints)"
homography heldout --images "$D" --sampler broad --num-pairs 200 --seed 42

echo "[3/4] fountain-P11 relative pose (55 pairs, 2,048 SIFT at 1,024 px, 3 RANSAC seeds)"
[ -f "$OUT/gt_pairs.txt" ] || "$SG" eval relpose-pairs --gt-strecha "$S/gt_dense_cameras" --out "$OUT/gt_pairs.txt" >/dev/null
awk '{ print $1, $2 }' "$OUT/gt_pairs.txt" > "$OUT/pairs.txt"
for k in 2048 4096; do
  [ -f "$OUT/features$k.h5" ] || "$SG" extract --images "$S/images" --conf sift --max-keypoints $k --resize-max 1024 \
    --out "$OUT/features$k.h5" >/dev/null 2>&1
done
for t in "${THRESHOLDS[@]}"; do
  rm -f "$OUT/matches2048_T$t.h5"
  "$SG" match --pairs "$OUT/pairs.txt" --features "$OUT/features2048.h5" --matcher sceneglue --weights "$W" \
    --prune-visibility "$t" --prune-signal "$SIGNAL" --out "$OUT/matches2048_T$t.h5" 2>/dev/null > "$OUT/match2048_T$t.log"
  "$SG" eval relpose --pairs "$OUT/gt_pairs.txt" --features "$OUT/features2048.h5" --matches "$OUT/matches2048_T$t.h5" \
    --out "$OUT/relpose_T$t.json" 2>/dev/null | head -2 | tr '\n' ' ' | sed "s/^/  T=$t: /"; echo
  grep "^visibility pruning" "$OUT/match2048_T$t.log" | sed "s/^/        /" || true
done

echo "[4/4] fountain-P11 match wall time, up to 4,096 SIFT per image"
for t in "${THRESHOLDS[@]}"; do
  rm -f "$OUT/matches4096_T$t.h5"
  "$SG" match --pairs "$OUT/pairs.txt" --features "$OUT/features4096.h5" --matcher sceneglue --weights "$W" \
    --prune-visibility "$t" --prune-signal "$SIGNAL" --out "$OUT/matches4096_T$t.h5" 2>/dev/null > "$OUT/match4096_T$t.log"
  echo "  T=$t: $(grep '^done:' "$OUT/match4096_T$t.log")"
  grep "^visibility pruning" "$OUT/match4096_T$t.log" | sed "s/^/        /" || true
done
