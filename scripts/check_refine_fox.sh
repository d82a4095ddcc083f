#!/usr/bin/env bash
# Issue #27's held-out clause, the nearest proxy in ../shared: camera error of
# `sfm` (refinement on, the default) against `sfm --no-refine` on the same
# features and matches, on multiview/fox (50 phone photos around a figurine),
# against the cameras its transforms.json carries (COLMAP-computed by its
# authors: a reference, not GT; `convert nerf`, then `eval model`, which
# aligns by a similarity). One camera, VLAD retrieval pairs (10 per image).
#   scripts/check_refine_fox.sh OUT        (a second run into OUT reuses the
#   features, matches and models already there)
set -euo pipefail
cd "$(dirname "$0")/.."
SG=$(realpath "${SG:-build/apps/sceneglue}")
OUT=$(realpath -m "${1:?usage: $0 OUT}")
F=$(realpath "${SCENEGLUE_SHARED:-../shared}/data/multiview/fox")
[ -f "$F/transforms.json" ] || { echo "error: $F/transforms.json not found (../shared is needed)" >&2; exit 1; }
mkdir -p "$OUT"
"$SG" convert nerf --transforms "$F/transforms.json" --images "$F/images" --out "$OUT/reference" --format txt > /dev/null
COMMON=(--camera-mode single --pairs-from retrieval --num-matched 10 --no-report)
A="$OUT/sfm_no_refine" B="$OUT/sfm"
echo "[1/3] sfm --no-refine"
[ -f "$A/summary.json" ] || "$SG" sfm --images "$F/images" --out "$A" "${COMMON[@]}" --no-refine > "$OUT/sfm_no_refine.log" 2>&1
echo "[2/3] sfm (refinement on) on the same features and matches"
mkdir -p "$B"
for f in features.h5 features.h5.items pairs.txt matches.h5 matches.h5.items; do
  [ -e "$A/$f" ] && [ ! -e "$B/$f" ] && cp "$A/$f" "$B/$f"
done
[ -f "$B/summary.json" ] || "$SG" sfm --images "$F/images" --out "$B" "${COMMON[@]}" > "$OUT/sfm.log" 2>&1
echo "[3/3] camera errors against the reference"
for ws in "$A" "$B"; do
  model=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["best_model"])' "$ws/summary.json")
  echo "$(basename "$ws"): $("$SG" eval model --model "$model" --gt-model "$OUT/reference" |
    awk '/^registered/ { sub(/^registered /, ""); printf "%s; ", $0 } /error: median/ { printf "%s ", $0 }')"
done
