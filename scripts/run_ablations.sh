#!/bin/bash
# The paper's ablation table on our data, at one reduced and equal budget:
# every row trains from scratch with the same width, depth, steps, seed and
# pairs (one shared pair cache; the multi-scale row has its own cache of the
# same pairs described at 4 scales), then is evaluated on the same held-out
# pairs as `nn`. Resumable: finished rows (eval.json present) are skipped.
#
#   scripts/run_ablations.sh OUT_DIR [IMAGE_FOLDER ...]
#
# Budget knobs (environment): LAYERS, STEPS, CACHE_PAIRS, KEYPOINTS, EVAL_PAIRS.
set -euo pipefail

SG="${SG:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/build/apps/sceneglue}"
[ -x "$SG" ] || { echo "error: $SG not found (run scripts/build.sh or set SG)" >&2; exit 1; }
[ $# -ge 1 ] || { echo "usage: $0 OUT_DIR [IMAGE_FOLDER ...]" >&2; exit 2; }
OUT="$1"; shift
if [ $# -eq 0 ]; then
  D="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/shared/data/train_images"
  [ -d "$D" ] || { echo "error: no image folders given and $D is missing" >&2; exit 1; }
  set -- "$D/bsds500" "$D/camvid" "$D/strecha_extra" "$D/sun_hays80" "$D/urban100"
fi
IMAGES=()
for dir in "$@"; do IMAGES+=(--images "$dir"); done

LAYERS="${LAYERS:-2}"
STEPS="${STEPS:-500}"
CACHE_PAIRS="${CACHE_PAIRS:-1000}"
KEYPOINTS="${KEYPOINTS:-512}"
EVAL_PAIRS="${EVAL_PAIRS:-150}"
mkdir -p "$OUT"

# name | extra train options
ROWS=(
  "full|"
  "serial_attention|--attention serial"
  "mlp_position_encoder|--position-encoder mlp"
  "multi_scale|--multi-scale"
  "no_visibility|--no-visibility"
  "alpha_0|--alpha 0"
  "alpha_1|--alpha 1"
)

TOTAL=$(( ${#ROWS[@]} + 1 ))
i=0
for row in "${ROWS[@]}"; do
  i=$((i + 1))
  name="${row%%|*}"; extra="${row#*|}"
  dir="$OUT/$name"
  echo "[$i/$TOTAL] $name ${extra:+($extra)}"
  [ -f "$dir/eval.json" ] && { echo "  done before, skipped"; continue; }
  mkdir -p "$dir"
  # Share the single-scale pair cache of the first row (same signature).
  if [ "$name" != full ] && [ "$name" != multi_scale ]; then
    for f in train_pairs.safetensors val_pairs.safetensors; do
      [ -f "$OUT/full/$f" ] && [ ! -f "$dir/$f" ] && ln "$OUT/full/$f" "$dir/$f"
    done
  fi
  start=$(date +%s)
  # shellcheck disable=SC2086
  "$SG" train "${IMAGES[@]}" --out "$dir" --layers "$LAYERS" --heads 4 --keypoints "$KEYPOINTS" \
    --cache-pairs "$CACHE_PAIRS" --val-pairs 100 --steps "$STEPS" --batch-size 8 --lr 2e-4 --warmup 50 \
    --checkpoint-every "$STEPS" --val-every "$STEPS" --precision bf16 --seed 1 $extra > "$dir/train.log" 2>&1
  echo "  trained in $(( $(date +%s) - start )) s"
  "$SG" eval homography --split "$dir/split.txt" --num-pairs "$EVAL_PAIRS" --seed 42 --max-keypoints "$KEYPOINTS" \
    --matcher sceneglue --weights "$dir/model.safetensors" --out "$dir/eval.json.tmp" 2>/dev/null | tail -1
  mv "$dir/eval.json.tmp" "$dir/eval.json"
done

echo "[$TOTAL/$TOTAL] nn baseline (mutual + ratio 0.8)"
if [ ! -f "$OUT/nn.json" ]; then
  "$SG" eval homography --split "$OUT/full/split.txt" --num-pairs "$EVAL_PAIRS" --seed 42 --max-keypoints "$KEYPOINTS" \
    --matcher nn --ratio 0.8 --out "$OUT/nn.json.tmp" 2>/dev/null | tail -1
  mv "$OUT/nn.json.tmp" "$OUT/nn.json"
fi

# Markdown table (precision, recall, F1, AUC@10px in %, matches per pair).
{
  echo "| row | precision | recall | F1 | AUC@10px | matches / pair |"
  echo "|---|---:|---:|---:|---:|---:|"
  for row in "${ROWS[@]}" "nn|"; do
    name="${row%%|*}"
    file="$OUT/$name/eval.json"; [ "$name" = nn ] && file="$OUT/nn.json"
    # The report is nlohmann's dump(2): one "key": value per line.
    awk -v name="$name" -F': ' '
      { gsub(/[",]/, "", $1); gsub(/[ ,]/, "", $2); gsub(/ /, "", $1); v[$1] = $2 }
      END { for (k in v) if (k ~ /^auc_at_/) auc = v[k];
            printf "| %s | %.1f%% | %.1f%% | %.1f%% | %.1f%% | %.1f |\n", name, 100 * v["precision"],
                   100 * v["recall"], 100 * v["f1"], 100 * auc, v["matches_per_pair"] }' "$file"
  done
} | tee "$OUT/ablations.md"
