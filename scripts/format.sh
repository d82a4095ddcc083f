#!/usr/bin/env bash
# clang-format (.clang-format) over the C++ of the repository.
#   scripts/format.sh            format every tracked .cc / .h in place
#   scripts/format.sh --check    list the files that are not formatted; exit 1 if any
# CTest runs the check (test format_check), so a change that leaves a file unformatted fails the suite.
set -euo pipefail
cd "$(dirname "$0")/.."
CLANG_FORMAT="${CLANG_FORMAT:-$(command -v clang-format || command -v clang-format-14 || true)}"
[ -n "$CLANG_FORMAT" ] || { echo "format: clang-format not found (scripts/setup.sh installs it)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cc' '*.h' 2>/dev/null || find . -path ./build -prune -o \( -name '*.cc' -o -name '*.h' \) -print)
if [ "${1:-}" = "--check" ]; then
  bad=0
  for f in "${files[@]}"; do
    if ! "$CLANG_FORMAT" --style=file "$f" | cmp -s - "$f"; then
      echo "not formatted: $f (scripts/format.sh)"
      bad=$((bad + 1))
    fi
  done
  [ "$bad" -eq 0 ] || { echo "format: $bad file(s) to format"; exit 1; }
  echo "format: ${#files[@]} files formatted"
else
  "$CLANG_FORMAT" --style=file -i "${files[@]}"
fi
