#!/usr/bin/env bash
# Issue #47's long run, in one place so that every session starts or resumes it
# identically: round 15 (the default) fine-tuned on half generated pairs
# (broad homographies + 30% rendered boxes) and half the wide-baseline real
# pairs of scripts/make_real_pairs.sh, at the users' keypoint counts (2,048
# keypoints per view, budgets 512 / 1,024 / 2,048 per step), weights averaged,
# a snapshot every 500 steps for the learning curve (docs/TRAINING.md).
# Ignored keypoints of the real pairs carry no loss (--real-ignored-weight 0):
# the first run (RUN runs/r4, weight 0.5, stopped at step 1,524) grew more
# conservative and worse on the validation every 500 steps (docs/TRAINING.md).
# Batch 4: at batch 8 the first 2,048-keypoint steps beside the caches passed
# the 24 GiB of the 2-core machines (killed by the kernel, 2026-12-25).
#   scripts/train_round4.sh RUN PAIRS [--stop-after N]
# PAIRS = scripts/make_real_pairs.sh's OUT (with monstree for the real
# validation signal). Resumes from RUN's checkpoint when there is one; pause it
# with kill -STOP / -CONT around builds and timings, stop it with kill -TERM
# (it checkpoints first).
set -euo pipefail
cd "$(dirname "$0")/.."
SG="${SG:-build/apps/sceneglue}"
RUN="${1:?usage: $0 RUN PAIRS [--stop-after N]}"
PAIRS="${2:?usage: $0 RUN PAIRS [--stop-after N]}"
shift 2
D="${SCENEGLUE_SHARED:-../shared}/data/train_images"
[ -d "$D" ] || { echo "error: $D not found (../shared is needed)" >&2; exit 1; }
real=()
# CamVid Seq05VD is left out: its nn reconstruction finds no initial pair at 8,192 or 16,000 keypoints with
# the 2026-12-25 sfm defaults (docs/TRAINING.md); its frames still feed the generated pairs.
for s in fox sceaux camvid_0006R0 camvid_0016E5; do
  [ -f "$PAIRS/$s/pairs.safetensors" ] || { echo "error: $PAIRS/$s/pairs.safetensors missing (scripts/make_real_pairs.sh)" >&2; exit 1; }
  real+=("$PAIRS/$s/pairs.safetensors")
done
[ -f "$PAIRS/monstree/pairs.safetensors" ] || { echo "error: $PAIRS/monstree/pairs.safetensors missing (scripts/make_real_pairs.sh $PAIRS monstree)" >&2; exit 1; }
resume=()
[ -f "$RUN/checkpoint.json" ] && resume=(--resume)
mkdir -p "$RUN"
exec "$SG" train --images "$D/bsds500" --images "$D/urban100" --images "$D/strecha_extra" \
  --images "$PAIRS/images/camvid_0006R0" --images "$PAIRS/images/camvid_0016E5" --images "$PAIRS/images/camvid_Seq05VD" \
  --out "$RUN" --pair-cache-dir "$RUN/../pair_cache" --layers 4 --heads 4 --sinkhorn-iterations 20 \
  --match-threshold 0.2 --sampler broad --rendered-share 0.3 --keypoints 2048 --keypoint-budgets 512,1024,2048 \
  --cache-pairs 1500 --val-pairs 100 --real-pairs "$(IFS=,; echo "${real[*]}")" --real-share 0.5 \
  --real-val-pairs "$PAIRS/monstree/pairs.safetensors" --real-ignored-weight 0 \
  --steps 10000 --batch-size 4 --lr 5e-5 --warmup 200 --alpha 1 --checkpoint-every 100 --val-every 500 \
  --snapshot-every 500 --ema-decay 0.999 --precision bf16 --seed 47 --threads 2 \
  --init-weights models/sceneglue_sift_round15.safetensors "${resume[@]}" "$@"
