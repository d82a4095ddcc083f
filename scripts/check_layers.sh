#!/usr/bin/env bash
# Fails on an include that runs up a layer. The layers are the table between
# "layers:begin" and "layers:end" in docs/ARCHITECTURE.md: a file in folder F
# may include its own folder and folders of a lower layer, nothing else.
# Usage: scripts/check_layers.sh [REPO_ROOT]   (exit 0: clean, 1: violations)
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
table="$root/docs/ARCHITECTURE.md"
[ -f "$table" ] || { echo "check_layers: $table not found" >&2; exit 2; }

declare -A layer
while IFS='|' read -r _ number folders _; do
  number=${number//[[:space:]]/}
  [[ $number =~ ^[0-9]+$ ]] || continue
  for folder in ${folders//\`/}; do layer[$folder]=$number; done
done < <(sed -n '/layers:begin/,/layers:end/p' "$table")
[ ${#layer[@]} -gt 0 ] || { echo "check_layers: no layer table in $table" >&2; exit 2; }

violations=0
cd "$root"
for folder in $(find . -mindepth 1 -maxdepth 1 -type d ! -name '.*' ! -name 'build*' ! -name runs ! -name docs \
                  ! -name models ! -name scripts ! -name cmake -printf '%f\n' | sort); do
  if ! find "$folder" -name '*.h' -o -name '*.cc' | grep -q .; then continue; fi
  if [ -z "${layer[$folder]:-}" ]; then
    echo "$folder/: not in the layer table of docs/ARCHITECTURE.md (add it to a layer)"
    violations=$((violations + 1))
    continue
  fi
  own=${layer[$folder]}
  while IFS=: read -r file line text; do
    target=$(sed -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"([^/"]+)\/.*/\1/' <<< "$text")
    [ "$target" = "$folder" ] && continue
    if [ -z "${layer[$target]:-}" ]; then
      echo "$file:$line: includes $target/, which is not in the layer table"
      violations=$((violations + 1))
    elif [ "${layer[$target]}" -ge "$own" ]; then
      echo "$file:$line: $folder/ (layer $own) includes $target/ (layer ${layer[$target]}): an include up or across a layer"
      violations=$((violations + 1))
    fi
  done < <(grep -rnE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"[^/"]+/' "$folder" --include='*.h' --include='*.cc' || true)
done
if [ "$violations" -gt 0 ]; then
  echo "check_layers: $violations violation(s)"
  exit 1
fi
echo "check_layers: no include runs up a layer (${#layer[@]} folders)"
