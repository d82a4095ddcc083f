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
