#!/usr/bin/env bash
# issue #12's planar real-image rows: hpatches_v_churchill and oxford_graf,
# SIFT at `extract`'s defaults, nn + ratio 0.8 once, then each SceneGlue
# weights file (at the threshold stored in it); one line per pair and a
# per-dataset summary (pairs solved = mean corner error < 5 px).
#   scripts/eval_homography_datasets.sh OUT WEIGHTS [WEIGHTS ...]
set -euo pipefail
cd "$(dirname "$0")/.."
SG="${SG:-build/apps/sceneglue}"
OUT="${1:?usage: $0 OUT WEIGHTS [WEIGHTS ...]}"; shift
[ $# -gt 0 ] || { echo "error: give at least one weights file" >&2; exit 1; }
S="${SCENEGLUE_SHARED:-../shared}/data/homography"
[ -d "$S" ] || { echo "error: $S not found (../shared is needed)" >&2; exit 1; }
mkdir -p "$OUT"
for DS in hpatches_v_churchill oxford_graf; do
  echo "== $DS"
  "$SG" eval homography-dataset --dataset "$S/$DS" --write-pairs "$OUT/$DS.pairs.txt" > /dev/null
  [ -f "$OUT/$DS.features.h5" ] || "$SG" extract --images "$S/$DS" --conf sift --out "$OUT/$DS.features.h5" > /dev/null
  "$SG" match --pairs "$OUT/$DS.pairs.txt" --features "$OUT/$DS.features.h5" --matcher nn --ratio 0.8 \
    --out "$OUT/$DS.nn.h5" > /dev/null
  echo "-- nn + ratio 0.8"
  "$SG" eval homography-dataset --dataset "$S/$DS" --features "$OUT/$DS.features.h5" --matches "$OUT/$DS.nn.h5"
  for w in "$@"; do
    tag=$(basename "$w" .safetensors)
    "$SG" match --pairs "$OUT/$DS.pairs.txt" --features "$OUT/$DS.features.h5" --matcher sceneglue --weights "$w" \
      --out "$OUT/$DS.$tag.h5" > /dev/null
    echo "-- $tag"
    "$SG" eval homography-dataset --dataset "$S/$DS" --features "$OUT/$DS.features.h5" --matches "$OUT/$DS.$tag.h5"
  done
done
