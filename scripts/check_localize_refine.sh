#!/usr/bin/env bash
# Issue #27's localization gate, one run: the leave-one-out protocol of
# docs/RESULTS.md on fountain-P11 (Strecha's GT cameras, known K, one camera,
# intrinsics fixed), with `sfm`'s other options at their defaults. Each image
# in turn is the query: the model is rebuilt without the query's pairs (the
# full run's features and matches reused), the query is localized against it
# with its pairs to all other images, once as extracted and once with
# `localize --refine`, and `eval localization` moves both poses into the GT
# frame by the similarity that aligns the leave-one-out model to the GT.
#   scripts/check_localize_refine.sh OUT        (EXTRA_SFM passes sfm options,
#   EXTRA_REFINE options of `localize --refine`, e.g. "--window-sigma 0.75";
#   REFINE_MODEL=1 builds every model with `sfm --refine` and refines the
#   queries against the refined reference keypoints: the refined pipeline end
#   to end, to compare with a default run's unrefined column)
# Prints one line per query (position / rotation error, unrefined and refined)
# and the medians; OUT/summary.tsv holds the rows.
set -euo pipefail
cd "$(dirname "$0")/.."
SG=$(realpath "${SG:-build/apps/sceneglue}")
OUT=$(realpath -m "${1:?usage: $0 OUT}")
S=$(realpath "${SCENEGLUE_SHARED:-../shared}/data/posed/strecha_fountain-P11")
IMG="$S/images" GT_CAMERAS="$S/gt_dense_cameras"
EXTRA_SFM=${EXTRA_SFM:-}
read -r -a EXTRA_REFINE <<< "${EXTRA_REFINE:-}"
REFINE_MODEL=${REFINE_MODEL:-0}
mkdir -p "$OUT/loo"

# The GT model (`convert strecha`, the one place that reads Strecha's K) as text; its cameras are the fixed intrinsics.
[ -f "$OUT/gt/cameras.txt" ] || "$SG" convert strecha --cameras "$GT_CAMERAS" --out "$OUT/gt" --format txt > /dev/null
INTRINSICS="$OUT/intrinsics.txt"
awk 'FNR == NR { if ($0 !~ /^#/ && NF >= 8) camera[$1] = $2 " " $3 " " $4 " " $5 " " $6 " " $7 " " $8; next }
     $0 !~ /^#/ && NF == 10 { print $10, camera[$9] }' "$OUT/gt/cameras.txt" "$OUT/gt/images.txt" > "$INTRINSICS"
SFM_OPTIONS="--camera-mode single --intrinsics $INTRINSICS --fixed-intrinsics --no-report $EXTRA_SFM"
if [ "$REFINE_MODEL" = 1 ]; then SFM_OPTIONS="$SFM_OPTIONS --refine"; else SFM_OPTIONS="$SFM_OPTIONS --no-refine"; fi
best_model() { python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["best_model"])' "$1/summary.json"; }
# "position_m rotation_deg" of one query's pose file against the GT, aligned by model $2.
errors() {
  "$SG" eval localization --poses "$1" --gt-model "$OUT/gt" --align-model "$2" |
    awk '$2 == "position" && $4 == "rotation" { print $3, $5; found = 1 } END { if (!found) print "nan nan" }'
}

echo "[1/3] full reconstruction (features and matches for every pair)"
# shellcheck disable=SC2086 # SFM_OPTIONS is a list of options
"$SG" sfm --images "$IMG" --out "$OUT/full" $SFM_OPTIONS > "$OUT/full.log" 2>&1 || { echo "sfm failed: $OUT/full.log"; exit 1; }
tail -n 1 "$OUT/full.log"

echo "[2/3] leave-one-out models, localize, localize --refine"
printf 'query\tposition_m\trotation_deg\trefined_position_m\trefined_rotation_deg\trefine_s\n' > "$OUT/summary.tsv"
for image in "$IMG"/*.jpg; do
  q=$(basename "$image")
  d="$OUT/loo/$q" && mkdir -p "$d"
  ln -f "$OUT/full/features.h5" "$OUT/full/features.h5.items" "$OUT/full/matches.h5" "$OUT/full/matches.h5.items" "$d/" 2>/dev/null ||
    cp "$OUT/full/features.h5"* "$OUT/full/matches.h5"* "$d/"
  grep -v -F "$q" "$OUT/full/pairs.txt" > "$d/pairs_reference.txt"
  grep -F "$q" "$OUT/full/pairs.txt" | awk -v q="$q" '{ print q, ($1 == q ? $2 : $1) }' > "$d/pairs_query.txt"
  grep -F "$q " "$INTRINSICS" > "$d/query.txt"
  # shellcheck disable=SC2086
  "$SG" sfm --images "$IMG" --out "$d/sfm" --pairs "$d/pairs_reference.txt" $SFM_OPTIONS > "$d/sfm.log" 2>&1 ||
    { echo "$q: sfm failed ($d/sfm.log)"; continue; }
  model=$(best_model "$d/sfm")
  common=(--reference "$model" --queries "$d/query.txt" --pairs "$d/pairs_query.txt" --features "$d/features.h5"
          --matches "$d/matches.h5" --names full)
  "$SG" localize "${common[@]}" --out "$d/pose.txt" > "$d/localize.log" 2>&1
  t0=$(date +%s.%N)
  references=()
  [ "$REFINE_MODEL" = 1 ] && references=(--features-ref "$d/sfm/features_refined.h5")
  "$SG" localize "${common[@]}" --refine "${references[@]}" "${EXTRA_REFINE[@]}" --images "$IMG" --out "$d/pose_refined.txt" > "$d/localize_refined.log" 2>&1
  t_refine=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  read -r p r < <(errors "$d/pose.txt" "$model")
  read -r pr rr < <(errors "$d/pose_refined.txt" "$model")
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$q" "$p" "$r" "$pr" "$rr" "$t_refine" | tee -a "$OUT/summary.tsv"
done

echo "[3/3] medians"
python3 - "$OUT/summary.tsv" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
p = [float(r["position_m"]) for r in rows]
pr = [float(r["refined_position_m"]) for r in rows]
worse = max(b - a for a, b in zip(p, pr))
print(f"{len(rows)} queries: median position error {statistics.median(p) * 1000:.2f} mm unrefined, "
      f"{statistics.median(pr) * 1000:.2f} mm refined; largest increase of one query {worse * 1000:+.2f} mm; "
      f"median rotation {statistics.median(float(r['rotation_deg']) for r in rows):.3f} / "
      f"{statistics.median(float(r['refined_rotation_deg']) for r in rows):.3f} deg")
EOF
