#!/usr/bin/env bash
# Issue #47's real training pairs: each training scene reconstructed with the
# classic matcher (`sfm --matcher nn`, so labels do not inherit the learned
# model's mistakes), re-extracted as users match (2,048 RootSIFT at 1,024 px),
# the model's 3D points attached to those keypoints, and pairs sampled evenly
# over overlap bins down to the widest pairs that still share geometry.
#   scripts/make_real_pairs.sh OUT [SCENE ...]
# Scenes: fox sceaux camvid_0006R0 camvid_0016E5 camvid_Seq05VD (the training
# scenes, the default), monstree (never trained on: train --real-val-pairs) and
# fountain (never trained on: its pairs exist only for the label-quality report
# against the Strecha GT, in both the old and the new way). Every step skips outputs
# that exist, so a killed run resumes. Writes OUT/<scene>/pairs.safetensors
# (+ .json with the per-stratum label counts).
set -euo pipefail
cd "$(dirname "$0")/.."
SG="${SG:-build/apps/sceneglue}"
OUT="${1:?usage: $0 OUT [SCENE ...]}"
shift
SCENES=("$@")
[ ${#SCENES[@]} -gt 0 ] || SCENES=(fox sceaux camvid_0006R0 camvid_0016E5 camvid_Seq05VD)
SHARED="${SCENEGLUE_SHARED:-../shared}"
D="$SHARED/data"
[ -d "$D" ] || { echo "error: $D not found (../shared is needed)" >&2; exit 1; }
KEYPOINTS="${KEYPOINTS:-2048}"
MAX_PAIRS="${MAX_PAIRS:-400}"
# The reconstruction's extraction: 8,192 keypoints keep nn matching of fox's 1,225 pairs in minutes on 2 cores;
# its points only label (and give depths to) the user-sized extraction above.
SFM_FLAGS="${SFM_FLAGS:---max-keypoints 8192}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"

images_of() {
  case "$1" in
    fox) echo "$D/multiview/fox/images" ;;
    sceaux) echo "$D/multiview/sceaux_castle" ;;
    fountain) echo "$D/posed/strecha_fountain-P11/images" ;;
    monstree) echo "$D/multiview/monstree" ;;
    camvid_*)
      local seq="${1#camvid_}" dir="$OUT/images/$1"
      mkdir -p "$dir"
      for f in "$D"/train_images/camvid/*/"${seq}"_*; do
        ln -sf "$(cd "$(dirname "$f")" && pwd)/$(basename "$f")" "$dir/"
      done
      echo "$dir" ;;
    *) echo "error: unknown scene $1" >&2; exit 1 ;;
  esac
}

n=0
for s in "${SCENES[@]}"; do
  n=$((n + 1))
  S="$OUT/$s"
  IM="$(images_of "$s")"
  [ -d "$IM" ] || { echo "error: $IM not found" >&2; exit 1; }
  mkdir -p "$S"
  echo "[$n/${#SCENES[@]}] $s ($(ls "$IM" | wc -l) images)"
  pairs_from=()
  case "$s" in camvid_*) pairs_from=(--pairs-from sequential --num-matched 10) ;; esac
  camera_mode=single
  [ "$s" = monstree ] && camera_mode=per-image  # as its pseudo-GT in scripts/eval_real_scenes.sh
  if [ ! -f "$S/sfm/summary.json" ]; then
    # shellcheck disable=SC2086
    "$SG" sfm --images "$IM" --out "$S/sfm" --matcher nn --camera-mode "$camera_mode" "${pairs_from[@]}" $SFM_FLAGS \
      > "$S/sfm.log" 2>&1
  fi
  best=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["best_model"])' "$S/sfm/summary.json")
  [ -f "$S/features_user.h5" ] || "$SG" extract --images "$IM" --conf sift --max-keypoints "$KEYPOINTS" \
    --resize-max 1024 --out "$S/features_user.h5" > /dev/null
  gt=()
  [ "$s" = fountain ] && gt=(--gt-strecha "$D/posed/strecha_fountain-P11/gt_dense_cameras")
  [ -f "$S/pairs.safetensors" ] || "$SG" train-pairs --model "$best" --attach-features "$S/features_user.h5" \
    --images "$IM" --keypoints "$KEYPOINTS" --max-pairs "$MAX_PAIRS" "${gt[@]}" --out "$S/pairs.safetensors"
  if [ "$s" = fountain ] && [ ! -f "$S/pairs_old.safetensors" ]; then
    # The labels as rounds 9-17 made them: the model's own features, >= 30 shared points, spread in id order.
    # The model's points2D are the refined keypoints where sfm refined them.
    features="$S/sfm/features.h5"
    [ -f "$S/sfm/features_refined.h5" ] && features="$S/sfm/features_refined.h5"
    "$SG" train-pairs --model "$best" --features "$features" --images "$IM" --keypoints 512 --min-shared-points 30 \
      --sampling spread "${gt[@]}" --out "$S/pairs_old.safetensors"
  fi
done
