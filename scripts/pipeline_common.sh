# Shared helpers of the benchmark pipelines (sourced, not run).
# Every step is resumable: the sceneglue commands skip finished items and the
# steps below skip outputs that exist.
set -euo pipefail

SG="${SG:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/build/apps/sceneglue}"
MATCHER="${MATCHER:-sceneglue}"
MAX_KEYPOINTS="${MAX_KEYPOINTS:-4096}"
[ -x "$SG" ] || { echo "error: $SG not found (run scripts/build.sh or set SG)" >&2; exit 1; }

STEP=0
step() {  # step TOTAL "title"
  STEP=$((STEP + 1))
  echo "[$STEP/$1] $2"
}

match_args() {  # the matcher options of $MATCHER
  if [ "$MATCHER" = nn ]; then echo "--matcher nn --ratio 0.8"; else echo "--matcher sceneglue"; fi
}

# Names of an HLoc query list (first column, comments skipped).
query_names() { cat "$@" | grep -v '^\s*#' | awk 'NF { print $1 }'; }

# db_pairs MODEL OUT K: covisibility pairs of the reference model, or pose
# pairs when it has no 3D points; $PAIRS_DB (HLoc's list) wins when set.
db_pairs() {
  if [ -n "${PAIRS_DB:-}" ]; then cp "$PAIRS_DB" "$2"; return; fi
  [ -f "$2" ] && return
  "$SG" pairs covisibility --reference "$1" --num-matched "$3" --out "$2"
  [ -s "$2" ] || "$SG" pairs poses --reference "$1" --num-matched "$3" --out "$2"
}

# query_pairs FEATURES QUERIES DB OUT K: VLAD retrieval of the K most similar
# references per query; $PAIRS_QUERY (HLoc's list) wins when set.
query_pairs() {
  if [ -n "${PAIRS_QUERY:-}" ]; then cp "$PAIRS_QUERY" "$4"; return; fi
  [ -f "$4" ] && return
  "$SG" pairs retrieval --features "$1" --image-list "$2" --ref-list "$3" --num-matched "$5" --out "$4"
}
