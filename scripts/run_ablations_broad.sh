#!/bin/bash
# Issue #12's ablation table at one equal budget on the current data recipe
# (broad homographies + rendered 3D pairs, the shipped 128-d / 4-block
# architecture): every row trains the same number of steps from the same seed
# and differs in one switch only; then all rows are evaluated side by side with
# scripts/eval_heldout_models.sh (held-out broad homographies, held-out rendered
# 3D pairs, fountain-P11 relative pose). Rows:
#   full            baseline initialisation, 30% rendered 3D, visibility decoder on
#   random_init     --init random (everything else as full)
#   no_visibility   --no-visibility (no Visibility Transformer, no visibility loss)
#   planar_only     --rendered-share 0 (its own cache: same images, planar pairs only)
# plus `baseline_untrained` (the full row's starting point, 0 steps). Every
# model is evaluated at the trainer's match threshold (0.2). Resumable: a row
# with model.safetensors is not retrained; a killed row continues from its
# checkpoint (--resume).
#
#   scripts/run_ablations_broad.sh OUT_DIR
#
# Budget knobs (environment): STEPS (500), CACHE_PAIRS (800), KEYPOINTS (512),
# LR (1e-4), THREADS (1), SG (the sceneglue binary).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SG="${SG:-$ROOT/build/apps/sceneglue}"
[ -x "$SG" ] || { echo "error: $SG not found (run scripts/build.sh or set SG)" >&2; exit 1; }
[ $# -eq 1 ] || { echo "usage: $0 OUT_DIR" >&2; exit 2; }
OUT="$1"
D="${SCENEGLUE_SHARED:-$ROOT/../shared}/data/train_images"
[ -d "$D" ] || { echo "error: $D not found (../shared is needed)" >&2; exit 1; }
# sun_hays80 is the held-out folder: never trained on.
IMAGES=(--images "$D/bsds500" --images "$D/camvid" --images "$D/strecha_extra" --images "$D/urban100")

STEPS="${STEPS:-500}"
CACHE_PAIRS="${CACHE_PAIRS:-800}"
KEYPOINTS="${KEYPOINTS:-512}"
LR="${LR:-1e-4}"
THREADS="${THREADS:-1}"
mkdir -p "$OUT"

# name | extra train options
# (each option once: the CLI rejects an option given twice)
ROWS=(
  "full|--init baseline --rendered-share 0.3"
  "random_init|--init random --rendered-share 0.3"
  "no_visibility|--init baseline --rendered-share 0.3 --no-visibility"
  "planar_only|--init baseline --rendered-share 0"
)
COMMON=(--layers 4 --heads 4 --sinkhorn-iterations 20 --match-threshold 0.2 --sampler broad
        --keypoints "$KEYPOINTS" --cache-pairs "$CACHE_PAIRS" --val-pairs 100
        --batch-size 8 --lr "$LR" --warmup 50 --alpha 1 --precision bf16 --threads "$THREADS" --seed 1)

TOTAL=$(( ${#ROWS[@]} + 2 ))
i=0
for row in "${ROWS[@]}"; do
  i=$((i + 1))
  name="${row%%|*}"; extra="${row#*|}"
  dir="$OUT/$name"
  echo "[$i/$TOTAL] $name ${extra:+($extra)}"
  [ -f "$dir/model.safetensors" ] && { echo "  trained before, skipped"; continue; }
  mkdir -p "$dir"
  # Rows with the full row's data options share its pair cache (same signature).
  if [ "$name" != full ] && [ "$name" != planar_only ]; then
    for f in train_pairs.safetensors val_pairs.safetensors; do
      [ -f "$OUT/full/$f" ] && [ ! -f "$dir/$f" ] && ln "$OUT/full/$f" "$dir/$f"
    done
  fi
  resume=(); [ -f "$dir/checkpoint.safetensors" ] && resume=(--resume)
  start=$(date +%s)
  # shellcheck disable=SC2086
  "$SG" train "${IMAGES[@]}" --out "$dir" "${COMMON[@]}" --steps "$STEPS" --checkpoint-every 50 \
    --val-every "$STEPS" $extra "${resume[@]}" >> "$dir/train.log" 2>&1
  echo "  trained in $(( $(date +%s) - start )) s"
done

i=$((i + 1))
echo "[$i/$TOTAL] baseline_untrained (the full row's initialisation, 0 steps)"
if [ ! -f "$OUT/baseline_untrained/model.safetensors" ]; then
  mkdir -p "$OUT/baseline_untrained"
  for f in train_pairs.safetensors val_pairs.safetensors; do
    [ -f "$OUT/full/$f" ] && [ ! -f "$OUT/baseline_untrained/$f" ] && ln "$OUT/full/$f" "$OUT/baseline_untrained/$f"
  done
  "$SG" train "${IMAGES[@]}" --out "$OUT/baseline_untrained" "${COMMON[@]}" --init baseline --rendered-share 0.3 --steps 0 \
    > "$OUT/baseline_untrained/train.log" 2>&1
fi

i=$((i + 1))
echo "[$i/$TOTAL] evaluation side by side"
MODELS=()
for name in baseline_untrained full random_init no_visibility planar_only; do
  mkdir -p "$OUT/models"
  ln -f "$OUT/$name/model.safetensors" "$OUT/models/$name.safetensors"
  MODELS+=("$OUT/models/$name.safetensors")
done
SG="$SG" bash "$ROOT/scripts/eval_heldout_models.sh" "$OUT/eval" "${MODELS[@]}" | tee "$OUT/eval.log"
