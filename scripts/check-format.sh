#!/usr/bin/env bash
# Style check: fails, listing them, when clang-format 14 with the repository's
# .clang-format would change any tracked C++ file. Run by ctest (test
# format_check, label style) and so by scripts/test.sh.
#
# Usage: check-format.sh          check; exit 1 listing the files that differ
#        check-format.sh --fix    rewrite those files in place
#        check-format.sh FILE...  check (or, after --fix, rewrite) only these
#
# Only clang-format 14 (Debian bookworm's, scripts/install-deps.sh): another
# version formats some constructs differently and would flag clean files.
set -euo pipefail
cd "$(dirname "$0")/.."

fix=0
if [ "${1:-}" = --fix ]; then
  fix=1
  shift
fi

cf=""
for c in "${CLANG_FORMAT:-}" clang-format-14 clang-format; do
  [ -n "$c" ] && command -v "$c" >/dev/null || continue
  if "$c" --version | grep -q 'version 14\.'; then
    cf=$c
    break
  fi
done
if [ -z "$cf" ]; then
  echo "check-format: no clang-format 14 found (bash scripts/install-deps.sh installs clang-format-14)" >&2
  exit 1
fi

if [ "$#" -gt 0 ]; then
  files=("$@")
else
  if ! git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    echo "check-format: not a git checkout; name the files to check" >&2
    exit 1
  fi
  mapfile -t files < <(git ls-files -- '*.cpp' '*.h' '*.hpp' '*.cc')
fi
if [ "${#files[@]}" -eq 0 ]; then
  echo "check-format: no C++ files to check" >&2
  exit 1
fi

if [ "$fix" = 1 ]; then
  "$cf" -i --style=file "${files[@]}"
  echo "check-format: formatted ${#files[@]} files with $cf"
  exit 0
fi

# --dry-run -Werror reports every place as "FILE:LINE:COL: error: code should
# be clang-formatted"; anything else on stderr (a bad .clang-format, a missing
# file) is an error of the check itself.
err=$(mktemp)
trap 'rm -f "$err"' EXIT
rc=0
"$cf" --dry-run -Werror --style=file "${files[@]}" 2>"$err" >/dev/null || rc=$?
if [ "$rc" -eq 0 ]; then
  echo "check-format: all ${#files[@]} files formatted ($cf)"
  exit 0
fi
mapfile -t flagged < <(sed -n 's/^\(.*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' "$err" |
  sort | uniq -c | awk '{ printf "  %s (%d places)\n", $2, $1 }')
if [ "${#flagged[@]}" -eq 0 ]; then
  echo "check-format: $cf failed (exit $rc):" >&2
  cat "$err" >&2
  exit 1
fi
echo "check-format: ${#flagged[@]} of ${#files[@]} files differ from $cf's formatting:"
printf '%s\n' "${flagged[@]}"
echo "check-format: 'bash scripts/check-format.sh --fix' rewrites them; 'clang-format-14 --dry-run FILE' shows where"
exit 1
