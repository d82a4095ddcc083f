#!/usr/bin/env bash
# Scale-out benchmark on the real Aachen v1.0 pair lists (85,515 db + 46,100
# query pairs; ../shared/data/pairs/aachen) with synthetic features for their
# image names: 4 `match` workers, `merge`, single-writer `import`; then 1% new
# pairs and the same steps again. Prints wall time and peak RSS of every step.
#   bench/scale_out_aachen.sh OUT [KEYPOINTS]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:?usage: $0 OUT [KEYPOINTS]}"
K="${2:-64}"
SG=build/apps/sceneglue
P="${SCENEGLUE_SHARED:-../shared}/data/pairs/aachen"
mkdir -p "$OUT"
step() {  # step NAME CMD...: runs CMD under /usr/bin/time, appends "NAME wall_s peak_mb" to OUT/steps.txt
  local name=$1; shift
  /usr/bin/time -f "%e %M" -o "$OUT/.time" "$@" > "$OUT/$name.log" 2>&1
  read -r wall kb < "$OUT/.time"
  printf '%-24s %8.2f s %8.1f MB\n' "$name" "$wall" "$(echo "$kb / 1024" | bc -l)" | tee -a "$OUT/steps.txt"
}
: > "$OUT/steps.txt"
# The lists have no final newline: add one between them.
{ cat "$P/pairs-db-covis20.txt"; echo; cat "$P/pairs-query-netvlad50.txt"; echo; } > "$OUT/pairs.txt"
echo "pairs: $(grep -c . "$OUT/pairs.txt")"
[ -f "$OUT/features.h5" ] || step features build/bench/bench_synthetic_features --keypoints "$K" --out "$OUT/features.h5" "$OUT/pairs.txt"
run_all() {  # run_all TAG PAIRS
  for k in 0 1 2 3; do
    step "$1-match-w$k" "$SG" match --pairs "$2" --features "$OUT/features.h5" --matcher nn --ratio 0.8 \
      --out "$OUT/matches.h5" --worker "$k/4"
  done
  step "$1-merge" "$SG" merge --out "$OUT/matches.h5" --workers 4 --pairs "$2"
  step "$1-import" "$SG" import --database "$OUT/database.db" --features "$OUT/features.h5" --matches "$OUT/matches.h5" \
    --pairs "$2" --colmap-version 3.8 --only-new
}
run_all full "$OUT/pairs.txt"
# 1% new pairs: random db-db pairs not in the lists.
python3 - "$OUT/pairs.txt" "$OUT/pairs_plus.txt" <<'PY'
import random, sys
pairs = [l.split() for l in open(sys.argv[1]) if l.strip()]
have = {tuple(sorted(p)) for p in pairs}
db = sorted({n for p in pairs for n in p if n.startswith("db/")})
rng = random.Random(1)
new = []
while len(new) < len(pairs) // 100:
    a, b = rng.sample(db, 2)
    if tuple(sorted((a, b))) not in have:
        have.add(tuple(sorted((a, b))))
        new.append((a, b))
with open(sys.argv[2], "w") as f:
    for p in pairs + new:
        f.write(" ".join(p) + "\n")
print(f"{len(new)} new pairs")
PY
run_all plus1pct "$OUT/pairs_plus.txt"
awk '{ t[$1 ~ /^full/ ? "full" : ($1 ~ /^plus/ ? "plus" : "other")] += $2 } END { printf "total full %.1f s, +1%% rerun %.1f s (%.1f%%)\n", t["full"], t["plus"], 100 * t["plus"] / t["full"] }' "$OUT/steps.txt" | tee -a "$OUT/steps.txt"
