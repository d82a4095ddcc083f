#!/usr/bin/env bash
# Issue #26's fixed validation set of real scenes (docs/RESULTS.md, "Model
# choice on many real scenes"): relative pose of nn + ratio 0.8 and each
# SceneGlue weights file on
#   fountain       Strecha fountain-P11, the exact GT cameras, all 55 pairs;
#   monstree       multiview/monstree, pseudo-GT from our nn + ratio reconstruction;
#   camvid_0001TP  CamVid sequence 0001TP (124 frames), pseudo-GT likewise.
# Pseudo-GT: `sfm --matcher nn` at its defaults, then again with each image's
# camera as SIMPLE_PINHOLE at the first run's focal length (so the pair file
# can carry a plain K), pairs = every pair of registered images sharing a 3D
# point of that reconstruction (tracks through other views count, so a pair
# counts whether or not nn matched it directly; issue #47; before 2026-12-25
# each image's 5 most covisible images, narrow pairs only).
# Matching protocol = scripts/eval_relpose_fountain.sh: 2,048 RootSIFT at
# 1,024 px, essential matrix at 1 px, mean of 3 RANSAC seeds.
#   scripts/eval_real_scenes.sh OUT [WEIGHTS[:THRESHOLD] ...]
# Every step skips outputs that exist; WEIGHTS default to the shipped model.
# Prints one row per scene and method, the same per tercile of the GT
# rotation (and of the overlap where the pseudo-GT has points), and the mean /
# worst over the scenes, whole and widest tercile.
set -euo pipefail
cd "$(dirname "$0")/.."
SG="${SG:-build/apps/sceneglue}"
OUT="${1:?usage: $0 OUT [WEIGHTS[:THRESHOLD] ...]}"
shift
WEIGHTS=("$@")
[ ${#WEIGHTS[@]} -gt 0 ] || WEIGHTS=(models/sceneglue_sift_round15.safetensors)
SHARED="${SCENEGLUE_SHARED:-../shared}"
D="$SHARED/data"
[ -d "$D" ] || { echo "error: $D not found (../shared is needed)" >&2; exit 1; }
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
# The untrained baseline initialisation (train --steps 0: optimal transport on descriptor similarities) is
# always in the table, beside nn + ratio and the weights given (issue #47).
if [ ! -f "$OUT/init_steps0.safetensors" ]; then
  "$SG" train --images "$D/train_images/bsds500" --out "$OUT/init" --layers 4 --heads 4 --sinkhorn-iterations 20 \
    --match-threshold 0.2 --steps 0 > /dev/null
  mv "$OUT/init/model.safetensors" "$OUT/init_steps0.safetensors"
fi
WEIGHTS=("$OUT/init_steps0.safetensors" "${WEIGHTS[@]}")

# Image folders: CamVid's sequence 0001TP lies in train/ and test/; link its frames into one folder.
mkdir -p "$OUT/images/camvid_0001TP"
for f in "$D"/train_images/camvid/*/0001TP_*.jpg; do
  ln -sf "$(cd "$(dirname "$f")" && pwd)/$(basename "$f")" "$OUT/images/camvid_0001TP/"
done
declare -A IMAGES=([fountain]="$D/posed/strecha_fountain-P11/images" [monstree]="$D/multiview/monstree"
                   [camvid_0001TP]="$OUT/images/camvid_0001TP")
declare -A CAMERA_MODE=([monstree]=per-image [camvid_0001TP]=single)
SCENES=(${EVAL_SCENES:-fountain monstree camvid_0001TP})  # EVAL_SCENES="fountain monstree": a subset
# The validation set's pseudo-GT was made with sfm's extraction of that day (8,192 RootSIFT at OpenCV's
# contrast threshold 0.04); pinned so that later sfm defaults (issue #30) don't move the fixed set.
PSEUDO_GT_EXTRACTION="--max-keypoints 8192 --sift-contrast-threshold 0.04"

echo "[1/4] GT pairs (fountain: Strecha cameras; others: pseudo-GT reconstructions)"
for s in "${SCENES[@]}"; do
  S="$OUT/$s"
  mkdir -p "$S"
  [ -f "$S/gt_pairs.txt" ] && continue
  if [ "$s" = fountain ]; then
    "$SG" eval relpose-pairs --gt-strecha "$D/posed/strecha_fountain-P11/gt_dense_cameras" --out "$S/gt_pairs.txt"
    continue
  fi
  # Exhaustive pairs for CamVid too: sequential ones (10 neighbours) leave its mapper without an initial pair.
  "$SG" sfm --images "${IMAGES[$s]}" --out "$S/sfm_nn" --matcher nn --camera-mode "${CAMERA_MODE[$s]}" $PSEUDO_GT_EXTRACTION \
    > "$S/sfm_nn.log" 2>&1
  best=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["best_model"])' "$S/sfm_nn/summary.json")
  colmap model_converter --input_path "$best" --output_path "$best" --output_type TXT > /dev/null
  # name SIMPLE_PINHOLE W H f cx cy from each registered image's camera (COLMAP pixel convention).
  awk 'FNR == NR { if ($0 !~ /^#/ && NF >= 7) { w[$1] = $3; h[$1] = $4; f[$1] = $5; cx[$1] = $6; cy[$1] = $7 } next }
       $0 !~ /^#/ && NF == 10 { c = $9; print $10, "SIMPLE_PINHOLE", w[c], h[c], f[c], cx[c], cy[c] }' \
    "$best/cameras.txt" "$best/images.txt" > "$S/intrinsics_pinhole.txt"
  # The registered images only, each with its own pinhole camera.
  mkdir -p "$S/images_registered"
  awk '{ print $1 }' "$S/intrinsics_pinhole.txt" | while read -r name; do
    ln -sf "$(cd "${IMAGES[$s]}" && pwd)/$name" "$S/images_registered/$name"
  done
  "$SG" sfm --images "$S/images_registered" --out "$S/sfm_nn_pinhole" --matcher nn --camera-mode per-image $PSEUDO_GT_EXTRACTION \
    --intrinsics "$S/intrinsics_pinhole.txt" > "$S/sfm_nn_pinhole.log" 2>&1
  best=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["best_model"])' "$S/sfm_nn_pinhole/summary.json")
  ln -sfn "$best" "$S/pseudo_gt_model"
  "$SG" eval relpose-pairs --gt-model "$best" --min-shared-points 1 --out "$S/gt_pairs.txt"
  tail -n 1 "$S/sfm_nn_pinhole.log"
done

echo "[2/4] features (SIFT, 2048 keypoints, 1024 px)"
for s in "${SCENES[@]}"; do
  S="$OUT/$s"
  awk '{ print $1, $2 }' "$S/gt_pairs.txt" > "$S/pairs.txt"
  [ -f "$S/features.h5" ] || "$SG" extract --images "${IMAGES[$s]}" --conf sift --max-keypoints 2048 \
    --resize-max 1024 --out "$S/features.h5" > /dev/null
done

echo "[3/4] matches"
tag_of() { local w="${1%%:*}" t="${1#*:}"; [ "$t" = "$1" ] && t=""; echo "$(basename "$w" .safetensors)${t:+_t$t}"; }
for s in "${SCENES[@]}"; do
  S="$OUT/$s"
  [ -f "$S/matches_nn_ratio.h5" ] || "$SG" match --pairs "$S/pairs.txt" --features "$S/features.h5" --matcher nn \
    --ratio 0.8 --out "$S/matches_nn_ratio.h5" > /dev/null
  for wt in "${WEIGHTS[@]}"; do
    w="${wt%%:*}" t="${wt#*:}"
    [ "$t" = "$wt" ] && t=""
    tag=$(tag_of "$wt")
    [ -f "$S/matches_$tag.h5" ] || "$SG" match --pairs "$S/pairs.txt" --features "$S/features.h5" \
      --matcher sceneglue --weights "$w" ${t:+--match-threshold "$t"} --out "$S/matches_$tag.h5" > /dev/null
  done
done

echo "[4/4] relative pose (3 RANSAC seeds)"
TAGS=(nn_ratio)
for wt in "${WEIGHTS[@]}"; do TAGS+=("$(tag_of "$wt")"); done
for s in "${SCENES[@]}"; do
  S="$OUT/$s"
  for tag in "${TAGS[@]}"; do
    overlap=()
    [ -e "$S/pseudo_gt_model" ] && overlap=(--overlap-model "$S/pseudo_gt_model")
    [ -f "$S/relpose_$tag.json" ] || "$SG" eval relpose --pairs "$S/gt_pairs.txt" --features "$S/features.h5" \
      --matches "$S/matches_$tag.h5" "${overlap[@]}" --out "$S/relpose_$tag.json" > /dev/null
  done
done
python3 - "$OUT" "${SCENES[@]}" -- "${TAGS[@]}" <<'EOF'
import json, sys
out = sys.argv[1]
split = sys.argv.index("--")
scenes, tags = sys.argv[2:split], sys.argv[split + 1:]
def fmt(v, w=6, sign=False):
    return f"{'n/a':>{w}s}" if v is None else (f"{v:+{w}.2f}" if sign else f"{v:{w}.2f}")
rows, widest = {}, {}
print(f"{'scene':15s} {'method':40s} {'stratum':16s} {'pairs':>5s} {'AUC@5':>6s} {'AUC@10':>6s} {'AUC@20':>6s} "
      f"{'prec%':>6s} {'match':>6s} {'dAUC10':>7s}")
for s in scenes:
    base = {}
    for t in tags:
        r = json.load(open(f"{out}/{s}/relpose_{t}.json"))
        entries = [("all", len(r["per_pair"]), r["auc"], r["precision"], r["matches_per_pair"])]
        for st in r.get("strata", []):
            label = ("rot " if st["quantity"] == "rotation_deg" else "ovl ") + st["name"].replace(" third", "")
            entries.append((label, st["pairs"], st["auc"], st["precision"], st["matches_per_pair"]))
        for label, n, auc, prec, matches in entries:
            a = None if auc is None else [100 * x for x in auc]  # at auc_thresholds_deg 5, 10, 20
            if t == tags[0]:
                base[label] = a[1] if a else None
            d = None if a is None or base.get(label) is None else a[1] - base[label]
            if label == "all":
                rows.setdefault(t, []).append(d)
            if label == "rot widest":
                widest.setdefault(t, []).append(d)
            print(f"{s:15s} {t:40s} {label:16s} {n:5d} {fmt(a and a[0])} {fmt(a and a[1])} {fmt(a and a[2])} "
                  f"{100 * prec:6.2f} {matches:6.1f} {fmt(d, 7, True)}")
    print()
for t in tags[1:]:
    d = [x for x in rows[t] if x is not None]
    w = [x for x in widest.get(t, []) if x is not None]
    print(f"{t:40s} mean dAUC@10 {sum(d) / len(d):+6.2f}, worst {min(d):+6.2f}; widest rotation tercile: "
          + (f"mean {sum(w) / len(w):+6.2f}, worst {min(w):+6.2f}" if w else "n/a"))
EOF
